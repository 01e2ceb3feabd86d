"""Evidence for specialisation: op counts, per-call cost and whole-simulation time, general vs specialised.

Run: ``python -m generator bench --specialization`` (a Markdown table on stdout). Ratios are general /
specialised, medians of repeated runs, both kernels timed side by side in one process.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

from ...pipeline import kernel
from ...model.scene import builtin
from ...names import PAPER_METHODS as METHODS
from ...runtime.params import parameter_values
from ...runtime.simulate import run
from ..common import markdown_table


def _per_call(fn, y, u, par, out, calls: int) -> float:
    raw = fn.raw
    args = (y.ctypes.data, u.ctypes.data, par.ctypes.data, out.ctypes.data)
    start = time.perf_counter()
    for _ in range(calls):
        raw(*args)
    return (time.perf_counter() - start) / calls


def measure(scene_name: str, method: str, repeats: int = 5) -> dict:
    scene = builtin(scene_name)
    counts = scene.counts.as_tuple()
    kernels = {"general": kernel(method, counts), "special": kernel(method, counts, scene=scene, specialize=True)}
    pars = {k: parameter_values(v.meta, scene) for k, v in kernels.items()}
    pars = {k: (p if p.size else np.zeros(1)) for k, p in pars.items()}
    rng = np.random.default_rng(0)
    y = rng.normal(size=kernels["general"].states) * 0.1
    u = np.array([3.0, 0.4, 0, 0, 0, 0])
    res = {"ops_rhs": {k: v.meta["ops"]["rhs"] for k, v in kernels.items()},
           "ops_jac": {k: v.meta["ops"]["jac"] for k, v in kernels.items()}}
    for fn, size in (("rhs", len(y)), ("jac", len(y) ** 2)):
        times = {k: [] for k in kernels}
        for _ in range(repeats):
            for k, kern in kernels.items():
                times[k].append(_per_call(getattr(kern, fn), y, u, pars[k], np.empty(size), 20000))
        res[f"{fn}_ns"] = {k: 1e9 * statistics.median(t) for k, t in times.items()}
    sim = {k: [] for k in kernels}
    for _ in range(repeats):
        for k, kern in kernels.items():
            sim[k].append(run(kern, scene, rtol=1e-8, atol=1e-11).wall_s)
    res["sim_ms"] = {k: 1e3 * statistics.median(t) for k, t in sim.items()}
    return res


def report(repeats: int = 5) -> str:
    """The Markdown table of op counts, per-call costs and 30 s runs, general against specialised kernels."""
    header = ("scene", "method", "ops rhs gen/spec", "ops jac gen/spec", "rhs ns gen/spec (ratio)",
              "jac ns gen/spec (ratio)", "30 s run ms gen/spec (ratio)")

    def cell(d: dict, f: str = "{:.0f}") -> str:
        return f"{f.format(d['general'])}/{f.format(d['special'])} ({d['general'] / d['special']:.1f}x)"

    rows = []
    for scene_name in ("cantilever", "simply-supported"):
        for method in METHODS:
            r = measure(scene_name, method, repeats)
            rows.append((scene_name, method, f"{r['ops_rhs']['general']}/{r['ops_rhs']['special']}",
                         f"{r['ops_jac']['general']}/{r['ops_jac']['special']}", cell(r["rhs_ns"]),
                         cell(r["jac_ns"]), cell(r["sim_ms"], "{:.1f}")))
    lines = markdown_table(header, rows)
    return "\n".join(lines)
