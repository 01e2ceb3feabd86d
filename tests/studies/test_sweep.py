"""Sweeps (generator/studies/sweep, docs/sweeps.md): the file format and its errors, the points, one kernel per
structure, rows equal to separate runs, failures as rows, --resume, Ctrl-C, and Dask (bit for bit, and a worker
killed mid-sweep)."""
from __future__ import annotations

import csv
import dataclasses
import os
import signal
import threading
from pathlib import Path

import numpy as np
import pytest

from generator import api, cli
from generator.studies.sweep import run as R
from generator.studies.sweep.point import Kernels, prepare
from generator.studies.sweep.spec import points, read_sweep, sweep_from_dict

RUN = {"rtol": 2e-4, "atol": 2e-7, "integrator": "rodas"}


def write(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


GRID = '''scene = "cantilever"
[axes]
"motion.Omega_s" = [2.0, 4.0]
"motion.T_s" = { start = 5.0, stop = 15.0, num = 3 }
[run]
rtol = 1e-8
atol = 1e-11
'''


def test_a_grid_varies_the_last_axis_fastest_and_lists_zip():
    spec = sweep_from_dict({"scene": "cantilever", "axes": {"motion.Omega_s": [1.0, 2.0],
                                                            "motion.T_s": {"start": 5.0, "stop": 7.0, "num": 3}}})
    assert points(spec) == [{"motion.Omega_s": a, "motion.T_s": b} for a in (1.0, 2.0) for b in (5.0, 6.0, 7.0)]
    zipped = sweep_from_dict({"scene": "cantilever", "sample": {"kind": "list"},
                              "axes": {"motion.Omega_s": [1.0, 2.0], "beam.hub_radius": [0.0, 0.5]}})
    assert points(zipped) == [{"motion.Omega_s": 1.0, "beam.hub_radius": 0.0},
                              {"motion.Omega_s": 2.0, "beam.hub_radius": 0.5}]


def test_a_latin_hypercube_has_one_point_per_stratum_and_its_seed_fixes_it():
    data = {"scene": "cantilever", "sample": {"kind": "lhs", "n": 50, "seed": 3},
            "axes": {"motion.Omega_s": {"start": 2.0, "stop": 6.0}, "motion.T_s": {"start": 5.0, "stop": 20.0}}}
    pts = points(sweep_from_dict(data))
    assert pts == points(sweep_from_dict(data)) and pts != points(sweep_from_dict(dict(data, sample={"kind": "lhs",
                                                                                                    "n": 50, "seed": 4})))
    for name, (lo, hi) in (("motion.Omega_s", (2.0, 6.0)), ("motion.T_s", (5.0, 20.0))):
        strata = sorted(int((p[name] - lo) / (hi - lo) * 50) for p in pts)
        assert strata == list(range(50))


@pytest.mark.parametrize("text,message", [
    ('scene = "cantilever"\n[axes]\n"motion.T_s" = [-1.0]\n', "point 0 (motion.T_s = -1.0): motion.T_s must be"),
    ('scene = "nowhere"\n[axes]\n"motion.T_s" = [1.0]\n', "scene nowhere: no such scene file"),
    ('scene = "cantilever"\n[axes]\n"motion.T_s" = {start = 1.0, stop = 2.0}\n', 'axes."motion.T_s".num is missing'),
    ('scene = "cantilever"\n[axes]\n"beam.colour" = [1.0]\n', "unknown key 'beam.colour'"),
    ('scene = "cantilever"\nspeed = 1\n[axes]\n"motion.T_s" = [1.0]\n', "unknown key 'speed'"),
    ('scene = "cantilever"\n[sample]\nkind = "lhs"\n[axes]\n"motion.T_s" = [1.0]\n', "sample.n must be"),
    ('scene = "cantilever"\n[sample]\nkind = "list"\n[axes]\n"motion.T_s" = [1.0, 2.0]\n"motion.Omega_s" = [1.0]\n',
     "need the same length"),
    ('scene = "cantilever"\n[axes]\nmethod = ["mixed", "fast"]\n', "point 1 (method = 'fast'): method must be"),
    ('scene = "cantilever"\n[run]\nspeed = 2\n[axes]\n"motion.T_s" = [1.0]\n', "unknown key 'run.speed'"),
])
def test_a_bad_sweep_is_one_line_exit_2_and_nothing_runs(tmp_path, capsys, text, message):
    path = write(tmp_path, text)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out" / "sweep.csv").exists()


def test_rows_match_separate_simulate_runs_with_one_kernel(tmp_path, capsys):
    """Six points, one general kernel; each row's metrics equal a separate `simulate` of that scene (its own
    specialised kernel) to the run's tolerance, on the output grid."""
    path = write(tmp_path, GRID)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert "kernels: 1 (mixed_5_5_5_5)" in capsys.readouterr().err
    rows = R.read_table(tmp_path / "out" / "sweep.csv")
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    for r in rows[::2]:
        scene = api.load_scene("cantilever")
        scene = dataclasses.replace(scene, motion=dataclasses.replace(scene.motion, Omega_s=r["motion.Omega_s"],
                                                                      T_s=r["motion.T_s"]))
        res = api.simulate(scene, rtol=1e-8, atol=1e-11)
        k = int(np.argmax(np.abs(res.u2)))
        assert r["peak_abs_u2"] == pytest.approx(abs(res.u2[k]), rel=1e-6)
        assert r["t_peak"] == pytest.approx(res.t[k]) and r["u2_end"] == pytest.approx(res.u2[-1], rel=1e-4, abs=1e-9)
        assert r["max_abs_u1"] == pytest.approx(np.max(np.abs(res.u1)), rel=1e-6)
        assert r["steps"] > 0 and r["wall_s"] > 0


def test_the_finished_table_is_sorted_by_point_and_its_peak_is_signed(tmp_path):
    """Rows stream in finish order; the finished sweep.csv has them by point, each line as the journal wrote it,
    with the signed peak_u2 beside peak_abs_u2 (u2 where |u2| peaks, as simulate's u2 has it: the spin-up's lag is
    negative), from the compiled batch and from a point at a time (radau) alike."""
    names = ["motion.Omega_s", *R.METRICS[:2], "point", "peak_u2"]
    journal = tmp_path / "sweep.csv"
    writer = R.TableWriter(journal, names, append=False)
    for k in (2, 0, 1):  # as three chunks might finish
        writer.write({"motion.Omega_s": float(k), "peak_abs_u2": 0.1 * k, "t_peak": 1.0, "point": k,
                      "peak_u2": -0.1 * k})
    writer.close()
    before = journal.read_text().splitlines()
    R.complete_table(journal)
    after = journal.read_text().splitlines()
    assert after == [before[0], before[2], before[3], before[1]]
    assert R.columns(sweep_from_dict({"scene": "cantilever", "axes": {"motion.T_s": [5.0]}}))[:11] == [
        "motion.T_s", "peak_abs_u2", "t_peak", "u2_end", "max_abs_u1", "status", "message", "steps", "wall_s",
        "point", "peak_u2"]  # the sweep format's columns in its order (docs/sweeps.md), then the new ones
    scene = api.load_scene("cantilever")
    for integrator in ("native", "radau"):
        spec = sweep_from_dict({"scene": "cantilever", "run": {"rtol": 1e-6, "atol": 1e-9, "integrator": integrator},
                                "axes": {"motion.Omega_s": [6.0, 2.0, 4.0]}})
        summary = R.run_sweep(spec, tmp_path / integrator, workers=2)
        with summary["path"].open(newline="") as fh:
            rows = list(csv.DictReader(fh))
        assert [r["point"] for r in rows] == ["0", "1", "2"]
        for r in rows:
            omega = float(r["motion.Omega_s"])
            res = api.simulate(dataclasses.replace(scene, motion=dataclasses.replace(scene.motion, Omega_s=omega)),
                               rtol=1e-6, atol=1e-9, integrator=integrator)
            k = int(np.argmax(np.abs(res.u2)))
            assert float(r["peak_u2"]) < 0 and float(r["peak_abs_u2"]) == -float(r["peak_u2"])
            assert float(r["peak_u2"]) == pytest.approx(res.u2[k], rel=1e-4)


def test_methods_and_counts_as_axes_build_one_kernel_each_and_failures_are_rows(tmp_path):
    """A method axis with cl (which diverges at 6 rad/s) and a counts axis: a kernel per (method, counts), the
    diverged points are rows that say why and when."""
    spec = sweep_from_dict({"scene": "cantilever", "run": RUN,
                            "axes": {"method": ["mixed", "cl"], "modes.counts": [3, 4], "motion.Omega_s": [6.0]}})
    summary = R.run_sweep(spec, tmp_path, workers=2)
    assert summary["kernels"] == ["cl_3_3", "cl_4_4", "mixed_3_3_3_3", "mixed_4_4_4_4"]
    rows = R.read_table(summary["path"])
    assert [r["status"] for r in rows] == ["ok", "ok", "diverged", "diverged"]
    assert all("exceeds 10 m (at t = " in r["message"] for r in rows if r["status"] == "diverged")


def test_batched_rows_equal_the_per_point_rows_bit_for_bit():
    """The rows of chunks run in one call into the compiled loop (run_points) are the rows of one simulate.run a
    point (run_point), to the bit, over a grid with points that pass, diverge (cl, and mixed spun up in 0.5 s) and
    stop at the slope limit (exact, spun up in 0.5 s), and a point whose scene fails (a zero-length run)."""
    from generator.studies.sweep.point import run_point, run_points

    spec = sweep_from_dict({"scene": "cantilever", "run": RUN,
                            "axes": {"method": ["mixed", "cl", "exact"], "modes.counts": [3],
                                     "motion.Omega_s": [6.0, 30.0], "motion.T_s": [0.5, 15.0]}})
    todo = prepare(spec)
    todo.append(dataclasses.replace(todo[0], index=len(todo), scene=dataclasses.replace(todo[0].scene, t_end=0.005)))
    kernels = Kernels()
    strip = lambda rows: [{k: v for k, v in r.items() if k not in ("wall_s", "loop_s")} for r in rows]  # noqa: E731
    batched = run_points(todo, kernels, spec.run)
    assert strip(batched) == strip([run_point(p, kernels, spec.run) for p in todo])
    status = [r["status"] for r in batched]
    assert status == ["diverged", "ok"] * 2 + ["diverged"] * 4 + ["failed", "ok"] * 2 + ["failed"]
    assert all(r["message"].startswith("the slope |u2,x| reached") for r in batched[8:12:2])
    assert "dt_out" in batched[-1]["message"] and "peak_abs_u2" not in batched[-1]
    assert all(0 < r["loop_s"] < r["wall_s"] for r in batched[:-1])


def test_resume_runs_only_the_missing_points(tmp_path):
    spec = read_sweep(write(tmp_path, GRID.replace("rtol = 1e-8\natol = 1e-11", 'rtol = 2e-4\natol = 2e-7\n'
                                                                           'integrator = "rodas"')))
    full = R.run_sweep(spec, tmp_path / "a", workers=1)
    path = full["path"]
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:3]) + "\n")  # keep the header and two rows
    again = R.run_sweep(spec, tmp_path / "a", workers=2, resume=True)
    assert again["ran"] == 4 and again["skipped"] == 2
    reference = R.run_sweep(spec, tmp_path / "b", workers=1)
    strip = lambda rows: [{k: v for k, v in r.items() if k not in ("wall_s", "loop_s")} for r in rows]  # noqa: E731
    assert strip(R.read_table(path)) == strip(R.read_table(reference["path"]))


def test_ctrl_c_keeps_every_finished_row(tmp_path):
    """SIGINT mid-sweep: the run stops after the chunks in flight, every row in the table is whole, and --resume
    then completes the sweep."""
    spec = sweep_from_dict({"scene": "cantilever", "run": RUN,
                            "axes": {"motion.Omega_s": {"start": 2.0, "stop": 6.0, "num": 40},
                                     "motion.T_s": {"start": 5.0, "stop": 20.0, "num": 25}}})
    seen = []

    def progress(done, total):
        seen.append(done)
        if done >= 50 and len(seen) == 1 + next(i for i, d in enumerate(seen) if d >= 50):  # once, past 50 rows
            threading.Thread(target=signal.raise_signal, args=(signal.SIGINT,)).start()

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # Python's own, whatever the runner set
    try:
        with pytest.raises(KeyboardInterrupt):
            R.run_sweep(spec, tmp_path, workers=2, progress=progress)
    finally:
        signal.signal(signal.SIGINT, previous)
    with (tmp_path / "sweep.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert 50 <= len(rows) < 1000 and all(r["status"] == "ok" and r["point"] for r in rows)
    rest = R.run_sweep(spec, tmp_path, workers=2, resume=True)
    assert rest["ran"] == 1000 - len(rows) and len(R.read_table(rest["path"])) == 1000


def test_a_thread_that_fails_stops_the_sweep_with_its_error_and_keeps_the_rows_written(tmp_path, monkeypatch):
    """A chunk that raises (a full disk, say) is not lost in silence: the sweep stops, waits for the other
    threads, and raises the error; the rows already written stay whole."""
    spec = read_sweep(write(tmp_path, GRID.replace("rtol = 1e-8\natol = 1e-11", 'rtol = 2e-4\natol = 2e-7\n'
                                                                           'integrator = "rodas"')))
    real, calls = R.run_points, []

    def flaky(todo, kernels, run):
        calls.append(len(todo))
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(todo, kernels, run)

    monkeypatch.setattr(R, "run_points", flaky)
    with pytest.raises(OSError, match="No space left"):
        R.run_sweep(spec, tmp_path, workers=2)
    rows = R.read_table(tmp_path / "sweep.csv")
    assert 1 <= len(rows) < 6 and all(r["status"] == "ok" for r in rows)


@pytest.fixture(scope="module")
def client():
    """A two-worker LocalCluster; the tests that need it (and only they) skip without dask.distributed."""
    pytest.importorskip("distributed", reason="dask.distributed is part of the test extra")
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=50)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.slow
def test_dask_gives_the_in_process_rows_bit_for_bit(tmp_path, client):
    spec = sweep_from_dict({"scene": "cantilever", "run": RUN,
                            "axes": {"method": ["mixed", "hdv"], "motion.Omega_s": [2.0, 4.0, 6.0],
                                     "beam.hub_radius": [0.0, 1.0]}})
    a = R.run_sweep(spec, tmp_path / "dask", dask=client)
    b = R.run_sweep(spec, tmp_path / "threads", workers=2)
    strip = lambda rows: [{k: v for k, v in r.items() if k not in ("wall_s", "loop_s")} for r in rows]  # noqa: E731
    ra, rb = strip(R.read_table(a["path"])), strip(R.read_table(b["path"]))
    assert len(ra) == 12 and ra == rb


def test_a_worker_killed_mid_sweep_loses_no_rows(tmp_path, client):
    """One of the two workers dies after the first rows arrive; the scheduler reruns its tasks, and every point is
    in the table exactly once."""
    from generator.studies.sweep.distributed import run_on_dask

    spec = sweep_from_dict({"scene": "cantilever", "run": RUN,
                            "axes": {"motion.Omega_s": {"start": 2.0, "stop": 6.0, "num": 20},
                                     "motion.T_s": {"start": 5.0, "stop": 20.0, "num": 10}}})
    todo = prepare(spec)
    pids = client.run(os.getpid)  # {worker address: process id}
    rows = []
    for chunk in run_on_dask(todo, spec.run, client, Kernels()):
        if not rows:
            os.kill(pids[sorted(pids)[0]], signal.SIGKILL)
        rows.extend(chunk)
    assert sorted(r["point"] for r in rows) == list(range(200))
    assert all(r["status"] == "ok" for r in rows)


def test_estimate_error_adds_each_points_estimate_as_columns(tmp_path):
    """``estimate_error = true``: every row adds err_u1, err_u2 and their modal, time and model parts, the same
    numbers as pipeline.error_estimate of that point's run on the same general kernel; without it, no such column."""
    from generator.pipeline import error_estimate, simulate
    from generator.studies.sweep.point import error_column_names

    base = {"scene": "cantilever", "method": "mixed", "run": {"t_end": 2.0}, "axes": {"motion.Omega_s": [4.0, 8.0]}}
    assert not [c for c in R.columns(sweep_from_dict(base)) if c.startswith("err_")]
    with pytest.raises(api.InputError, match="estimate_error"):
        sweep_from_dict({**base, "estimate_error": "yes"})
    spec = sweep_from_dict({**base, "estimate_error": True})
    summary = R.run_sweep(spec, tmp_path, workers=1)
    with summary["path"].open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[-len(error_column_names(False)):] == error_column_names(False)
    for row, point in zip(rows, prepare(spec), strict=True):
        assert row["status"] == "ok"
        result = simulate(point.scene, method="mixed", t_end=2.0, specialize=False)
        est = error_estimate(result, point.scene, "mixed", specialize=False)
        for name in ("u1", "u2"):
            assert float(row[f"err_{name}"]) == est.total[name]
            parts = sum(float(row[f"err_{name}_{k}"]) for k in ("modal", "time", "model"))
            assert parts == pytest.approx(float(row[f"err_{name}"]), rel=1e-12)
        assert float(row["err_u2_model"]) > 0  # mixed is von Kármán's: it differs from exact at its counts
