"""SymPy derivation of the equations of motion for the four methods (Eqs. 7-28).

All four share the kinetic energy of Eq. 7 with the velocity of Eq. 6. They differ in the deformation
variables and in the strain energy:

* ``mixed`` (the paper): u1, u2, eps11, kappa3 all in modes (Eqs. 11-14); V(p) of Eq. 16; the geometric
  relations (17-18) imposed in the Galerkin form (23-24); Lagrange equations with the chain rule of Eqs. 19-20.
* ``nnc``: Eqs. 11-12 substituted straight into Eqs. 8-10 (cubic elastic force).
* ``hdv``: stretch s and u2 in modes, u1 = s - 1/2 int_0^x u2,xi^2 dxi, V = 1/2 int EA s,x^2 + 1/2 int EI u2,xx^2,
  equations kept linear in the coordinates.
* ``cl``: Cartesian u1, u2 with the linear strain u1,x and no geometric stiffening.

The result is ``M qddot = f(q, qdot, inputs)`` with a constant M. Coefficients stay symbols (``integrals``);
numbers are bound only when code is emitted. Intermediate quantities that the paper names (the strain
projections e_k of Eq. 25 and the strain coordinates p_k) are kept as auxiliary definitions, so the
equations stay in tensor-contraction form and are never expanded.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from fractions import Fraction

import sympy as sp

from . import integrals as ig
from .spoly import SPoly, register, symbol
from ..contract import NO_FEATURES, Features, as_features
from ..names import METHODS
from ..contract import OUTPUTS_3D, OUTPUTS_PLANAR
from . import blade
from .blade import field as _field, foreshortening
from .symbols import INPUT_RATES, INPUTS, PLANAR_INPUTS, Coordinates, coordinates, omega, strain_coordinates, v1, v2


def as_counts(counts) -> tuple[int, ...]:
    """(mu1, mu2, nu1, nu2) from a tuple or any object with those attributes; a 3-D beam's counts add
    (mu3, mu4, nu3): flap, twist and flap curvature (seven in all)."""
    if hasattr(counts, "as_tuple"):
        counts = counts.as_tuple()
    elif hasattr(counts, "mu1"):
        return (counts.mu1, counts.mu2, counts.nu1, counts.nu2)
    values = tuple(int(c) for c in counts)
    if len(values) not in (4, 7):
        raise ValueError(f"mode counts: 4 (planar) or 7 (3-D) numbers, got {len(values)}")
    return values


@dataclass
class DerivedSystem:
    """Equations of motion M qddot = f, with auxiliary definitions evaluated in order before f."""

    method: str
    counts: tuple[int, int, int, int]
    coords: Coordinates
    M: sp.Matrix
    f: list[sp.Expr]
    aux: list[tuple[sp.Symbol, sp.Expr]]
    T: sp.Expr
    V: sp.Expr
    T2: sp.Expr
    T0: sp.Expr
    outputs: dict[str, sp.Expr]
    #: Derived constants (symbol -> (name of the constant family, indices)), e.g. GS_1_2 = (K^S)^-1 entry.
    derived: dict[sp.Symbol, tuple] = field(default_factory=dict)
    seconds: float = 0.0
    #: The same f and aux definitions as sparse polynomials (fast exact differentiation downstream).
    f_poly: list[SPoly] = field(default_factory=list, repr=False)
    aux_poly: list[tuple[sp.Symbol, SPoly]] = field(default_factory=list, repr=False)
    #: Numerical M^-1 entries (a system specialised to a scene); None: M^-1 is a run-time parameter block.
    minv_values: dict | None = None
    #: f holds the inertial terms alone; the strain energy is the method's pointwise model (quadrature form)
    kinetic_only: bool = False
    #: The derivation features it holds (contract.FEATURES), e.g. a tip body's rotary inertia in T (the "J"
    #: integrals): every form emitted from it carries them
    features: Features = NO_FEATURES
    #: The potential of a uniform field along the spin axis (the 3-D beam, generator/symbolic/blade.py): part of
    #: the energy output's V, not of the equations (they get the field through v3_dot)
    field_V: sp.Expr = sp.Integer(0)

    @property
    def spatial(self) -> bool:
        """A 3-D beam's system (flap, twist; seven counts)."""
        return len(self.counts) == 7

    @property
    def n(self) -> int:
        return len(self.coords.q)

    @property
    def inputs(self) -> tuple[sp.Symbol, ...]:
        """The prescribed inputs of its kernel, in order (a planar kernel's six, a 3-D kernel's eight)."""
        return INPUTS if self.spatial else PLANAR_INPUTS

    def output_exprs(self) -> list[sp.Expr]:
        """The out function's entries: u1, u2 (and u3, phi for the 3-D beam) at the output point."""
        return [self.outputs[k] for k in (OUTPUTS_3D if self.spatial else OUTPUTS_PLANAR)]

    def substituted_f(self) -> list[sp.Expr]:
        """f with the auxiliary definitions substituted (for checks; not for code emission)."""
        return [substitute_aux(fi, self.aux) for fi in self.f]

    def substituted_V(self) -> sp.Expr:
        return substitute_aux(self.V, self.aux)

    def parameters(self) -> list[sp.Symbol]:
        """Every coefficient, point value and derived constant the equations, outputs and energies use."""
        exprs = list(self.f) + [e for _, e in self.aux] + list(self.M) + list(self.outputs.values())
        exprs += [self.T, self.V, self.field_V]
        syms: set[sp.Symbol] = set()
        for e in exprs:
            syms |= sp.sympify(e).free_symbols
        known = set(self.coords.y) | set(INPUTS) | {s for s, _ in self.aux}
        return sorted((s for s in syms if s not in known), key=lambda s: s.name)


def substitute_aux(expr: sp.Expr, aux: list[tuple[sp.Symbol, sp.Expr]]) -> sp.Expr:
    for sym, definition in reversed(aux):
        expr = expr.xreplace({sym: definition})
    return expr


# ---------------------------------------------------------------------------------------------- fields
def _names(syms) -> list[str]:
    return [register(s) for s in syms]


# ---------------------------------------------------------------------------------------------- energies
def kinetic_energy(method: str, c: Coordinates, rotary: bool = False) -> SPoly:
    """T of Eq. 7 with the velocity of Eq. 6, in modal form (Eq. 15, with v1, v2 the base velocities).

    A tip body's mass is part of the rho integrals (a point weight); with ``rotary`` T adds its rotary inertia,
    1/2 int J (omega3 + d/dt u2,x)^2 dx with J = J_t delta(x - x_t): the body turns with frame A and with the
    beam's slope there (the small-slope angle u2,x, for every method: the exact tangent angle asin(u2,x) would
    make the mass matrix depend on the state)."""
    u2 = _field("phi2", c.q2)
    u2_dot = _field("phi2", c.qd2)
    if method == "hdv":
        u1 = _field("phi1", c.q1) - foreshortening("H2", c.q2)
        u1_dot = _field("phi1", c.qd1) - foreshortening("H2", c.q2, rates=c.qd2)
    else:
        u1 = _field("phi1", c.q1)
        u1_dot = _field("phi1", c.qd1)
    w = SPoly.of(omega)
    vp1 = SPoly.of(v1) + u1_dot - w * u2  # Eq. 6, a1 component
    vp2 = SPoly.of(v2) + u2_dot + w * (SPoly.of(ig.x) + u1)  # Eq. 6, a2 component
    if method == "hdv":
        # Linear equations need T only to second degree in the coordinates (Lagrange keeps the degree of
        # each term and removes one coordinate), so higher terms are never formed.
        y = frozenset(_names(c.y))
        integrand = vp1.mul(vp1, y, 2) + vp2.mul(vp2, y, 2)
    else:
        integrand = vp1 * vp1 + vp2 * vp2
    T = ig.integrate_poly(integrand * Fraction(1, 2), "rho")
    if rotary:
        turn = w + _field("phi2", c.qd2, 1)
        T = T + ig.integrate_poly(turn * turn * Fraction(1, 2), "J")
    return T


@dataclass
class StrainEnergy:
    V: SPoly  # V in terms of q (and of the aux symbols)
    Q: list[SPoly]  # generalised elastic forces dV/dq_i
    aux: list[tuple[sp.Symbol, SPoly]]
    derived: dict[sp.Symbol, tuple]


def _elastic_direct(V: SPoly, c: Coordinates) -> StrainEnergy:
    grad = V.gradient(_names(c.q))
    return StrainEnergy(V, [grad[n] for n in _names(c.q)], [], {})


def strain_energy(method: str, c: Coordinates, nu1: int, nu2: int) -> StrainEnergy:
    """The strain energy and the elastic generalised forces of each method."""
    u1_x = _field("phi1", c.q1, 1)  # for HDV this is the stretch s,x
    u2_x = _field("phi2", c.q2, 1)
    u2_xx = _field("phi2", c.q2, 2)
    half = Fraction(1, 2)
    bending = ig.integrate_poly(u2_xx * u2_xx * half, "EI")
    if method in ("cl", "hdv"):
        return _elastic_direct(ig.integrate_poly(u1_x * u1_x * half, "EA") + bending, c)
    if method == "nnc":
        eps = u1_x + u2_x * u2_x * half  # Eq. 9
        return _elastic_direct(ig.integrate_poly(eps * eps * half, "EA") + bending, c)
    return _mixed_strain_energy(c, nu1, nu2)


def _galerkin(psi: str, weight: str, p, geometric: SPoly):
    """Eqs. 23-24: int w psi_k (sum_j psi_j p_j) dx = int w psi_k (geometric strain) dx, for each k."""
    model = _field(psi, p)
    lhs = [ig.integrate_poly(SPoly.of(ig.shape(psi, k)) * model, weight) for k in range(1, len(p) + 1)]
    rhs = [ig.integrate_poly(SPoly.of(ig.shape(psi, k)) * geometric, weight) for k in range(1, len(p) + 1)]
    return lhs, rhs


def _inverse_symbols(name: str, size: int) -> list[list[sp.Symbol]]:
    """Symbols for the entries of the inverse Gram matrix (K^S)^-1 or (K^B)^-1 (symmetric), bound numerically."""
    return [[sp.Symbol(f"{name}_{min(a, b) + 1}_{max(a, b) + 1}", real=True) for b in range(size)] for a in range(size)]


def _mixed_strain_energy(c: Coordinates, nu1: int, nu2: int) -> StrainEnergy:
    """The proposed method: V(p) (Eq. 16), Galerkin constraints (Eqs. 23-24), chain rule (Eqs. 19-20)."""
    p1, p2 = strain_coordinates(nu1, nu2)
    half = Fraction(1, 2)
    eps_geometric = _field("phi1", c.q1, 1) + _field("phi2", c.q2, 1) * _field("phi2", c.q2, 1) * half  # Eq. 17
    kappa_geometric = _field("phi2", c.q2, 2)  # Eq. 18
    return mixed_strain_energy(c, [StrainField(p1, "psi1", "EA", eps_geometric, "e1", "GS"),
                                   StrainField(p2, "psi2", "EI", kappa_geometric, "e2", "GB")])


@dataclass(frozen=True)
class StrainField:
    """One strain measure of the mixed method: its coordinates p (Eqs. 13-14), basis psi, Galerkin weight, the
    geometric relation it is projected on (Eqs. 17-18), and the names of its projections e_k and of its inverse
    Gram matrix's entries."""

    p: tuple
    psi: str
    weight: str
    geometric: SPoly
    projection: str
    inverse: str


def mixed_strain_energy(c: Coordinates, fields: list[StrainField]) -> StrainEnergy:
    """V(p) (Eq. 16) of the strain fields, their Galerkin constraints (Eqs. 23-24) and the chain rule (Eqs. 19-20)."""
    half = Fraction(1, 2)
    V_p = SPoly.total(ig.integrate_poly(_field(sf.psi, sf.p) * _field(sf.psi, sf.p) * half, sf.weight)
                      for sf in fields)  # Eq. 16
    q_names = _names(c.q)
    aux: list[tuple[sp.Symbol, SPoly]] = []
    derived: dict[sp.Symbol, tuple] = {}
    Q = [SPoly() for _ in c.q]
    V_terms = []
    for sf in fields:
        p, psi, weight, geometric, proj, inv = sf.p, sf.psi, sf.weight, sf.geometric, sf.projection, sf.inverse
        p_names = _names(p)
        lhs, rhs = _galerkin(psi, weight, p, geometric)  # Eqs. 23-24
        # Strain projections e_k: the right side of Eq. 23/24, which is dV/dp_k by Eqs. 21-22 and 25-26.
        e = [sp.Symbol(f"{proj}_{k}", real=True) for k in range(1, len(p) + 1)]
        aux += list(zip(e, rhs, strict=True))
        # Eqs. 23-24 solved for p with the numerically inverted Gram matrix (K^S or K^B, Eqs. 40-41).
        G = _inverse_symbols(inv, len(p))
        for a in range(len(p)):
            for b in range(len(p)):
                derived[G[a][b]] = (inv, min(a, b) + 1, max(a, b) + 1)
        aux += [(pk, SPoly.total(SPoly.of(G[k][j]) * SPoly.of(e[j]) for j in range(len(p)))) for k, pk in enumerate(p)]
        grad_V = V_p.gradient(p_names)
        dV_dp = [grad_V[name] for name in p_names]  # Eqs. 21-22
        # Eq. 25 / 26 rests on this: dV/dp_k is exactly the left side of the Galerkin row k.
        for k in range(len(p)):
            if dV_dp[k] != lhs[k]:
                raise AssertionError(f"dV/d{p[k]} differs from the Galerkin left side")
        # V is quadratic in p, so V = 1/2 sum_k p_k dV/dp_k = 1/2 sum_k p_k e_k at the constrained state.
        V_terms += [SPoly.of(pk) * SPoly.of(ek) * half for pk, ek in zip(p, e, strict=True)]
        drhs = [r.gradient(q_names) for r in rhs]
        for i, qi in enumerate(q_names):
            if not any(d[qi] for d in drhs):
                continue
            # Chain rule (Eqs. 19-20): sum_k dV/dp_k * C_ki with C_ki = dp_k/dq_i (Eq. 35, corrected).
            C = [SPoly.of(sp.Symbol(f"C_{k + 1}_{i + 1}")) for k in range(len(p))]
            chain = SPoly.total(d * Ck for d, Ck in zip(dV_dp, C, strict=True))
            # Differentiated Galerkin rows (Eqs. 36-39): sum_k K_jk C_ki = d(e_j)/dq_i. Since K is symmetric,
            # sum_k (K p)_k C_ki = sum_j p_j (K C)_ji = sum_j p_j de_j/dq_i.
            groups = chain.split_by(p_names)
            for j, pj in enumerate(p_names):
                lhs_d = lhs[j].substitute({pk: Ck for pk, Ck in zip(p_names, C, strict=True)})
                if groups.pop((pj,), SPoly()) != lhs_d:
                    raise AssertionError(f"chain-rule coefficient of {pj} is not the differentiated Galerkin row")
                Q[i] = Q[i] + SPoly.of(p[j]) * drhs[j][qi]
            if groups:
                raise AssertionError("chain-rule terms free of the strain coordinates remain")
    return StrainEnergy(SPoly.total(V_terms), Q, aux, derived)


def _spatial_strain_energy(method: str, c: Coordinates, nu1: int, nu2: int, nu3: int) -> StrainEnergy:
    """The 3-D beam's strain energy and elastic forces (generator/symbolic/blade.py): the mixed method's strain
    fields through Eqs. 19-26, the rest straight from V."""
    q_names = _names(c.q)
    if method != "mixed":
        return _elastic_direct(blade.elastic_energy(method, c), c)
    mixed = mixed_strain_energy(c, [StrainField(*f) for f in blade.strain_fields(method, c, nu1, nu2, nu3)])
    direct = blade.direct_strain_energy(method, c, diagonal_bending=False)
    grad = direct.gradient(q_names)
    Q = [qi + grad[n] for qi, n in zip(mixed.Q, q_names, strict=True)]
    return StrainEnergy(mixed.V + direct, Q, mixed.aux, mixed.derived)


# ---------------------------------------------------------------------------------------------- Lagrange
def _lagrange(T: SPoly, Q: list[SPoly], c: Coordinates):
    """Lagrange equations d/dt(dT/dqd) - dT/dq + dV/dq = 0 written as M qdd = f, with plain symbols.

    d/dt of dT/dqd_i(q, qd, inputs) is taken by the chain rule: dq/dt = qd, dqd/dt = qdd, and each input's
    own rate (omega3 -> omega3_dot, v1 -> v1_dot, v2 -> v2_dot).
    """
    q, qd = _names(c.q), _names(c.qd)
    rates = {register(s): SPoly.of(r) for s, r in INPUT_RATES.items()}
    grad_T = T.gradient(q + qd)
    n = len(q)
    M = sp.zeros(n, n)
    f = []
    dynamic = set(q) | set(qd) | set(_names(INPUTS))
    for i in range(n):
        P = grad_T[qd[i]]
        grad_P = P.gradient(q + qd + list(rates))
        for j in range(n):
            Mij = grad_P[qd[j]]
            if Mij.names() & dynamic:
                raise AssertionError("mass matrix is not constant")
            M[i, j] = Mij.to_expr()
        dPdt_rest = SPoly.total([grad_P[qj] * SPoly.of(symbol(qdj)) for qj, qdj in zip(q, qd, strict=True)])
        dPdt_rest = dPdt_rest + SPoly.total([grad_P[s] * r for s, r in rates.items()])
        f.append(grad_T[q[i]] - dPdt_rest - Q[i])
    return M, f


def _outputs(method: str, c: Coordinates) -> dict[str, sp.Expr]:
    """u1 (Cartesian, every method) and u2 at the output point x_o, in the rotating frame."""
    u2 = sp.Add(*[ig.point_value("phi2", i) * q for i, q in enumerate(c.q2, start=1)])
    u1 = sp.Add(*[ig.point_value("phi1", i) * q for i, q in enumerate(c.q1, start=1)])
    if method == "hdv":
        # u1 = s - 1/2 int_0^x u2,xi^2 dxi: the Cartesian axial displacement rebuilt from the stretch.
        terms = []
        for j, qj in enumerate(c.q2, start=1):
            for k, qk in enumerate(c.q2, start=1):
                terms.append(ig.point_value("H2", (min(j, k), max(j, k))) * qj * qk)
        u1 = u1 - sp.Rational(1, 2) * sp.Add(*terms)
    return {"u1": u1, "u2": u2}


def derive(method: str, counts, kinetic_only: bool = False, features: Features = NO_FEATURES) -> DerivedSystem:
    """Derive M and f for ``method`` at mode counts (mu1, mu2, nu1, nu2); nu1, nu2 matter only for the mixed
    methods. With ``kinetic_only``, f holds the inertial terms alone (V = 0): the quadrature form adds the strain
    energy from the pointwise functions of ``pointwise`` (and ``exact``, whose strain energy is not a polynomial,
    exists only so). ``features`` (contract.FEATURES) adds terms beyond the paper's: ``tip_inertia``, a tip
    body's rotary inertia in T (:func:`kinetic_energy`)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
    if method == "exact" and not kinetic_only:
        raise ValueError("the exact method's strain energy is not a polynomial: derive it with kinetic_only=True "
                         "and the pointwise functions of generator.symbolic.pointwise (the quadrature form)")
    all_counts = as_counts(counts)
    mu1, mu2, nu1, nu2 = all_counts[:4]
    spatial = len(all_counts) == 7
    start = time.perf_counter()
    features = as_features(features)
    if spatial:
        mu3, mu4, nu3 = all_counts[4:]
        if "tip_inertia" in features:
            raise ValueError("the 3-D beam has no tip body rotary inertia term")
        c = coordinates(mu1, mu2, mu3, mu4)
        T = blade.kinetic_energy(method, c)
        se = (StrainEnergy(SPoly(), [SPoly() for _ in c.q], [], {}) if kinetic_only
              else _spatial_strain_energy(method, c, nu1, nu2, nu3))
    else:
        c = coordinates(mu1, mu2)
        T = kinetic_energy(method, c, "tip_inertia" in features)
        se = StrainEnergy(SPoly(), [SPoly() for _ in c.q], [], {}) if kinetic_only else strain_energy(method, c, nu1, nu2)
    M, f_poly = _lagrange(T, se.Q, c)
    inputs = _names(INPUTS)
    f = [fi.to_expr(group_by=inputs) for fi in f_poly]
    parts = T.degree_parts(_names(c.qd))
    T2 = parts.get(2, SPoly()).to_expr(group_by=inputs)
    T0 = parts.get(0, SPoly()).to_expr(group_by=inputs)
    if method not in ("mixed", "exact"):
        nu1, nu2 = 0, 0
    final_counts = (mu1, mu2, nu1, nu2)
    outputs = _outputs(method, c)
    field_V = sp.Integer(0)
    if spatial:
        final_counts += (mu3, mu4, nu3 if method in ("mixed", "exact") else 0)
        outputs = blade.outputs(method, c)
        field_V = blade.field_potential(method, c).to_expr()
    return DerivedSystem(
        method=method,
        counts=final_counts,
        coords=c,
        M=M,
        f=f,
        aux=[(s, e.to_expr()) for s, e in se.aux],
        T=T.to_expr(group_by=inputs),
        V=se.V.to_expr(),
        T2=T2,
        T0=T0,
        outputs=outputs,
        field_V=field_V,
        derived=se.derived,
        f_poly=f_poly,
        aux_poly=se.aux,
        seconds=time.perf_counter() - start,
        kinetic_only=kinetic_only,
        features=features,
    )
