"""From a derived system to a straight-line program: first-order form, staged Jacobian, one CSE pass.

The first-order system is y = (q, qd), ydot = (qd, M^-1 f). M is constant, so M^-1 is a numerical parameter
block (factored numerically by ``params``), never a symbolic inverse. The Jacobian is taken in forward mode
through the auxiliary definitions (strain projections e_k, strain coordinates p_k), so the tensor-contraction
form of the derivation survives into the code and is never expanded. One CSE pass (``order='none'``) then
covers the right-hand side, the Jacobian, the outputs and the energies together.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from ..symbolic.derive import DerivedSystem
from .printing import lambdify_cse
from ..symbolic.spoly import SPoly, register
from ..symbolic.symbols import INPUTS


@dataclass
class Program:
    """Straight-line code: ``assignments`` in dependency order, then each output block's expressions."""

    assignments: list[tuple[sp.Symbol, sp.Expr]]
    blocks: dict[str, list[sp.Expr]]
    #: Jacobian sparsity (row, col) pairs that are not structurally zero, row-major.
    jac_structure: list[tuple[int, int]] = field(default_factory=list)


def minv_symbols(system: DerivedSystem) -> dict[tuple[int, int], sp.Symbol]:
    """Entries of M^-1 that are not structurally zero: those within a connected block of M."""
    n = system.n
    comp = list(range(n))

    def find(i: int) -> int:
        while comp[i] != i:
            comp[i] = comp[comp[i]]
            i = comp[i]
        return i

    for i in range(n):
        for j in range(n):
            if system.M[i, j] != 0:
                comp[find(i)] = find(j)
    return {
        (i, j): sp.Symbol(f"Minv_{min(i, j) + 1}_{max(i, j) + 1}", real=True)
        for i in range(n)
        for j in range(n)
        if find(i) == find(j)
    }


def _staged_gradient(defs: list[tuple[sp.Symbol, SPoly]], wrt: list[sp.Symbol], prefix: str, group_by):
    """Forward-mode gradients of each defined symbol with respect to ``wrt``.

    Partial derivatives are taken exactly on the sparse polynomials; the chain rule is assembled as SymPy
    sums ``direct + sum_s (d def/d s) * (d s/d y_j)`` that keep each partial factored. Non-trivial
    derivatives are named, so that later stages refer to them instead of repeating them.
    Returns (new definitions, {symbol name: {wrt index: expression}}).
    """
    wrt_names = [register(s) for s in wrt]
    grads: dict[str, dict[int, sp.Expr]] = {}
    new_defs: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, poly in defs:
        names = poly.names()
        direct = poly.gradient([w for w in wrt_names if w in names])
        acc: dict[int, list[sp.Expr]] = {j: [direct[w].to_expr(group_by)] for j, w in enumerate(wrt_names) if direct.get(w)}
        for s in sorted(names & grads.keys()):
            partial = poly.diff(s).to_expr(group_by)
            for j, d in grads[s].items():
                acc.setdefault(j, []).append(partial * d)
        named: dict[int, sp.Expr] = {}
        for j in sorted(acc):
            d = sp.Add(*acc[j])
            if d == 0:
                continue
            if d.is_Atom or (d.is_Mul and len(d.args) == 2 and d.args[0].is_Number and d.args[1].is_Atom):
                named[j] = d
            else:
                dsym = sp.Symbol(f"{prefix}{sym.name}_{j}", real=True)
                new_defs.append((dsym, d))
                named[j] = dsym
        grads[register(sym)] = named
    return new_defs, grads


def first_order_program(system: DerivedSystem, jacobian: bool = True) -> Program:
    """rhs (ydot), Jacobian d ydot/dy (row-major 2n x 2n), outputs (u1, u2) and energies (T, V, h)."""
    n = system.n
    y = list(system.coords.y)
    minv = minv_symbols(system)
    if system.minv_values is not None:
        minv = {ij: sp.Float(repr(v), 17) for ij, v in system.minv_values.items()}
    f_syms = [sp.Symbol(f"f_{i + 1}", real=True) for i in range(n)]
    poly_defs = list(system.aux_poly) + list(zip(f_syms, system.f_poly, strict=True))
    acc = [sp.Add(*[minv[(i, j)] * f_syms[j] for j in range(n) if (i, j) in minv]) for i in range(n)]
    rhs = list(system.coords.qd) + acc
    blocks: dict[str, list[sp.Expr]] = {"rhs": rhs}
    structure: list[tuple[int, int]] = []
    inputs = [register(s) for s in INPUTS]
    if jacobian:
        grad_defs, grads = _staged_gradient(poly_defs, y, "d_", inputs)
        jac = [[sp.S.Zero] * (2 * n) for _ in range(2 * n)]
        for i in range(n):
            jac[i][n + i] = sp.S.One
            for col in range(2 * n):
                terms = [
                    minv[(i, j)] * grads[f_syms[j].name][col]
                    for j in range(n)
                    if (i, j) in minv and col in grads[f_syms[j].name]
                ]
                jac[n + i][col] = sp.Add(*terms)
        blocks["jac"] = [e for row in jac for e in row]
        structure = [(r, c) for r in range(2 * n) for c in range(2 * n) if jac[r][c] != 0]
    blocks["out"] = system.output_exprs()
    V = system.V + system.field_V
    h = system.T2 - system.T0 + V
    blocks["energy"] = [system.T, V, h]
    defs = [(s, d.to_expr(group_by=inputs)) for s, d in poly_defs] + (grad_defs if jacobian else [])
    return Program(*_cse(defs, blocks), jac_structure=structure)


def kinetic_program(system: DerivedSystem) -> Program:
    """The inertial part of a kinetic-only system (``derive(..., kinetic_only=True)``), for the quadrature form:
    ``fkin`` (f_i of M qdd = f without the strain energy), ``dfkin`` (d f_i / d y_j, row-major n x 2n), ``u12``
    (u1, u2 at the output point; and u3, phi for the 3-D beam) and ``tparts`` (T and T2 - T0; and the field
    potential for the 3-D beam), in one CSE pass. f is linear in the state here, so its gradient is
    the direct one."""
    n = system.n
    y = list(system.coords.y)
    inputs = [register(s) for s in INPUTS]
    y_names = [register(s) for s in y]
    dfkin = []
    for fp in system.f_poly:
        grad = fp.gradient(y_names)
        dfkin += [grad[w].to_expr(inputs) if grad.get(w) else sp.S.Zero for w in y_names]
    blocks = {
        "fkin": [fp.to_expr(group_by=inputs) for fp in system.f_poly],
        "dfkin": dfkin,
        "u12": system.output_exprs(),
        # a 3-D beam's field potential (blade.field_potential) is part of the energy output's V
        "tparts": [system.T, system.T2 - system.T0] + ([system.field_V] if system.spatial else []),
    }
    assert len(dfkin) == n * 2 * n
    assignments, blocks = _cse([], blocks)
    return Program(assignments, blocks)


def _cse(defs, blocks):
    """One CSE pass over every definition and output; results in a stable dependency order."""
    names = list(blocks)
    sizes = [len(blocks[k]) for k in names]
    exprs = [e for _, e in defs] + [e for k in names for e in blocks[k]]
    replacements, reduced = lambdify_cse(exprs, real=True)
    defined = [(s, r) for (s, _), r in zip(defs, reduced[: len(defs)], strict=True)]
    rest = reduced[len(defs):]
    out, pos = {}, 0
    for k, size in zip(names, sizes, strict=True):
        out[k] = rest[pos : pos + size]
        pos += size
    return _dependency_order(list(replacements) + defined), out


def _dependency_order(assignments):
    """Topological order of assignments, stable with respect to the given order (deterministic)."""
    defined = {s for s, _ in assignments}
    deps = {s: {t for t in e.free_symbols if t in defined} for s, e in assignments}
    expr_of = dict(assignments)
    done: set = set()
    ordered = []
    for s, _ in assignments:
        stack = [(s, iter(sorted(deps[s], key=lambda t: t.name)))]
        if s in done:
            continue
        visiting = {s}
        while stack:
            node, it = stack[-1]
            nxt = next((d for d in it if d not in done), None)
            if nxt is None:
                stack.pop()
                visiting.discard(node)
                if node not in done:
                    done.add(node)
                    ordered.append((node, expr_of[node]))
            else:
                if nxt in visiting:
                    raise AssertionError(f"cyclic definition through {nxt}")
                visiting.add(nxt)
                stack.append((nxt, iter(sorted(deps[nxt], key=lambda t: t.name))))
    return ordered


def needed_assignments(program: Program, exprs) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The assignments an output block depends on, in program order."""
    defs = dict(program.assignments)
    need: set[sp.Symbol] = set()
    stack = [s for e in exprs for s in sp.sympify(e).free_symbols if s in defs]
    while stack:
        s = stack.pop()
        if s in need:
            continue
        need.add(s)
        stack.extend(t for t in defs[s].free_symbols if t in defs and t not in need)
    return [(s, e) for s, e in program.assignments if s in need]


def operation_counts(program: Program) -> dict[str, int]:
    """Operations after CSE per output block: the block's expressions and the assignments they need."""
    counts = {}
    for name, exprs in program.blocks.items():
        assigns = needed_assignments(program, exprs)
        counts[name] = int(sum(sp.count_ops(e) for _, e in assigns) + sum(sp.count_ops(e) for e in exprs))
    return counts
