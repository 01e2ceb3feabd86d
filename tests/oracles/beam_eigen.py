"""Reference natural frequencies of Euler-Bernoulli cantilevers, independent of the project's modal method.

The project computes frequencies with a modal Galerkin / Rayleigh-Ritz discretisation in beam mode shapes.
These oracles do not: the eigenvalues here are the zeros of the boundary determinant of the exact ODE,
found by *shooting* (``scipy.integrate.solve_ivp``, DOP853, rtol = atol = 1e-12) and ``scipy.optimize.brentq``,
or, where one exists, the zeros of a closed-form frequency equation. A Chebyshev spectral collocation
solution, a third, unrelated discretisation, is used in ``test_beam_eigen.py`` to cross-check them.

Dimensionless variables
-----------------------
xi = x / L in [0, 1]; the beam is clamped at xi = 0 and free (or carries a tip body) at xi = 1.
rho(xi) = rho_ref P(xi), EI(xi) = EI_ref Q(xi), where P and Q are polynomials given by coefficient lists
``[c0, c1, ...]`` (P(xi) = sum c_k xi^k). The lists are divided by their own c0, so **the reference values
are the root values**: rho_ref = rho(0), EI_ref = EI(0), and P(0) = Q(0) = 1. Then

    lambda = omega_n sqrt(rho_ref L^4 / EI_ref)      (eigenvalue parameter, lambda^2 = eigenvalue)
    gamma  = Omega   sqrt(rho_ref L^4 / EI_ref)      (spin rate)
    delta  = r / L                                   (hub radius: distance from the spin axis to the root)
    mu     = m_t / (rho_ref L)                       (tip mass ratio)
    j      = J_t / (rho_ref L^3)                     (tip rotary inertia ratio, about the bending axis)

Governing equation (primes are d/dxi; s = 0 flapwise / out of plane, s = 1 chordwise / in plane)
---------------------------------------------------------------------------------------------

    (Q w'')'' - (tau w')' - s gamma^2 P w = lambda^2 P w,           0 < xi < 1,

    tau(xi) = gamma^2 [ int_xi^1 P(z) (delta + z) dz + mu (1 + delta) ]     (centrifugal tension / (EI_ref/L^2))

For a uniform beam tau = gamma^2 [ (1 - xi^2)/2 + delta (1 - xi) + mu (1 + delta) ].

Boundary conditions::

    xi = 0:  w = 0,  w' = 0
    xi = 1:  Q w''              = + lambda^2 j w'                        (moment: tip rotary inertia)
             (Q w'')' - tau(1) w' = - (lambda^2 + s gamma^2) mu w        (shear: tip mass), tau(1) = gamma^2 mu (1 + delta)

Derivation of the tip conditions (dimensional, harmonic motion w e^{i omega t}). With kinetic energy
T = 1/2 int rho w_t^2 dx + 1/2 m_t w_t(L)^2 + 1/2 J_t w_xt(L)^2 and potential
V = 1/2 int EI w_xx^2 dx + 1/2 int T_c w_x^2 dx [- 1/2 Omega^2 (int rho w^2 dx + m_t w(L)^2) in plane],
Hamilton's principle leaves, at x = L, the coefficients of delta w_x(L) and delta w(L):

    EI w_xx(L)                    = - J_t w_xtt(L)                 = + omega^2 J_t w_x(L)
    (EI w_xx)_x(L) - T_c(L) w_x(L) = + m_t w_tt(L) [- m_t Omega^2 w(L)] = - (omega^2 [+ Omega^2]) m_t w(L)

with T_c(L) = m_t Omega^2 (r + L), the pull of the tip mass. The bracketed in-plane terms come from the
centrifugal potential -1/2 Omega^2 m (distance to the axis)^2 of the laterally displaced mass; the out-of-plane
displacement does not change that distance, so the flapwise problem has neither. Dividing by EI_ref/L^2 (moment)
and EI_ref/L^3 (shear) gives the dimensionless conditions above. Sign check: for a heavy tip mass on a (nearly)
massless beam the static shape under a tip force F is w = F xi^2 (3 - xi)/6, so w'''(1) = -F and w(1) = F/3;
w'''(1) = -lambda^2 mu w(1) then gives lambda^2 = 3/mu, the spring-mass result (stiffness 3 EI/L^3).

Tip body in a rotating beam: the body is a point mass plus the rotary inertia J_t about the bending axis. Only
its inertial moment enters. In plane (bending axis parallel to the spin axis) that is exact. Flapwise, a finite
rigid body tilted by w'(1) also feels a centrifugal moment Omega^2 (I_z - I_x) w'(1) (I_x about the beam axis,
I_z about the spin-parallel axis); it is not modelled, i.e. I_x = I_z is assumed. Without a tip body (mu = j = 0)
nothing is assumed.

Note: without a tip rotary inertia the chordwise problem is the flapwise one with lambda^2 replaced by
lambda^2 + gamma^2 (ODE and tip-mass condition shift alike), so lambda_chord^2 = lambda_flap^2 - gamma^2 holds
exactly then; with j > 0 it does not (the moment condition keeps lambda^2). The code never uses the relation:
it solves the stated ODE.

Method (shooting with the compound matrix)
------------------------------------------
State y = [w, theta, M, V] with theta = w', M = Q w'' and V = (Q w'')' - tau w'::

    w' = theta,  theta' = M / Q,  M' = V + tau theta,  V' = (lambda^2 + s gamma^2) P w.

The clamped conditions leave two solutions, y_a(0) = e_M and y_b(0) = e_V. Instead of integrating them (at
lambda ~ 250 both are dominated by the same growing exponential ~ e^{sqrt(lambda) xi}, and their 2 x 2 boundary
determinant would cancel ~7 digits), the six 2 x 2 minors m_ik = y_a,i y_b,k - y_a,k y_b,i are integrated
(the compound-matrix method): W = y_a y_b^T - y_b y_a^T obeys W' = A W + W A^T. The boundary determinant is
then b1^T W(1) b2 with b1 = [0, -lambda^2 j, 1, 0], b2 = [(lambda^2 + s gamma^2) mu, 0, 0, 1]::

    D(lambda) = m_MV - Lam mu m_wM - lambda^2 j m_thV + lambda^2 j Lam mu m_wth,   Lam = lambda^2 + s gamma^2,

which has no cancellation between large terms. Sign changes of D on a grid in sqrt(lambda) (uniform-beam roots
are ~pi apart there; the grid step is 0.04) bracket the eigenvalues, and brentq refines each bracket to ~1e-13.
m_wV - m_thM is conserved by the compound system (it starts at 0); the scan checks that it stays ~0.

Accuracy: the roots agree with the closed-form frequency equations (uniform cantilever, tip body, truncated
wedge and cone) to <= 3e-11 relative and with the Chebyshev collocation of the tests to <= 7e-11, for up to five
modes and gamma up to 12 (and gamma = 50 for the first mode). The target is 1e-7.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import special
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = [
    "rotating_cantilever",
    "cantilever_tip_body",
    "tapered_cantilever",
    "rotating_cantilever_general",
    "truncated_wedge_cone",
    "static_tip_deflection_uniform_load",
    "static_deflection_uniform_load",
]

RTOL = 1e-12            # shooting tolerances (brief: rtol = atol ~ 1e-12, DOP853)
ATOL = 1e-12
_SCAN_RTOL = 1e-9       # the vectorised bracketing scan only needs the sign of D
_SCAN_STEP = 0.04       # grid step in sqrt(lambda)
_SCAN_CHUNK = 100       # grid points integrated together in one vectorised solve
_BETA_MAX = 60.0        # give up beyond lambda = 3600


def _horner(c, x):
    r = 0.0
    for a in reversed(c):
        r = r * x + a
    return r


def _normalised(coeffs, name):
    c = np.atleast_1d(np.asarray(coeffs, dtype=float))
    if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
        raise ValueError(f"{name}: a non-empty list of finite polynomial coefficients is required")
    if c[0] <= 0.0:
        raise ValueError(f"{name}: c0 (the root value) must be positive")
    c = c / c[0]
    xs = np.linspace(0.0, 1.0, 2001)
    if np.min(np.polynomial.polynomial.polyval(xs, c)) <= 0.0:
        raise ValueError(f"{name}: the polynomial must stay positive on [0, 1]")
    return c


def refine_bracket(det, a: float, b: float) -> float:
    """The root of ``det`` in [a, b] by brentq, each value computed once; a bracket that a coarse scan misplaced
    next to a root (no sign change) is widened once by its own width."""
    memo = {}

    def f(lam):
        if lam not in memo:
            memo[lam] = det(lam)
        return memo[lam]

    if f(a) * f(b) > 0.0:
        a, b = max(a - (b - a), 1e-12), b + (b - a)
        if f(a) * f(b) > 0.0:
            raise RuntimeError(f"lost the bracket [{a}, {b}]")
    return float(brentq(f, a, b, xtol=1e-14 * b, rtol=4 * np.finfo(float).eps, maxiter=200))


class _Cantilever:
    """The dimensionless eigenproblem of the module docstring, with its shooting determinant."""

    def __init__(self, gamma, delta, rho_coeffs, EI_coeffs, chordwise, tip_mass_ratio, tip_inertia_ratio):
        gamma, delta = float(gamma), float(delta)
        mu, j = float(tip_mass_ratio), float(tip_inertia_ratio)
        if not (math.isfinite(gamma) and math.isfinite(delta) and math.isfinite(mu) and math.isfinite(j)):
            raise ValueError("parameters must be finite")
        if delta < 0.0:
            raise ValueError("delta (hub radius / L) must be >= 0")
        if mu < 0.0 or j < 0.0:
            raise ValueError("tip mass and inertia ratios must be >= 0")
        self.p = _normalised(rho_coeffs, "rho_coeffs")
        self.q = _normalised(EI_coeffs, "EI_coeffs")
        g2 = gamma * gamma
        # tau(xi) = g2 [F(1) - F(xi) + mu (1 + delta)],  F' = P(z) (delta + z),  F(0) = 0
        r = np.polynomial.polynomial.polymul(self.p, [delta, 1.0])
        F = np.concatenate(([0.0], r / np.arange(1, r.size + 1)))
        tau = -g2 * F
        tau[0] = g2 * (F.sum() + mu * (1.0 + delta))
        self.tau = tau
        self.tau1 = g2 * mu * (1.0 + delta)
        self.shift = g2 if chordwise else 0.0
        self.mu, self.j = mu, j
        self._p, self._q, self._t = tuple(self.p), tuple(self.q), tuple(self.tau)

    # -- compound-matrix ODE: y = [m01, m02, m03, m12, m13, m23] over the state [w, theta, M, V] -----------
    def _rhs(self, x, y, lam2):
        qinv = 1.0 / _horner(self._q, x)
        t = _horner(self._t, x)
        p = (lam2 + self.shift) * _horner(self._p, x)
        m01, m02, m03, m12, m13, m23 = y
        return np.array([qinv * m02, m12 + t * m01 + m03, m13, m13, qinv * m23 - p * m01, t * m13 - p * m02])

    def _det_from(self, lam2, m):
        m01, m02, m03, m12, m13, m23 = m
        big = (lam2 + self.shift) * self.mu
        return m23 - big * m02 - lam2 * self.j * m13 + lam2 * self.j * big * m01

    def det(self, lam):
        """Boundary determinant D(lambda), integrated with DOP853 at rtol = atol = 1e-12."""
        lam2 = lam * lam
        sol = solve_ivp(self._rhs, (0.0, 1.0), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0], method="DOP853",
                        rtol=RTOL, atol=ATOL, args=(lam2,))
        if sol.status != 0:
            raise RuntimeError(f"shooting failed at lambda = {lam}: {sol.message}")
        return self._det_from(lam2, sol.y[:, -1])

    def det_many(self, lams, rtol=_SCAN_RTOL):
        """D at many lambda in one vectorised solve (for the bracketing scan); also the conserved drift."""
        lam2 = np.asarray(lams, dtype=float) ** 2
        n = lam2.size
        big = lam2 + self.shift
        p_, q_, t_ = self._p, self._q, self._t

        def rhs(x, yflat):
            m01, m02, m03, m12, m13, m23 = yflat.reshape(6, n)
            qinv = 1.0 / _horner(q_, x)
            t = _horner(t_, x)
            p = big * _horner(p_, x)
            return np.concatenate([qinv * m02, m12 + t * m01 + m03, m13, m13, qinv * m23 - p * m01,
                                   t * m13 - p * m02])

        y0 = np.zeros((6, n))
        y0[5] = 1.0
        sol = solve_ivp(rhs, (0.0, 1.0), y0.ravel(), method="DOP853", rtol=rtol, atol=ATOL)
        if sol.status != 0:
            raise RuntimeError(f"scan failed: {sol.message}")
        m = sol.y[:, -1].reshape(6, n)
        drift = np.abs(m[2] - m[3]) / np.maximum(np.max(np.abs(m), axis=0), 1e-300)
        return self._det_from(lam2, m), float(np.max(drift))

    def eigenvalues(self, count):
        count = int(count)
        if count < 1:
            raise ValueError("count must be >= 1")
        roots = []
        beta0 = 1e-3
        while len(roots) < count:
            if beta0 > _BETA_MAX:
                raise RuntimeError(f"found only {len(roots)} eigenvalues below lambda = {_BETA_MAX ** 2}")
            betas = beta0 + _SCAN_STEP * np.arange(_SCAN_CHUNK + 1)
            d, drift = self.det_many(betas ** 2)
            if drift > 1e-6:
                raise RuntimeError(f"compound-matrix invariant drifted by {drift:.1e}")
            for k in range(_SCAN_CHUNK):
                if len(roots) == count:
                    break
                if d[k] == 0.0:              # a grid point on a root: refine across its neighbours
                    roots.append(self._refine(betas[max(k - 1, 0)] ** 2, betas[k + 1] ** 2))
                elif d[k] * d[k + 1] < 0.0:
                    roots.append(self._refine(betas[k] ** 2, betas[k + 1] ** 2))
            beta0 = betas[-1]
        return roots

    def _refine(self, a, b):
        return refine_bracket(self.det, a, b)


def rotating_cantilever_general(gamma=0.0, delta=0.0, rho_coeffs=(1.0,), EI_coeffs=(1.0,), count=3,
                                chordwise=False, tip_mass_ratio=0.0, tip_inertia_ratio=0.0) -> list[float]:
    """Lowest ``count`` lambda of the general problem of the module docstring (shooting + brentq).

    gamma: spin rate Omega sqrt(rho(0) L^4 / EI(0)); delta = r / L >= 0 the hub radius; rho_coeffs, EI_coeffs:
    polynomial coefficients of rho(xi) and EI(xi) (normalised by their c0); chordwise: in-plane bending (adds the
    -gamma^2 P w softening and the tip-mass term) instead of flapwise; tip_mass_ratio mu = m_t / (rho(0) L);
    tip_inertia_ratio j = J_t / (rho(0) L^3). The centrifugal tension is
    tau(xi) = gamma^2 [int_xi^1 P(z)(delta + z) dz + mu (1 + delta)].
    """
    beam = _Cantilever(gamma, delta, rho_coeffs, EI_coeffs, chordwise, tip_mass_ratio, tip_inertia_ratio)
    return beam.eigenvalues(count)


def rotating_cantilever(gamma, delta=0.0, count=3, chordwise=False, tip_mass_ratio=0.0) -> list[float]:
    """Uniform cantilever spinning about an axis at hub radius delta = r/L: the lowest ``count`` lambda.

    Flapwise:  w'''' - (tau w')' = lambda^2 w;  chordwise:  w'''' - (tau w')' - gamma^2 w = lambda^2 w;
    tau = gamma^2 [(1 - xi^2)/2 + delta (1 - xi) + mu (1 + delta)]; clamped at 0; at 1: w'' = 0 and
    w''' - tau(1) w' = -lambda^2 mu w (flapwise) or -(lambda^2 + gamma^2) mu w (chordwise).

    Published values (delta = 0, flapwise, first mode), reproduced to all printed digits by this function:
      Hodges & Rutkowski, AIAA J. 19 (1981) 1459-1466 (variable-order FE), as tabulated in
      github.com/samhughes-fea/1d-fem examples/rotating_beam/run.py (HODGES_FLAP):
        gamma  0       1       2       3       4       5       6       7       8       9       10      11      12
        lam1   3.5160  3.6816  4.1373  4.7973  5.5850  6.4495  7.3604  8.2996  9.2568  10.2257 11.2023 12.1843 13.1702
      Hamza Cherif & Houmat, ICAS 2004 (p-version FE), Table 2, as quoted in github.com/octave-user/mboct-fem-pkg
      (fem_tests.m, test 60): gamma = 2, 4, 6, 8, 10, 50 -> 4.1373, 5.5850, 7.3603, 9.2568, 11.2023, 51.0805.
      (Their chordwise column, 3.6195 ... 7.3362, includes axial extensibility at slenderness 70 and is not the
      inextensible model solved here.)
      At gamma = 50 this function gives 51.07981 (Chebyshev collocation agrees to 1e-11); the p-FE value
      51.0805 is 1.4e-5 higher, which is more than its rounding -- their 3-D model is extensible, this one is
      not -- so that entry is reported, not asserted. Their gamma = 6 entry, 7.3603, is 7.36037 truncated.
    No table with a hub radius (delta > 0) could be found in the searchable sources (Wright et al. 1982,
    Banerjee 2000 and Ozdemir Ozgumus & Kaya 2006 were located only as abstracts); delta > 0 is checked in the
    tests against the Chebyshev collocation and against the Rayleigh quotient of the energy functional.
    Values of this oracle (flapwise; not published values; collocation agrees to 1e-11):
      delta = 0.5: gamma 1: 3.786676, 22.278236, 61.942504   gamma 12: 16.778640, 44.896933, 89.684050
      delta = 1.0: gamma 1: 3.888824, 22.375014, 62.043053   gamma 12: 19.721542, 51.070134, 98.526797
    """
    return rotating_cantilever_general(gamma, delta, (1.0,), (1.0,), count, chordwise, tip_mass_ratio, 0.0)


def tapered_cantilever(rho_coeffs, EI_coeffs, count=3) -> list[float]:
    """Non-rotating cantilever with rho = rho(0) P(xi), EI = EI(0) Q(xi): (Q w'')'' = lambda^2 P w.

    lambda = omega sqrt(rho(0) L^4 / EI(0)) (the coefficient lists are normalised by their c0).
    Clamped at xi = 0; free at xi = 1: Q w'' = 0, (Q w'')' = 0.

    Published values: double-tapered rectangular section b = b0 (1 - tb xi), h = h0 (1 - th xi), i.e.
    P = (1 - tb xi)(1 - th xi), Q = (1 - tb xi)(1 - th xi)^3 -- Ozdemir Ozgumus & Kaya (DTM), as tabulated in
    Table 1 of "Flapwise bending vibration analysis of functionally graded rotating double-tapered beams",
    Int. J. Mech. Mater. Eng. 10 (2015) 19, doi:10.1186/s40712-015-0040-0 (rows th, columns tb = 0 ... 0.8):
      th = 0.0: lam1 3.51602 3.76286 4.09698 4.58531 5.39759 | lam2 22.0345 22.5018 23.1186 24.0211 25.6558
                lam3 61.6972 62.1525 62.7763 63.7515 65.7470
      th = 0.4: lam1 3.73708 3.98419 4.31878 4.80842 5.62552 | lam2 19.1138 19.5166 20.0500 20.8343 22.2710
    (see the tests for the cases asserted). Closed form for truncated wedges and cones: truncated_wedge_cone().
    """
    return rotating_cantilever_general(0.0, 0.0, rho_coeffs, EI_coeffs, count, False, 0.0, 0.0)


# -- closed-form frequency equations -----------------------------------------------------------------------

def _tip_body_equation(beta, mu, j):
    """Frequency function of a uniform cantilever with a tip body, divided by cosh(beta) (bounded).

    With w = A (cosh - cos)(beta xi) + B (sinh - sin)(beta xi) (clamped at 0), the tip conditions
    w''(1) = beta^4 j w'(1) and w'''(1) = -beta^4 mu w(1) give the 2 x 2 system
      [ (ch + c) - beta^3 j (sh + s) ] A + [ (sh + s) - beta^3 j (ch - c) ] B = 0
      [ (sh - s) + beta mu (ch - c)  ] A + [ (ch + c) + beta mu (sh - s)  ] B = 0
    whose determinant is 2 F(beta) with
      F = 1 + c ch + beta mu (c sh - s ch) - beta^3 j (s ch + c sh) + beta^4 mu j (1 - c ch).
    Returned: F / ch.
    """
    c, s = np.cos(beta), np.sin(beta)
    sech, th = 1.0 / np.cosh(beta), np.tanh(beta)
    return (sech + c + beta * mu * (c * th - s) - beta ** 3 * j * (s + c * th)
            + beta ** 4 * mu * j * (sech - c))


def cantilever_tip_body(mass_ratio, inertia_ratio, count=3) -> list[float]:
    """Uniform non-rotating cantilever carrying a tip mass mu = m_t/(rho L) and rotary inertia j = J_t/(rho L^3).

    Tip conditions (from Hamilton's principle, see the module docstring; beta^4 = lambda^2):
        EI w''(L)  = + omega^2 J_t w'(L)    ->  w''(1)  = + beta^4 j w'(1)
        EI w'''(L) = - omega^2 m_t w(L)     ->  w'''(1) = - beta^4 mu w(1)
    Frequency equation (roots in beta, lambda = beta^2):
        1 + cos b cosh b + b mu (cos b sinh b - sin b cosh b) - b^3 j (sin b cosh b + cos b sinh b)
          + b^4 mu j (1 - cos b cosh b) = 0.
    Found by sign changes on a fine beta grid and brentq. mu = j = 0 gives 1 + cos b cosh b = 0.

    Published: mu = 1, j = 0: lambda = 1.557298, 16.25009, 50.89584, 105.1983, 179.2320 (Table 1, last two
    columns, of "Frequency equation of flexural vibrating cantilever beam considering the rotary inertial moment
    of an attached mass", Math. Probl. Eng. 2017, Article 1568019; beta1 = 1.24792).
    """
    mu, j = float(mass_ratio), float(inertia_ratio)
    if not (mu >= 0.0 and j >= 0.0 and math.isfinite(mu) and math.isfinite(j)):
        raise ValueError("mass and inertia ratios must be finite and >= 0")
    count = int(count)
    if count < 1:
        raise ValueError("count must be >= 1")
    roots = []
    lo, step = 1e-4, 1e-3
    while len(roots) < count:
        if lo > _BETA_MAX:
            raise RuntimeError("roots not found")
        b = lo + step * np.arange(20001)
        f = _tip_body_equation(b, mu, j)
        for k in np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) <= 0.0)[0]:
            if len(roots) == count:
                break
            if f[k] == 0.0:
                root = b[k]
            elif f[k + 1] == 0.0:
                continue             # counted at the next point
            else:
                root = brentq(_tip_body_equation, b[k], b[k + 1], args=(mu, j), xtol=1e-15, rtol=1e-15)
            roots.append(float(root) ** 2)
        lo = b[-1]
    return roots


def _wedge_cone_matrix(lam, n, taper):
    """4 x 4 frequency matrix of the truncated wedge (n = 1) / cone (n = 2), columns exponentially scaled."""
    k = math.sqrt(lam / taper)
    s0, s1 = 1.0 / taper, 1.0 / taper - 1.0           # distances from the apex: root, tip
    x0, x1 = 2.0 * k * math.sqrt(s0), 2.0 * k * math.sqrt(s1)
    e = math.exp(x1 - x0)
    jv, yv, ive, kve = special.jv, special.yv, special.ive, special.kve
    return np.array([
        [jv(n, x0), yv(n, x0), ive(n, x0), kve(n, x0) * e],
        [-jv(n + 1, x0), -yv(n + 1, x0), ive(n + 1, x0), -kve(n + 1, x0) * e],
        [jv(n + 2, x1), yv(n + 2, x1), ive(n + 2, x1) * e, kve(n + 2, x1)],
        [-jv(n + 3, x1), -yv(n + 3, x1), ive(n + 3, x1) * e, -kve(n + 3, x1)],
    ])


def _wedge_cone_det(lam, n, taper):
    return float(np.linalg.det(_wedge_cone_matrix(lam, n, taper)))


def truncated_wedge_cone(n, taper, count=3) -> list[float]:
    """Closed form: cantilever with P = (1 - c xi)^n, Q = (1 - c xi)^(n + 2), 0 < c < 1 (truncated, tip > 0).

    n = 1: truncated wedge (constant width, depth linear: A ~ h, I ~ h^3); n = 2: truncated cone (solid circle,
    diameter linear: A ~ d^2, I ~ d^4). lambda = omega sqrt(rho(0) L^4 / EI(0)), as in tapered_cantilever.

    With s = 1/c - xi (distance from the apex) the equation becomes (s^(n+2) w'')'' = k^4 s^n w, k^4 = lambda^2/c^2,
    whose solutions are w = x^-n [A J_n(x) + B Y_n(x) + C I_n(x) + D K_n(x)], x = 2 k sqrt(s) (Conway, Becker &
    Dubil 1964; Naguleswaran, J. Sound Vib. 172 (1994)); each s-derivative maps x^-m Z_m to
    (2k^2) sigma x^-(m+1) Z_(m+1), sigma = -1 for J, Y, K and +1 for I. Clamped root (s0 = 1/c: w = w_s = 0) and
    free tip (s1 = 1/c - 1: w_ss = w_sss = 0, as s1 > 0) give a 4 x 4 determinant of Bessel functions; its zeros
    are bracketed on a grid and refined with brentq.
    """
    n, c = int(n), float(taper)
    if n not in (1, 2):
        raise ValueError("n must be 1 (wedge) or 2 (cone)")
    if not 0.0 < c < 1.0:
        raise ValueError("taper must be in (0, 1)")
    roots, lo, step = [], 0.05, 0.02
    while len(roots) < count:
        if lo > _BETA_MAX:
            raise RuntimeError("roots not found")
        b = lo + step * np.arange(501)
        f = np.array([_wedge_cone_det(x * x, n, c) for x in b])
        for k in range(b.size - 1):
            if len(roots) == count:
                break
            if f[k] * f[k + 1] < 0.0:
                r = brentq(lambda x: _wedge_cone_det(x * x, n, c), b[k], b[k + 1], xtol=1e-15, rtol=1e-15)
                roots.append(float(r) ** 2)
        lo = b[-1]
    return roots


# -- statics -----------------------------------------------------------------------------------------------

def static_deflection_uniform_load(q, L, EI, x):
    """Cantilever (clamped at x = 0) under a uniform load q: w(x) = q x^2 (6 L^2 - 4 L x + x^2) / (24 EI)."""
    x = np.asarray(x, dtype=float)
    w = q * x ** 2 * (6.0 * L ** 2 - 4.0 * L * x + x ** 2) / (24.0 * EI)
    return float(w) if w.ndim == 0 else w


def static_tip_deflection_uniform_load(q, L, EI):
    """Tip deflection of a cantilever under a uniform load q: q L^4 / (8 EI)."""
    return q * L ** 4 / (8.0 * EI)
