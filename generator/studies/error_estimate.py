"""The error estimate against the truth: every committed reference scene and method at its default counts and
tolerances (docs/validation.md, "Error estimates").

``python -m generator.studies.error_estimate [--json FILE] [--scene NAME ...] [--method NAME ...]`` prints the
table of docs/validation.md: for each output, the estimate of the total error (``pipeline.error_estimate``) and
the true error against the committed reference (max |Δu| over the rows the run has, as a share of the
reference's peak of that output), and their ratio, which must lie in [1, 10].
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..files import write_atomic
from ..names import DEFAULT_ATOL, DEFAULT_RTOL, METHODS
from .common import markdown_table
from .validation import DOC_SCENES, scene_by_name

#: The 3-D references (docs/validation.md, "The 3-D references").
SPATIAL_SCENES = ("blade-gravity", "blade-gravity-precone")
SCENES = DOC_SCENES + SPATIAL_SCENES
#: The bound the estimate must keep: truth <= estimate <= UPPER x truth.
UPPER = 10.0


def true_errors(result, reference, rows: int | None = None) -> dict[str, float]:
    """max |u - u_ref| over the rows both have (at most the first ``rows``), as a share of the reference's peak of
    each output it has."""
    k = min(len(result.t), len(reference.t), len(result.t) if rows is None else rows)
    out = {}
    for name in ("u1", "u2", "u3"):
        ref = getattr(reference, name)
        if ref is None or name not in result.columns:
            continue
        d = np.abs(result[name][:k] - ref[:k])
        out[name] = float(np.max(np.where(np.isfinite(d), d, np.inf)) / np.max(np.abs(ref)))
    return out


def case(scene_name: str, method: str, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> dict:
    """One scene and method at the scene's counts: the estimate, the truth and the cost."""
    from ..pipeline import simulate
    from ..validation.reference import find_committed

    scene = scene_by_name(scene_name)
    reference = find_committed(scene)
    start = time.perf_counter()
    result = simulate(scene, method=method, rtol=rtol, atol=atol, dt_out=0.01)
    base_s = time.perf_counter() - start
    from ..pipeline import error_estimate

    est = error_estimate(result, scene, method, rtol=rtol, atol=atol)
    # the estimate speaks for the rows its runs all have: the truth over the same rows (and over all, apart)
    covered = int(np.searchsorted(result.t, est.t_end, side="right"))
    truth = true_errors(result, reference, covered)
    return {"scene": scene_name, "method": method, "counts": list(scene.counts.as_tuple()), "ok": result.ok,
            "t_last": float(result.t[-1]), "truth": truth, "truth_all_rows": true_errors(result, reference),
            "estimate": est.as_dict(), "base_wall_s": base_s,
            "ratio": {n: (est.total[n] / truth[n] if truth[n] > 0 else math.inf) for n in truth}}


def bound_kept(row: dict) -> bool:
    """Whether every output's estimate lies in [truth, UPPER x truth]."""
    return all(1.0 <= r <= UPPER for r in row["ratio"].values())


def table(rows: list[dict]) -> str:
    """The markdown table: per scene, method and output, the estimate (and its parts) against the truth."""
    out = []
    for row in rows:
        e = row["estimate"]
        for name, truth in row["truth"].items():
            out.append([row["scene"], row["method"], ",".join(map(str, row["counts"])), name,
                        f"{truth:.3g}", f"{e['total'][name]:.3g}", f"{e['modal'][name]:.2g}",
                        f"{e['integration'][name]:.2g}", f"{e['model'][name]:.2g}", f"{row['ratio'][name]:.2f}",
                        "yes" if row["ok"] else f"no (t = {row['t_last']:g} s)"])
    return "\n".join(markdown_table(["scene", "method", "counts", "output", "true error", "estimate", "modal", "integration",
                           "model", "estimate / truth", "completed"], out))


INTRO = [
    "## Error estimates", "",
    "`simulate --estimate-error` (`simulate(..., estimate_error=True)`: `result.stats[\"error_estimate\"]`; the "
    "`--summary FILE` JSON's `error_estimate`; a sweep's `err_` columns) estimates a run's error in each output as "
    "a share of its peak, from three or four more runs (generator/analysis/error_estimate.py states it in full):", "",
    "- **modal truncation**: the exact method at the next two rungs of the ladder of counts (3, 5, 7, 10, 14, 20, "
    "28, 40), at a tenth of the tolerances. With d1 = max |u(n0) − u(n1)|, d2 = max |u(n1) − u(n2)| and the "
    "observed ratio r = d2 / d1, the error of n0 is d1 times the larger of a geometric tail, 1 / (1 − r), and an "
    "algebraic one, 1 / (1 − (n0/n1)^p) with the rate p fitted to r on the three rungs (Richardson's extrapolation "
    "with the observed rate), times 1.25, Roache's safety factor for a grid convergence index on three grids. The "
    "rungs are not evenly spaced (3 → 5 is 1.67x, 5 → 7 1.4x): the exact method's u1 converges as 1/n and shows "
    "r = 0.43 on 3, 5, 7, where the geometric tail alone was 0.70x the cantilever's true error at 3 modes (0.24 % "
    "against 0.35 % of the peak deflection, the first `--accuracy` pick's underestimate); the fitted algebraic tail "
    "is 0.99x, sharp and not a bound, hence the safety factor (1.24x with it). r is the slowest ratio observed on "
    "any output, since all outputs are functions of the same coordinates (the exact method's u1 error feeds u2's "
    "tail: with u2's own ratio the hub with a tip's u2 was 0.87x its true error). r is capped at 0.9.",
    "- **integration**: the same counts at rtol/10, atol/10; the difference d times 1 / (1 − 10^−0.5) = 1.46, the "
    "factor for a global error proportional to tol^0.5. On the cantilever, the hub with a tip and the simply "
    "supported beam (exact and mixed, 3 and 5 modes, rtol 1e-4) the integration part is 1.37-1.44x the run's "
    "difference to a run at rtol 1e-10 (d is 0.94-0.99x it): the integration part is not where the first pick's "
    "underestimate came from.",
    "- **model** (mixed, nnc, hdv, cl): the difference to `exact` at the same counts and tight tolerances. The total "
    "is the sum of the three (the triangle inequality; for a von Kármán method the modal part is the exact method's "
    "at the run's counts). Each share is of the best-resolved run's peak less that run's own error.", "",
    "Every part is measured over the rows all the runs have: where an extra run stops sooner (the exact method's "
    "slope limit at the 1 s spin-up, while nnc runs on to 30 s) the estimate covers t ≤ its `t_end` only, says so "
    "(`covers_run` false, a note on its line), and `--accuracy` does not count it as meeting a target.", "",
    "The table: every committed reference, every method, at the scene's counts and the default tolerances (rtol "
    "1e-6, atol 1e-9); the true error is max |Δu| over the rows the estimate covers, as a share of the reference's "
    "peak of that output (u1's peak is the foreshortening, about 3 % of u2's in the planar scenes). `python -m "
    "generator.studies.error_estimate --json docs/validation/error_estimate.json` makes the record this section is "
    "written from (`validate --docs` keeps it).", ""]


def _covered(row: dict) -> str:
    e = row["estimate"]
    if not e["covers_run"]:
        return f"t ≤ {e['t_end']:g} s of {row['t_last']:g} s"
    return "all" if row["ok"] else f"to {row['t_last']:g} s (the run stopped)"


OUTRO = ("Above 10x: hdv's u1, which hdv builds from u2's foreshortening and which is 5-60 times closer to the "
         "reference than the exact method's u1 at 5 modes (the rod modes cannot carry the exact end condition, "
         "docs/physics.md §10); its model part, measured against the exact method, then holds the exact method's "
         "u1 error. The estimate there is a bound, not a sharp one. Not measured: phi (no reference holds the "
         "twist), and the 3-D rows compare u1, u2, u3 only. `tests/analysis/test_error_estimate.py` asserts the "
         "bound (both sides) on the cantilever (exact, mixed), the simply-supported beam and the hub with a tip "
         "(exact).")


def section(rows: list[dict]) -> list[str]:
    """docs/validation.md's section on the estimate, from the study's rows (``--json``): the estimator, the table
    of estimate against truth per output, and where the bound [truth, UPPER x truth] holds."""
    names = [n for n in ("u1", "u2", "u3") if any(n in r["truth"] for r in rows)]
    out = []
    for r in rows:
        e = r["estimate"]
        cells = [r["scene"], r["method"], ",".join(map(str, r["counts"]))]
        for n in names:
            if n in r["truth"]:
                cells += [f"{r['truth'][n]:.3g}", f"{e['total'][n]:.3g}", f"{r['ratio'][n]:.2f}"]
            else:
                cells += ["-", "-", "-"]
        out.append(cells + [_covered(r)])
    header = ["scene", "method", "counts"] + [f"{n} {w}" for n in names for w in ("true", "estimate", "ratio")]
    lines = INTRO + markdown_table(header + ["rows covered"], out) + [""]
    ratios = [(r, n, x) for r in rows for n, x in r["ratio"].items()]
    low = [(r, n, x) for r, n, x in ratios if x < 1.0]
    high = [(r, n, x) for r, n, x in ratios if x > UPPER]
    lines.append(f"Of {len(ratios)} estimates ({len(rows)} runs, each output), {len(ratios) - len(low)} are at least "
                 f"the true error and {len(ratios) - len(high)} at most {UPPER:g} times it." +
                 ("" if not low else " Below the truth: " + "; ".join(
                     f"{r['scene']} {r['method']} {n} ({x:.2f}x)" for r, n, x in low) + ".") +
                 ("" if not high else " Above: " + "; ".join(
                     f"{r['scene']} {r['method']} {n} ({x:.0f}x)" for r, n, x in high) + "."))
    return lines + ["", OUTRO]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m generator.studies.error_estimate", description=__doc__)
    p.add_argument("--scene", action="append", help="a reference scene (repeatable; default all)")
    p.add_argument("--method", action="append", help="a method (repeatable; default all five)")
    p.add_argument("--json", help="write the rows as JSON here")
    args = p.parse_args(argv)
    rows = []
    for scene_name in args.scene or SCENES:
        for method in args.method or METHODS:
            row = case(scene_name, method)
            rows.append(row)
            print(f"{scene_name} {method}: " + ", ".join(f"{n} {row['truth'][n]:.3g} -> {row['estimate']['total'][n]:.3g}"
                                                          f" ({row['ratio'][n]:.2f}x)" for n in row["truth"]),
                  file=sys.stderr, flush=True)
    if args.json:
        write_atomic(Path(args.json), json.dumps(rows, indent=1) + "\n")
    print(table(rows))
    kept = sum(bound_kept(r) for r in rows)
    print(f"\nThe bound truth <= estimate <= {UPPER:g} x truth holds in {kept} of {len(rows)} runs.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
