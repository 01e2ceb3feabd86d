"""The quadrature form of a kernel: pointwise functions at Gauss-Legendre nodes, contracted by loops.

The strain energy of each method is a set of pointwise functions of the local field values (a, b, c) =
(u1,x, u2,x, u2,xx) (``symbolic.pointwise``). The kernel evaluates the fields at the n_g nodes of a Gauss-Legendre
rule from tabulated mode values, the emitted pointwise functions and their partials there, and contracts them
back to generalised forces and Jacobian entries with dense loops (templates/c/kernel/quadrature.c.j2):

    e_j = Psi_j (w W_j s_j),  p_j = G_j e_j,  N_j = W_j Psi_j^T p_j            (Eqs. 23-25, per projected strain)
    sigma = sum_j N_j grad s_j + sum_m W_m grad F_m                            (per node)
    Q1 = D_a (w sigma_a),  Q2 = D_b (w sigma_b) + D_c (w sigma_c)              (the elastic forces)
    K = sum_g w_g F_g^T (sum_j N_j H s_j + sum_m W_m H F_m) F_g + sum_j B_j^T G_j B_j

with D_a = phi1' (mu1 x nodes, a member per row), D_b = phi2', D_c = phi2'' at the nodes, Psi_j likewise, F_g the map q -> (a, b, c) at node g, and
B_j = d e_j / d q. A rhs costs O(n_g n) and a Jacobian O(n_g n^2), with no n^3 tensor stored. The inertial terms
(constant modal coefficients, linear in the state) are the unrolled program of the kinetic part (``optimize``),
and ydot = (qd, M^-1 (f_kin - Q)).

A projected strain's part that is linear in the local values with constant coefficients (the mixed method's
a in s1 = a + b^2/2, Eq. 17, and the whole of s2 = c, Eq. 18) is projected once: e_j = E_j q + Psi_j (w W_j r_j)
with E_j = d e_j / d q of that part (generator/model/nodes.py, ``linear_projection``) and r_j the rest. Its
force is E_j^T p_j and its share of B_j is E_j, so the kernel evaluates only r_j at the nodes. At
(10,10,10,10) this drops the fields a and c from the node loops of the mixed method: the rhs costs 0.67x and
the Jacobian 0.50x (docs/architecture.md).

The node count n_g follows from the modes (:func:`node_count`): the integrand of highest wavenumber is resolved
by a single Gauss-Legendre rule, which integrates e^{iKx} over [0, L] to rounding once the rule's polynomial
degree 2 n_g - 1 passes K L / 2 by a margin (tests/codegen/test_quadrature.py shows the convergence).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np
import sympy as sp

from ..model.modal import gauss_legendre
from ..model.nodes import FIELD_MODES, block_values, coordinate_blocks, value_range
from ..symbolic.derive import DerivedSystem
from ..symbolic.pointwise import (PointwiseFunction, PointwiseModel, ProjectedStrain, pointwise_model,
                                  spatial_model)
from .optimize import Program, kinetic_program, operation_counts as program_ops
from .printing import lambdify_cse

#: The projected strains' bases and weights by field (generator/model/modal.py's names)
BASIS_COUNT = {"psi1": 2, "psi2": 3}  # index of nu1, nu2 in the counts
VALUE_NAMES = ("a", "b", "c")
PAIRS = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


def value_names(model: PointwiseModel) -> tuple[str, ...]:
    """The names of the model's local values: (a, b, c), or the 3-D beam's seven."""
    return tuple(v.name for v in model.fields)


def value_pairs(model: PointwiseModel) -> list[tuple[int, int]]:
    """The Hessian's upper triangle (i <= j) over the model's values."""
    k = len(model.fields)
    return PAIRS if k == 3 else [(i, j) for i in range(k) for j in range(i, k)]


def weight_names(model: PointwiseModel) -> tuple[str, ...]:
    """The node weights the pointwise functions take as symbols W_<name>: EA and EI (planar); EA and the 3-D
    beam's bending and torsion weights (generator/model/blade.py)."""
    return ("EA", "EI22", "EI23", "EI33", "GJ") if model.spatial else ("EA", "EI")

#: Extra polynomial degree of the rule beyond the integrands' phase, and the factor of the exact method's
#: integrands over the mixed method's (their strains are not band-limited; the margin covers their smooth tail).
NODE_MARGIN = 12


@dataclass
class ArraySpec:
    """A block of the kernel's data: its name, shape, and what it holds (a parameter spec, bound at run time by
    runtime/params.py, or folded in as values in a kernel specialised to a scene)."""

    name: str
    shape: tuple[int, ...]
    spec: list
    values: np.ndarray | None = None

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))


@dataclass(frozen=True)
class StrainPlan:
    """How a kernel evaluates projected strain j: s_j = sum coefficient x value over ``terms`` (projected once,
    E_j, over the coordinates [lo, hi)) + ``nodal`` (evaluated at the nodes; None where s_j is all linear)."""

    j: int
    strain: ProjectedStrain
    nodal: PointwiseFunction | None
    terms: tuple[tuple[str, float], ...] = ()
    lo: int = 0
    hi: int = 0


def strain_plans(model: PointwiseModel, counts) -> list[StrainPlan]:
    """The split of each projected strain into its linear part (constant partials) and the rest. A constant
    partial g in a value v makes the strain affine in v: s = g v + s|_(v = 0), and the rest is s at v = 0."""
    plans = []
    for j, p in enumerate(model.projected):
        f = p.strain
        terms = [(v, g) for v, g in zip(model.fields, f.gradient, strict=True) if g.is_number and g != 0]
        rest = f.expr.subs({v: 0 for v, _ in terms})
        if not terms:
            plans.append(StrainPlan(j, p, f))
            continue
        names = tuple((v.name, float(g)) for v, g in terms)
        lo, hi = value_range({v for v, _ in names}, counts)
        plans.append(StrainPlan(j, p, PointwiseFunction.of(rest) if rest != 0 else None, names, lo, hi))
    return plans


def nodal_uses(model: PointwiseModel, plans: list[StrainPlan]) -> set[str]:
    """The local values the kernel evaluates at the nodes: those of the strains' nodal parts and the densities."""
    out: set[str] = set()
    for plan in plans:
        if plan.nodal is not None:
            out |= plan.nodal.uses
    for d in model.densities:
        out |= d.function.uses
    return out


@dataclass
class QuadratureProgram:
    """Everything a quadrature kernel needs (see the module docstring)."""

    kinetic: Program
    model: PointwiseModel
    counts: tuple[int, int, int, int]
    n: int
    nodes: int
    rule: tuple[list[float], list[float]]  # Gauss-Legendre on [-1, 1]
    arrays: list[ArraySpec]
    scalars: list[sp.Symbol]  # kinetic parameters, in par order before the blocks
    pointwise: dict[str, tuple[list, list]]  # function -> (CSE assignments, [(output name, expr)])
    general: bool
    uses: set[str]
    jac_structure: list[tuple[int, int]] = field(default_factory=list)
    ops: dict[str, int] = field(default_factory=dict)
    strains: list[StrainPlan] = field(default_factory=list)  # one per projected strain, in the model's order


def node_count(model: PointwiseModel, counts) -> int:
    """The Gauss-Legendre node count that resolves the method's integrands at these mode counts.

    The phase K L of the highest integrand is the sum of its factors' wavenumbers. Every mode family and strain
    basis of the project has its k-th member's wavenumber below k pi / L (clamped-free beam modes
    (k - 1/2) pi / L, sines k pi / L, polynomials (k - 1) pi / L), so K L is bounded by the counts alone and a
    general kernel serves every scene. A force term of a projected strain is psi (the stress) times the
    strain's partial (up to one more mode factor: b in d(b^2/2)/db) times a mode's derivative; a density's is its
    partial (up to three factors: NNC's (a + b^2/2) b) times a mode's derivative. The exact method's strains
    are not band-limited; they take one factor more than NNC's (measured: 1e-12 at slopes up to 0.25). The rule's degree 2 n_g - 1 then passes K L / 2
    by a margin that grows as (K L)^(1/3), where the Chebyshev coefficients of e^{iKx} fall off.
    """
    mu1, mu2 = counts[0], counts[1]
    top = math.pi * max(mu1, mu2, *(counts[4:6] if len(counts) == 7 else ()))
    factors = {"exact": 5, "nnc": 4}.get(model.method, 3)
    phase = 0.0
    for p in model.projected:
        phase = max(phase, math.pi * counts[BASIS_COUNT[p.basis]] + (factors - 1) * top)
    if model.densities:
        phase = max(phase, factors * top)
    omega = 0.5 * phase
    return int(math.ceil(0.5 * (omega + 4.0 * omega ** (1.0 / 3.0)) + NODE_MARGIN))


def pointwise_code(model: PointwiseModel, plans: list[StrainPlan]) -> dict[str, tuple[list, list]]:
    """The emitted pointwise functions: (CSE assignments, outputs) for the rhs ("rhs": strains, their gradients,
    the densities' weighted gradient), the Jacobian ("jac": also the Hessians) and the energy ("energy": the
    strains and the densities' weighted value). Node weights enter as the symbols W_EA, W_EI. A strain enters
    by its nodal part (``plans``)."""
    W = {w: sp.Symbol(f"W_{w}", real=True) for w in weight_names(model)}
    names, pairs = value_names(model), value_pairs(model)
    outs: dict[str, list] = {"rhs": [], "jac": [], "energy": []}
    for plan in plans:
        j, f = plan.j, plan.nodal
        if f is None:
            continue
        for key in ("rhs", "jac", "energy"):
            outs[key].append((f"s{j}", f.expr))
        for v, gexpr in zip(names, f.gradient, strict=True):
            if gexpr != 0:
                outs["rhs"].append((f"g{v}{j}", gexpr))
                outs["jac"].append((f"g{v}{j}", gexpr))
        for (i1, i2), hexpr in sorted(f.hessian.items()):
            outs["jac"].append((f"h{names[i1]}{names[i2]}{j}", hexpr))
    if model.densities:
        value = sp.Add(*[W[d.weight] * d.function.expr for d in model.densities])
        outs["energy"].append(("dv", value))
        for i, v in enumerate(names):
            g = sp.Add(*[W[d.weight] * d.function.gradient[i] for d in model.densities])
            if g != 0:
                outs["rhs"].append((f"d{v}", g))
                outs["jac"].append((f"d{v}", g))
        for i1, i2 in pairs:
            h = sp.Add(*[W[d.weight] * d.function.hessian.get((i1, i2), sp.S.Zero) for d in model.densities])
            if h != 0:
                outs["jac"].append((f"d{names[i1]}{names[i2]}", h))
    code = {}
    for key, items in outs.items():
        replacements, reduced = lambdify_cse([e for _, e in items], symbol_prefix="pt", real=True)
        code[key] = (list(replacements), [(name, r) for (name, _), r in zip(items, reduced, strict=True)])
    return code


def _rule(nodes: int) -> tuple[list[float], list[float]]:
    t, w = gauss_legendre(nodes)
    return [float(v) for v in t], [float(v) for v in w]


def section_rule(nodes: int, scene) -> tuple[int, tuple[list[float], list[float]]]:
    """(node count, rule on [-1, 1]) of a kernel specialised to a scene with a section: a polynomial section of
    degree d adds ceil(d/2) + 1 nodes; a tabulated one gets a composite rule whose panels end at the table's rows
    (each piece its share of the nodes, at least 4), so the kinks of the linear interpolant fall between
    panels, not inside one."""
    section = scene.section
    L = scene.beam.L
    breaks = section.breaks(L)
    if len(breaks) == 2:
        nodes += math.ceil(section.degree(L) / 2) + 1
        return nodes, _rule(nodes)
    ts, ws = [], []
    for a, b in pairwise(breaks):
        t, w = gauss_legendre(max(4, math.ceil(nodes * (b - a)) + 2))
        ts += [float(2.0 * (a + 0.5 * (b - a) * (v + 1.0)) - 1.0) for v in t]  # [a, b] of x/L, as t in [-1, 1]
        ws += [float((b - a) * v) for v in w]
    return len(ts), (ts, ws)


def block_specs(model: PointwiseModel, counts, n: int, nodes: int, uses: set[str],
                plans: list[StrainPlan]) -> list[ArraySpec]:
    """The data blocks of a quadrature kernel, in par order after the scalar parameters: a strain's Psi_j where
    it has a nodal part, its E_j where it has a linear one (``plans``)."""
    mu1, mu2 = counts[0], counts[1]
    arrays = [ArraySpec("w", (nodes,), ["nodes", "weights"])]
    weights = {pl.strain.weight for pl in plans if pl.nodal is not None} | {d.weight for d in model.densities}
    for weight in sorted(weights):
        arrays.append(ArraySpec(f"W_{weight}", (nodes,), ["node_weight", weight]))
    sizes = {fld: size for fld, _, size in coordinate_blocks(counts)}
    for v in value_names(model):
        if v in uses:
            fld, deriv = FIELD_MODES[v]
            count = sizes[fld]
            arrays.append(ArraySpec(f"D_{v}", (count, nodes), ["node_values", fld, deriv, count]))
    for plan in plans:
        j, p = plan.j, plan.strain
        nu = counts[BASIS_COUNT[p.basis]]
        if plan.nodal is not None:
            arrays.append(ArraySpec(f"Psi{j}", (nu, nodes), ["node_values", p.basis, 0, nu]))
        arrays.append(ArraySpec(f"G{j}", (nu, nu), ["gram_inverse", p.basis, nu]))
        if plan.terms:
            arrays.append(ArraySpec(f"E{j}", (nu, plan.hi - plan.lo), ["linear_projection", p.basis, nu, p.weight,
                                                                       [list(t) for t in plan.terms], mu1, mu2]))
    arrays.append(ArraySpec("Minv", (n, n), ["mass_inverse", n]))
    return arrays


def fill_blocks(arrays: list[ArraySpec], scene, rule, mass_values: np.ndarray) -> None:
    """Fold the scene's numbers into the blocks (a kernel specialised to the scene)."""
    for a in arrays:
        if a.spec[0] == "mass_inverse":
            a.values = np.asarray(mass_values, dtype=float).reshape(a.shape)
        else:
            a.values = block_values(a.spec, scene, rule).reshape(a.shape)


def build_quadrature(system: DerivedSystem, scene=None) -> QuadratureProgram:
    """The quadrature program of a kinetic-only derived system (general, or specialised to ``scene``)."""
    if not system.kinetic_only:
        raise ValueError("the quadrature form takes a kinetic-only derivation (derive(..., kinetic_only=True))")
    model = spatial_model(system.method) if system.spatial else pointwise_model(system.method)
    counts = tuple(system.counts)
    n = system.n
    kinetic = kinetic_program(system)
    general = system.minv_values is None
    plans = strain_plans(model, counts)
    uses = nodal_uses(model, plans)
    if model.spatial:
        if any(pl.terms for pl in plans):
            raise ValueError("the 3-D quadrature form projects its strains at the nodes only (no linear parts)")
        # a value of a field without modes (no twist modes: phi = 0) is a constant 0 in the loops
        empty = {fld for fld, _, size in coordinate_blocks(counts) if size == 0}
        uses = {v for v in uses if FIELD_MODES[v][0] not in empty}
    nodes = node_count(model, counts)
    rule = _rule(nodes)
    if not general and scene.section is not None:
        nodes, rule = section_rule(nodes, scene)
    arrays = block_specs(model, counts, n, nodes, uses, plans)
    if not general:
        minv = np.zeros((n, n))
        for (i, j), v in system.minv_values.items():
            minv[i, j] = v
        fill_blocks(arrays, scene, rule, minv)
    code = pointwise_code(model, plans)
    prog = QuadratureProgram(kinetic, model, counts, n, nodes, rule, arrays, _kinetic_parameters(kinetic, system),
                             code, general, uses, jac_structure=_jac_structure(n), strains=plans)
    prog.ops = operation_counts(prog)
    return prog


def _kinetic_parameters(kinetic: Program, system: DerivedSystem) -> list[sp.Symbol]:
    from ..symbolic.symbols import INPUTS

    used: set = set()
    for _, e in kinetic.assignments:
        used |= e.free_symbols
    for exprs in kinetic.blocks.values():
        for e in exprs:
            used |= sp.sympify(e).free_symbols
    local = {s for s, _ in kinetic.assignments}
    y = set(system.coords.y)
    return sorted((s for s in used if s not in local and s not in y and s not in INPUTS), key=lambda s: s.name)


def jac_columns(plan: StrainPlan, counts) -> tuple[int, int]:
    """[lo, hi) of the coordinates that B_j = d e_j / d q has nonzero columns for: its nodal values' and its
    linear part's (a on q1, b and c on q2)."""
    values = set(plan.nodal.uses if plan.nodal is not None else ()) | {v for v, _ in plan.terms}
    return value_range(values, counts)


def _jac_structure(n: int) -> list[tuple[int, int]]:
    """[[0, I], [A, B]]: the strain energy couples every coordinate with every other through the stresses, and
    M^-1 spreads the inertial terms over its blocks, so A and B are taken as full."""
    return sorted({(i, n + i) for i in range(n)} | {(n + r, col) for r in range(n) for col in range(2 * n)})


def operation_counts(prog: QuadratureProgram) -> dict[str, int]:
    """Floating-point operations per call, as the loops execute them (multiplies and adds)."""
    kin = program_ops(prog.kinetic)
    if prog.model.spatial:
        return _spatial_operation_counts(prog, kin)
    g, n = prog.nodes, prog.n
    mu1, mu2 = prog.counts[0], prog.counts[1]
    field_ops = 2 * g * sum(mu1 if v == "a" else mu2 for v in prog.uses)
    pt_rhs = g * sum(sp.count_ops(e) for _, e in prog.pointwise["rhs"][0]) + g * sum(
        sp.count_ops(e) for _, e in prog.pointwise["rhs"][1])
    nus = [prog.counts[BASIS_COUNT[pl.strain.basis]] for pl in prog.strains]
    proj = sum(2 * g * nu * 2 * (pl.nodal is not None) + 2 * nu * nu + 4 * nu * (pl.hi - pl.lo)
               for pl, nu in zip(prog.strains, nus, strict=True))
    rhs = kin["fkin"] + field_ops + pt_rhs + proj + field_ops + 2 * n * n
    pt_jac = g * sum(sp.count_ops(e) for _, e in prog.pointwise["jac"][0]) + g * sum(
        sp.count_ops(e) for _, e in prog.pointwise["jac"][1])
    nb = len(prog.uses & {"b", "c"})
    local = 2 * g * (("a" in prog.uses) * (mu1 * mu1 + nb * mu1 * mu2) + nb * nb * mu2 * mu2)
    bterm = 0
    for pl, nu in zip(prog.strains, nus, strict=True):
        lo, hi = jac_columns(pl, prog.counts)
        nodal = 0 if pl.nodal is None else (mu1 * ("a" in pl.nodal.uses) + mu2 * bool(pl.nodal.uses & {"b", "c"}))
        bterm += 2 * g * nu * nodal + 2 * nu * (hi - lo) ** 2
    jac = kin["dfkin"] + field_ops + pt_jac + proj + local + bterm + 2 * n * n * n
    return {"rhs": int(rhs), "jac": int(jac), "out": int(kin["u12"]), "energy": int(kin["tparts"] + rhs)}


def _spatial_operation_counts(prog: QuadratureProgram, kin: dict) -> dict[str, int]:
    """:func:`operation_counts` of a 3-D kernel: the same terms over the seven local values (the values' own
    blocks of q, a Hessian pair's block of K)."""
    g, n = prog.nodes, prog.n
    size = {fld: count for fld, _, count in coordinate_blocks(prog.counts)}
    count = {v: size[FIELD_MODES[v][0]] for v in prog.uses}
    field_ops = 2 * g * sum(count.values())
    pt = {key: g * sum(sp.count_ops(e) for _, e in prog.pointwise[key][0])
          + g * sum(sp.count_ops(e) for _, e in prog.pointwise[key][1]) for key in ("rhs", "jac")}
    nus = [prog.counts[BASIS_COUNT[pl.strain.basis]] for pl in prog.strains]
    proj = sum(4 * g * nu + 2 * nu * nu for nu in nus)
    rhs = kin["fkin"] + 2 * field_ops + pt["rhs"] + proj + 2 * n * n
    names = value_names(prog.model)
    jac_names = {name for name, _ in prog.pointwise["jac"][1]}
    local = sum(2 * g * count[names[i]] * count[names[j]] for i, j in value_pairs(prog.model)
                if names[i] in count and names[j] in count and (f"d{names[i]}{names[j]}" in jac_names or any(f"h{names[i]}{names[j]}{pl.j}" in jac_names
                                                                  for pl in prog.strains)))
    bterm = sum(2 * g * nu * n + 2 * nu * n * n for nu in nus)
    jac = kin["dfkin"] + field_ops + pt["jac"] + proj + local + bterm + 2 * n * n * n
    return {"rhs": int(rhs), "jac": int(jac), "out": int(kin["u12"]), "energy": int(kin["tparts"] + rhs)}
