"""The driven hub's equations against an independent route (``check``): ``LagrangesMethod`` with the hub angle as a
coordinate (docs/physics.md §12).

The independent Lagrangian is the kinetic energy T of the method (its beam rows' inertial part; the strain energy
does not depend on the hub angle, and its terms are checked by ``check``'s other routes) with the root's velocity
written out in the hub angle: v1 = cos(theta) X' + sin(theta) Y', v2 = cos(theta) Y' - sin(theta) X' + r theta',
v3 = Z', omega3 = theta', plus the hub's 1/2 J_h theta'^2, where X(t), Y(t), Z(t) are the root's path. LagrangesMethod
forms the mass matrix and forcing of (theta, q) with the trigonometry explicit, where generator/symbolic/hub.py has
the hub row's J, h and r through the frame-A components w, a and their turning rule. The two are set side by side
numerically at random states, paths and coefficients: the full mass matrix [[J_h + J, h^T], [h, M]] and the
forcing [-r, f(omega_dot = 0)] must agree to 1e-12.
"""
from __future__ import annotations

import random

import sympy as sp

from .check_result import CheckResult
from .derive import kinetic_energy
from .spoly import SPoly, register
from .symbols import coordinates, omega, omega_dot, v1, v1_dot, v2, v2_dot, v3, v3_dot

TOLERANCE = 1e-12
HUB_COUNTS = [(1, 1), (2, 2)]


def compare_hub_lagranges(method: str, counts, seed: int = 3) -> CheckResult:
    """The driven hub's mass matrix and forcing against LagrangesMethod (module docstring), planar, ``counts``
    (mu1, mu2) of ``method``."""
    from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols

    from .hub import _beam_rows, a1, a2, a3, hub_r, hub_terms, w1, w2, w3

    mu1, mu2 = counts
    c = coordinates(mu1, mu2)
    T = kinetic_energy(method, c)
    hub = hub_terms(T, c)
    t = dynamicsymbols._t
    theta = dynamicsymbols("theta")
    qs = [dynamicsymbols(s.name) for s in c.q]
    X, Y, Z = (sp.Function(n)(t) for n in ("X", "Y", "Z"))
    Jh = sp.Symbol("J_h", positive=True)
    cs, sn = sp.cos(theta), sp.sin(theta)
    to_dyn = {s: q for s, q in zip(c.q, qs, strict=True)}
    to_dyn.update({s: q.diff(t) for s, q in zip(c.qd, qs, strict=True)})
    to_dyn.update({omega: theta.diff(t), v1: cs * X.diff(t) + sn * Y.diff(t),
                   v2: cs * Y.diff(t) - sn * X.diff(t) + hub_r * theta.diff(t), v3: Z.diff(t)})
    lagrangian = T.to_expr().xreplace(to_dyn) + Jh * theta.diff(t) ** 2 / 2
    lm = LagrangesMethod(lagrangian, [theta, *qs])
    lm.form_lagranges_equations()
    M_lm, f_lm = lm.mass_matrix, lm.forcing
    # random values of everything: coefficients, state, the path's rates
    rng = random.Random(seed)
    state = {q: rng.uniform(-0.3, 0.3) for q in qs}
    state.update({q.diff(t): rng.uniform(-0.5, 0.5) for q in qs})
    th, w = rng.uniform(-3, 3), rng.uniform(-2, 2)
    path = {X.diff(t): rng.uniform(-1, 1), Y.diff(t): rng.uniform(-1, 1), Z.diff(t): rng.uniform(-1, 1),
            X.diff(t, 2): rng.uniform(-1, 1), Y.diff(t, 2): rng.uniform(-1, 1), Z.diff(t, 2): rng.uniform(-1, 1)}
    coeffs = {}
    for e in [*M_lm, *f_lm]:
        for s in e.free_symbols:
            if s not in coeffs and s not in (t, Jh, hub_r):
                coeffs[s] = rng.uniform(0.5, 1.5)
    coeffs.update({Jh: rng.uniform(0.5, 2.0), hub_r: rng.uniform(0.1, 1.0)})

    def value_lm(e):
        e = e.subs({**path}).subs({theta.diff(t): w}).subs(state).subs({theta: th})
        return float(e.subs(coeffs))

    ca, sa = float(sp.cos(th)), float(sp.sin(th))
    Xd, Yd, Zd = path[X.diff(t)], path[Y.diff(t)], path[Z.diff(t)]
    Xdd, Ydd, Zdd = path[X.diff(t, 2)], path[Y.diff(t, 2)], path[Z.diff(t, 2)]
    mine = {s: state[q] for s, q in zip(c.q, qs, strict=True)}
    mine.update({s: state[q.diff(t)] for s, q in zip(c.qd, qs, strict=True)})
    mine.update({omega: w, w1: ca * Xd + sa * Yd, w2: ca * Yd - sa * Xd, w3: Zd, a1: ca * Xdd + sa * Ydd,
                 a2: ca * Ydd - sa * Xdd, a3: Zdd, hub_r: coeffs[hub_r]})
    mine.update({s: v for s, v in coeffs.items() if isinstance(s, sp.Symbol)})

    def value(e):
        return float(sp.sympify(e).xreplace(mine))

    n = len(c.q)
    # the beam rows at the driven inputs, omega_dot = 0 (hub.py's substitution), and their constant M
    rows = _beam_rows(T, c)
    to_driven = {register(v1): SPoly.of(w1), register(v2): SPoly.of(w2) + SPoly.of(hub_r) * SPoly.of(omega),
                 register(v3): SPoly.of(w3),
                 register(v1_dot): SPoly.of(a1) + SPoly.of(omega) * SPoly.of(w2),
                 register(v2_dot): SPoly.of(a2) - SPoly.of(omega) * SPoly.of(w1), register(v3_dot): SPoly.of(a3),
                 register(omega_dot): SPoly()}
    f_mine = [value(row.substitute(to_driven).to_expr()) for row in rows]
    M_beam = [[value(T.diff(register(c.qd[i])).diff(register(c.qd[j])).to_expr()) for j in range(n)]
              for i in range(n)]
    M_full = [[coeffs[Jh] + value(hub.J), *(value(x) for x in hub.h)]]
    M_full += [[value(hub.h[i]), *M_beam[i]] for i in range(n)]
    F_full = [-value(hub.r), *f_mine]
    scale = max(1.0, max(abs(x) for row in M_full for x in row), max(abs(x) for x in F_full))
    worst = 0.0
    for i in range(n + 1):
        worst = max(worst, abs(value_lm(f_lm[i]) - F_full[i]))
        for j in range(n + 1):
            worst = max(worst, abs(value_lm(M_lm[i, j]) - M_full[i][j]))
    ok = worst <= TOLERANCE * scale
    detail = (f"hub row and beam rows with theta a coordinate: mass matrix and forcing agree to {worst / scale:.1e}"
              if ok else f"differ by {worst / scale:.2e} of their scale")
    return CheckResult("LagrangesMethod (driven hub)", method, tuple(counts), ok, detail)
