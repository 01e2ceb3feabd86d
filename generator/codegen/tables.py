"""The tables form of a kernel: the derived polynomials as coefficient tables walked by short loops.

The unrolled form (``optimize`` + CSE) prints every term of every equation as straight-line code. Its size
grows as n^3 through the Jacobian, and past n ~ 12 the C compiler's time grows faster still (register
allocation on one huge function). The tables form keeps the equations in the tensor-contraction shape of
the derivation (Eqs. 23-28): every definition -- a strain projection e_k (Eq. 25), a strain coordinate p_k,
a generalised force f_i (Eqs. 27-28), an output or an energy -- is a sparse polynomial

    slot[d] = sum_t  c_t * par[k_t] * x[v_t1] * ... * x[v_tD]

over a workspace x = (y, u, 1, e, p, ..., f). The tables hold (c_t, k_t, v_t); one loop evaluates them, so
the source grows only with the number of terms (n^2 per strain mode) and compiles in seconds at any n.

The Jacobian is forward mode through the same tables (the chain rule of Eqs. 19-20):
    dslot[d]/dy_j = (direct partials of d's terms in y_j) + sum_s (d slot[d] / d slot[s]) * dslot[s]/dy_j,
where s runs over the auxiliary definitions d uses. The partials of each term are scattered to precomputed
targets (a direct entry, a (d, s) pair, or a discarded slot for inputs and the constant 1); the pairs are
then contracted row by row, over only the columns an auxiliary definition can depend on.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import sympy as sp

from ..symbolic.derive import DerivedSystem
from .optimize import minv_symbols
from ..symbolic.spoly import SPoly, register
from ..contract import OUTPUTS_3D, OUTPUTS_PLANAR


@dataclass
class Table:
    """Rows of sparse polynomial terms in CSR order: slot[row] = sum over its terms (see module doc)."""

    degree: int
    slots: list[int]            # workspace slot each row writes
    start: list[int]            # term range of row r: start[r] .. start[r + 1]
    coef: list[float]           # rational or folded numerical factor of each term
    param: list[int]            # index into par of each term's coefficient (general kernels), else empty
    var: list[int]              # degree workspace indices per term (padded with the slot of the constant 1)
    unit_terms: bool = False    # some terms have no parameter (param -1): e.g. V = e.p / 2 of Eq. 16

    @property
    def terms(self) -> int:
        return len(self.coef)


@dataclass
class TablesProgram:
    """Everything a tables kernel needs; ``layout`` names each workspace slot."""

    n: int
    layout: list[str]
    one: int                    # workspace slot holding 1.0
    dyn: Table                  # auxiliary definitions (by dependency level) then the forces f
    aux_rows: int               # the first aux_rows rows of dyn are the auxiliary definitions
    levels: list[int]           # row boundaries of the dependency levels of dyn
    f_slot: list[int]           # workspace slot of f_i
    minv_start: list[int]       # CSR over rows i of M^-1: entries minv_start[i] .. minv_start[i + 1]
    minv_col: list[int]         # k of each entry M^-1_ik
    minv_param: list[int]       # its index into par (general kernels)
    minv_value: list[float]     # its value (kernels specialised to a scene)
    target: list[int]           # per (term, position): index into the partials buffer
    pair_row: list[int]         # chain pairs (row d, aux row s, partials index), in row order
    pair_aux: list[int]
    pair_slot: list[int]
    col_lo: list[int]           # state columns an aux/f row can depend on: lo .. hi (exclusive)
    col_hi: list[int]
    partials_size: int          # rows * 2n direct entries, then one per pair, then the discarded slot
    out: Table
    energy: Table
    out_needs_aux: bool
    energy_needs_aux: bool
    parameters: list[sp.Symbol]
    jac_structure: list[tuple[int, int]] = field(default_factory=list)
    ops: dict[str, int] = field(default_factory=dict)
    general: bool = True


def spoly_from_expr(expr: sp.Expr) -> SPoly:
    """A polynomial SymPy expression (energies, outputs) as a sparse polynomial."""
    terms: dict[tuple, Fraction | float] = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        if term == 0:
            continue
        coeff, rest = term.as_coeff_Mul()
        names: list[str] = []
        for factor in sp.Mul.make_args(rest):
            if factor == 1:
                continue
            base, exp = factor.as_base_exp()
            if not (isinstance(base, sp.Symbol) and exp.is_Integer and exp > 0):
                raise ValueError(f"not a polynomial term: {term}")
            names += [register(base)] * int(exp)
        c = float(coeff) if coeff.is_Float else Fraction(int(coeff.p), int(coeff.q))
        key = tuple(sorted(names))
        terms[key] = terms.get(key, 0) + c
    return SPoly({m: c for m, c in terms.items() if c})


def _levels(defs: list[tuple[str, SPoly]], aux_names: set[str]) -> list[int]:
    level: dict[str, int] = {}
    out = []
    for name, poly in defs:
        used = poly.names() & aux_names
        lv = 1 + max((level[s] for s in used), default=-1)
        level[name] = lv
        out.append(lv)
    return out


def build_tables(system: DerivedSystem) -> TablesProgram:
    """The tables form of a (general or specialised) derived system."""
    n = system.n
    ny = 2 * n
    general = system.minv_values is None
    y_names = [register(s) for s in system.coords.y]
    u_names = [register(s) for s in system.inputs]
    layout = y_names + u_names + ["1"]
    one = len(layout) - 1
    aux_defs = [(register(s), p) for s, p in system.aux_poly]
    aux_names = {name for name, _ in aux_defs}
    f_defs = [(f"f_{i + 1}", p) for i, p in enumerate(system.f_poly)]
    # Rows by dependency level (stable): every auxiliary quantity is evaluated before its first use.
    aux_level = _levels(aux_defs, aux_names)
    aux_order = sorted(range(len(aux_defs)), key=lambda i: (aux_level[i], i))
    dyn_defs = [aux_defs[i] for i in aux_order] + f_defs
    # Row boundaries of the dependency levels (the forces form the last level): numpy evaluates level by level.
    sorted_levels = [aux_level[i] for i in aux_order]
    levels = [0] + [r for r in range(1, len(aux_order)) if sorted_levels[r] != sorted_levels[r - 1]]
    levels += [len(aux_order)] if aux_order else []
    levels += [len(dyn_defs)]
    slot_of = {name: k for k, name in enumerate(layout)}
    for name, _ in dyn_defs:
        slot_of[name] = len(layout)
        layout.append(name)
    variables = set(slot_of) - {"1"}

    params: dict[str, int] = {}

    def param_index(name: str) -> int:
        return params.setdefault(name, len(params))

    def split(monomial: tuple) -> tuple[list[str], list[str]]:
        var = [s for s in monomial if s in variables]
        par = [s for s in monomial if s not in variables]
        return var, par

    def table(defs: list[tuple[str, SPoly]], slots: list[int]) -> Table:
        rows = []
        degree = 1
        for _, poly in defs:  # row k writes slots[k]
            terms = []
            for monomial, c in sorted(poly.terms.items()):
                var, par = split(monomial)
                if len(par) > (1 if general else 0):
                    raise ValueError(f"term {monomial} has coefficient factors {par}: the tables form takes "
                                     f"{'at most one' if general else 'none'}")
                terms.append((c, par, var))
                degree = max(degree, len(var))
            rows.append(terms)
        coef, param, var, start = [], [], [], [0]
        for terms in rows:
            for c, par, v in terms:
                coef.append(float(c))
                if general:
                    param.append(param_index(par[0]) if par else -1)
                var += [slot_of[s] for s in v] + [one] * (degree - len(v))
            start.append(len(coef))
        return Table(degree, list(slots), start, coef, param, var, unit_terms=-1 in param)

    dyn = table(dyn_defs, [slot_of[name] for name, _ in dyn_defs])

    # Outputs and energies, in their own workspace slots after the dynamics.
    out_defs = [(k, spoly_from_expr(system.outputs[k])) for k in (OUTPUTS_3D if system.spatial else OUTPUTS_PLANAR)]
    T, V = spoly_from_expr(system.T), spoly_from_expr(system.V + system.field_V)
    h = spoly_from_expr(system.T2) - spoly_from_expr(system.T0) + V
    energy_defs = [("T", T), ("V", V), ("h", h)]
    extra_slots = {}
    for name, _ in out_defs + energy_defs:
        extra_slots[name] = len(layout)
        layout.append(name)
    out = table(out_defs, [extra_slots[k] for k, _ in out_defs])
    energy = table(energy_defs, [extra_slots[k] for k, _ in energy_defs])

    # M^-1 rows: parameters (general) or folded values (specialised).
    minv_start, minv_col, minv_param, minv_value = [0], [], [], []
    entries = minv_symbols(system) if general else system.minv_values
    for i in range(n):
        for k in range(n):
            if (i, k) in entries:
                minv_col.append(k)
                if general:
                    minv_param.append(param_index(register(entries[(i, k)])))
                else:
                    minv_value.append(float(entries[(i, k)]))
        minv_start.append(len(minv_col))

    # Jacobian: which state columns each row can depend on, the chain pairs, the scatter targets.
    row_of_slot = {s: r for r, s in enumerate(dyn.slots)}
    cols: list[set[int]] = []
    pairs: dict[tuple[int, int], int] = {}
    direct_size = len(dyn.slots) * ny
    for r, (_, poly) in enumerate(dyn_defs):
        c: set[int] = set()
        for monomial in poly.terms:
            for s in monomial:
                k = slot_of.get(s)
                if k is None:
                    continue
                if k < ny:
                    c.add(k)
                elif k in row_of_slot:
                    c |= cols[row_of_slot[k]]
                    pairs.setdefault((r, row_of_slot[k]), len(pairs))
        cols.append(c)
    trash = direct_size + len(pairs)
    target = []
    for r in range(len(dyn.slots)):
        for t in range(dyn.start[r], dyn.start[r + 1]):
            for v in dyn.var[t * dyn.degree:(t + 1) * dyn.degree]:
                if v < ny:
                    target.append(r * ny + v)
                elif v in row_of_slot:
                    target.append(direct_size + pairs[(r, row_of_slot[v])])
                else:
                    target.append(trash)
    ordered_pairs = sorted(pairs.items(), key=lambda kv: kv[1])
    col_lo = [min(c) if c else 0 for c in cols]
    col_hi = [max(c) + 1 if c else 0 for c in cols]

    f_rows = [row_of_slot[slot_of[name]] for name, _ in f_defs]
    structure = set()
    for i in range(n):
        structure.add((i, n + i))
        for e in range(minv_start[i], minv_start[i + 1]):
            for j in cols[f_rows[minv_col[e]]]:
                structure.add((n + i, j))

    # Parameters sorted by name, as in the unrolled form, so both forms take the same par array.
    names = sorted(params)
    renumber = {params[name]: k for k, name in enumerate(names)}
    for tab in (dyn, out, energy):
        tab.param = [renumber[k] if k >= 0 else -1 for k in tab.param]
    minv_param = [renumber[k] for k in minv_param]
    parameters = [sp.Symbol(name, real=True) for name in names]
    prog = TablesProgram(
        n=n, layout=layout, one=one, dyn=dyn, aux_rows=len(aux_defs), levels=levels,
        f_slot=[slot_of[name] for name, _ in f_defs],
        minv_start=minv_start, minv_col=minv_col, minv_param=minv_param, minv_value=minv_value,
        target=target, pair_row=[r for (r, _), _ in ordered_pairs], pair_aux=[s for (_, s), _ in ordered_pairs],
        pair_slot=[direct_size + k for _, k in ordered_pairs], col_lo=col_lo, col_hi=col_hi,
        partials_size=trash + 1, out=out, energy=energy,
        out_needs_aux=any(v in row_of_slot for v in out.var),
        energy_needs_aux=any(v in row_of_slot for v in energy.var),
        parameters=parameters, jac_structure=sorted(structure), general=general,
    )
    prog.ops = operation_counts(prog)
    return prog


def operation_counts(prog: TablesProgram) -> dict[str, int]:
    """Floating-point operations per call, as the loops execute them (multiplies and adds)."""
    par = 1 if prog.general else 0

    def values(tab: Table, rows: int | None = None) -> int:
        terms = tab.start[rows] if rows is not None else tab.terms
        return terms * (tab.degree + par + 1)

    aux_pass = values(prog.dyn, prog.aux_rows)
    deg = prog.dyn.degree
    partials = prog.dyn.terms * (par + 4 * deg)  # prefix and suffix products, one scatter-add per position
    chain = sum(2 * (prog.col_hi[s] - prog.col_lo[s]) for s in prog.pair_aux)
    f_row = [prog.aux_rows + k for k in prog.minv_col]
    jac_rows = sum(2 * (prog.col_hi[r] - prog.col_lo[r]) for r in f_row)
    return {
        "rhs": values(prog.dyn) + 2 * len(prog.minv_col),
        "jac": aux_pass + partials + chain + jac_rows,
        "out": (aux_pass if prog.out_needs_aux else 0) + values(prog.out),
        "energy": (aux_pass if prog.energy_needs_aux else 0) + values(prog.energy),
    }
