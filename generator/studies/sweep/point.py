"""One point of a sweep: its scene, the general kernel of its structure with the point's parameters bound, and
its row of metrics (generator/studies/sweep/run.py writes the rows; distributed.py runs them on Dask)."""
from __future__ import annotations

import hashlib
import threading
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...errors import InputError
from .spec import SweepSpec, point_scene, points

METRICS = ("peak_abs_u2", "t_peak", "u2_end", "max_abs_u1", "status", "message", "steps", "wall_s")
#: after the columns of the sweep format (docs/sweeps.md): ``peak_u2`` is u2 where |u2| peaks, signed, as
#: ``simulate`` writes it
EXTRA = ("point", "peak_u2", "method", "counts", "loop_s", "n_rejected", "nfev", "njev", "nlu")


def error_column_names(spatial: bool) -> list[str]:
    """The columns a sweep with ``estimate_error`` adds (docs/sweeps.md): per output (u1, u2; u3, phi in 3-D)
    ``err_NAME`` and its parts ``err_NAME_modal``, ``err_NAME_time``, ``err_NAME_model``
    (``analysis.error_estimate.flat``), then ``err_wall_s``, the estimate's time."""
    from ...analysis.error_estimate import PART_KEYS

    names = ("u1", "u2", "u3", "phi") if spatial else ("u1", "u2")
    return [f"err_{n}{'' if not s else '_' + s}" for n in names for s in ("", *(k for k, _ in PART_KEYS))] + [
        "err_wall_s"]




@dataclass
class Point:
    index: int
    values: dict
    scene: object
    method: str
    #: what the point's parameter array depends on besides its structure: the sweep's base scene and the axes
    #: that are not the motion or the run length (every point's scene is the base with its axis values set)
    par_key: str = ""
    #: the row adds the point's error estimate (the sweep's ``estimate_error``: :func:`error_columns`)
    estimate: bool = False

    @property
    def structure(self) -> tuple:
        """What a kernel is chosen by: the method, the counts and the derivation features (a general kernel
        takes every other number of the scene as a run-time parameter)."""
        return (self.method, self.scene.counts.as_tuple(), self.scene.rotary_inertia)


def prepare(spec: SweepSpec) -> list[Point]:
    """Every point with its validated scene, before anything runs (one bad point: InputError, nothing run)."""
    base = hashlib.sha256(repr((spec.base, str(spec.base_dir))).encode()).hexdigest()[:16]
    return [Point(k, p, *point_scene(spec, p, k), par_key=_parameter_key(base, p), estimate=spec.estimate_error)
            for k, p in enumerate(points(spec))]


def _parameter_key(base: str, values: dict) -> str:
    """A point's parameter key: its base scene and its axis values but the motion's and the run length's, which
    the parameter array does not hold (a kernel takes the motion as a program of its own)."""
    return repr((base, sorted((k, v) for k, v in values.items() if not k.startswith("motion.") and k != "run.t_end")))


class Kernels:
    """The general kernels of a sweep, one per structure, built once (thread-safe), the parameter arrays (and
    slope tables) of its distinct scenes, and its output grids."""

    def __init__(self, loader: Callable | None = None):
        self._lock = threading.Lock()
        self._kernels: dict[tuple, object] = {}
        self._pars: dict[tuple, tuple] = {}
        self._grids: dict[tuple, object] = {}
        self._loader = loader

    def kernel(self, point: Point):
        key = point.structure
        with self._lock:
            if key not in self._kernels:
                if self._loader is not None:
                    self._kernels[key] = self._loader(key)
                else:
                    from ...pipeline import kernel_for_run

                    self._kernels[key] = kernel_for_run(point.scene, point.method, specialize=False)
            return self._kernels[key]

    def parameters(self, point: Point, kernel):
        """The point's parameter array (bound once per distinct scene: tens of milliseconds)."""
        return self.arrays(point, kernel)[0]

    def arrays(self, point: Point, kernel) -> tuple:
        """The point's parameter array and, for a kernel with a slope limit, its slope table
        (runtime.simulate.slope_table; else None), bound once per distinct scene."""
        import numpy as np

        from ...runtime.params import parameter_values
        from ...runtime.simulate import slope_table

        key = (point.structure, point.par_key)
        with self._lock:
            got = self._pars.get(key)
        if got is None:
            par = parameter_values(kernel.meta, point.scene)
            D = slope_table(kernel.meta, point.scene)
            got = (par, None if D is None else np.ascontiguousarray(D, dtype=np.float64))
            with self._lock:
                self._pars[key] = got
        return got

    def grid(self, t_end: float, dt_out: float):
        """The output times of a run (runtime.simulate.output_times), one array per (t_end, dt_out)."""
        from ...runtime.simulate import output_times

        key = (t_end, dt_out)
        got = self._grids.get(key)  # a race builds the same array twice, harmlessly
        if got is None:
            got = self._grids[key] = output_times(t_end, dt_out)
        return got

    @property
    def built(self) -> list[str]:
        return sorted(k.name for k in self._kernels.values())


def _row(point: Point) -> dict:
    row = dict(point.values)
    row.update(point=point.index, method=point.method, counts=",".join(map(str, point.scene.counts.as_tuple())))
    return row


def _status(ok: bool, message: str) -> str:
    return "ok" if ok else ("diverged" if message.startswith("diverged") else "failed")


def run_points(todo: list[Point], kernels: Kernels, run: dict) -> list[dict]:
    """The rows of some points, in their order (never raises for a failed run: the row says why). The points of a
    C kernel with a compiled loop run in one call into it per kernel (runtime.batch: the loop and the row's numbers
    in C, the same bits as run_point's); the others one by one with run_point. A batched row's ``loop_s`` is its
    loop timed in C, its ``wall_s`` that plus its share of the whole call's time outside the loops."""
    from ...runtime.batch import Job, batchable, outcome, run_batch
    from ...runtime.simulate import DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_RTOL, check_run

    start = time.perf_counter()
    rows: list = [None] * len(todo)
    groups: dict[str, tuple] = {}  # kernel name -> (kernel, integrator, [(index, job)])
    rtol, atol = run.get("rtol", DEFAULT_RTOL), run.get("atol", DEFAULT_ATOL)
    dt_out = run.get("dt_out", DEFAULT_DT_OUT)
    alone = 0.0  # the time of the points run one by one
    for i, point in enumerate(todo):
        try:
            kernel = kernels.kernel(point)
            integrator = run.get("integrator") or ("native" if kernel.backend == "c" else "radau")
            if batchable(kernel, integrator):
                par, D = kernels.arrays(point, kernel)
                t_end = check_run(point.scene, run.get("t_end"), dt_out, rtol, atol, integrator)
                job = Job(point.scene.program(), par, kernels.grid(t_end, dt_out),
                          point.scene.beam.L, D)
                groups.setdefault(kernel.name, (kernel, integrator, []))[2].append((i, job))
                continue
        except Exception:  # noqa: BLE001 -- run_point gives the row its reason
            pass
        rows[i] = run_point(point, kernels, run)
        alone += rows[i]["wall_s"]
    batched = []
    for kernel, integrator, items in groups.values():
        try:
            summary = run_batch(kernel, [job for _, job in items], integrator, rtol, atol).tolist()
        except Exception:  # noqa: BLE001 -- the call failed as a whole (no memory): each point's own row says why
            for i, _ in items:
                rows[i] = run_point(todo[i], kernels, run)
                alone += rows[i]["wall_s"]
            continue
        for (i, job), s in zip(items, summary, strict=True):
            got = outcome(kernel, s, job.bound)
            row = _row(todo[i])
            row.update({k: got[k] for k in (*METRICS[:4], "peak_u2") if k in got}, status=_status(got["ok"], got["message"]),
                       message=got["message"], steps=got["stats"]["n_accepted"], loop_s=got["loop_s"],
                       wall_s=got["point_s"], **{k: got["stats"][k] for k in ("n_rejected", "nfev", "njev", "nlu")})
            rows[i] = row
            batched.append(row)
    if batched:  # the call's time outside the C points, shared out
        share = (time.perf_counter() - start - alone - sum(r["wall_s"] for r in batched)) / len(batched)
        for r in batched:
            r["wall_s"] += share
    for point, row in zip(todo, rows, strict=True):  # after the timing: an estimate's runs are not the point's cost
        if point.estimate and row.get("status") != "failed":
            row.update(error_columns(point, run))
    return rows


def error_columns(point: Point, run: dict) -> dict:
    """The point's error estimate as its row's ``err_`` columns (:func:`error_column_names`): the point run once
    more through ``pipeline.simulate`` on its general kernel, then ``pipeline.error_estimate``'s runs (the next
    two rungs of counts, a tenth of the tolerances, the exact method for a model part; general kernels, built
    once per structure). Empty where the estimate cannot be made (the row's message says why the run stopped)."""
    from ...analysis.error_estimate import flat
    from ...pipeline import error_estimate, simulate
    from ...runtime.simulate import DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_RTOL

    start = time.perf_counter()
    rtol, atol = run.get("rtol", DEFAULT_RTOL), run.get("atol", DEFAULT_ATOL)
    opts = {"integrator": run.get("integrator"), "dt_out": run.get("dt_out", DEFAULT_DT_OUT)}
    try:
        result = simulate(point.scene, method=point.method, rtol=rtol, atol=atol, t_end=run.get("t_end"),
                          specialize=False, **opts)
        if not len(result.t):
            return {}
        est = error_estimate(result, point.scene, point.method, rtol=rtol, atol=atol, specialize=False, **opts)
    except InputError:
        return {}
    return {**flat(est.as_dict(), "err_"), "err_wall_s": time.perf_counter() - start}


def run_point(point: Point, kernels: Kernels, run: dict) -> dict:
    """One point's row by ``simulate.run`` (never raises for a failed run: the row says why)."""
    from ...runtime.simulate import run as run_kernel

    start = time.perf_counter()
    row = _row(point)
    try:
        kernel = kernels.kernel(point)
        par = kernels.parameters(point, kernel)
        result = run_kernel(kernel, point.scene, par=par, **run)
        u1, u2 = result.u1, result.u2
        if len(u2):
            k = int(np.argmax(np.abs(u2)))
            row.update(peak_abs_u2=float(abs(u2[k])), peak_u2=float(u2[k]), t_peak=float(result.t[k]),
                       u2_end=float(u2[-1]),
                       max_abs_u1=float(np.max(np.abs(u1))))
        status = _status(result.ok, result.message)
        message = result.message if not result.ok else ""
        if not result.ok and result.t_failed is not None:
            message = f"{message} (at t = {result.t_failed:g} s)"
        stats = result.stats
        row.update(status=status, message=message, steps=stats.get("n_accepted"), loop_s=result.wall_s,
                   **{k: stats.get(k) for k in ("n_rejected", "nfev", "njev", "nlu")})
    except InputError as exc:
        row.update(status="failed", message=str(exc))
    except Exception as exc:  # noqa: BLE001 -- a point that breaks is a row with its reason, never a lost sweep
        row.update(status="failed", message=f"{type(exc).__name__}: {exc}")
    row["wall_s"] = time.perf_counter() - start
    return row


def default_workers() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
