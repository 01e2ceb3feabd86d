"""``python -m generator bench --exudyn``: the exact method against Exudyn's ANCF model at equal error.

Both sides run in this one process, on the same scene, against the same converged reference (the committed
curve of docs/validation/references): the exact method at several mode counts and tolerances (a compiled
kernel, loaded before the clock), and Exudyn on a ladder of meshes and steps. The error of a run is max |Δu2|
over 0..30 s as a share of the reference's peak |u2|; the time is CPU time (``time.process_time``: all threads,
which is fair to Exudyn's). Each side's runs are reduced to their Pareto front (no other run is both cheaper
and closer, by more than 1 %). At each point of the exact method's front, Exudyn's CPU time at the same error is interpolated on
its front (linear in log error and log time between the two rungs around it; no extrapolation), and
``speedup`` is that time over the exact run's.
"""
from __future__ import annotations

import statistics
import time
from itertools import pairwise
from typing import Callable

from ..common import markdown_table

#: Exudyn's ladder (elements, step in s), cheap to dear: the runs that reach each error level cheapest in a
#: trial of 24 settings on the cantilever (from 1e-3 at 4 elements to 7e-7 at 16 elements and 2.5e-4 s; a step
#: must divide the 0.01 s output step).
EXUDYN_LADDER: tuple[tuple[int, float], ...] = ((4, 1e-2), (8, 5e-3), (8, 2e-3), (16, 1e-3), (32, 5e-4),
                                                (16, 5e-4), (16, 2.5e-4))
EXACT_COUNTS = (3, 5, 7, 10)
EXACT_RTOLS = (1e-4, 1e-6, 1e-8)
DEFAULT_SCENE = "cantilever"


def exact_runs(scene, reference, counts_n=EXACT_COUNTS, rtols=EXACT_RTOLS, repeats: int = 3,
               log: Callable[[str], None] = lambda m: None) -> list[dict]:
    """The exact method's (error, median CPU) at each count and tolerance."""
    from ..validation import counts_for, run_method

    rows = []
    for n in counts_n:
        counts = counts_for(scene, n)
        for rtol in rtols:
            cpus, r = [], None
            for _ in range(max(repeats, 1)):
                r = run_method(scene, "exact", reference, counts, rtol=rtol, atol=rtol * 1e-2)
                cpus.append(r.cpu_s)
            rows.append(dict(side="exact", counts=list(counts), rtol=rtol, rel_u2=r.deviation.rel_u2,
                             completed=r.deviation.completed, cpu_s=statistics.median(cpus), cpu_all=cpus))
            log(f"  exact {counts} rtol {rtol:g}: error {r.deviation.rel_u2:.3g}, CPU {statistics.median(cpus):.4f} s")
    return rows


def exudyn_runs(scene, reference, ladder=EXUDYN_LADDER, log: Callable[[str], None] = lambda m: None) -> list[dict]:
    """Exudyn's (error, CPU) on each rung of ``ladder`` (one run each: a rung takes seconds to minutes)."""
    import numpy as np

    from ...validation import exudyn_model as ex
    from ...validation.reference import DT_OUT, reference_beam

    beam = reference_beam(scene)
    rows = []
    for ne, h in ladder:
        cpu = time.process_time()
        sol = ex.solve(beam, t_end=float(scene.t_end), dt_out=DT_OUT, elements=ne, step=h)
        cpu = time.process_time() - cpu
        k = min(len(sol["u2"]), len(reference.u2))
        rel = float(np.max(np.abs(np.asarray(sol["u2"][:k]) - reference.u2[:k])) / reference.peak_u2)
        rows.append(dict(side="exudyn", elements=ne, step=h, rel_u2=rel, cpu_s=cpu))
        log(f"  Exudyn {ne} elements, step {h:g} s: error {rel:.3g}, CPU {cpu:.2f} s")
    return rows


#: A dearer run joins a Pareto front only if it is closer by more than this share (a tighter tolerance that
#: moves the error by 0.1 % buys nothing a user would pay for).
FRONT_STEP = 0.01


def pareto(rows: list[dict]) -> list[dict]:
    """The runs no other run beats in both CPU time and error (by more than FRONT_STEP), cheapest first."""
    front = []
    for r in sorted(rows, key=lambda r: (r["cpu_s"], r["rel_u2"])):
        if not front or r["rel_u2"] < (1 - FRONT_STEP) * front[-1]["rel_u2"]:
            front.append(r)
    return front


def cpu_at(front: list[dict], error: float) -> float | None:
    """CPU time on a Pareto front at ``error``: log-log interpolation between the rungs around it, or None
    outside the front's range (no extrapolation)."""
    import math

    for coarse, fine in pairwise(front):
        if fine["rel_u2"] <= error <= coarse["rel_u2"]:
            w = math.log(coarse["rel_u2"] / error) / math.log(coarse["rel_u2"] / fine["rel_u2"])
            return math.exp((1 - w) * math.log(coarse["cpu_s"]) + w * math.log(fine["cpu_s"]))
    return front[0]["cpu_s"] if len(front) == 1 and error == front[0]["rel_u2"] else None


def at_equal_error(exact: list[dict], exudyn: list[dict]) -> list[dict]:
    """Per point of the exact method's Pareto front: Exudyn's interpolated CPU time at its error, and the ratio."""
    front = pareto(exudyn)
    out = []
    for e in pareto(exact):
        other = cpu_at(front, e["rel_u2"])
        out.append(dict(counts=e["counts"], rtol=e["rtol"], rel_u2=e["rel_u2"], exact_cpu_s=e["cpu_s"],
                        exudyn_cpu_s=other, speedup=None if other is None else other / e["cpu_s"]))
    return out


def study(scene_name: str = DEFAULT_SCENE, repeats: int = 3, log: Callable[[str], None] = lambda m: None) -> dict:
    """The side-by-side comparison; ``speedup_min`` is the smallest ratio over the exact runs Exudyn matches."""
    from ..validation import find_reference, scene_by_name
    from .work_precision import machine

    scene = scene_by_name(scene_name)
    reference, _ = find_reference(scene, "committed")
    log(f"{scene.name}: the exact method")
    exact = exact_runs(scene, reference, repeats=repeats, log=log)
    log(f"{scene.name}: Exudyn (ANCF cable elements, generalized-alpha)")
    exu = exudyn_runs(scene, reference, log=log)
    pairs = at_equal_error(exact, exu)
    ratios = [p["speedup"] for p in pairs if p["speedup"] is not None]
    return dict(scene=scene.name, reference=reference.name, exact=exact, exudyn=exu, at_equal_error=pairs,
                speedup_min=min(ratios) if ratios else None, speedup_max=max(ratios) if ratios else None,
                machine=machine())


def report(result: dict) -> str:
    """Markdown: the exact method's front with Exudyn's time at the same error, then every run of both sides."""
    lines = [f"# The exact method against Exudyn at equal error ({result['scene']})", "",
             f"Reference: the committed curve `{result['reference']}`. Error: max |Δu2| over 0..30 s / peak |u2|. "
             "CPU time of the run alone (the kernel is compiled and loaded before the clock; Exudyn's model is "
             "built inside it). Exudyn's time at an error is interpolated on its Pareto front.", ""]
    lines += markdown_table(
        ["exact: counts", "rtol", "error", "CPU (s)", "Exudyn's CPU at that error (s)", "speedup"],
        [(",".join(map(str, p["counts"])), f"{p['rtol']:g}", f"{p['rel_u2']:.3g}", f"{p['exact_cpu_s']:.4f}",
          "outside its ladder" if p["exudyn_cpu_s"] is None else f"{p['exudyn_cpu_s']:.2f}",
          "-" if p["speedup"] is None else format(p["speedup"], ".0f") + "x") for p in result["at_equal_error"]])
    lines += ["", *markdown_table(["exact: counts", "rtol", "error", "CPU (s)"],
                                  [(",".join(map(str, e["counts"])), f"{e['rtol']:g}", f"{e['rel_u2']:.3g}",
                                    f"{e['cpu_s']:.4f}") for e in result["exact"]])]
    lines += ["", *markdown_table(["Exudyn: elements", "step (s)", "error", "CPU (s)"],
                                  [(x["elements"], f"{x['step']:g}", f"{x['rel_u2']:.3g}", f"{x['cpu_s']:.2f}")
                                   for x in result["exudyn"]])]
    fmt = lambda v: "-" if v is None else f"{v:.0f}x"
    lines += ["", f"Speedup at equal error along the exact method's front: {fmt(result['speedup_min'])} to "
              f"{fmt(result['speedup_max'])}. Machine: {result['machine'].get('cpu', '?')}.", ""]
    return "\n".join(lines)
