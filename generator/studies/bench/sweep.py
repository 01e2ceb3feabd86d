"""Sweep throughput (issue 18): points per second in-process (1 and 2 threads; 1, 2 and N points), on a Dask
LocalCluster (1 and 2 workers), and the per-point path (one ``simulate.run`` a point, as before the batched entry
point) beside them, with the share of a point's time spent outside the compiled loop.

The scene is the paper's cantilever spin-up at its default counts, with Rodas5P at rtol 2e-4, atol 2e-7 (the
tolerance at which bench found an error of 1e-6 m), Omega_s and T_s swept over a grid. The kernel is built and
bound and the points prepared before the clock starts. Every figure is the median of ``repeats`` rounds, each
round running every configuration once (a sweep of one or two points ten or twenty times), so that they share the
machine's state side by side.

"Outside the compiled loop" is a core's wall time per point minus the loop's own time, over the loop's time:
(threads used x the sweep's wall time / points - the mean loop time) / the mean loop time, the loop timed in C
around each integration (``loop_s``; runtime/batch.py). It holds everything else: the rows' numbers, the Python of
the chunks and the table, threads waiting for the GIL, starting and joining the threads, and cores idle at the end
of a sweep. "Of it in the chunks' calls" is the part spent inside the calls that run the points (point.run_points:
the batch call, its rows' numbers and its Python), summed over the threads: the cost that every point pays,
without the sweep's fixed cost of starting, joining and waiting for its threads. "Cores busy" is the
process's CPU time over the wall time: about 2 where two threads had both cores, less where the machine's other
work took one.
"""
from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from ..common import markdown_table

RUN = {"rtol": 2e-4, "atol": 2e-7, "integrator": "rodas"}
#: A sweep of fewer points than this runs SMALL_POINTS // points times a round (one of a few ms is noisy)
SMALL_POINTS = 20


def _spec(n: int):
    from ..sweep.spec import sweep_from_dict

    side = max(1, int(round(n ** 0.5)))
    axes = {"motion.Omega_s": {"start": 2.0, "stop": 6.0, "num": side},
            "motion.T_s": {"start": 10.0, "stop": 20.0, "num": max(1, n // side)}} if n > 2 else \
        {"motion.Omega_s": [6.0, 5.0][:n]}
    return sweep_from_dict({"scene": "cantilever", "axes": axes, "run": RUN})


def _share(wall: float, cores: int, loops: list[float]) -> float:
    """The time outside the compiled loop over the loop's time (this module's docstring)."""
    loop = statistics.fmean(loops)
    return (cores * wall / len(loops) - loop) / loop


def _medians(points: int, workers: int, samples: list[tuple]) -> dict:
    rates, shares, cores, threads, in_chunks = zip(*samples, strict=True)
    out = {"points": points, "workers": workers, "threads_used": max(threads),
           "points_per_s": statistics.median(rates), "overhead_share": statistics.median(shares),
           "cores_busy": statistics.median(cores)}
    if None not in in_chunks:
        out["in_chunks_share"] = statistics.median(in_chunks)
    return out


def study(sizes=(1, 2, 400), workers=(1, 2), repeats: int = 3, dask_workers=(1, 2), dask_points: int = 400) -> dict:
    from ..sweep.point import Kernels, prepare, run_point
    from ..sweep.run import TableWriter, _run_threads, columns, read_table

    out: dict = {"in_process": [], "per_point": [], "dask": [], "run": RUN}
    kernels = Kernels()
    cases = []
    for n in sizes:
        spec = _spec(n)
        todo = prepare(spec)
        kernels.parameters(todo[0], kernels.kernel(todo[0]))
        cases += [(n, w, spec, todo) for w in workers]
    got: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(repeats):
            for n, w, spec, todo in cases:
                for j in range(max(1, SMALL_POINTS // n)):  # a sweep of a point or two, many times
                    path = Path(tmp) / f"in-{n}-{w}-{r}-{j}.csv"
                    writer = TableWriter(path, columns(spec), append=False)
                    start, cpu, used = time.perf_counter(), time.process_time(), {}
                    _run_threads(todo, kernels, spec.run, writer, w, None, used)
                    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
                    writer.close()
                    loops = [x["loop_s"] for x in read_table(path)]
                    in_chunks = (used["chunk_s"] - sum(loops)) / sum(loops)
                    got.setdefault((n, w), []).append((len(todo) / wall, _share(wall, used["threads"], loops),
                                                       cpu / wall, used["threads"], in_chunks))
            # the per-point path at N points on one thread, in the same round
            n, _, spec, todo = cases[-1]
            start, cpu = time.perf_counter(), time.process_time()
            rows = [run_point(p, kernels, spec.run) for p in todo]
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu
            got.setdefault("per_point", []).append((len(todo) / wall, _share(wall, 1, [x["loop_s"] for x in rows]),
                                                    cpu / wall, 1, None))
    for (n, w, _, todo) in cases:
        out["in_process"].append(_medians(len(todo), w, got[(n, w)]))
    out["per_point"].append(_medians(len(cases[-1][3]), 1, got["per_point"]))
    batched = next(r for r in out["in_process"] if r["points"] == len(cases[-1][3]) and r["workers"] == 1)
    out["batched_over_per_point"] = batched["points_per_s"] / out["per_point"][0]["points_per_s"]
    if dask_workers:
        out["dask"] = _dask(dask_points, dask_workers, repeats, kernels)
    return out


def _dask(n: int, counts, repeats: int, kernels) -> list[dict]:
    from distributed import Client, LocalCluster

    from ..sweep.distributed import run_on_dask
    from ..sweep.point import prepare

    spec = _spec(n)
    todo = prepare(spec)
    rows = []
    for w in counts:
        cluster = LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=50)
        client = Client(cluster)
        try:
            list(run_on_dask(todo[:w * 8], spec.run, client, kernels))  # warm: libraries shipped and loaded
            rates, shares = [], []
            for _ in range(repeats):
                start = time.perf_counter()
                got = [row for chunk in run_on_dask(todo, spec.run, client, kernels) for row in chunk]
                wall = time.perf_counter() - start
                rates.append(len(got) / wall)
                shares.append(_share(wall, w, [x["loop_s"] for x in got]))
            rows.append({"points": len(todo), "workers": w, "points_per_s": statistics.median(rates),
                         "overhead_share": statistics.median(shares)})
        finally:
            client.close()
            cluster.close()
    return rows


def table(result: dict) -> str:
    rows = []
    for where, key in (("threads", "in_process"), ("threads, per-point path", "per_point"),
                       ("Dask LocalCluster", "dask")):
        for r in result.get(key, []):
            rows.append((where, r["points"], r["workers"], r.get("threads_used", ""), f"{r['points_per_s']:.0f}",
                         f"{100 * r['overhead_share']:.0f} %",
                         f"{100 * r['in_chunks_share']:.0f} %" if "in_chunks_share" in r else "",
                         f"{r['cores_busy']:.2f}" if "cores_busy" in r else ""))
    lines = markdown_table(["where", "points", "workers", "threads used", "points/s", "outside the compiled loop",
                            "of it in the chunks' calls", "cores busy"], rows)
    if "batched_over_per_point" in result:
        lines.append(f"\nbatched / per-point path at {result['per_point'][0]['points']} points, one thread: "
                     f"{result['batched_over_per_point']:.2f}x the points per second")
    return "\n".join(lines)
