"""``--accuracy`` against the references: how often the chosen run meets its target, and what the search costs
beside a user who knew the right counts (docs/validation.md, "Accuracy on request").

``python -m generator.studies.accuracy [--scene NAME ...] [--method NAME ...] [--target A ...] [--json FILE]``
prints the table. The true error is the bar ``--accuracy`` holds: max |Δu| of u1 and u2 over the rows the run has,
as a share of the reference's peak deflection (the larger of its peaks of |u1|, |u2|). The oracle is the cheapest
run on the same grid of counts (the ladder's rungs 3 to 14, in the scene's shape) and tolerances whose true error
meets the target; its cost is that one run's wall time (warm: its kernel loaded once before), the search's is every
run it made. A search that built kernels on first use is timed again warm; the first time and the kernels it built
are in the row (``cold_s``, ``built``).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .common import markdown_table
from .validation import scene_by_name

SCENES = ("cantilever", "simply-supported", "cantilever-hub-tip", "cantilever-spin-10", "cantilever-spin-up-5s",
          "cantilever-spin-up-2s")
METHODS = ("exact", "mixed")
TARGETS = (1e-2, 3e-3, 1e-3)
#: The oracle's rungs: the ladder up to 14 (a target the grid cannot meet has no oracle: "none").
ORACLE_RUNGS = 5


def true_share(result, reference) -> float:
    """max |Δu1|, |Δu2| over the rows both have, over the reference's peak deflection."""
    k = min(len(result.t), len(reference.t))
    top = max(np.max(np.abs(reference.u1)), np.max(np.abs(reference.u2)))
    if k == 0:
        return float("inf")
    return float(max(np.max(np.abs(result[n][:k] - getattr(reference, n)[:k])) for n in ("u1", "u2")) / top)


def grid(scene, method: str, reference) -> list[dict]:
    """Every (counts, rtol) of the oracle's grid: its warm wall time, its true error and whether it finished."""
    from ..analysis.accuracy import ATOL_RATIO, RTOLS, shifted
    from ..analysis.error_estimate import LADDER
    from ..pipeline import simulate

    out = []
    for n in LADDER[:ORACLE_RUNGS]:
        shape = shifted(scene.counts.as_tuple(), n)
        if shape is None:
            continue
        for rtol in RTOLS:
            simulate(scene, method=method, modes=shape, rtol=rtol, atol=rtol * ATOL_RATIO, t_end=0.1)  # warm
            start = time.perf_counter()
            result = simulate(scene, method=method, modes=shape, rtol=rtol, atol=rtol * ATOL_RATIO)
            out.append({"counts": list(shape), "rtol": rtol, "wall_s": time.perf_counter() - start,
                        "truth": true_share(result, reference), "ok": result.ok})
    return out


def oracle(points: list[dict], target: float) -> dict | None:
    """The cheapest finished run of the grid whose true error meets ``target``, or None."""
    meeting = [p for p in points if p["ok"] and p["truth"] <= target]
    return min(meeting, key=lambda p: p["wall_s"]) if meeting else None


def _search(scene, method: str, target: float):
    """(the choice, its wall time, the kernels and time loops it built on first use: their notices, counted)."""
    from ..pipeline import simulate_to_accuracy
    from ..progress import held_notices

    with held_notices() as lines:
        start = time.perf_counter()
        choice = simulate_to_accuracy(scene, target, method=method)
        wall = time.perf_counter() - start
    built = [line for line in lines if line.startswith(("building kernel", "compiling the time loops"))]
    for line in built:
        print(line, file=sys.stderr)
    return choice, wall, len(built)


def case(scene_name: str, method: str, target: float, points: list[dict], reference) -> dict:
    """One search: its pick, its estimate and true error, and its cost (cold and warm) beside the oracle's."""
    scene = scene_by_name(scene_name)
    choice, search_s, built = _search(scene, method, target)
    cold_s = None
    if built:  # kernels were built on first use: time the search again, warm
        cold_s = search_s
        choice, search_s, _ = _search(scene, method, target)
    truth = true_share(choice.result, reference)
    best = oracle(points, target)
    return {"scene": scene_name, "method": method, "target": target, "reached": choice.reached,
            "counts": list(choice.counts), "rtol": choice.rtol, "estimate": choice.estimate.on_deflection,
            "truth": truth, "met": truth <= target, "candidates": len(choice.tried), "search_s": search_s,
            "cold_s": cold_s, "built": built, "run_s": choice.result.wall_s, "oracle": best}


def table(rows: list[dict]) -> list[str]:
    out = []
    for r in rows:
        o = r["oracle"]
        chosen = ",".join(map(str, r["counts"])) + f" @ {r['rtol']:g}" + ("" if r["reached"] else " (out of reach)")
        out.append([r["scene"], r["method"], f"{r['target']:g}", chosen, str(r["candidates"]),
                    f"{r['estimate']:.2g}", f"{r['truth']:.2g}", "yes" if r["met"] else "no",
                    "none" if o is None else ",".join(map(str, o["counts"])) + f" @ {o['rtol']:g}",
                    "-" if o is None else f"{o['truth']:.2g}", "-" if o is None else f"{o['wall_s']:.3f}",
                    f"{r['search_s']:.2f}", "-" if o is None else f"{r['search_s'] / o['wall_s']:.0f}x",
                    "-" if r["cold_s"] is None else f"{r['cold_s']:.1f} ({r['built']} built)"])
    return markdown_table(["scene", "method", "target", "chosen (counts @ rtol)", "candidates", "estimate",
                           "true error", "met", "oracle (counts @ rtol)", "oracle's error", "oracle's run (s)",
                           "search, warm (s)", "search / oracle", "first use (s)"], out)


def tally(rows: list[dict]) -> str:
    """The hit rate: of the picks whose estimate reached the target, how many meet it against the reference."""
    reached = [r for r in rows if r["reached"]]
    return (f"Of {len(reached)} searches that reached their target by the estimate, {sum(r['met'] for r in reached)} "
            f"meet it against the reference; {len(rows) - len(reached)} were out of reach (exit 4) of the model (a "
            "von Kármán method's model part) or of the ladder (the exact method at 20 modes, the top rung with an "
            "estimate).")


INTRO = [
    "## Accuracy on request", "",
    "`simulate --accuracy A` climbs the ladder of counts (from 3, in the scene's shape) and, at each rung, the "
    "tolerances from rtol 1e-4 down (atol = rtol × 1e-3), and runs the first (counts, rtol) whose whole estimate "
    "(every part, every output, on the scale of the peak deflection, covering the whole run) is at most A "
    "(generator/analysis/accuracy.py). A rung whose modal and model parts alone exceed A is left after its first "
    "tolerance. `python -m generator.studies.accuracy --json docs/validation/accuracy.json` measures it against "
    "the references: the pick's true error (max |Δu1|, |Δu2| over the peak deflection of the reference), and its "
    "cost against the oracle, the cheapest run on the grid of rungs 3-14 and rtol 1e-4 to 1e-9 whose true error "
    "meets the target (a user who knew the counts and the tolerance; its run timed warm). The search's time is "
    "every run it made, in one process, its kernels in the cache (warm); where it built kernels or time loops on "
    "first use, that first time is in the last column with the number built (the rows run in order with one "
    "kernel cache, so a kernel an earlier row built is not built again; the exact method's quadrature kernels "
    "took 3-25 s each to derive, generate and compile up to 28 modes here, 70 s at 40).", ""]


def section(rows: list[dict]) -> list[str]:
    """docs/validation.md's section on --accuracy, from the study's rows (``--json``)."""
    from ..names import METHODS as ALL_METHODS
    from .error_estimate import SCENES as REFERENCES

    ratios = sorted(r["search_s"] / r["oracle"]["wall_s"] for r in rows if r["oracle"] is not None)
    cost = ("" if not ratios else
            f" The search took {ratios[0]:.0f}x to {ratios[-1]:.0f}x the oracle's one run (median "
            f"{ratios[len(ratios) // 2]:.0f}x): each candidate costs its run and three or four more for its "
            "estimate, and the oracle knew the answer.")
    unreached = [r for r in rows if not r["reached"]]
    note = (f" Of those out of reach, the best reached's estimate is at least its true error in "
            f"{sum(r['estimate'] >= r['truth'] for r in unreached)} of {len(unreached)}." if unreached else "")
    scenes, methods = sorted({r["scene"] for r in rows}), sorted({r["method"] for r in rows})
    left = [s for s in REFERENCES if s not in scenes] + [m for m in ALL_METHODS if m not in methods]
    return INTRO + table(rows) + ["", tally(rows) + note + cost + " An oracle of none: no run of the grid, up to 14 "
                                  "modes, meets the target.", "",
                                  f"Measured: {', '.join(scenes)}; methods {', '.join(methods)}; targets "
                                  f"{', '.join(f'{t:g}' for t in sorted({r['target'] for r in rows}, reverse=True))}."
                                  + (f" Not measured (each run of the study kept near 15 minutes on a shared 2-core "
                                     f"machine): {', '.join(left)}." if left else "")]


def main(argv: list[str] | None = None) -> int:
    from ..files import write_atomic
    from ..validation.reference import find_committed

    p = argparse.ArgumentParser(prog="python -m generator.studies.accuracy", description=__doc__)
    p.add_argument("--scene", action="append")
    p.add_argument("--method", action="append")
    p.add_argument("--target", action="append", type=float)
    p.add_argument("--json", help="write the rows as JSON here")
    args = p.parse_args(argv)
    rows = []
    for scene_name in args.scene or SCENES:
        reference = find_committed(scene_by_name(scene_name))
        for method in args.method or METHODS:
            points = grid(scene_by_name(scene_name), method, reference)
            for target in args.target or TARGETS:
                rows.append(case(scene_name, method, target, points, reference))
                print(rows[-1], file=sys.stderr, flush=True)
    if args.json:
        write_atomic(Path(args.json), json.dumps(rows, indent=1) + "\n")
    print("\n".join(table(rows)))
    print("\n" + tally(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
