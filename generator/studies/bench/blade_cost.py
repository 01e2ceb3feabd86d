"""The 3-D beam's cost against the planar beam's: compiled runs side by side (issue 27's bar: a 3-D run at 5 modes
per bending field and 3 twist modes costs at most 3x the planar run at the same bending counts).

The planar run is the paper's cantilever at (5, 5, 5, 5). The 3-D run is the same spin-up with the section turned
out of the plane: pitch 20 degrees with EI_flap = EI/2 (EI_lag = EI, the planar beam's), so the spin-up drives flap
through the pitch coupling, and a torsional stiffness and section inertias, so the twist field is on (axial=5,
lag=5, flap=5, twist=3). Each method runs both interleaved, ``repeats`` times, through ``pipeline.simulate`` with
the kernels loaded first (each specialised to its scene), and the study reports median CPU times, their ratio and
the steps. The gravity scene (docs/validation/scenes/blade-gravity.toml, released straight at t = 0) is harsher:
the release excites every flap mode, which the step size must follow (docs/benchmarks.md gives its cost).
``python -m generator.studies.bench.blade_cost`` prints the table.
"""
from __future__ import annotations

import sys
from functools import partial

from .interleaved import median_runs

METHODS = ("mixed", "hdv")
#: the twist field's section: the mass moments (kg m) of a 40 mm x 10 mm strip of the beam's density (3000 kg/m^3),
#: and a GJ that puts the first twist frequency at (pi / 2L) sqrt(GJ / Ip) = 540 rad/s, near the axial ones
TWIST_SECTION = {"section.GJ": 2.0e3, "section.flap_inertia": 1.0e-5, "section.edge_inertia": 1.6e-4}
COUNTS = "axial=5,lag=5,flap=5,twist=3"


def scenes():
    """(planar, spatial): the paper's cantilever, and the same spin-up with a pitched, twisting section."""
    from ...model.scene import builtin

    planar = builtin("cantilever")
    EI = planar.beam.E * planar.beam.I
    spatial = planar.replace({**TWIST_SECTION, "beam.pitch": 20.0, "section.EI_lag": EI, "section.EI_flap": 0.5 * EI,
                              "modes.counts": COUNTS})
    return planar, spatial


def study(repeats: int = 7, methods=METHODS, rtol: float = 1e-6) -> list[dict]:
    """Rows {method, planar_cpu_s, spatial_cpu_s, ratio, planar_steps, spatial_steps}: median CPU seconds of
    whole runs (0-30 s) and their step counts."""
    from ...pipeline import kernel_for_run, simulate

    planar, spatial = scenes()
    rows = []
    for m in methods:
        kernels = {"planar": kernel_for_run(planar, m, specialize=True),
                   "spatial": kernel_for_run(spatial, m, specialize=True)}
        med, last = median_runs({k: partial(simulate, scene, method=m, kernel=kernels[k], rtol=rtol, atol=rtol * 1e-3)
                                 for k, scene in (("planar", planar), ("spatial", spatial))}, repeats, what=f"{m} ")
        rows.append({"method": m, "planar_cpu_s": med["planar"], "spatial_cpu_s": med["spatial"],
                     "ratio": med["spatial"] / med["planar"], "repeats": repeats, "form": kernels["spatial"].meta["form"],
                     "planar_steps": int(last["planar"].stats["n_accepted"]),
                     "spatial_steps": int(last["spatial"].stats["n_accepted"])})
    return rows


def exact_kernel_cost(n: int = 20, repeats: int = 7) -> dict:
    """ns per call of the 3-D exact kernel's rhs and Jacobian at n modes per field (axial, lag, flap; the quadrature
    form), from a C loop (``kernels.c_from_c``), at a random small state of the gravity scene with its inputs at
    the spin's end: {rhs_ns, jac_ns, states, nodes}."""
    import numpy as np

    from ...pipeline import kernel_sources
    from ...runtime.params import parameter_values
    from .kernels import _state, c_from_c

    _, spatial = scenes()
    counts = (n, n, n, n, n, 0, n)
    meta, sources, _ = kernel_sources("exact", counts)
    par = parameter_values(meta, spatial.replace({"modes.counts": f"axial={n},lag={n},flap={n}"}))
    u = np.array([6.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.81])
    cost = c_from_c(sources["c"], "bg_" + meta["kernel"], _state(meta["states"]), u, par, repeats)
    return {**cost, "states": meta["states"], "nodes": meta["quadrature"]["nodes"]}


def table(rows: list[dict]) -> str:
    from ...formatting import fmt
    from ..common import markdown_table

    return "\n".join(markdown_table(
        ["method", "planar 5,5 (ms CPU)", "3-D 5,5,5 + 3 twist (ms CPU)", "3-D / planar", "steps planar, 3-D",
         "3-D form"],
        [(r["method"], fmt(1e3 * r["planar_cpu_s"]), fmt(1e3 * r["spatial_cpu_s"]), f"{r['ratio']:.2f}",
          f"{r['planar_steps']}, {r['spatial_steps']}", r["form"]) for r in rows]))


if __name__ == "__main__":
    print(table(study(int(sys.argv[1]) if len(sys.argv) > 1 else 7)))
    cost = exact_kernel_cost()
    print(f"exact 3-D at 20 modes per field ({cost['states']} states, {cost['nodes']} nodes): rhs "
          f"{cost['rhs_ns'] / 1e3:.2f} us, Jacobian {cost['jac_ns'] / 1e3:.1f} us")
