"""Reference solutions for the 3-D rotating blade (issue 27), independent of the project's modal method.

Like ``beam_eigen``, nothing here uses beam mode shapes: eigenvalues are zeros of the boundary determinant of
the exact ODE, found by shooting (``scipy.integrate.solve_ivp``, DOP853, rtol = 1e-12, atol = 1e-16: the
compound-matrix coordinates start at 0) and secant / ``scipy.optimize.brentq`` steps, or closed forms.
``test_blade_eigen.py`` cross-checks them with a Chebyshev collocation, ``solve_bvp`` and shooting solves that
share no code with this module. The conventions are those of
the 3-D model (frame B: b1 along the beam, b2 lag / in the plane of rotation, b3 flap / along the spin axis at
zero precone; the section is turned about b1 by the pitch theta; chord c = cos(theta) b2 + sin(theta) b3,
normal n = -sin(theta) b2 + cos(theta) b3).

1. Coupled flap-lag bending of a pitched uniform cantilever (``coupled_flap_lag``)
--------------------------------------------------------------------------------
xi = x / L; w = (u2, u3) (lag, flap). The bending stiffness matrix in (u2, u3) is
K = EI_lag c c^T + EI_flap n n^T; with EI_ref = EI_flap and r = EI_lag / EI_flap (``ei_ratio``),
K / EI_flap = r c c^T + n n^T. Dimensionless groups (rho = mass per length):

    lambda = omega sqrt(rho L^4 / EI_flap),   gamma = Omega sqrt(rho L^4 / EI_flap),   delta = r_hub / L.

Equations (primes d/dxi; zero precone, no torsion, no rotary inertia, inextensible)::

    (K w'')'' - (tau w')' - gamma^2 S w = lambda^2 w,     S = diag(1, 0),
    tau(xi) = gamma^2 [ (1 - xi^2)/2 + delta (1 - xi) ]            (centrifugal tension / (EI_flap / L^2)).

The tension acts on both components; the centrifugal softening -gamma^2 u2 only on the in-plane (lag) one: a
flap displacement (along the spin axis) does not change the distance to the axis. Pitch enters only through K,
so with r = 1 (K = I) it does nothing. Boundary conditions::

    xi = 0:  w = 0, w' = 0                        (clamped)
    xi = 1:  K w'' = 0,  (K w'')' - tau w' = 0    (free; tau(1) = 0)

At theta = 0 the problem splits: u3 is the planar flapwise problem (lambda of ``beam_eigen.rotating_cantilever``
at gamma), u2 the chordwise one with stiffness r. Dividing the u2 equation by r shows it is the unit-stiffness
chordwise problem at gamma' = gamma / sqrt(r) with eigenvalue lambda / sqrt(r): lambda_lag = sqrt(r)
rotating_cantilever(gamma / sqrt(r), chordwise=True). At theta = 90 deg K = diag(1, r): the lag component gets
EI_flap (lambda_lag = rotating_cantilever(gamma, chordwise=True)), the flap one EI_lag
(lambda_flap = sqrt(r) rotating_cantilever(gamma / sqrt(r))).

Method: state y = [u2, u3, u2', u3', M2, M3, V2, V3] with M = K w'', V = M' - tau w'::

    w' = t,   t' = K^-1 M,   M' = V + tau t,   V' = (lambda^2 I + gamma^2 S) w.

The clamped root leaves four solutions (y(0) = e_M2, e_M3, e_V2, e_V3); the 4 x 4 boundary determinant is
det [M(1); V(1)] of these. Integrating the four solutions and taking the determinant would lose digits (the
columns all grow like the fastest exponential), so the 70 Plucker coordinates y_I = det Y[I, :] (I a set of four
of the eight rows; the 4th compound matrix) are integrated instead: y' = A^(4) y, with A^(4) the additive
compound of A, and the determinant is the single coordinate y_{M2 M3 V2 V3}(1). The scan uses it scaled by
||y(1)|| (the same sign, bounded by 1). Brackets: sign changes on a grid of step 0.02 in sqrt(lambda)
(the roots of each family are ~pi apart there), refined together by secant steps from an inverse-cubic
estimate (one vectorised solve per step; brentq where a step leaves its bracket). Measured accuracy: 1e-11
relative against ``beam_eigen`` (theta = 0, 90 deg) and the collocation of the tests. Close or double roots do not change the
sign between grid points: at every grid point where |D| has a local minimum and no neighbouring sign change,
D is minimised (times its sign) on the two grid steps around it; a negative minimum splits the bracket into two
roots, a minimum below 1e-4 of the larger neighbouring |D| (at theta = 0 the lag and flap families can
coincide: a double root) is counted twice. At an exact double root the scaled D is not 0 but a rounding floor
(1e-11 at lambda = 3.5, 5e-8 at lambda = 121, i.e. <= 1e-5 of the neighbours), so two roots closer than about
the square root of that floor are not resolved (they are reported as one double root). The count is cross-checked in the tests against a collocation, which finds all eigenvalues at once.

2. Torsion with the propeller moment (``torsion_frequencies``, ``static_twist``)
-----------------------------------------------------------------------------
Section mass moments per length: j_c about the chord axis c (flap_inertia), j_n about the normal n
(edge_inertia); polar j_p = j_c + j_n. At zero precone the section spins with Omega b3 = Omega (sin psi c +
cos psi n) (from c and n above, psi = theta + phi), so its kinetic energy per length is

    T = 1/2 Omega^2 (j_c sin^2 psi + j_n cos^2 psi) + 1/2 j_p phi_t^2     (the cross term vanishes: b1 _|_ b3),

i.e. a potential V(psi) = -1/2 Omega^2 (j_c sin^2 psi + j_n cos^2 psi) with
dV/dpsi = 1/2 Omega^2 (j_n - j_c) sin 2 psi. Hamilton's principle with the strain energy 1/2 GJ phi_x^2 gives
j_p phi_tt - GJ phi_xx + dV/dpsi = 0, and linearising sin 2 psi = sin 2theta + 2 cos 2theta phi::

    GJ phi_xx - j_p phi_tt - k phi = -m0,     k = Omega^2 (j_n - j_c) cos 2theta,
    m0 = -dV/dpsi(theta) = -1/2 Omega^2 (j_n - j_c) sin 2theta        (the propeller moment at phi = 0).

For a flat section (j_n > j_c) the moment turns the section toward zero pitch and stiffens torsion at
|theta| < 45 deg. Fixed-free (phi(0) = 0, phi_x(L) = 0), uniform: phi_k = sin((2k - 1) pi x / (2L)) and

    omega_k^2 = (GJ / j_p) ((2k - 1) pi / (2L))^2 + Omega^2 (j_n - j_c) cos 2theta / j_p.

Dimensionless: Lambda = omega L sqrt(j_p / GJ), Gamma = Omega L sqrt(j_p / GJ), kappa = (j_n - j_c) / j_p:
Lambda_k^2 = ((2k - 1) pi / 2)^2 + kappa Gamma^2 cos 2theta. Static twist (phi(0) = 0, phi_x(L) = 0), with
a = sqrt(|k| / GJ):  k > 0: phi = (m0/k) [1 - cosh(a (L - x)) / cosh(a L)];  k < 0: phi = (m0/k) [1 -
cos(a (L - x)) / cos(a L)] (a L < pi/2: below torsional divergence, omega_1^2 > 0);  k = 0: phi = (m0/GJ)
(L x - x^2/2). Not modelled: the tension's torsional stiffening (trapeze effect) and the coupling to bending.

3. Extensible chordwise bending (``extensible_chordwise``)
--------------------------------------------------------
In-plane bending coupled to the stretch s of the axis by the Coriolis force, with the nominal (inextensible)
centrifugal tension -- the linearised hybrid-deformation-variable model (Yoo & Shin, J. Sound Vib. 212 (1998)
807-828). Slenderness alpha = L sqrt(A / I), so EA / (EI / L^2) = alpha^2; time scale sqrt(rho L^4 / EI)::

    s_tt - 2 gamma v_t - gamma^2 s - alpha^2 s'' = 0,
    v_tt + 2 gamma s_t - gamma^2 v + v'''' - (tau v')' = 0,   tau = gamma^2 [(1 - xi^2)/2 + delta (1 - xi)].

Harmonic motion v = V cos(lambda t), s = sigma sin(lambda t) gives the real system
alpha^2 sigma'' + (lambda^2 + gamma^2) sigma + 2 gamma lambda V = 0 and
V'''' - (tau V')' - (lambda^2 + gamma^2) V - 2 gamma lambda sigma = 0, with sigma(0) = 0, sigma'(1) = 0 and V
clamped-free; a 3 x 3 boundary determinant of three shot solutions (no conditioning trouble at these lambda).
alpha -> infinity gives the inextensible chordwise problem.
"""
from __future__ import annotations

import math
from itertools import combinations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

__all__ = [
    "coupled_flap_lag",
    "flap_lag_table",
    "torsion_frequencies",
    "static_twist",
    "extensible_chordwise",
    "HAMZA_CHERIF_TABLE2",
]

RTOL = 1e-12
ATOL = 1e-16              # the Plucker coordinates start at 0: atol = 1e-12 cost 1.5e-9 in lambda, 1e-16 gives 1e-11
_SCAN_RTOL = 1e-9          # the vectorised bracketing scans only need the sign
_SCAN_ATOL = 1e-12
_SCAN_STEP = 0.02          # grid step in sqrt(lambda)
_SCAN_CHUNK = 100
_BETA_MAX = 40.0           # give up beyond lambda = 1600
_DOUBLE_ROOT = 1e-4        # a dip below this fraction of its neighbours is a double root (floor: <= 1e-5)

# Hamza-Cherif & Houmat, "Free vibration of rotating uniform Euler-Bernoulli beams using the p-version of the
# finite element method", ICAS 2004, Table 2: lambda_1 = omega sqrt(rho A L^4 / EI) of the uniform cantilever
# (slenderness 70, hub radius 0) at mu = Omega sqrt(rho A L^4 / EI). Flapwise and chordwise rows as printed.
HAMZA_CHERIF_TABLE2 = {
    "mu": (2.0, 4.0, 6.0, 8.0, 10.0),
    "flap": (4.1373, 5.5850, 7.3603, 9.2568, 11.2023),
    "chord": (3.6195, 3.888, 4.2393, 4.6105, 4.97),
    "slenderness": 70.0,
}


# -- the 4th compound of the 8 x 8 system matrix ------------------------------------------------------------

_SETS = list(combinations(range(8), 4))
_INDEX = {s: i for i, s in enumerate(_SETS)}
_TARGET = _INDEX[(4, 5, 6, 7)]       # rows M2, M3, V2, V3


def _compound4(A: np.ndarray) -> np.ndarray:
    """The additive 4th compound: d/dxi det Y[I, :] = sum_J C[I, J] det Y[J, :] when Y' = A Y.

    Differentiating det Y[I, :] row by row replaces row r = I[p] by (A Y)[r, :] = sum_k A[r, k] Y[k, :]; the
    determinant with row set I (r -> k in place p) is sign * det Y[sorted, :] (zero if k repeats a row).
    """
    C = np.zeros((70, 70))
    for i, rows in enumerate(_SETS):
        for p, r in enumerate(rows):
            for k in range(8):
                a = A[r, k]
                if a == 0.0:
                    continue
                new = list(rows)
                new[p] = k
                if len(set(new)) < 4:
                    continue
                order = sorted(range(4), key=new.__getitem__)
                sign = _permutation_sign(order)
                C[i, _INDEX[tuple(new[q] for q in order)]] += sign * a
    return C


def _permutation_sign(order):
    sign, seen = 1, [False] * len(order)
    for start in range(len(order)):
        if seen[start]:
            continue
        length, j = 0, start
        while not seen[j]:
            seen[j] = True
            j = order[j]
            length += 1
        if length % 2 == 0:
            sign = -sign
    return sign


def _system_parts(ei_ratio, pitch_rad):
    """A(xi) = A0 + tau(xi) At + lambda^2 Al + gamma^2 Ag over y = [u2, u3, u2', u3', M2, M3, V2, V3]."""
    c = np.array([math.cos(pitch_rad), math.sin(pitch_rad)])
    n = np.array([-math.sin(pitch_rad), math.cos(pitch_rad)])
    K = ei_ratio * np.outer(c, c) + np.outer(n, n)
    A0, At, Al, Ag = (np.zeros((8, 8)) for _ in range(4))
    A0[0, 2] = A0[1, 3] = 1.0                       # w' = t
    A0[2:4, 4:6] = np.linalg.inv(K)                  # t' = K^-1 M
    A0[4, 6] = A0[5, 7] = 1.0                       # M' = V + tau t
    At[4, 2] = At[5, 3] = 1.0
    Al[6, 0] = Al[7, 1] = 1.0                       # V' = (lambda^2 I + gamma^2 S) w
    Ag[6, 0] = 1.0
    return A0, At, Al, Ag


def _inverse_cubic(lams, d):
    """lambda at d = 0 from four scan points (lambda as a cubic in d); the bracket's linear root if d is not
    monotonic there."""
    lams, d = np.asarray(lams, float), np.asarray(d, float)
    if lams.size == 4 and (np.all(np.diff(d) > 0.0) or np.all(np.diff(d) < 0.0)):
        est = 0.0
        for i in range(4):
            w = 1.0
            for j in range(4):
                if j != i:
                    w *= (0.0 - d[j]) / (d[i] - d[j])
            est += w * lams[i]
        if lams[1] <= est <= lams[2]:
            return float(est)
    return float(lams[1] - d[1] * (lams[2] - lams[1]) / (d[2] - d[1]))


class _FlapLag:
    def __init__(self, gamma, ei_ratio, pitch_deg, delta):
        gamma, ei_ratio, pitch_deg, delta = (float(v) for v in (gamma, ei_ratio, pitch_deg, delta))
        if not all(math.isfinite(v) for v in (gamma, ei_ratio, pitch_deg, delta)):
            raise ValueError("gamma, ei_ratio, pitch_deg and delta must be finite")
        if ei_ratio <= 0.0:
            raise ValueError("ei_ratio (EI_lag / EI_flap) must be > 0")
        if delta < 0.0:
            raise ValueError("delta (hub radius / L) must be >= 0")
        self.g2, self.delta = gamma * gamma, delta
        A0, At, Al, Ag = _system_parts(ei_ratio, math.radians(pitch_deg))
        self.C0 = _compound4(A0) + self.g2 * _compound4(Ag)
        self.Ct, self.Cl = _compound4(At), _compound4(Al)
        self.y0 = np.zeros(70)
        self.y0[_TARGET] = 1.0              # Y(0) = [e_M2, e_M3, e_V2, e_V3]: det Y[{M, V}, :] = 1

    def tau(self, x):
        return self.g2 * (0.5 * (1.0 - x * x) + self.delta * (1.0 - x))

    def det(self, lam):
        """Scaled boundary determinant y_{M2 M3 V2 V3}(1) / ||y(1)|| (DOP853, rtol = 1e-12, atol = 1e-16)."""
        lam2 = lam * lam
        C0, Ct = self.C0 + lam2 * self.Cl, self.Ct

        def rhs(x, y):
            return (C0 + self.tau(x) * Ct) @ y

        sol = solve_ivp(rhs, (0.0, 1.0), self.y0, method="DOP853", rtol=RTOL, atol=ATOL)
        if sol.status != 0:
            raise RuntimeError(f"shooting failed at lambda = {lam}: {sol.message}")
        y = sol.y[:, -1]
        return float(y[_TARGET] / np.linalg.norm(y))

    def det_many(self, lams, rtol=_SCAN_RTOL, atol=_SCAN_ATOL):
        """The scaled determinant at many lambda in one vectorised solve (the scan; the joint refinement)."""
        lam2 = np.asarray(lams, dtype=float) ** 2
        n = lam2.size

        def rhs(x, yflat):
            y = yflat.reshape(70, n)
            return ((self.C0 + self.tau(x) * self.Ct) @ y + (self.Cl @ y) * lam2).ravel()

        y0 = np.repeat(self.y0[:, None], n, axis=1)
        sol = solve_ivp(rhs, (0.0, 1.0), y0.ravel(), method="DOP853", rtol=rtol, atol=atol)
        if sol.status != 0:
            raise RuntimeError(f"scan failed: {sol.message}")
        y = sol.y[:, -1].reshape(70, n)
        return y[_TARGET] / np.linalg.norm(y, axis=0)

    def eigenvalues(self, count):
        count = int(count)
        if count < 1:
            raise ValueError("count must be >= 1")
        roots: list[float] = []                         # refined (dips, grid hits)
        brackets: list[tuple[float, float]] = []        # sign changes, refined together at the end
        beta0 = 1e-3
        while len(roots) + len(brackets) < count:
            if beta0 > _BETA_MAX:
                raise RuntimeError(f"found only {len(roots) + len(brackets)} eigenvalues below "
                                   f"lambda = {_BETA_MAX ** 2}")
            betas = beta0 + _SCAN_STEP * np.arange(-1, _SCAN_CHUNK + 2)   # one point of overlap either side
            lams = betas ** 2
            d = self.det_many(lams)
            for k in range(1, _SCAN_CHUNK + 1):          # intervals [lams[k], lams[k + 1]]
                if d[k] == 0.0:
                    roots.append(self._refine(lams[k - 1], lams[k + 1]))
                elif d[k] * d[k + 1] < 0.0:
                    brackets.append((lams[k], lams[k + 1], _inverse_cubic(lams[k - 1:k + 3], d[k - 1:k + 3])))
                # a dip at grid point k + 1 with no sign change on either side: two close roots, or a double one
                j = k + 1
                if (j + 1 < d.size and abs(d[j]) < abs(d[j - 1]) and abs(d[j]) < abs(d[j + 1])
                        and d[j - 1] * d[j] > 0.0 and d[j] * d[j + 1] > 0.0):
                    roots.extend(self._dip(lams[j - 1], lams[j + 1], math.copysign(1.0, d[j]),
                                           max(abs(d[j - 1]), abs(d[j + 1]))))
            beta0 = betas[_SCAN_CHUNK + 1]
        roots = sorted(roots + self._secant_many(sorted(brackets)))
        return roots[:count]

    def _dip(self, a, b, sign, scale):
        res = minimize_scalar(lambda lam: sign * self.det(lam), bounds=(a, b), method="bounded",
                              options={"xatol": 1e-12 * b, "maxiter": 200})
        x, v = float(res.x), float(res.fun)
        if v < 0.0:
            return [self._refine(a, x), self._refine(x, b)]
        if v < _DOUBLE_ROOT * scale:
            return [x, x]
        return []

    def _secant_many(self, brackets):
        """All sign-change brackets at once: secant steps from the scan's inverse-cubic estimate x0 and x0 (1 + 1e-7),
        one vectorised solve (rtol = 1e-12, atol = 1e-16) per step, to |step| <= 1e-13 lambda; a root that leaves
        its bracket or does not converge in 8 steps goes to the bracketing refinement."""
        if not brackets:
            return []
        lo, hi, x0 = (np.array(v, dtype=float) for v in zip(*brackets, strict=True))
        x1 = x0 * (1.0 + 1e-7)
        f01 = self.det_many(np.concatenate([x0, x1]), RTOL, ATOL)
        f0, f1 = f01[: x0.size], f01[x0.size:]
        done = np.zeros(x0.size, dtype=bool)
        failed = ~((lo <= x0) & (x0 <= hi))
        for _ in range(8):
            active = ~done & ~failed
            if not np.any(active):
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                x2 = np.where(active, x1 - f1 * (x1 - x0) / (f1 - f0), x1)
            failed |= active & ~((lo <= x2) & (x2 <= hi))
            active &= ~failed
            conv = active & (np.abs(x2 - x1) <= 1e-13 * np.abs(x2))
            done |= conv
            x0, f0, x1 = np.where(active, x1, x0), np.where(active, f1, f0), np.where(active, x2, x1)
            todo = active & ~conv
            if np.any(todo):
                f1 = f1.copy()
                f1[todo] = self.det_many(x1[todo], RTOL, ATOL)
            else:
                break
        out = [float(v) for v in x1[done]]
        out += self._refine_many([(a, b) for a, b, ok in zip(lo, hi, done, strict=True) if not ok])
        return out

    def _refine_many(self, brackets):
        """All sign-change brackets of a scan chunk at once: Illinois (modified regula falsi), one vectorised
        solve (rtol = 1e-12, atol = 1e-16) per step, to |step| <= 1e-13 lambda; brentq if one does not converge."""
        if not brackets:
            return []
        a, b = (np.array(v, dtype=float) for v in zip(*brackets, strict=True))
        fab = self.det_many(np.concatenate([a, b]), RTOL, ATOL)
        fa, fb = fab[: a.size], fab[a.size:]
        bad = fa * fb > 0.0                             # the scan's sign not confirmed: leave it to brentq
        x = b.copy()
        side = np.zeros(a.size)
        done = bad.copy()
        for _ in range(60):
            if np.all(done):
                break
            x_new = np.where(done, x, b - fb * (b - a) / (fb - fa))
            fx = self.det_many(x_new[~done], RTOL, ATOL)
            idx = np.nonzero(~done)[0]
            for i, f in zip(idx, fx, strict=True):
                step = abs(x_new[i] - x[i])
                x[i] = x_new[i]
                if f == 0.0 or step <= 1e-13 * x[i]:
                    done[i] = True
                elif f * fb[i] < 0.0:                   # root in [x, b]: x replaces a
                    a[i], fa[i] = b[i], fb[i]
                    b[i], fb[i] = x[i], f
                    side[i] = 0.0
                else:                                   # root in [a, x]: x replaces b, a's value is halved
                    b[i], fb[i] = x[i], f
                    if side[i] == -1.0:
                        fa[i] *= 0.5
                    side[i] = -1.0
        out = [float(v) for v in x[done & ~bad]]
        out += [self._refine(lo, hi) for lo, hi, flag in zip(*zip(*brackets, strict=True), ~done | bad,
                                                               strict=True) if flag]
        return out

    def _refine(self, a, b):
        memo = {}

        def f(lam):
            if lam not in memo:
                memo[lam] = self.det(lam)
            return memo[lam]

        if f(a) * f(b) > 0.0:
            a, b = max(a - (b - a), 1e-12), b + (b - a)
            if f(a) * f(b) > 0.0:
                raise RuntimeError(f"lost the bracket [{a}, {b}]")
        return float(brentq(f, a, b, xtol=1e-14 * b, rtol=4 * np.finfo(float).eps, maxiter=200))


def coupled_flap_lag(gamma: float, ei_ratio: float, pitch_deg: float, count: int = 3,
                     delta: float = 0.0) -> list[float]:
    """The lowest ``count`` lambda = omega sqrt(rho L^4 / EI_flap) of the pitched rotating cantilever (Sec. 1).

    gamma = Omega sqrt(rho L^4 / EI_flap); ei_ratio = EI_lag / EI_flap; pitch_deg = theta; delta = r_hub / L.
    (K w'')'' - (tau w')' - gamma^2 diag(1, 0) w = lambda^2 w, w = (u2, u3), K / EI_flap = r c c^T + n n^T,
    tau = gamma^2 [(1 - xi^2)/2 + delta (1 - xi)]; clamped at 0, K w'' = 0 and (K w'')' = 0 at 1.
    Ascending, a double root listed twice.
    """
    return _FlapLag(gamma, ei_ratio, pitch_deg, delta).eigenvalues(count)


def flap_lag_table(ei_ratio: float = 5.0, pitches_deg=(0.0, 30.0, 60.0, 90.0), gammas=(2.0, 5.0),
                   count: int = 3) -> dict[tuple[float, float], list[float]]:
    """{(gamma, theta_deg): the first ``count`` lambda} of ``coupled_flap_lag`` (delta = 0): the 3-D model's targets."""
    return {(g, t): coupled_flap_lag(g, ei_ratio, t, count) for g in gammas for t in pitches_deg}


# -- torsion ------------------------------------------------------------------------------------------------

def _torsion_inputs(length, GJ, j_c, j_n, spin_rate, pitch_deg):
    vals = tuple(float(v) for v in (length, GJ, j_c, j_n, spin_rate, pitch_deg))
    if not all(math.isfinite(v) for v in vals):
        raise ValueError("torsion parameters must be finite")
    length, GJ, j_c, j_n, spin_rate, pitch_deg = vals
    if length <= 0.0 or GJ <= 0.0:
        raise ValueError("length and GJ must be > 0")
    if j_c < 0.0 or j_n < 0.0 or j_c + j_n <= 0.0:
        raise ValueError("j_c and j_n must be >= 0 with j_c + j_n > 0")
    return vals


def propeller_stiffness(j_c: float, j_n: float, spin_rate: float, pitch_deg: float) -> float:
    """k = Omega^2 (j_n - j_c) cos 2theta (torque per length per radian, Sec. 2)."""
    return spin_rate ** 2 * (j_n - j_c) * math.cos(2.0 * math.radians(pitch_deg))


def propeller_moment(j_c: float, j_n: float, spin_rate: float, pitch_deg: float) -> float:
    """m0 = -dV/dpsi at psi = theta = -1/2 Omega^2 (j_n - j_c) sin 2theta (torque per length, Sec. 2)."""
    return -0.5 * spin_rate ** 2 * (j_n - j_c) * math.sin(2.0 * math.radians(pitch_deg))


def torsion_frequencies(length: float, GJ: float, j_c: float, j_n: float, spin_rate: float, pitch_deg: float,
                        count: int = 3) -> list[float]:
    """omega_k (rad/s), k = 1..count, of the uniform fixed-free blade in torsion with the propeller moment:

    omega_k^2 = (GJ / j_p) ((2k - 1) pi / (2L))^2 + Omega^2 (j_n - j_c) cos 2theta / j_p,  j_p = j_c + j_n
    (Sec. 2 of the module docstring). ValueError if omega_1^2 <= 0 (torsional divergence).
    """
    length, GJ, j_c, j_n, spin_rate, pitch_deg = _torsion_inputs(length, GJ, j_c, j_n, spin_rate, pitch_deg)
    jp = j_c + j_n
    k = propeller_stiffness(j_c, j_n, spin_rate, pitch_deg)
    w2 = [(GJ / jp) * ((2 * i - 1) * math.pi / (2.0 * length)) ** 2 + k / jp for i in range(1, int(count) + 1)]
    if w2[0] <= 0.0:
        raise ValueError(f"spin_rate: the twist diverges (omega_1^2 = {w2[0]:.3e} <= 0)")
    return [math.sqrt(v) for v in w2]


def static_twist(x, length: float, GJ: float, j_c: float, j_n: float, spin_rate: float, pitch_deg: float):
    """phi(x) solving GJ phi'' - k phi = -m0, phi(0) = 0, phi'(L) = 0 (Sec. 2): cosh, cos or parabola form."""
    length, GJ, j_c, j_n, spin_rate, pitch_deg = _torsion_inputs(length, GJ, j_c, j_n, spin_rate, pitch_deg)
    x = np.asarray(x, dtype=float)
    k = propeller_stiffness(j_c, j_n, spin_rate, pitch_deg)
    m0 = propeller_moment(j_c, j_n, spin_rate, pitch_deg)
    a = math.sqrt(abs(k) / GJ)
    if a * length < 1e-6:           # k = 0 (or so small that the series term is below rounding)
        phi = (m0 / GJ) * (length * x - 0.5 * x * x)
    elif k > 0.0:
        phi = (m0 / k) * (1.0 - np.cosh(a * (length - x)) / math.cosh(a * length))
    else:
        if a * length >= 0.5 * math.pi:
            raise ValueError("spin_rate: beyond torsional divergence (a L >= pi/2), no static twist")
        phi = (m0 / k) * (1.0 - np.cos(a * (length - x)) / math.cos(a * length))
    return float(phi) if phi.ndim == 0 else phi


# -- extensible chordwise bending ------------------------------------------------------------------------------

def _extensible_det(lams, gamma, alpha, delta, rtol=RTOL):
    """Scaled 3 x 3 boundary determinant at each lambda of ``lams`` (one vectorised solve)."""
    lam = np.atleast_1d(np.asarray(lams, dtype=float))
    n = lam.size
    g2, a2, lg = gamma * gamma, alpha * alpha, 2.0 * gamma * lam[None, :]
    big = (lam * lam + g2)[None, :]

    def rhs(x, Yflat):
        v, t, m, s, sg, sg1 = Yflat.reshape(6, 3, n)
        tau = g2 * (0.5 * (1.0 - x * x) + delta * (1.0 - x))
        # S = M' - tau V':  S' = (lambda^2 + gamma^2) V + 2 gamma lambda sigma;
        # alpha^2 sigma'' = -(lambda^2 + gamma^2) sigma - 2 gamma lambda V
        return np.concatenate([t, m, s + tau * t, big * v + lg * sg, sg1, -(big * sg + lg * v) / a2]).ravel()

    Y0 = np.zeros((6, 3, n))
    Y0[2, 0] = Y0[3, 1] = Y0[5, 2] = 1.0            # the free root values M(0), S(0), sigma'(0)
    sol = solve_ivp(rhs, (0.0, 1.0), Y0.ravel(), method="DOP853", rtol=rtol, atol=ATOL)
    if sol.status != 0:
        raise RuntimeError(sol.message)
    Y = sol.y[:, -1].reshape(6, 3, n)
    Y = Y / np.linalg.norm(Y, axis=0)                # columns scaled (the sign is kept)
    B = np.moveaxis(Y[[2, 3, 5]], -1, 0)             # M(1), S(1) (tau(1) = 0), sigma'(1)
    return np.linalg.det(B)


def extensible_chordwise(gamma: float, slenderness: float, count: int = 1, delta: float = 0.0) -> list[float]:
    """Lowest ``count`` chordwise lambda of the extensible cantilever of slenderness alpha = L sqrt(A / I) (Sec. 3).

    lambda = omega sqrt(rho A L^4 / EI), gamma = Omega sqrt(rho A L^4 / EI), delta = r_hub / L. Brackets: sign
    changes on a grid of step 0.02 in sqrt(lambda); brentq.
    """
    gamma, alpha, delta = float(gamma), float(slenderness), float(delta)
    if not (math.isfinite(gamma) and math.isfinite(alpha) and alpha > 0.0 and math.isfinite(delta)):
        raise ValueError("gamma, slenderness (> 0) and delta must be finite")
    if delta < 0.0:
        raise ValueError("delta (hub radius / L) must be >= 0")

    def f(lam):
        return float(_extensible_det([lam], gamma, alpha, delta)[0])

    roots: list[float] = []
    beta0 = 1e-3
    while len(roots) < int(count):
        if beta0 > _BETA_MAX:
            raise RuntimeError("roots not found")
        lams = (beta0 + _SCAN_STEP * np.arange(_SCAN_CHUNK + 1)) ** 2
        d = _extensible_det(lams, gamma, alpha, delta, _SCAN_RTOL)
        for k in np.nonzero(d[:-1] * d[1:] < 0.0)[0]:
            roots.append(float(brentq(f, lams[k], lams[k + 1], xtol=1e-14 * lams[k + 1],
                                      rtol=4 * np.finfo(float).eps)))
        beta0 = math.sqrt(lams[-1])
    return sorted(roots)[:int(count)]


if __name__ == "__main__":      # python tests/oracles/blade_eigen.py: the tables of docs/frequencies.md
    print("EI_lag / EI_flap = 5, delta = 0: lambda_1..3")
    for (g, t), lam in flap_lag_table().items():
        print(f"  gamma = {g:g}, theta = {t:4g} deg: " + ", ".join(f"{v:.8f}" for v in lam))
    print("Hamza-Cherif & Houmat Table 2 (slenderness 70): mu, flap row, coupled_flap_lag (r = 1, theta = 0) "
          "lambda_flap_1, chord row, extensible_chordwise, inextensible lambda_chord_1")
    T = HAMZA_CHERIF_TABLE2
    for mu, flap, chord in zip(T["mu"], T["flap"], T["chord"], strict=True):
        lam = coupled_flap_lag(mu, 1.0, 0.0, 2)       # [chordwise lambda_1, flapwise lambda_1]
        ext = extensible_chordwise(mu, T["slenderness"])[0]
        print(f"  {mu:4g}  {flap:.4f} {lam[1]:.6f}  {chord:.4f} {ext:.6f} {lam[0]:.6f}  "
              f"(inextensible - row {lam[0] - chord:.2e}, extensible - row {ext - chord:.2e})")
