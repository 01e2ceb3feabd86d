"""Accuracy on request against the references: how often the run ``--accuracy`` picks meets its target, and what
the search costs against a user who knew the right counts (docs/validation.md, "Accuracy on request").

``python -m generator.studies.accuracy [--scene NAME ...] [--method NAME ...] [--target A ...]`` prints the table.
The true error is the bar ``--accuracy`` holds: max |Δu| of u1 and u2 over the rows the run has, as a share of
the reference's peak deflection (the larger of its peaks of |u1|, |u2|). The oracle is the cheapest run on the
same grid of counts (the ladder, in the scene's shape) and tolerances whose true error meets the target; its cost
is that one run's wall time, the search's is every run it made.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from .common import markdown_table
from .validation import scene_by_name

SCENES = ("cantilever", "simply-supported", "cantilever-spin-10", "cantilever-spin-up-5s", "cantilever-hub-tip",
          "cantilever-spin-up-2s")
METHODS = ("exact", "mixed")
TARGETS = (1e-2, 1e-3)


def true_share(result, reference) -> float:
    """max |Δu1|, |Δu2| over the rows both have, over the reference's peak deflection."""
    k = min(len(result.t), len(reference.t))
    top = max(np.max(np.abs(reference.u1)), np.max(np.abs(reference.u2)))
    if k == 0:
        return float("inf")
    return float(max(np.max(np.abs(result[n][:k] - getattr(reference, n)[:k])) for n in ("u1", "u2")) / top)


def oracle(scene, method: str, target: float, reference):
    """(counts, rtol, wall s) of the cheapest run on the grid whose true error meets ``target``, or None."""
    from ..analysis.accuracy import ATOL_RATIO, RTOLS, shifted
    from ..analysis.error_estimate import LADDER
    from ..pipeline import simulate

    best = None
    for n in LADDER[:5]:
        shape = shifted(scene.counts.as_tuple(), n)
        if shape is None:
            continue
        for rtol in RTOLS:
            simulate(scene, method=method, modes=shape, rtol=rtol, atol=rtol * ATOL_RATIO, t_end=0.1)  # warm
            start = time.perf_counter()
            result = simulate(scene, method=method, modes=shape, rtol=rtol, atol=rtol * ATOL_RATIO)
            wall = time.perf_counter() - start
            if result.ok and true_share(result, reference) <= target and (best is None or wall < best[2]):
                best = (shape, rtol, wall)
    return best


def case(scene_name: str, method: str, target: float) -> dict:
    from ..pipeline import simulate_to_accuracy
    from ..validation.reference import find_committed

    scene = scene_by_name(scene_name)
    reference = find_committed(scene)
    start = time.perf_counter()
    choice = simulate_to_accuracy(scene, target, method=method)
    search_s = time.perf_counter() - start
    truth = true_share(choice.result, reference)
    best = oracle(scene, method, target, reference)
    return {"scene": scene_name, "method": method, "target": target, "reached": choice.reached,
            "counts": choice.counts, "rtol": choice.rtol, "estimate": choice.estimate.on_deflection, "truth": truth,
            "met": truth <= target, "search_s": search_s, "run_s": choice.result.wall_s,
            "oracle": None if best is None else {"counts": best[0], "rtol": best[1], "wall_s": best[2]}}


def table(rows: list[dict]) -> str:
    out = []
    for r in rows:
        o = r["oracle"]
        out.append([r["scene"], r["method"], f"{r['target']:g}",
                    ",".join(map(str, r["counts"])) + f" @ {r['rtol']:g}" + ("" if r["reached"] else " (out of reach)"),
                    f"{r['estimate']:.2g}", f"{r['truth']:.2g}", "yes" if r["met"] else "no",
                    "none" if o is None else ",".join(map(str, o["counts"])) + f" @ {o['rtol']:g}",
                    f"{r['run_s']:.3f}", "-" if o is None else f"{o['wall_s']:.3f}", f"{r['search_s']:.2f}",
                    "-" if o is None else f"{r['search_s'] / o['wall_s']:.0f}x"])
    return "\n".join(markdown_table(["scene", "method", "target", "chosen", "estimate", "true error", "met",
                                     "oracle's counts", "chosen run (s)", "oracle's run (s)", "search (s)",
                                     "search / oracle"], out))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m generator.studies.accuracy", description=__doc__)
    p.add_argument("--scene", action="append")
    p.add_argument("--method", action="append")
    p.add_argument("--target", action="append", type=float)
    args = p.parse_args(argv)
    rows = []
    for scene_name in args.scene or SCENES:
        for method in args.method or METHODS:
            for target in args.target or TARGETS:
                rows.append(case(scene_name, method, target))
                print(rows[-1], file=sys.stderr, flush=True)
    print(table(rows))
    met = [r for r in rows if r["reached"]]
    print(f"\nOf {len(met)} runs that reached their target by the estimate, {sum(r['met'] for r in met)} met it "
          f"against the reference; {len(rows) - len(met)} were out of reach.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
