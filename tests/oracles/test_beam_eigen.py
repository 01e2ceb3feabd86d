"""Tests of the beam-frequency oracles themselves.

Every assertion is one of: a published value (to its printed digits), a closed-form frequency equation, or the
agreement of two independent methods -- the shooting oracle of ``beam_eigen`` and the Chebyshev collocation
below (which shares no code with it) -- or the Rayleigh quotient of the energy functional, which checks the
derived tip conditions independently of both.
"""
from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C
from numpy.polynomial import polynomial as Pl
from scipy.linalg import eig

from .beam_eigen import (
    cantilever_tip_body,
    rotating_cantilever,
    rotating_cantilever_general,
    static_deflection_uniform_load,
    static_tip_deflection_uniform_load,
    tapered_cantilever,
    truncated_wedge_cone,
)


# -- second method: Chebyshev collocation of the moment M = Q w'' ------------------------------------------
#
# w is recovered from M by spectral double integration from the clamped root, w = J2 (M / Q), so w(0) = w'(0) = 0
# hold exactly and only second derivatives of M are collocated (the 4th-order collocation of w loses ~6 digits
# to rounding at N ~ 60; this form keeps ~12). The equation M'' - (tau w')' - s gamma^2 P w = lambda^2 P w is
# collocated at the interior points; the two end rows carry the tip conditions
# M(1) = lambda^2 j w'(1) and M'(1) - tau(1) w'(1) = -(lambda^2 + s gamma^2) mu w(1).

def _chebyshev(gamma=0.0, delta=0.0, rho=(1.0,), EI=(1.0,), chordwise=False, mu=0.0, j=0.0, N=40):
    """Eigenvalues lambda^2 (ascending) and, per eigenvalue, (w, w', w'') on the grid, plus the quadrature row."""
    p = np.asarray(rho, float) / rho[0]
    q = np.asarray(EI, float) / EI[0]
    g2 = gamma ** 2
    F = Pl.polyint(Pl.polymul(p, [delta, 1.0]))                 # int_0^xi P(z)(delta + z) dz
    tau = -g2 * F
    tau[0] += g2 * (Pl.polyval(1.0, F) + mu * (1.0 + delta))
    x = np.cos(np.pi * np.arange(N + 1) / N)                     # x = +1 is xi = 1 (row 0), x = -1 is xi = 0
    xi = (x + 1.0) / 2.0
    Vinv = np.linalg.inv(C.chebvander(x, N))                     # values -> Chebyshev coefficients
    J1 = C.chebvander(x, N + 1) @ C.chebint(Vinv, m=1, lbnd=-1, scl=0.5, axis=0)
    J2 = C.chebvander(x, N + 2) @ C.chebint(Vinv, m=2, lbnd=-1, scl=0.5, axis=0)
    D1 = C.chebvander(x, N - 1) @ C.chebder(Vinv, m=1, scl=2.0, axis=0)
    D2 = C.chebvander(x, N - 2) @ C.chebder(Vinv, m=2, scl=2.0, axis=0)
    Qi = np.diag(1.0 / Pl.polyval(xi, q))
    T = np.diag(Pl.polyval(xi, tau))
    Tp = np.diag(Pl.polyval(xi, Pl.polyder(tau)))
    P = np.diag(Pl.polyval(xi, p))
    s = g2 if chordwise else 0.0
    to_w1, to_w = J1 @ Qi, J2 @ Qi                               # M -> w', M -> w
    A = D2 - Tp @ to_w1 - T @ Qi - s * P @ to_w                  # M'' - (tau w')' - s g^2 P w
    B = P @ to_w
    A[0], B[0] = np.eye(N + 1)[0], j * to_w1[0]                  # moment condition at xi = 1
    A[N] = D1[0] - Pl.polyval(1.0, tau) * to_w1[0] + s * mu * to_w[0]
    B[N] = -mu * to_w[0]                                         # shear condition at xi = 1
    vals, vecs = eig(A, B)
    keep = np.isfinite(vals) & (np.abs(vals.imag) <= 1e-8 * np.abs(vals)) & (vals.real > 0)
    order = np.argsort(vals.real[keep])
    e = vals.real[keep][order]
    modes = []
    for v in vecs[:, keep][:, order].T:
        m = v.real if np.linalg.norm(v.real) >= np.linalg.norm(v.imag) else v.imag
        modes.append((to_w @ m, to_w1 @ m, Qi @ m))
    return e, modes, J1[0]                                       # J1[0] @ f = int_0^1 f dxi


def _cheb_lambdas(count, **kw):
    return list(np.sqrt(_chebyshev(**kw)[0][:count]))


def _assert_rel(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    rel = np.max(np.abs(a / b - 1.0))
    assert rel <= tol, f"max relative difference {rel:.2e} > {tol:.0e}\n{a}\n{b}"


# -- closed forms -----------------------------------------------------------------------------------------

# roots of 1 + cos(b) cosh(b) = 0, the classical clamped-free values to 10 decimals (the brief's 1.8751040687)
CLAMPED_FREE_BETA = [1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349, 14.1371683910]


def test_clamped_free_frequency_equation_and_shooting():
    exact = [b * b for b in CLAMPED_FREE_BETA]
    _assert_rel(cantilever_tip_body(0.0, 0.0, 5), exact, 1e-10)
    _assert_rel(rotating_cantilever(0.0, count=5), exact, 1e-10)
    _assert_rel(tapered_cantilever([1.0], [1.0], 3), exact[:3], 1e-10)
    # the brief's check values, lambda = 1.8751040687^2 = 3.5160152, 22.0344916, 61.6972144
    _assert_rel(rotating_cantilever(0.0, count=3), [3.5160152, 22.0344916, 61.6972144], 3e-8)


def test_static_deflection_closed_form():
    q, L, EI = 3.7, 2.3, 410.0
    x = np.linspace(0.0, L, 41)
    # independent integration of EI w'''' = q with w(0) = w'(0) = 0, w''(L) = w'''(L) = 0
    w = q * ((x - L) ** 4 - L ** 4 + 4.0 * L ** 3 * x) / (24.0 * EI)
    np.testing.assert_allclose(static_deflection_uniform_load(q, L, EI, x), w, rtol=1e-12, atol=1e-15)
    assert static_tip_deflection_uniform_load(q, L, EI) == pytest.approx(q * L ** 4 / (8.0 * EI), rel=1e-14)
    assert static_deflection_uniform_load(q, L, EI, L) == pytest.approx(static_tip_deflection_uniform_load(q, L, EI),
                                                                         rel=1e-14)


# -- published values ---------------------------------------------------------------------------------------

# Hodges & Rutkowski, AIAA J. 19 (1981): first flapwise lambda of a uniform cantilever rotating about its root
# (delta = 0), as tabulated in github.com/samhughes-fea/1d-fem, examples/rotating_beam/run.py.
HODGES_FLAP = {0: 3.5160, 1: 3.6816, 2: 4.1373, 3: 4.7973, 4: 5.5850, 5: 6.4495, 6: 7.3604, 7: 8.2996,
               8: 9.2568, 9: 10.2257, 10: 11.2023, 11: 12.1843, 12: 13.1702}

# Hamza Cherif & Houmat, ICAS 2004, Table 2 (p-version FE), flapwise, as quoted in
# github.com/octave-user/mboct-fem-pkg (fem_tests.m, test 60). The gamma = 50 entry, 51.0805, is not asserted:
# this (inextensible) model gives 51.07981, confirmed by the collocation -- see rotating_cantilever.__doc__.
HAMZA_CHERIF_FLAP = {2: 4.1373, 4: 5.5850, 6: 7.3603, 8: 9.2568, 10: 11.2023}


@pytest.mark.parametrize("gamma", sorted(HODGES_FLAP))
def test_rotating_flapwise_hodges_rutkowski(gamma):
    lam1 = rotating_cantilever(float(gamma), count=1)[0]
    assert round(lam1, 4) == HODGES_FLAP[gamma]


def test_rotating_flapwise_hamza_cherif():
    for gamma, ref in HAMZA_CHERIF_FLAP.items():
        lam1 = rotating_cantilever(float(gamma), count=1)[0]
        assert abs(lam1 - ref) <= 1e-4, (gamma, lam1, ref)     # printed to 4 decimals (7.3603 is truncated)


def test_tip_mass_published():
    # mu = 1, j = 0: Math. Probl. Eng. 2017, Article 1568019, Table 1 (the j = 0 and "ref [11]" columns)
    ref = [1.557298, 16.25009, 50.89584, 105.1983, 179.2320]
    lam = cantilever_tip_body(1.0, 0.0, 5)
    for a, b in zip(lam, ref, strict=True):
        assert abs(a - b) <= 0.5 * 10.0 ** (np.floor(np.log10(b)) - 6), (a, b)   # 7 significant digits
    assert np.sqrt(lam[0]) == pytest.approx(1.24792, abs=5e-6)                   # beta1 = 1.24792


# Ozdemir Ozgumus & Kaya (DTM), double-tapered beam b = b0 (1 - tb xi), h = h0 (1 - th xi), non-rotating, as
# tabulated (the "a" values) in Table 1 of Int. J. Mech. Mater. Eng. 10 (2015) 19, doi:10.1186/s40712-015-0040-0.
# Keys (th, tb). The entry (0.4, 0.4) lambda2 is printed as 38.4920 with a footnote; the same table's own value
# 20.0500 is used for it.
DOUBLE_TAPER = {
    (0.0, 0.0): (3.51602, 22.0345, 61.6972), (0.0, 0.4): (4.09698, 23.1186, 62.7763),
    (0.0, 0.8): (5.39759, 25.6558, 65.7470), (0.2, 0.2): (3.85512, 21.0567, 56.6303),
    (0.4, 0.0): (3.73708, 19.1138, 50.3537), (0.4, 0.4): (4.31878, 20.0500, 51.3346),
    (0.4, 0.8): (5.62552, 22.2710, 53.9173), (0.6, 0.6): (5.00903, 19.0649, 45.7384),
    (0.8, 0.0): (4.29249, 15.7427, 36.8846), (0.8, 0.4): (4.88244, 16.5123, 37.7223),
    (0.8, 0.8): (6.19639, 18.3855, 39.8336),
}


@pytest.mark.parametrize("th,tb", sorted(DOUBLE_TAPER))
def test_double_tapered_published(th, tb):
    P = Pl.polymul([1.0, -tb], [1.0, -th])
    Q = Pl.polymul([1.0, -tb], Pl.polypow([1.0, -th], 3))
    lam = tapered_cantilever(P, Q, 3)
    for a, b in zip(lam, DOUBLE_TAPER[(th, tb)], strict=True):
        assert abs(a - b) <= 0.5e-5 * 10.0 ** np.floor(np.log10(b)) * 1.0001, (th, tb, a, b)  # 6 digits


# -- closed-form frequency equations against the shooting oracle ---------------------------------------------

@pytest.mark.parametrize("mu,j", [(1.0, 0.0), (0.2, 0.01), (1.0, 0.1), (10.0, 1.0), (0.0, 5.0)])
def test_tip_body_equation_against_shooting(mu, j):
    analytic = cantilever_tip_body(mu, j, 4)
    shot = rotating_cantilever_general(0.0, 0.0, (1.0,), (1.0,), 4, False, mu, j)
    _assert_rel(shot, analytic, 1e-9)


@pytest.mark.parametrize("n,c", [(1, 0.5), (2, 0.5), (1, 0.8), (2, 0.3)])
def test_truncated_wedge_cone_against_shooting(n, c):
    closed = truncated_wedge_cone(n, c, 3)
    P = Pl.polypow([1.0, -c], n)
    Q = Pl.polypow([1.0, -c], n + 2)
    _assert_rel(tapered_cantilever(P, Q, 3), closed, 1e-9)
    _assert_rel(_cheb_lambdas(3, rho=P, EI=Q), closed, 1e-8)


# -- shooting against Chebyshev collocation --------------------------------------------------------------------

WEDGE_RHO, WEDGE_EI = (1.0, -0.5), (1.0, -1.5, 0.75, -0.125)    # truncated wedge, c = 0.5
CROSS_CASES = [
    # (gamma, delta, rho, EI, chordwise, mu, j, count)
    (2.0, 0.5, (1.0,), (1.0,), False, 0.0, 0.0, 5),
    (6.0, 1.0, (1.0,), (1.0,), False, 0.0, 0.0, 5),
    (12.0, 0.5, (1.0,), (1.0,), False, 0.0, 0.0, 5),
    (12.0, 1.0, (1.0,), (1.0,), False, 0.0, 0.0, 5),
    (5.0, 0.5, (1.0,), (1.0,), True, 0.0, 0.0, 3),
    (12.0, 1.0, (1.0,), (1.0,), True, 0.0, 0.0, 3),
    (6.0, 0.0, (1.0,), (1.0,), True, 1.0, 0.0, 3),
    (8.0, 1.0, (1.0,), (1.0,), False, 0.5, 0.1, 3),
    (0.0, 0.0, (1.0, -0.5), (1.0, -0.5), False, 0.0, 0.0, 5),       # P = Q = 1 - xi/2
    (10.0, 0.5, WEDGE_RHO, WEDGE_EI, False, 0.0, 0.0, 3),
    (10.0, 0.5, WEDGE_RHO, WEDGE_EI, True, 0.2, 0.05, 3),
]


@pytest.mark.parametrize("case", CROSS_CASES)
def test_shooting_against_chebyshev(case):
    gamma, delta, rho, EI, chordwise, mu, j, count = case
    shot = rotating_cantilever_general(gamma, delta, rho, EI, count, chordwise, mu, j)
    cheb = _cheb_lambdas(count, gamma=gamma, delta=delta, rho=rho, EI=EI, chordwise=chordwise, mu=mu, j=j)
    _assert_rel(shot, cheb, 1e-9)


def test_chordwise_is_flapwise_shifted_without_rotary_inertia():
    # (w'')'' - (tau w')' - g^2 w = lam^2 w with the tip-mass term -(lam^2 + g^2) mu w is the flapwise problem
    # in lam^2 + g^2: an exact property of the equations (each side solved separately here)
    for gamma, delta, mu in [(3.0, 0.0, 0.0), (12.0, 1.0, 0.0), (6.0, 0.5, 1.0)]:
        flap = np.array(rotating_cantilever(gamma, delta, 3, False, mu))
        chord = np.array(rotating_cantilever(gamma, delta, 3, True, mu))
        _assert_rel(chord ** 2 + gamma ** 2, flap ** 2, 1e-10)


# -- the tip conditions are the natural conditions of the energy ----------------------------------------------

@pytest.mark.parametrize("case", [
    (8.0, 1.0, (1.0,), (1.0,), False, 0.5, 0.1),
    (10.0, 0.5, WEDGE_RHO, WEDGE_EI, True, 0.2, 0.05),
    (0.0, 0.0, (1.0,), (1.0,), False, 2.0, 0.3),
    (6.0, 0.0, (1.0,), (1.0,), True, 1.0, 0.0),      # the in-plane tip-mass term (lambda^2 + gamma^2) mu
])
def test_rayleigh_quotient_of_energy(case):
    """R[w] = (int Q w''^2 + int tau w'^2 - s g^2 (int P w^2 + mu w(1)^2)) / (int P w^2 + mu w(1)^2 + j w'(1)^2).

    Integrating by parts, R[w] equals the eigenvalue exactly when the boundary conditions are the natural ones
    of this (independently written) energy. Dropping the in-plane tip term -gamma^2 mu w(1)^2 from the energy,
    for example, moves R by 1e-2 to 9 relative in these cases; the agreement found is ~1e-11.
    """
    gamma, delta, rho, EI, chordwise, mu, j = case
    shot = np.array(rotating_cantilever_general(gamma, delta, rho, EI, 3, chordwise, mu, j))
    e, modes, quad = _chebyshev(gamma, delta, rho, EI, chordwise, mu, j, N=40)
    x = np.cos(np.pi * np.arange(41) / 40)
    xi = (x + 1.0) / 2.0
    P = Pl.polyval(xi, np.asarray(rho) / rho[0])
    Q = Pl.polyval(xi, np.asarray(EI) / EI[0])
    F = Pl.polyint(Pl.polymul(np.asarray(rho) / rho[0], [delta, 1.0]))
    tau = gamma ** 2 * (Pl.polyval(1.0, F) - Pl.polyval(xi, F) + mu * (1.0 + delta))
    s = gamma ** 2 if chordwise else 0.0
    for k in range(3):
        w, w1, w2 = modes[k]
        mass = quad @ (P * w * w) + mu * w[0] ** 2
        stiff = quad @ (Q * w2 * w2) + quad @ (tau * w1 * w1) - s * mass
        R = stiff / (mass + j * w1[0] ** 2)
        assert R == pytest.approx(shot[k] ** 2, rel=1e-9), (k, R, shot[k] ** 2)


def test_invalid_input():
    with pytest.raises(ValueError):
        rotating_cantilever(1.0, delta=-0.1)
    with pytest.raises(ValueError):
        tapered_cantilever([1.0, -1.5], [1.0])                  # rho becomes negative
    with pytest.raises(ValueError):
        cantilever_tip_body(-1.0, 0.0)
