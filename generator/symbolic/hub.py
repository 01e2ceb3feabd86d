"""The driven hub: the spin angle theta as a generalised coordinate beside the beam's (docs/physics.md §12).

With a prescribed spin, omega3 is an input of the beam's equations M qddot = f(q, qdot, u) (Eqs. 19-28). A hub of
inertia J_h driven by a torque tau makes theta a coordinate, with the Lagrangian of the same kinetic energy
(Eq. 7 with the velocity of Eq. 6):

    L(theta, omega, q, qdot) = T(q, qdot; omega3 = omega, v1 = w1, v2 = w2 + r omega, v3 = w3) + 1/2 J_h omega^2,

w = R(theta)^T X' the base's velocity in frame A (it turns with the hub: dw1/dtheta = w2, dw2/dtheta = -w1) and
r omega a2 the velocity of a root at the hub radius r. Lagrange's equation for theta is the hub row

    (J_h + J(q)) omega_dot + h(q) . qddot + r_hub(q, qdot, omega, w, a) = tau - c omega,

J = d^2 L / d omega^2 the beam's inertia about the axis (it changes with the deflection), h_i = d^2 L / d omega
d qdot_i the coupling of the hub to each coordinate, and r_hub the rest of d/dt (dL/domega) - dL/dtheta: the rate
of the beam's angular momentum at omega_dot = qddot = 0, with the base's acceleration a = R^T (X'' - g) relative
to the field (the convention of generator/runtime/c/beamgen_motion.h). The beam's rows keep their constant M:
their omega_dot (and r omega_dot in v2_dot) enter f linearly with coefficient -h (the symmetry of the second
derivatives of L, asserted below), so qddot = a + b omega_dot with a = M^-1 f at omega_dot = 0 and b = -M^-1 h, and
the hub row gives omega_dot = (tau - c omega - r_hub - h . a) / (J_h + J - h^T M^-1 h): one scalar Schur complement
per evaluation, with the constant M^-1 of the prescribed kernels unchanged (docs/physics.md §12).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from .spoly import SPoly, register
from .symbols import INPUT_RATES, Coordinates, omega, omega_dot, v1, v1_dot, v2, v2_dot, v3, v3_dot

#: The driven hub's inputs of the hub terms, in order: the hub rate (a state), the base's velocity and its
#: acceleration relative to the field in frame A (beamgen_motion.h), and the hub radius
w1, w2, w3, a1, a2, a3 = sp.symbols("w1 w2 w3 a1 a2 a3", real=True)
hub_r = sp.Symbol("hub_r", real=True)
HUB_INPUTS = (omega, w1, w2, w3, a1, a2, a3, hub_r)


def _n(s: sp.Symbol) -> str:
    return register(s)


def turn(p: SPoly) -> SPoly:
    """d/dtheta of a polynomial in the frame-A components w, a of the base's velocity and acceleration: they
    turn with the hub (w = R(theta)^T X', so dw1/dtheta = w2, dw2/dtheta = -w1; a likewise; w3, a3 do not)."""
    grad = p.gradient([_n(w1), _n(w2), _n(a1), _n(a2)])
    return (grad[_n(w1)] * SPoly.of(w2) - grad[_n(w2)] * SPoly.of(w1)
            + grad[_n(a1)] * SPoly.of(a2) - grad[_n(a2)] * SPoly.of(a1))


@dataclass
class HubTerms:
    """The hub row's pieces and what its Jacobian needs, as SymPy expressions in (q, qdot) and HUB_INPUTS.

    ``J``, ``h`` (n), ``r``: the hub row above. ``g_omega``, ``g_theta`` (n): d f / d omega and d f / d theta of
    the beam's rows at omega_dot = 0 (through the inputs omega3, v and dv/dt). ``dJ`` (n: d/dq), ``dh`` (n x n:
    dh_i/dq_j), ``dr_q``, ``dr_qd`` (n), ``dr_omega``, ``dr_theta``: their partials. ``P``: dL/domega without
    the hub's own J_h omega (the beam's angular momentum about the axis, for the checks)."""

    n: int
    J: sp.Expr
    h: list[sp.Expr]
    r: sp.Expr
    P: sp.Expr
    g_omega: list[sp.Expr]
    g_theta: list[sp.Expr]
    dJ: list[sp.Expr]
    dh: list[list[sp.Expr]]
    dr_q: list[sp.Expr]
    dr_qd: list[sp.Expr]
    dr_omega: sp.Expr
    dr_theta: sp.Expr
    #: the force of the hub on the beam at the root, frame-A components (F1, F2, F3), in (q, qdot, qddot) and the
    #: prescribed inputs u: the rate of the beam's momentum p = dT/dv less the field's pull (root loads)
    F: list[sp.Expr] = field(default_factory=list)
    #: the linear models' partials (:func:`linear_terms`), in (q, qdot), [u, qddot, r]
    lin: list[sp.Expr] = field(default_factory=list)
    polys: dict = field(default_factory=dict, repr=False)

    def rhs_exprs(self) -> list[sp.Expr]:
        """What every right-hand side needs: [J, r, h_1..h_n]."""
        return [self.J, self.r, *self.h]

    def jac_exprs(self) -> list[sp.Expr]:
        """What the Jacobian adds: [g_omega (n), g_theta (n), dJ (n), dr_q (n), dr_qd (n), dr_omega, dr_theta,
        dh (n x n, row-major: dh_i/dq_j at i n + j)]."""
        return [*self.g_omega, *self.g_theta, *self.dJ, *self.dr_q, *self.dr_qd, self.dr_omega, self.dr_theta,
                *(e for row in self.dh for e in row)]


@lru_cache(maxsize=None)
def accelerations(n: int) -> tuple[sp.Symbol, ...]:
    """The symbols qddot_1..qddot_n of the root force's expressions (the beam's accelerations, from the kernel)."""
    return tuple(sp.Symbol(f"qdd_{i}", real=True) for i in range(1, n + 1))


def root_force(T: SPoly, c: Coordinates) -> list[SPoly]:
    """The hub's force on the beam at the root in frame A: F = dp/dt with p_k = dT/dv_k the beam's momentum (its
    frame-A components; a1, a2 turn, so F1 = p1' - omega p2, F2 = p2' + omega p1, F3 = p3'). The inputs' rates
    carry the field (dv/dt = R^T (X'' - g) + ..., beamgen_motion.h), so F holds the field's pull: F = dp/dt - m g."""
    q, qd = [_n(s) for s in c.q], [_n(s) for s in c.qd]
    qdd = accelerations(len(q))
    rates = {_n(s): SPoly.of(r) for s, r in INPUT_RATES.items()}
    W = SPoly.of(omega)
    p = [T.diff(_n(v)) for v in (v1, v2, v3)]
    dp = []
    for pk in p:
        grad = pk.gradient(q + qd + list(rates))
        rate = SPoly.total([grad[qj] * SPoly.of(c.qd[j]) for j, qj in enumerate(q)])
        rate = rate + SPoly.total([grad[qdj] * SPoly.of(qdd[j]) for j, qdj in enumerate(qd)])
        dp.append(rate + SPoly.total([grad[s] * r for s, r in rates.items()]))
    return [dp[0] - W * p[1], dp[1] + W * p[0], dp[2]]


def linear_terms(T: SPoly, c: Coordinates, J: SPoly, h: list[SPoly], r: SPoly, outputs: list[sp.Expr]) -> list[SPoly]:
    """What a linear model needs beyond the Jacobians (generator/analysis/linearize.py), row-major, each row over
    the columns [q, qdot (2n), qddot (n), u (8)]: the partials of F1, F2, F3 (:func:`root_force`) and of the
    beam's torque tau = J omega_dot + h . qddot + r (r in the prescribed inputs u); then d out_k / d q_j (the
    outputs' rows, n each); then d f / d v1_dot, v2_dot, v3_dot (n each: the base's acceleration as an input);
    then d r / d a1, a2, a3 (the hub row's)."""
    q, qd = [_n(s) for s in c.q], [_n(s) for s in c.qd]
    n = len(q)
    W, R = SPoly.of(omega), SPoly.of(hub_r)
    # the hub row's rest in the prescribed inputs: w = v less the hub radius's r omega a2, a = dv/dt - the turn
    w2_of_u = SPoly.of(v2) - R * W
    to_u = {_n(w1): SPoly.of(v1), _n(w2): w2_of_u, _n(w3): SPoly.of(v3), _n(a1): SPoly.of(v1_dot) - W * w2_of_u,
            _n(a2): SPoly.of(v2_dot) + W * SPoly.of(v1) - R * SPoly.of(omega_dot), _n(a3): SPoly.of(v3_dot)}
    qdd = accelerations(n)
    tau = J * SPoly.of(omega_dot) + SPoly.total([hj * SPoly.of(qdd[j]) for j, hj in enumerate(h)]) + r.substitute(to_u)
    columns = q + qd + [_n(s) for s in qdd] + [_n(s) for s in (omega, omega_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot)]
    rows: list[SPoly] = []
    for load in (*root_force(T, c), tau):
        grad = load.gradient(columns)
        rows += [grad[col] for col in columns]
    for expr in outputs:
        poly = _spoly(expr)
        grad = poly.gradient(q)
        rows += [grad[qj] for qj in q]
    beam = _beam_rows(T, c)
    for rate in (v1_dot, v2_dot, v3_dot):
        rows += [row.diff(_n(rate)) for row in beam]
    grad_r = r.gradient([_n(a1), _n(a2), _n(a3)])
    rows += [grad_r[_n(a)] for a in (a1, a2, a3)]
    return rows


def _spoly(expr: sp.Expr) -> SPoly:
    """A polynomial SymPy expression (an output's) as an SPoly."""
    out = []
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, factors = term.as_coeff_mul()
        poly = SPoly.const(sp.Rational(coeff)) if coeff.is_Rational else None
        if poly is None:
            raise ValueError(f"output term {term} has a non-rational coefficient")
        for f in factors:
            base, k = f.as_base_exp()
            poly = poly * SPoly.of(base) ** int(k)
        out.append(poly)
    return SPoly.total(out)


def _beam_rows(T: SPoly, c: Coordinates) -> list[SPoly]:
    """The inertial part of f (Lagrange, Eqs. 19-20, without the strain energy and the M qddot term): -d/dt
    (dT/dqdot) + dT/dq with the inputs' rates, as derive._lagrange writes it."""
    q, qd = [_n(s) for s in c.q], [_n(s) for s in c.qd]
    rates = {_n(s): SPoly.of(r) for s, r in INPUT_RATES.items()}
    grad_T = T.gradient(q + qd)
    rows = []
    for i in range(len(q)):
        P = grad_T[qd[i]]
        grad_P = P.gradient(q + list(rates))
        rest = SPoly.total([grad_P[qj] * SPoly.of(c.qd[j]) for j, qj in enumerate(q)])
        rest = rest + SPoly.total([grad_P[s] * r for s, r in rates.items()])
        rows.append(grad_T[q[i]] - rest)
    return rows


def hub_terms(T: SPoly, c: Coordinates, outputs: list[sp.Expr] = ()) -> HubTerms:
    """The hub row of the kinetic energy ``T`` (derive.kinetic_energy or blade.kinetic_energy) of coordinates
    ``c``, and the partials the driven Jacobian needs (generator/runtime/c/beamgen_driven.h assembles them)."""
    q, qd = [_n(s) for s in c.q], [_n(s) for s in c.qd]
    W, R = SPoly.of(omega), SPoly.of(hub_r)
    to_driven = {_n(v1): SPoly.of(w1), _n(v2): SPoly.of(w2) + R * W, _n(v3): SPoly.of(w3)}
    L = T.substitute(to_driven)
    P = L.diff(_n(omega))
    grad_P = P.gradient(q + qd + [_n(omega), _n(w1), _n(w2), _n(w3)])
    J = grad_P[_n(omega)]
    h = [grad_P[s] for s in qd]
    if J.names() & set(qd + [_n(omega)]) or any(hi.names() & set(qd + [_n(omega)]) for hi in h):
        raise AssertionError("the hub's inertia or coupling depends on a rate: T is not quadratic in the rates")
    r = SPoly.total([grad_P[qj] * SPoly.of(c.qd[j]) for j, qj in enumerate(q)])
    r = r + grad_P[_n(w1)] * (SPoly.of(a1) + W * SPoly.of(w2)) + grad_P[_n(w2)] * (SPoly.of(a2) - W * SPoly.of(w1))
    r = r + grad_P[_n(w3)] * SPoly.of(a3) - turn(L)
    # the beam's rows at the driven inputs; omega_dot enters them linearly (dv2/dt holds r omega_dot)
    rows = _beam_rows(T, c)
    rates = {_n(v1_dot): SPoly.of(a1) + W * SPoly.of(w2), _n(v2_dot): SPoly.of(a2) - W * SPoly.of(w1) + R * SPoly.of(omega_dot),
             _n(v3_dot): SPoly.of(a3)}
    driven_rows = [row.substitute({**to_driven, **rates}) for row in rows]
    g_omega, g_theta = [], []
    for i, row in enumerate(driven_rows):
        parts = row.split_by([_n(omega_dot)])
        coupling = parts.pop((_n(omega_dot),), SPoly())
        if parts.keys() - {()}:
            raise AssertionError("omega_dot enters the beam's rows nonlinearly")
        if coupling != -h[i]:
            raise AssertionError(f"row {i + 1}: the coefficient of omega_dot is not -d^2 L/d omega d qdot")
        at_rest = parts.get((), SPoly())
        g_omega.append(at_rest.diff(_n(omega)))
        g_theta.append(turn(at_rest))
    grad_r = r.gradient(q + qd + [_n(omega)])
    grad_J = J.gradient(q)
    dh = [[hi.diff(qj) for qj in q] for hi in h]
    ex = _exprs
    return HubTerms(
        n=len(q), J=ex(J), h=[ex(x) for x in h], r=ex(r), P=ex(P),
        g_omega=[ex(x) for x in g_omega], g_theta=[ex(x) for x in g_theta],
        dJ=[ex(grad_J[s]) for s in q], dh=[[ex(x) for x in row] for row in dh],
        dr_q=[ex(grad_r[s]) for s in q], dr_qd=[ex(grad_r[s]) for s in qd], dr_omega=ex(grad_r[_n(omega)]),
        dr_theta=ex(turn(r)), F=[ex(x) for x in root_force(T, c)],
        lin=[ex(x) for x in linear_terms(T, c, J, h, r, list(outputs))], polys={"J": J, "h": h, "r": r, "P": P},
    )


def _exprs(p: SPoly) -> sp.Expr:
    return p.to_expr()
