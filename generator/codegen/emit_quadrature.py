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
from ..model.nodes import FIELD_MODES, coordinate_blocks, coordinate_range
from .quadrature import (PAIRS, VALUE_NAMES, QuadratureProgram, jac_columns, value_names, value_pairs,
                         weight_names)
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
    point_printer = KernelCPrinter({s: s.name for s in prog_symbols(prog)})
    spatial = prog.model.spatial
    return templates.get_template("c/kernel/quadrature3d.c.j2" if spatial else "c/kernel/quadrature.c.j2").render(
        header=header, prefix=prefix, n=prog.n, mu1=prog.counts[0], mu2=prog.counts[1], ng=prog.nodes,
        arrays=layout(prog), kinetic=kinetic, pointwise=_pointwise_statements(prog, point_printer),
        doc=FUNCTIONS, **(_spatial_template_values(prog) if spatial else _template_values(prog)),
    )


#: What the 3-D beam's local values are (the C kernel's comments)
VALUE_MEANING = {"a": "u1,x", "b": "u2,x", "c": "u2,xx", "d": "u3,x", "e": "u3,xx", "f": "phi", "r": "phi,x"}


def _spatial_template_values(prog: QuadratureProgram) -> dict:
    """The names the 3-D template's loops read (templates/c/kernel/quadrature3d.c.j2): the values at the nodes
    (k: their slot), the nonzero Hessian pairs (m: their slot), the blocks of q they sit on, and per projected
    strain its gradients, Hessians and blocks."""
    names = value_names(prog.model)
    rhs_names = {name for name, _ in prog.pointwise["rhs"][1]}
    jac_names = {name for name, _ in prog.pointwise["jac"][1]}
    blocks = {fld: (index, lo, size) for index, (fld, lo, size) in enumerate(coordinate_blocks(prog.counts), start=1)}
    values = []
    for v in names:
        if v in prog.uses:
            index, lo, size = blocks[FIELD_MODES[v][0]]
            values.append({"name": v, "what": VALUE_MEANING[v], "k": len(values), "lo": lo, "count": size,
                           "block": index, "sigma": f"d{v}" if f"d{v}" in rhs_names else "0.0"})
    slot = {v["name"]: v for v in values}
    pairs = []
    for i1, i2 in value_pairs(prog.model):
        v1, v2 = names[i1], names[i2]
        pair = f"{v1}{v2}"
        if v1 in slot and v2 in slot and (f"d{pair}" in jac_names
                                          or any(f"h{pair}{pl.j}" in jac_names for pl in prog.strains)):
            pairs.append({"name": pair, "v1": v1, "v2": v2, "m": len(pairs),
                          "init": f"d{pair}" if f"d{pair}" in jac_names else "0.0"})
    pair_of = {frozenset((p["v1"], p["v2"])): p["m"] for p in pairs}
    used_blocks = sorted({v["block"] for v in values})
    info = {b: {"index": b, "lo": blocks[f][1], "count": blocks[f][2]} for f, b in
            ((f, blocks[f][0]) for f in blocks) if b in used_blocks}
    block_pairs = []
    for bi in used_blocks:
        for bj in used_blocks:
            if bj < bi:
                continue
            terms = []
            for u in (v for v in values if v["block"] == bj):
                total = [(v["name"], pair_of[frozenset((v["name"], u["name"]))]) for v in values
                         if v["block"] == bi and frozenset((v["name"], u["name"])) in pair_of]
                if total:
                    terms.append({"u": u, "sum": total})
            if terms:
                block_pairs.append({"P": info[bi], "Q": info[bj], "diagonal": bi == bj, "terms": terms})
    projected = []
    for plan in prog.strains:
        j, p = plan.j, plan.strain
        grads = [slot[v] for v in names if f"g{v}{j}" in rhs_names and v in slot]
        hess = [{"pair": f"{names[i1]}{names[i2]}", "name": f"h{names[i1]}{names[i2]}{j}",
                 "m": pair_of[frozenset((names[i1], names[i2]))]}
                for i1, i2 in value_pairs(prog.model) if f"h{names[i1]}{names[i2]}{j}" in jac_names
                and frozenset((names[i1], names[i2])) in pair_of]
        pblocks = [{**info[b], "names": [v["name"] for v in grads if v["block"] == b]}
                   for b in used_blocks if any(v["block"] == b for v in grads)]
        lo, hi = jac_columns(plan, prog.counts)
        projected.append({"j": j, "nu": prog.counts[2], "weight": p.weight, "grads": grads, "hess": hess,
                          "blocks": pblocks, "col_from": lo, "col_to": hi})
    absent = [v for v in names if v not in slot]
    return {"values": values, "absent": absent, "all_names": list(names), "pairs": pairs,
            "block_pairs": block_pairs, "projected": projected, "densities": bool(prog.model.densities),
            "node_weights": sorted({pl.strain.weight for pl in prog.strains} | {d.weight for d in prog.model.densities})}


def prog_symbols(prog: QuadratureProgram | None = None) -> list[sp.Symbol]:
    """The symbols of the pointwise functions: the local values and the node weights."""
    from ..symbolic.pointwise import FIELDS

    if prog is not None and prog.model.spatial:
        return list(prog.model.fields) + [sp.Symbol(f"W_{w}", real=True) for w in weight_names(prog.model)]
    return list(FIELDS) + [sp.Symbol("W_EA", real=True), sp.Symbol("W_EI", real=True)]


def pointwise_numpy_sources(prog: QuadratureProgram, lambdified) -> dict[str, str]:
    """``lambdified(name, args, exprs)`` source of each pointwise function over node arrays (a, b, c, W_EA, W_EI)."""
    args = prog_symbols(prog)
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
    spec = {
        "n": prog.n, "mu1": prog.counts[0], "mu2": prog.counts[1], "nodes": prog.nodes,
        "uses": sorted(prog.uses), "blocks": blocks,
        "projected": [_numpy_strain(plan, prog.counts) for plan in prog.strains],
        "outputs": {key: [name for name, _ in outputs] for key, (_, outputs) in prog.pointwise.items()},
    }
    if prog.model.spatial:  # the 3-D beam's values: (name, first coordinate, count) in the pointwise order
        sizes = {fld: (lo, size) for fld, lo, size in coordinate_blocks(prog.counts)}
        spec["values"] = [[v, *sizes[FIELD_MODES[v][0]]] for v in value_names(prog.model)]
        spec["weights"] = list(weight_names(prog.model))
    return spec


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
