"""Emit a driven hub's kernel: a prescribed-motion kernel, the hub row of its kinetic energy, and their assembly.

The base kernel (any method, form and counts; general or specialised) is embedded as generated, without its time
loops; the hub row (generator/symbolic/hub.py) is printed as two straight-line functions after one CSE pass each;
generator/runtime/c/beamgen_driven.h defines the kernel's four functions over the state (q, theta, qdot, omega),
and the time loops are built for that state count. The hub terms' coefficients are run-time parameters, bound
like a general kernel's (their count is O(n^2), beside the base's folded or bound ones).
"""
from __future__ import annotations

import json
import re
from functools import lru_cache

import sympy as sp

from ..contract import DRIVE_SCALARS, array_sizes, driven_name, output_names
from ..symbolic import integrals as ig
from ..symbolic.hub import HUB_INPUTS, HubTerms, accelerations, hub_r, hub_terms
from ..symbolic.symbols import INPUTS, coordinates
from ..version import __version__
from .printing import KernelCPrinter, cse_assignments
from .templating import environment

INTEGRATORS_INCLUDE = '#include "beamgen_integrators.h"'
#: an unrolled base's vector stage function (AVX2 build) and the workspace it takes, in vectors
_BASE_STAGES_WORK = re.compile(r"^#define BEAMGEN_RHS_STAGES_WORK (\d+)\b", re.MULTILINE)


@lru_cache(maxsize=8)
def derived_hub(method: str, counts: tuple, features: frozenset) -> tuple[HubTerms, list, object]:
    """(the hub terms, the mass matrix's specs, the derived system) of a method at counts (the general M, whose inverse the driven
    kernel takes as a parameter block: a specialised base has its own folded in, out of reach)."""
    from ..symbolic import blade
    from ..symbolic.derive import kinetic_energy
    from .emit import _derived, _spec

    system = _derived(method, counts, kinetic_only=True, features=features)
    c = system.coords
    if system.spatial:
        T = blade.kinetic_energy(method, coordinates(*[len(x) for x in (c.q1, c.q2, c.q3, c.q4)]))
    else:
        T = kinetic_energy(method, c, "tip_inertia" in features)
    mass = [[_spec(system.M[i, j], system) if system.M[i, j] != 0 else None for j in range(system.n)]
            for i in range(system.n)]
    return hub_terms(T, c, system.output_exprs()), mass, system


def mass_blocks(mass: list) -> list[int]:
    """The boundaries of the mass matrix's diagonal blocks (from its specs' pattern: None is a structural zero), as
    [0, b1, ..., n]: the smallest cuts with no entry across them; [0, n] where there are none. M^-1 has the same
    blocks, and the driven kernel's products with it skip the others (beamgen_driven.h)."""
    n = len(mass)
    cuts, furthest = [0], 0
    for i in range(n):
        furthest = max([furthest, i] + [j for j in range(n) if mass[i][j] is not None or mass[j][i] is not None])
        if furthest == i and i + 1 < n:
            cuts.append(i + 1)
    return cuts + [n]


def _hub_parameters(hub: HubTerms) -> list[sp.Symbol]:
    exprs = hub.rhs_exprs() + hub.jac_exprs() + hub.F + hub.lin
    syms: set[sp.Symbol] = set()
    for e in exprs:
        syms |= sp.sympify(e).free_symbols
    return sorted((s for s in syms if ig.is_coefficient(s) or ig.point_spec(s) is not None), key=lambda s: s.name)


def _function(name: str, exprs: list[sp.Expr], printer, doc: str, scalars: set | None = None) -> dict:
    """One hub function's C statements after one CSE pass. With ``scalars`` (the hub parameters), also the same
    statements on four-lane vectors ("vector"): an expression of the parameters alone (or a number) becomes a
    vector literal, as in an unrolled kernel's stage function (generator/codegen/emit.py, _vector_literal), so
    each lane does the scalar statement's operations."""
    from .emit import _vector_literal

    temps, reduced = cse_assignments(exprs, symbol_prefix="h")
    fn = {"name": name, "doc": doc, "size": len(exprs), "zero_fill": any(e == 0 for e in reduced),
          "assignments": [(printer.doprint(s), printer.doprint(e)) for s, e in temps],
          "outputs": [(k, printer.doprint(e)) for k, e in enumerate(reduced) if e != 0],
          "ops": int(sum(sp.count_ops(e) for _, e in temps) + sum(sp.count_ops(e) for e in reduced))}
    fn["hot"] = name in ("rhs", "jac")  # called at every stage or step: built for AVX2 too (BEAMGEN_HOT)
    if scalars is not None:
        def vec(e, text: str) -> str:
            return _vector_literal(text) if sp.sympify(e).free_symbols <= scalars else text

        fn["vector"] = {
            "assignments": [(lhs, vec(e, rhs)) for (lhs, rhs), (_, e) in zip(fn["assignments"], temps, strict=True)],
            "outputs": [(k, vec(reduced[k], rhs)) for k, rhs in fn["outputs"]]}
    return fn


def generate_driven(base_meta: dict, base_c: str) -> dict[str, str]:
    """The files ({name: text}: .c, .py, .json) of the driven kernel over the base kernel of ``base_meta`` whose C
    source is ``base_c``."""
    from .emit import _spec

    method, counts = base_meta["method"], tuple(int(c) for c in base_meta["counts"])
    features = frozenset(base_meta.get("features", ()))
    hub, mass, system = derived_hub(method, counts, features)
    params = _hub_parameters(hub)
    n = hub.n
    c = coordinates(*_field_counts(counts))
    symbols = {s: f"y[{k}]" for k, s in enumerate(c.y)}
    symbols.update({s: f"d[{k}]" for k, s in enumerate(HUB_INPUTS)})
    symbols.update({s: f"hp[{k}]" for k, s in enumerate(params)})
    printer = KernelCPrinter(symbols)
    # the root force reads the prescribed inputs u and the accelerations: d = [u (8), qddot (n)]
    force_symbols = {s: f"y[{k}]" for k, s in enumerate(c.y)}
    force_symbols.update({s: f"d[{k}]" for k, s in enumerate(INPUTS)})
    force_symbols.update({s: f"d[{len(INPUTS) + k}]" for k, s in enumerate(accelerations(n))})
    force_symbols.update({s: f"hp[{k}]" for k, s in enumerate(params)})
    base_name = base_meta["kernel"]
    stages_work = _BASE_STAGES_WORK.search(base_c) if f"bg_{base_name}_rhs_stages(" in base_c else None
    functions = [_function("rhs", hub.rhs_exprs(), printer, "the hub row's terms: J, r, h_1..h_n",
                           set(params) if stages_work else None),
                 _function("jac", hub.jac_exprs(), printer,
                           "their partials and the beam rows' d f/d omega, d f/d theta (beamgen_driven.h's layout)"),
                 _function("force", hub.F, KernelCPrinter(force_symbols),
                           "the hub's force on the beam at the root, frame A (F1, F2, F3): d = [u, qddot]"),
                 _function("lin", hub.lin, KernelCPrinter({**force_symbols, hub_r: f"d[{len(INPUTS) + n}]"}),
                           "the linear models' partials (generator/symbolic/hub.py, linear_terms): d = [u, qddot, r]")]
    base_par = array_sizes(base_meta).parameters
    name = driven_name(base_meta["kernel"])
    if base_c.count(INTEGRATORS_INCLUDE) != 1:
        raise ValueError(f"{base_meta['kernel']}: the base kernel's source must include the time loops once")
    base_source = base_c.replace(INTEGRATORS_INCLUDE, "/* (its time loops: the driven kernel's, below) */")
    meta = {
        "generator": __version__,
        "kernel": name,
        "form": base_meta["form"],
        "method": method,
        "counts": list(counts),
        "n": n + 1,
        "states": 2 * n + 2,
        "scene": base_meta["scene"],
        **({"features": base_meta["features"]} if base_meta.get("features") else {}),
        "driven": {
            "base": base_meta,
            "hub_parameters": [[s.name, _spec(s, system)] for s in params],
            "mass": mass,
            "drive": list(DRIVE_SCALARS),
            "offsets": {"hub": base_par, "minv": base_par + len(params), "drive": base_par + len(params) + n * n},
            "parameter_count": base_par + len(params) + n * n + len(DRIVE_SCALARS),
        },
        "parameters": [],
        "mass": [],
        "ops": {"hub_rhs": functions[0]["ops"], "hub_jac": functions[1]["ops"], "root_force": functions[2]["ops"],
                "linear": functions[3]["ops"]},
        "linear_outputs": len(system.output_exprs()),
    }
    offsets = meta["driven"]["offsets"]
    text = environment().get_template("c/kernel/driven.c.j2").render(
        title=f"beamgen kernel {name}: a driven hub on the {method} method's beam", version=__version__,
        base=base_meta["kernel"], base_source=base_source, prefix=f"bg_{name}", base_prefix=f"bg_{base_meta['kernel']}",
        states=2 * n + 2, outputs=len(output_names(base_meta)) + 2, n=n, base_outputs=len(output_names(base_meta)),
        hub_offset=offsets["hub"], minv_offset=offsets["minv"], drive_offset=offsets["drive"], blocks=mass_blocks(mass),
        parameters=meta["driven"]["parameter_count"], hub_ops=sum(f["ops"] for f in functions),
        functions=functions, stages={"work": int(stages_work.group(1)), **functions[0]} if stages_work else None)
    py = _numpy_source(name, hub, params, c.y, meta)
    return {f"{name}.c": text, f"{name}.py": py, f"{name}.json": json.dumps(meta, sort_keys=True, indent=1) + "\n"}


def _field_counts(counts: tuple) -> tuple[int, ...]:
    from ..contract import field_counts

    return field_counts(counts)


def _numpy_source(name: str, hub: HubTerms, params: list[sp.Symbol], ysyms, meta: dict) -> str:
    """The hub terms as numpy functions; the assembly over the base's numpy kernel is
    generator/runtime/driven_numpy.py's (the same operations as beamgen_driven.h)."""
    from .emit import _lambdified

    args = [*ysyms, *HUB_INPUTS, *params]
    functions = []
    for fname, exprs, fargs in (("hub_rhs", hub.rhs_exprs(), args), ("hub_jac", hub.jac_exprs(), args),
                                ("hub_force", hub.F, [*ysyms, *INPUTS, *accelerations(hub.n), *params]),
                                ("hub_lin", hub.lin, [*ysyms, *INPUTS, *accelerations(hub.n), hub_r, *params])):
        source, _ = _lambdified(fname, fargs, [sp.sympify(e) for e in exprs])
        functions.append({"name": fname, "source": source, "size": len(exprs)})
    return environment().get_template("numpy/driven.py.j2").render(
        name=name, version=__version__, functions=functions,
        meta="json.loads(" + repr(json.dumps(meta, sort_keys=True)) + ")")
