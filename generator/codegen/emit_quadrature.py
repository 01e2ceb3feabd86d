"""Emit the quadrature form of a kernel (``quadrature``): C and numpy sources from jinja2 templates.

The C kernel (templates/c/kernel/quadrature.c.j2) holds the unrolled kinetic functions, the pointwise
functions printed by the project's C printer, the node data as static arrays (a kernel specialised to a scene)
or as offsets into the parameter array (a general kernel), and the loops that contract them. The numpy kernel
(templates/numpy/quadrature.py.j2) holds the same functions as ``sympy.lambdify`` output and hands the loops to
``generator.runtime.quadrature_numpy``, so a ready kernel imports neither SymPy nor jinja2.
"""
from __future__ import annotations

import json

import numpy as np
import sympy as sp

from ..contract import FUNCTIONS
from .printing import KernelCPrinter
from ..model.nodes import coordinate_range
from .quadrature import PAIRS, VALUE_NAMES, QuadratureProgram, jac_columns
from .templating import double_literal

#: The kinetic functions of a quadrature kernel, and what each computes
KINETIC = {
    "fkin": "f_kin: the inertial part of f in M qdd = f (Lagrange's equations with V = 0)",
    "dfkin": "d f_kin / d y, row-major n x 2n",
    "u12": FUNCTIONS["out"],
    "tparts": "T (Eq. 7) and T2 - T0, the kinetic part of the Jacobi integral",
}
PER_LINE = 8


def _literal(values) -> str:
    values = [float(v) for v in np.asarray(values).ravel()] or [0.0]
    lines = [", ".join(double_literal(v) for v in values[i:i + PER_LINE]) for i in range(0, len(values), PER_LINE)]
    return "    " + ",\n    ".join(lines)


def layout(prog: QuadratureProgram) -> list[dict]:
    """The blocks with their offsets into par (general kernels: after the scalar parameters) or their values."""
    out, offset = [], len(prog.scalars)
    for a in prog.arrays:
        entry = {"name": a.name, "size": max(1, a.size), "shape": list(a.shape), "spec": a.spec}
        if prog.general:
            entry["offset"] = offset
            offset += a.size
        else:
            entry["literal"] = _literal(a.values)
        out.append(entry)
    return out


def _pointwise_statements(prog: QuadratureProgram, printer) -> dict[str, dict]:
    out = {}
    for key, (assignments, outputs) in prog.pointwise.items():
        out[key] = {"assignments": [(printer.doprint(s), printer.doprint(e)) for s, e in assignments],
                    "outputs": [(name, printer.doprint(e)) for name, e in outputs]}
    return out


def _template_values(prog: QuadratureProgram) -> dict:
    """The names the template's loops read: which gradients and Hessians each projected strain has, and the
    densities' parts that start sigma and C at a node."""
    rhs_names = {name for name, _ in prog.pointwise["rhs"][1]}
    jac_names = {name for name, _ in prog.pointwise["jac"][1]}
    projected = []
    for plan in prog.strains:
        j, p = plan.j, plan.strain
        nu = prog.counts[2 if p.basis == "psi1" else 3]
        grads = [v for v in VALUE_NAMES if f"g{v}{j}" in rhs_names]
        hess = [(f"{VALUE_NAMES[i1]}{VALUE_NAMES[i2]}", f"h{VALUE_NAMES[i1]}{VALUE_NAMES[i2]}{j}")
                for i1, i2 in PAIRS if f"h{VALUE_NAMES[i1]}{VALUE_NAMES[i2]}{j}" in jac_names]
        linear = {"lo": plan.lo, "r": plan.hi - plan.lo} if plan.terms else None
        # loop bounds over q as C text: all of q is 0 .. NQ; B_j's nonzero columns, and those of its nodal part
        bound = lambda lo, hi: ("0", "NQ") if (lo, hi) == (0, prog.n) else (str(lo), str(hi))
        col_from, col_to = bound(*jac_columns(plan, prog.counts))
        nodal = (0, 0) if plan.nodal is None else coordinate_range(plan.nodal.uses, *prog.counts[:2])
        nodal_from, nodal_to = bound(*nodal)
        projected.append({"j": j, "nu": nu, "weight": p.weight, "grads": grads, "hess": hess,
                          "grad": {v: f"g{v}{j}" if v in grads else "0.0" for v in VALUE_NAMES},
                          "nodal": plan.nodal is not None, "linear": linear, "zero_bj": nodal != (0, prog.n),
                          "col_from": col_from, "col_to": col_to, "nodal_from": nodal_from, "nodal_to": nodal_to})
    pairs = [f"{VALUE_NAMES[i1]}{VALUE_NAMES[i2]}" for i1, i2 in PAIRS]
    return {
        "projected": projected,
        "densities": bool(prog.model.densities),
        "sigma_init": {v: f"d{v}" if f"d{v}" in rhs_names else "0.0" for v in VALUE_NAMES},
        "pairs": pairs,
        "c_init": {pair: f"d{pair}" if f"d{pair}" in jac_names else "0.0" for pair in pairs},
        "node_weights": sorted({pl.strain.weight for pl in prog.strains if pl.nodal is not None}
                               | {d.weight for d in prog.model.densities}),
        "uses_a": "a" in prog.uses, "uses_b": "b" in prog.uses, "uses_c": "c" in prog.uses,
    }


def render_c(prog: QuadratureProgram, kernel, prefix: str, header: dict, symbol_map: dict, function_of, templates) -> str:
    """The C source; ``function_of(kernel, name, printer)`` prints one block of the kinetic program (emit)."""
    printer = KernelCPrinter(symbol_map)
    kinetic = []
    for name, doc in KINETIC.items():
        fn = function_of(kernel, name, printer)
        fn["doc"] = doc
        kinetic.append(fn)
    point_printer = KernelCPrinter({s: s.name for s in prog_symbols()})
    return templates.get_template("c/kernel/quadrature.c.j2").render(
        header=header, prefix=prefix, n=prog.n, mu1=prog.counts[0], mu2=prog.counts[1], ng=prog.nodes,
        arrays=layout(prog), kinetic=kinetic, pointwise=_pointwise_statements(prog, point_printer),
        doc=FUNCTIONS, **_template_values(prog),
    )


def prog_symbols() -> list[sp.Symbol]:
    """The symbols of the pointwise functions: the local values and the node weights."""
    from ..symbolic.pointwise import FIELDS

    return list(FIELDS) + [sp.Symbol("W_EA", real=True), sp.Symbol("W_EI", real=True)]


def pointwise_numpy_sources(prog: QuadratureProgram, lambdified) -> dict[str, str]:
    """``lambdified(name, args, exprs)`` source of each pointwise function over node arrays (a, b, c, W_EA, W_EI)."""
    args = prog_symbols()
    out = {}
    for key, (assignments, outputs) in prog.pointwise.items():
        full = {}
        for s, e in assignments:
            full[s] = e.xreplace(full)
        exprs = [e.xreplace(full) for _, e in outputs]
        source, _ = lambdified(f"point_{key}", args, exprs)
        out[key] = source
    return out


def numpy_spec(prog: QuadratureProgram) -> dict:
    """The data the numpy walker needs: counts, the blocks' layout and values, which outputs each pointwise
    function returns."""
    blocks = []
    for entry, a in zip(layout(prog), prog.arrays, strict=True):
        blocks.append({"name": a.name, "shape": list(a.shape), "offset": entry.get("offset"),
                       "values": None if prog.general else [float(v) for v in np.asarray(a.values).ravel()]})
    return {
        "n": prog.n, "mu1": prog.counts[0], "mu2": prog.counts[1], "nodes": prog.nodes,
        "uses": sorted(prog.uses), "blocks": blocks,
        "projected": [_numpy_strain(plan, prog.counts) for plan in prog.strains],
        "outputs": {key: [name for name, _ in outputs] for key, (_, outputs) in prog.pointwise.items()},
    }


def _numpy_strain(plan, counts) -> dict:
    """A projected strain in the numpy walker's spec; a split one (generator/codegen/quadrature.py) adds whether
    it has a nodal part and the coordinates [lo, hi) of its linear one."""
    p = plan.strain
    out = {"j": plan.j, "weight": p.weight, "nu": counts[2 if p.basis == "psi1" else 3]}
    if plan.terms:
        out.update(nodal=plan.nodal is not None, lo=plan.lo, hi=plan.hi)
    return out


def render_numpy(prog: QuadratureProgram, header: dict, meta: dict, kinetic_sources: list[dict], point_sources,
                 templates) -> str:
    return templates.get_template("numpy/quadrature.py.j2").render(
        header=header,
        meta="json.loads(" + repr(json.dumps(meta, sort_keys=True)) + ")",
        spec="json.loads(" + repr(json.dumps(numpy_spec(prog), sort_keys=True)) + ")",
        kinetic=kinetic_sources, pointwise=point_sources, docs=FUNCTIONS,
    )
