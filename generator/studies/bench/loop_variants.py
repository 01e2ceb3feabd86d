"""The compiled Radau loop against its own variants, side by side: what each of its departures from a plain port buys.

The loop (generator/runtime/c/beamgen_radau5.h) departs from scipy's Radau in two ways that change its cost on the
beam scenes, and each can be built out with a define:

* ``scipy-controller`` (``-DRADAU5_SCIPY_CONTROLLER``): scipy's predictive step-size controller after every
  accepted step, instead of the PI.4.2 controller;
* ``lu-solves`` (``-DRADAU5_VECTOR_MAX_M=12``): LU factors and triangular solves for the reduced Newton systems
  above m = 12 coordinates, instead of explicit inverses in four-lane vectors (beamgen_solve.h).

The same specialised kernel source is compiled once per variant (the cache keys the flags), and every rtol of the
work-precision grid runs on all variants in turn, ``repeats`` rounds, each round starting from another variant.
The error is max |u2 - u2_ref| over the output grid against the work-precision study's reference (the default
build at rtol 1e-12; work_precision.Case). Rows give median CPU times, accepted steps, rejected attempts and
factorisations, and the cost at err <= 1e-6 m (the cheapest grid point) of each variant against the default.
"""
from __future__ import annotations

import statistics
import time

from ..common import markdown_table

#: The variants: name -> extra compiler flags (on top of the build's own)
VARIANTS = {"default": (), "scipy-controller": ("-DRADAU5_SCIPY_CONTROLLER",),
            "lu-solves": ("-DRADAU5_VECTOR_MAX_M=12",)}
RTOLS = (5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5, 1e-6)
CASES = (("cantilever", (5, 5, 5, 5)), ("cantilever", (10, 10, 10, 10)), ("simply-supported", (10, 10, 11, 10)))
TARGET_M = 1e-6


def _variants(case, variants) -> dict:
    """The case's specialised C kernel once per variant: its own build for "default", the same source with the
    variant's extra flags for the others."""
    from ...pipeline import kernel_sources
    from ...runtime import build
    from ...runtime.kernel import load_prebuilt

    meta, sources, _ = kernel_sources("mixed", case.counts, scene=case.scene, specialize=True)
    base = build.effective_cflags()
    return {name: case.kernels["c"] if not extra else
            load_prebuilt(meta, build.build_library(sources["c"], meta["kernel"], (*base, *extra)))
            for name, extra in variants.items()}


def study(repeats: int = 7, cases=CASES, rtols=RTOLS, variants=VARIANTS, log=lambda message: None) -> list[dict]:
    """One row per case, variant and rtol: {scene, counts, variant, rtol, cpu_s, err_m, ok, steps, rejected, nlu}.
    The reference and the error are the work-precision study's (``work_precision.Case``)."""
    from ...runtime.simulate import integrate
    from .work_precision import Case

    rows = []
    for scene_name, counts in cases:
        case = Case(scene_name, counts, log=log)
        log(f"loop variants: {scene_name} {counts}: building {len(variants)} variants")
        kernels = _variants(case, variants)
        scene, par, t_out = case.scene, case.par, case.t_out
        names = list(kernels)
        for rtol in rtols:
            cpu: dict[str, list[float]] = {name: [] for name in names}
            last = {}
            for r in range(max(repeats, 1)):
                for name in names[r % len(names):] + names[:r % len(names)]:  # another first variant each round
                    start = time.process_time()
                    res = integrate(kernels[name], scene, par, t_out, "native", rtol, rtol * 1e-3)
                    cpu[name].append(time.process_time() - start)
                    last[name] = res
            for name in names:
                res = last[name]
                err = case.error(res.ok, res.rows)
                rows.append({"scene": scene_name, "counts": list(counts), "variant": name, "rtol": rtol,
                             "cpu_s": statistics.median(cpu[name]), "err_m": err, "ok": res.ok,
                             "steps": int(res.stats["n_accepted"]), "rejected": int(res.stats["n_rejected"]),
                             "nlu": int(res.stats["nlu"])})
            log(f"  rtol {rtol:g}: " + ", ".join(f"{n} {1e3 * statistics.median(cpu[n]):.2f} ms" for n in names))
    return rows


def at_target(rows: list[dict]) -> list[dict]:
    """Per case and variant, the cheapest row with err <= 1e-6 m, and its cost over the default's."""
    best: dict[tuple, dict] = {}
    for r in rows:
        if r["err_m"] is None or r["err_m"] > TARGET_M:
            continue
        key = (r["scene"], tuple(r["counts"]), r["variant"])
        if key not in best or r["cpu_s"] < best[key]["cpu_s"]:
            best[key] = r
    out = []
    for (scene, counts, _variant), r in sorted(best.items()):
        ref = best.get((scene, counts, "default"))
        out.append({**r, "vs_default": r["cpu_s"] / ref["cpu_s"] if ref else None})
    return out


def table(rows: list[dict]) -> str:
    from ...formatting import fmt

    def case(r: dict) -> str:
        return f"{r['scene']} {','.join(map(str, r['counts']))}"

    lines = markdown_table(["case", "variant", "rtol", "CPU (ms)", "err u2 (m)", "steps", "rejected", "factorisations"],
                           [(case(r), r["variant"], f"{r['rtol']:g}", fmt(1e3 * r["cpu_s"]),
                             "failed" if r["err_m"] is None else f"{r['err_m']:.2e}", r["steps"], r["rejected"],
                             r["nlu"]) for r in rows])
    lines += ["", "At err <= 1e-6 m (each variant's cheapest grid point):", "",
              *markdown_table(["case", "variant", "rtol", "CPU (ms)", "err u2 (m)", "cost / default"],
                              [(case(r), r["variant"], f"{r['rtol']:g}", fmt(1e3 * r["cpu_s"]), f"{r['err_m']:.2e}",
                                "-" if r["vs_default"] is None else f"{r['vs_default']:.2f}")
                               for r in at_target(rows)])]
    return "\n".join(lines)
