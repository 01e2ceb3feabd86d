"""Tests of the 3-D blade oracles (``blade_eigen``) themselves.

Every assertion is a published value (to its printed digits), an exact property of the equations (decoupling at
theta = 0 and 90 deg, pitch invariance at EI_lag = EI_flap), or the agreement of two independent methods: the
compound-matrix shooting of ``blade_eigen`` against the Chebyshev collocation below and the planar shooting of
``beam_eigen``; the torsion closed forms against a shooting solve, ``solve_bvp`` and the rotational kinetic
energy of the section built from the frame conventions.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C
from scipy.integrate import solve_bvp, solve_ivp
from scipy.linalg import eig
from scipy.optimize import brentq

from .beam_eigen import rotating_cantilever
from .blade_eigen import (
    HAMZA_CHERIF_TABLE2,
    coupled_flap_lag,
    extensible_chordwise,
    flap_lag_table,
    propeller_moment,
    propeller_stiffness,
    static_twist,
    torsion_frequencies,
)


def _assert_rel(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    rel = np.max(np.abs(a / b - 1.0))
    assert rel <= tol, f"max relative difference {rel:.2e} > {tol:.0e}\n{a}\n{b}"


def _decoupled(gamma, ei_lag, ei_u3, count, delta=0.0):
    """Union of the planar families: u2 in-plane with stiffness ei_lag, u3 out of plane with ei_u3 (EI_flap = 1).

    A planar problem with stiffness r is the unit one at gamma / sqrt(r), its lambda times sqrt(r) (divide the
    equation by r); the tension is gamma^2 [(1 - xi^2)/2 + delta (1 - xi)] either way.
    """
    lag = [math.sqrt(ei_lag) * v for v in rotating_cantilever(gamma / math.sqrt(ei_lag), delta, count, True)]
    out = [math.sqrt(ei_u3) * v for v in rotating_cantilever(gamma / math.sqrt(ei_u3), delta, count, False)]
    return sorted(lag + out)[:count]


# -- collocation of the coupled problem: the moment M = K w'' (two components) is collocated -------------------
#
# w = J2 K^-1 M (spectral double integration from the clamped root), so w(0) = w'(0) = 0 hold exactly; the
# equation M'' - (tau w')' - gamma^2 S w = lambda^2 w is collocated at the nodes, and for each component the rows
# of xi = 1 and xi = 0 (where the integrated form needs no equation) carry M(1) = 0 and M'(1) - tau(1) w'(1) = 0.

def _cheb_flap_lag(gamma, ei_ratio, pitch_deg, count, delta=0.0, N=44):
    th = math.radians(pitch_deg)
    c, n = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    Kinv = np.linalg.inv(ei_ratio * np.outer(c, c) + np.outer(n, n))
    x = np.cos(np.pi * np.arange(N + 1) / N)                    # row 0: xi = 1, row N: xi = 0
    xi = (x + 1.0) / 2.0
    Vinv = np.linalg.inv(C.chebvander(x, N))
    J1 = C.chebvander(x, N + 1) @ C.chebint(Vinv, m=1, lbnd=-1, scl=0.5, axis=0)
    J2 = C.chebvander(x, N + 2) @ C.chebint(Vinv, m=2, lbnd=-1, scl=0.5, axis=0)
    D1 = C.chebvander(x, N - 1) @ C.chebder(Vinv, m=1, scl=2.0, axis=0)
    D2 = C.chebvander(x, N - 2) @ C.chebder(Vinv, m=2, scl=2.0, axis=0)
    g2 = gamma ** 2
    tau = g2 * (0.5 * (1.0 - xi ** 2) + delta * (1.0 - xi))
    dtau = g2 * (-xi - delta)
    I2, In = np.eye(2), np.eye(N + 1)
    G = np.kron(Kinv, In)                                        # M -> w''
    W, W1 = np.kron(I2, J2) @ G, np.kron(I2, J1) @ G             # M -> w, w'
    A = (np.kron(I2, D2) - np.kron(I2, np.diag(dtau)) @ W1 - np.kron(I2, np.diag(tau)) @ G
         - g2 * np.kron(np.diag([1.0, 0.0]), In) @ W)
    B = W.copy()
    for comp in range(2):
        top, bottom = comp * (N + 1), comp * (N + 1) + N
        A[top], B[top] = np.eye(2 * (N + 1))[top], 0.0                       # M_comp(1) = 0
        A[bottom] = np.kron(I2[comp], D1[0]) - tau[0] * W1[top]            # M_comp'(1) - tau(1) w_comp'(1) = 0
        B[bottom] = 0.0
    vals = eig(A, B, right=False)
    keep = np.isfinite(vals) & (np.abs(vals.imag) <= 1e-8 * np.abs(vals)) & (vals.real > 0)
    return list(np.sqrt(np.sort(vals.real[keep]))[:count])


# -- exact properties ----------------------------------------------------------------------------------------

def test_zero_pitch_is_the_planar_families():
    # u2 with EI_lag = 5 (in plane), u3 with EI_flap (out of plane); gamma = 2 is in the table test
    _assert_rel(coupled_flap_lag(5.0, 5.0, 0.0, 5), _decoupled(5.0, 5.0, 1.0, 5), 1e-9)


def test_ninety_degrees_swaps_the_stiffnesses():
    # theta = 90 deg: the chord lies along b3, so u2 bends with EI_flap and u3 with EI_lag
    _assert_rel(coupled_flap_lag(5.0, 5.0, 90.0, 5, delta=0.3), _decoupled(5.0, 1.0, 5.0, 5, delta=0.3), 1e-9)


def test_pitch_does_nothing_at_equal_stiffness():
    # K = I whatever the pitch: the planar chordwise and flapwise families (90 deg at r = 5: the test above)
    _assert_rel(coupled_flap_lag(3.0, 1.0, 37.0, 4), _decoupled(3.0, 1.0, 1.0, 4), 1e-9)


def test_double_roots_are_counted():
    # at rest with EI_lag = EI_flap every clamped-free eigenvalue is double (lambda = beta^2, 1 + cos cosh = 0)
    lam = coupled_flap_lag(0.0, 1.0, 20.0, 4)
    exact = [1.8751040687 ** 2, 1.8751040687 ** 2, 4.6940911330 ** 2, 4.6940911330 ** 2]
    _assert_rel(lam, exact, 1e-7)         # a double root is located to about the root of the determinant's floor


# -- against the collocation ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def table():
    return flap_lag_table()


def test_flap_lag_table_against_collocation(table):
    """The item-2 targets (EI_lag / EI_flap = 5, theta = 0, 30, 60, 90 deg, gamma = 2, 5): collocation agrees."""
    assert sorted(table) == [(g, t) for g in (2.0, 5.0) for t in (0.0, 30.0, 60.0, 90.0)]
    for (gamma, pitch), lam in table.items():
        assert len(lam) == 3
        _assert_rel(lam, _cheb_flap_lag(gamma, 5.0, pitch, 3), 1e-8)
    # the pitch couples the families: at 30 and 60 deg the values are neither set of the planar ones
    for gamma in (2.0, 5.0):
        for pitch in (30.0, 60.0):
            assert abs(table[(gamma, pitch)][0] - table[(gamma, 0.0)][0]) > 1e-2
            assert abs(table[(gamma, pitch)][0] - table[(gamma, 90.0)][0]) > 1e-2


@pytest.mark.slow
@pytest.mark.parametrize("gamma,ratio,pitch,delta", [(5.0, 5.0, 30.0, 0.5), (8.0, 2.0, 60.0, 0.0),
                                                     (4.0, 0.3, 45.0, 0.2)])
def test_coupled_against_collocation_five_modes(gamma, ratio, pitch, delta):
    # five modes (the count is verified: the collocation finds all eigenvalues at once)
    _assert_rel(coupled_flap_lag(gamma, ratio, pitch, 5, delta), _cheb_flap_lag(gamma, ratio, pitch, 5, delta), 1e-8)


# -- Hamza-Cherif & Houmat, ICAS 2004, Table 2 ----------------------------------------------------------------

def test_hamza_cherif_flap_row():
    # EI_lag = EI_flap, theta = 0: the union of the chordwise and flapwise families; the chordwise lambda_1 is
    # the lowest, the flapwise lambda_1 the second (chordwise lambda_2 > 22 at these mu)
    for mu, ref in zip(HAMZA_CHERIF_TABLE2["mu"], HAMZA_CHERIF_TABLE2["flap"], strict=True):
        lam = coupled_flap_lag(mu, 1.0, 0.0, 2)
        assert abs(lam[1] - ref) <= 1e-4, (mu, lam[1], ref)


def test_hamza_cherif_chord_row_is_extensible():
    """The chord row is reproduced by the extensible (Coriolis-coupled) model at slenderness 70, printed truncated.

    The inextensible chordwise lambda_1 lies 2.3e-3 (mu = 2) to 7.9e-2 (mu = 10) above the row; the extensible one
    0 to 1e-4 above it (the table's digits are truncated, as its flap entry 7.3603 for 7.36037 is).
    """
    alpha = HAMZA_CHERIF_TABLE2["slenderness"]
    for mu, ref in zip(HAMZA_CHERIF_TABLE2["mu"], HAMZA_CHERIF_TABLE2["chord"], strict=True):
        ext = extensible_chordwise(mu, alpha)[0]
        assert 0.0 <= ext - ref < 1e-4, (mu, ext, ref)
        inext = rotating_cantilever(mu, count=1, chordwise=True)[0]
        assert inext - ref > 2e-3, (mu, inext, ref)


def test_extensible_tends_to_inextensible():
    # the Coriolis coupling to the stretch lowers lambda by O(1 / alpha^2): doubling alpha quarters the gap
    gamma = 6.0
    inext = rotating_cantilever(gamma, count=2, chordwise=True)
    gaps = [np.array(inext) - np.array(extensible_chordwise(gamma, a, 2)) for a in (400.0, 800.0)]
    assert np.all(gaps[0] > 0.0)
    np.testing.assert_allclose(gaps[0] / gaps[1], 4.0, rtol=1e-2)
    assert extensible_chordwise(0.0, 70.0, 2) == pytest.approx([1.8751040687 ** 2, 4.6940911330 ** 2], rel=1e-9)


# -- torsion --------------------------------------------------------------------------------------------------

BLADE = dict(length=2.0, GJ=35.0, j_c=0.004, j_n=0.09)    # a flat section: j_n > j_c


def _rotational_potential(psi, j_c, j_n, omega):
    """-1/2 w.J.w for w = Omega a3 (= Omega b3 at zero precone), J built from the section frame of the conventions."""
    b1, b2, b3 = np.eye(3)
    c = math.cos(psi) * b2 + math.sin(psi) * b3
    n = -math.sin(psi) * b2 + math.cos(psi) * b3
    J = j_c * np.outer(c, c) + j_n * np.outer(n, n) + (j_c + j_n) * np.outer(b1, b1)
    w = omega * b3
    return -0.5 * w @ J @ w


@pytest.mark.parametrize("pitch", [0.0, 20.0, 45.0, 60.0, 90.0])
def test_propeller_moment_and_stiffness_from_the_energy(pitch):
    j_c, j_n, omega, h = BLADE["j_c"], BLADE["j_n"], 7.0, 1e-4
    th = math.radians(pitch)
    V = [_rotational_potential(th + s * h, j_c, j_n, omega) for s in (-1, 0, 1)]
    scale = omega ** 2 * (j_n - j_c)
    assert -(V[2] - V[0]) / (2 * h) == pytest.approx(propeller_moment(j_c, j_n, omega, pitch), abs=1e-7 * scale)
    assert (V[2] - 2 * V[1] + V[0]) / h ** 2 == pytest.approx(propeller_stiffness(j_c, j_n, omega, pitch),
                                                              abs=1e-5 * scale)


def _shoot_torsion(length, GJ, j_c, j_n, omega, pitch, count):
    """omega_k from GJ phi'' + (w^2 j_p - k) phi = 0, phi(0) = 0, phi'(0) = 1, zeros of phi'(L) in w^2."""
    jp, k = j_c + j_n, propeller_stiffness(j_c, j_n, omega, pitch)

    def end_slope(w2):
        sol = solve_ivp(lambda x, y: [y[1], -(w2 * jp - k) / GJ * y[0]], (0.0, length), [0.0, 1.0],
                        method="DOP853", rtol=1e-12, atol=1e-12)
        return sol.y[1, -1]

    unit = GJ / jp * (math.pi / (2.0 * length)) ** 2        # the w^2 roots are >= 8 unit apart
    grid = np.arange(1e-6, ((2 * count + 1) ** 2 + 2.0) * unit + 2.0 * abs(k) / jp, unit)
    vals = [end_slope(v) for v in grid]
    roots = [brentq(end_slope, a, b, xtol=1e-13, rtol=1e-14)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True) if fa * fb < 0.0]
    return [math.sqrt(r) for r in roots[:count]]


@pytest.mark.parametrize("pitch", [0.0, 30.0, 45.0, 70.0, 90.0])
def test_torsion_frequencies_against_shooting(pitch):
    omega = 8.0
    closed = torsion_frequencies(**BLADE, spin_rate=omega, pitch_deg=pitch, count=3)
    _assert_rel(closed, _shoot_torsion(*BLADE.values(), omega, pitch, 3), 1e-9)
    rest = torsion_frequencies(**BLADE, spin_rate=0.0, pitch_deg=pitch, count=3)
    # stiffened below 45 deg, softened above (j_n > j_c), unchanged at 45 deg
    shift = closed[0] - rest[0]
    assert shift > 0.0 if pitch < 45.0 else (shift < 0.0 if pitch > 45.0 else abs(shift) < 1e-12)


def test_thin_plate_zero_pitch_adds_the_spin_rate_squared():
    # j_c = 0, theta = 0: omega^2 = omega_0^2 + Omega^2, the classical propeller-moment result
    w = torsion_frequencies(1.0, 2.0, 0.0, 0.5, 3.0, 0.0, 2)
    w0 = torsion_frequencies(1.0, 2.0, 0.0, 0.5, 0.0, 0.0, 2)
    _assert_rel(np.square(w), np.square(w0) + 9.0, 1e-14)


@pytest.mark.parametrize("pitch,j_c,j_n", [(20.0, 0.004, 0.09), (60.0, 0.004, 0.09), (45.0, 0.004, 0.09),
                                           (30.0, 0.09, 0.004), (-25.0, 0.004, 0.09)])
def test_static_twist_against_solve_bvp(pitch, j_c, j_n):
    L, GJ, omega = BLADE["length"], BLADE["GJ"], 15.0          # at 60 deg: a L = 1.05 < pi/2
    k, m0 = propeller_stiffness(j_c, j_n, omega, pitch), propeller_moment(j_c, j_n, omega, pitch)
    x = np.linspace(0.0, L, 41)
    sol = solve_bvp(lambda s, y: np.vstack([y[1], (k * y[0] - m0) / GJ]),
                    lambda ya, yb: np.array([ya[0], yb[1]]), x, np.zeros((2, x.size)), tol=1e-8,
                    max_nodes=100000)
    assert sol.success
    phi = static_twist(x, L, GJ, j_c, j_n, omega, pitch)
    np.testing.assert_allclose(phi, sol.sol(x)[0], rtol=1e-7, atol=1e-9 * np.max(np.abs(phi)))
    # the moment turns a flat section (j_n > j_c) toward zero pitch; the twist grows toward the tip
    assert np.sign(phi[-1]) == -np.sign(pitch) * np.sign(j_n - j_c)
    assert np.all(np.diff(np.abs(phi)) > 0.0)


def test_invalid_input():
    with pytest.raises(ValueError):
        coupled_flap_lag(1.0, -5.0, 0.0)
    with pytest.raises(ValueError):
        coupled_flap_lag(1.0, 5.0, 0.0, delta=-1.0)
    with pytest.raises(ValueError):
        torsion_frequencies(1.0, 1.0, 0.0, 1.0, 10.0, 90.0)     # omega_1^2 = 2.47 - 100 < 0: divergence
    with pytest.raises(ValueError):
        static_twist(0.5, 1.0, 1.0, 0.0, 1.0, 10.0, 80.0)
    with pytest.raises(ValueError):
        extensible_chordwise(1.0, 0.0)
