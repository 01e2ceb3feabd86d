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

from ..names import DEFAULT_ATOL, DEFAULT_RTOL, METHODS
from .common import markdown_table
from .validation import DOC_SCENES, scene_by_name

#: The 3-D references (docs/validation.md, "The 3-D references").
SPATIAL_SCENES = ("blade-gravity", "blade-gravity-precone")
SCENES = DOC_SCENES + SPATIAL_SCENES
#: The bound the estimate must keep: truth <= estimate <= UPPER x truth.
UPPER = 10.0


def true_errors(result, reference) -> dict[str, float]:
    """max |u - u_ref| over the rows both have, as a share of the reference's peak of each output it has."""
    k = min(len(result.t), len(reference.t))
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
    truth = true_errors(result, reference)
    return {"scene": scene_name, "method": method, "counts": list(scene.counts.as_tuple()), "ok": result.ok,
            "t_last": float(result.t[-1]), "truth": truth, "estimate": est.as_dict(), "base_wall_s": base_s,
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
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    print(table(rows))
    kept = sum(bound_kept(r) for r in rows)
    print(f"\nThe bound truth <= estimate <= {UPPER:g} x truth holds in {kept} of {len(rows)} runs.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
