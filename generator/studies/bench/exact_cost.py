"""The exact method's cost against the paper's mixed method: compiled runs of the paper's scenes, side by side.

Issue 16's bar: at the default counts a compiled ``exact`` run costs at most 3x a compiled ``mixed`` run at the
same tolerance. Each case runs both methods interleaved, ``repeats`` times, through ``pipeline.simulate`` with the
kernels loaded first, and reports the median CPU time of each and their ratio.
"""
from __future__ import annotations

from functools import partial

from .interleaved import median_runs

SCENES = ("cantilever", "simply-supported")
RTOLS = (1e-6, 1e-8)


def study(repeats: int = 7, scenes=SCENES, rtols=RTOLS) -> list[dict]:
    """Rows {scene, rtol, mixed_cpu_s, exact_cpu_s, ratio}: median CPU seconds of whole runs (0-30 s)."""
    from ...model.scene import builtin
    from ...pipeline import kernel_for_run, simulate

    rows = []
    for name in scenes:
        scene = builtin(name)
        kernels = {m: kernel_for_run(scene, m) for m in ("mixed", "exact")}
        for rtol in rtols:
            med, _ = median_runs({m: partial(simulate, scene, method=m, kernel=k, rtol=rtol, atol=rtol * 1e-3)
                                  for m, k in kernels.items()}, repeats, what=f"{name} rtol {rtol:g} ")
            rows.append({"scene": name, "rtol": rtol, "mixed_cpu_s": med["mixed"], "exact_cpu_s": med["exact"],
                         "ratio": med["exact"] / med["mixed"]})
    return rows


def table(rows: list[dict]) -> str:
    from ...formatting import fmt
    from ..common import markdown_table

    return "\n".join(markdown_table(
        ["scene", "rtol", "mixed (ms CPU)", "exact (ms CPU)", "exact / mixed"],
        [(r["scene"], f"{r['rtol']:g}", fmt(1e3 * r["mixed_cpu_s"]), fmt(1e3 * r["exact_cpu_s"]), f"{r['ratio']:.2f}")
         for r in rows]))
