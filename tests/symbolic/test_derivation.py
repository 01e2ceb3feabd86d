"""The symbolic core: derivation against the hand form, and physics that needs no time integration."""
import numpy as np
import pytest
import sympy as sp

from generator.symbolic import check
from generator.symbolic.derive import derive
from generator.symbolic.hand import MISPRINTS, hand_equations
from generator import api
from generator.model.modal import ModalEvaluator, quadrature_error
from generator.model.modes import clamped_free_beta
from generator.runtime.params import parameter_values
from generator.model.scene import Counts, builtin, with_counts
from generator.names import PAPER_METHODS as METHODS

EXACT = [(1, 1, 1, 1), (2, 2, 2, 2), (2, 3, 3, 2), (2, 2, 3, 2)]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("counts", EXACT)
def test_symbolic_equals_hand_form_exactly(method, counts):
    """Eqs. 27-28 (corrected) and the derivation from T and V are the same polynomials."""
    r = check.compare_exact(method, counts)
    assert r.ok, r.detail


@pytest.mark.parametrize("method", METHODS)
def test_symbolic_equals_hand_form_numerically_n5(method):
    r = check.compare_numeric(method, (5, 5, 5, 5))
    assert r.ok, r.detail


@pytest.mark.slow
def test_symbolic_equals_hand_form_numerically_n10():
    r = check.compare_numeric("mixed", (10, 10, 10, 10), trials=1)
    assert r.ok, r.detail


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("counts", [(1, 1, 1, 1), (2, 2, 2, 2)])
def test_lagranges_method_gives_the_same_equations(method, counts):
    """sympy.physics.mechanics.LagrangesMethod on the same T and V: an independent third route."""
    r = check.compare_lagranges_method(method, counts)
    assert r.ok, r.detail


@pytest.mark.parametrize("misprint", MISPRINTS)
def test_each_printed_misprint_is_detected(misprint):
    """Putting any misprint of docs/errata.md back makes the hand form disagree with the derivation."""
    counts = (2, 3, 4, 3)  # mu1 != mu2 and nu1 > mu1 so that every misprinted limit and index shows
    derived = derive("mixed", counts).substituted_f()
    printed = hand_equations("mixed", counts, printed=(misprint,))
    assert any(sp.expand(a - b) != 0 for a, b in zip(derived, printed, strict=True))


def test_mass_matrix_is_constant_symmetric_block_diagonal():
    s = derive("mixed", (3, 4, 3, 4))
    assert s.M == s.M.T
    assert all(s.M[i, j] == 0 for i in range(3) for j in range(3, 7))


@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
@pytest.mark.parametrize("method", METHODS)
def test_mass_matrix_is_positive_definite(scene_name, method):
    scene = builtin(scene_name)
    k = api.kernel(method, scene.counts.as_tuple(), backend="numpy")
    par = parameter_values(k.meta, scene)
    names = [n for n, _ in k.meta["parameters"]]
    M = np.array([[0.0 if spec is None else par[names.index(_name_of(spec, k.meta))] for spec in row] for row in k.meta["mass"]])
    assert np.allclose(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0


def _name_of(spec, meta):
    return next(n for n, s in meta["parameters"] if s == spec)


@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
@pytest.mark.parametrize("method", METHODS)
def test_no_rotation_no_forcing_at_rest(scene_name, method):
    """omega = 0 and v = 0 leave the undeformed beam at rest: the right-hand side vanishes."""
    scene = builtin(scene_name)
    k = api.kernel(method, scene.counts.as_tuple(), backend="numpy")
    par = parameter_values(k.meta, scene)
    assert np.all(k.rhs(np.zeros(k.states), np.zeros(6), par) == 0.0)


def _frequencies_at_rest(scene, method):
    k = api.kernel(method, scene.counts.as_tuple(), backend="numpy")
    par = parameter_values(k.meta, scene)
    n = k.states // 2
    J = k.jac(np.zeros(k.states), np.zeros(6), par).reshape(2 * n, 2 * n)
    stiffness = -J[n:, :n]  # d(qdd)/dq = -M^-1 K at rest
    return np.sort(np.sqrt(np.linalg.eigvals(stiffness).real))


@pytest.mark.parametrize("method", METHODS)
def test_cantilever_bending_frequencies_at_rest_are_analytic(method):
    scene = builtin("cantilever")
    b = scene.beam
    mu1, mu2 = scene.counts.mu1, scene.counts.mu2
    bending = [clamped_free_beta(i) ** 2 * np.sqrt(b.E * b.I / (b.rho * b.L**4)) for i in range(1, mu2 + 1)]
    axial = [(2 * i - 1) * np.pi / (2 * b.L) * np.sqrt(b.E * b.A / b.rho) for i in range(1, mu1 + 1)]
    expected = np.sort(bending + axial)
    assert np.allclose(_frequencies_at_rest(scene, method), expected, rtol=1e-8, atol=0)


@pytest.mark.parametrize("method", METHODS)
def test_simply_supported_bending_frequencies_at_rest_are_analytic(method):
    scene = builtin("simply-supported")
    b = scene.beam
    mu1, mu2 = scene.counts.mu1, scene.counts.mu2
    bending = [(i * np.pi / b.L) ** 2 * np.sqrt(b.E * b.I / b.rho) for i in range(1, mu2 + 1)]
    axial = [i * np.pi / b.L * np.sqrt(b.E * b.A / b.rho) for i in range(1, mu1 + 1)]
    assert np.allclose(_frequencies_at_rest(scene, method), np.sort(bending + axial), rtol=1e-8, atol=0)


def test_first_bending_frequencies_quoted_in_the_notes():
    """physics.md: about 3.80 rad/s (cantilever, L = 10 m) and 2.66 rad/s (simply supported, L = 20 m)."""
    b = builtin("cantilever").beam
    assert clamped_free_beta(1) ** 2 * np.sqrt(b.E * b.I / (b.rho * 10.0**4)) == pytest.approx(3.80, abs=0.01)
    assert (np.pi / 20.0) ** 2 * np.sqrt(b.E * b.I / b.rho) == pytest.approx(2.66, abs=0.01)


# ------------------------------------------------------------------------------- modal integrals
def _pp_scene(n=6):
    return with_counts(builtin("simply-supported"), Counts(n, n, n + 1, n))


def test_modal_integrals_match_closed_forms_for_sines():
    """Pinned-pinned and fixed-fixed sines: R, S, m and the quartic D2222 have closed forms."""
    scene = _pp_scene()
    b = scene.beam
    ev = ModalEvaluator(scene)
    L, rho = b.L, b.rho
    for i in range(1, 7):
        k = i * np.pi / L
        assert ev.integral(("rho", 0, (("phi2", 0, i),))) == pytest.approx(rho * (1 - np.cos(i * np.pi)) / k, rel=1e-13, abs=1e-13)
        assert ev.integral(("rho", 1, (("phi2", 0, i),))) == pytest.approx(rho * L**2 * (-1) ** (i + 1) / (i * np.pi), rel=1e-13)
        for j in range(1, 7):
            mij = ev.integral(("rho", 0, (("phi2", 0, i), ("phi2", 0, j))))
            assert mij == pytest.approx(rho * L / 2 * (i == j), abs=1e-13 * rho * L)
        # int EA (phi_i')^4 = EA k^4 * 3L/8
        assert ev.integral(("EA", 0, (("phi2", 1, i),) * 4)) == pytest.approx(b.E * b.A * k**4 * 3 * L / 8, rel=1e-12)
        # HDV geometric stiffness int rho x H_ii = int rho (L^2 - x^2)/2 (phi_i')^2 dx; with cos^2 = (1 + cos 2kx)/2
        # and int_0^L x^2 cos(2kx) dx = L/(2k^2) (sin 2kL = 0): rho k^2 (L^3/6 - L/(8k^2)).
        kg = ev.integral(("rho", 1, (("H2", 0, (i, i)),)))
        closed = rho * k**2 * (L**3 / 6 - L / (8 * k**2))
        assert kg == pytest.approx(closed, rel=1e-12)


def test_cantilever_modes_normalised_and_curvature_integral():
    scene = builtin("cantilever")
    ev = ModalEvaluator(scene)
    b = scene.beam
    for i in range(1, 8):
        beta = clamped_free_beta(i) / b.L
        assert ev.integral(("rho", 0, (("phi2", 0, i), ("phi2", 0, i)))) == pytest.approx(b.rho * b.L, rel=1e-12)
        assert ev.integral(("EI", 0, (("phi2", 2, i), ("phi2", 2, i)))) == pytest.approx(b.E * b.I * beta**4 * b.L, rel=1e-10)


@pytest.mark.parametrize("n", [5, 20])
def test_gauss_legendre_rule_is_correctly_rounded(n):
    """The rule behind every printed integral: each node a root of P_n and each weight 2/((1-x^2) P_n'(x)^2),
    found here by mpmath's own root finder and differentiation at 40 digits, to within half an ulp."""
    import mpmath

    from generator.model.modal import _gauss

    t, w = _gauss(n)
    with mpmath.workdps(40):
        for ti, wi in zip(t, w, strict=True):
            x = mpmath.findroot(lambda v: mpmath.legendre(n, v), mpmath.mpf(ti))
            exact_w = 2 / ((1 - x * x) * mpmath.diff(lambda v: mpmath.legendre(n, v), x) ** 2)
            assert abs(mpmath.mpf(ti) - x) <= 0.5 * np.spacing(abs(float(x)))
            assert abs(mpmath.mpf(wi) - exact_w) <= 0.5 * np.spacing(float(exact_w))


@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
def test_quadrature_converged_for_every_kernel_integral(scene_name):
    """The shown accuracy check: halving every panel changes no integral by more than 1e-12 (relative)."""
    scene = builtin(scene_name)
    keys = set()
    for method in METHODS:
        meta = api.kernel(method, scene.counts.as_tuple(), backend="numpy").meta
        for _, spec in meta["parameters"]:
            if spec[0] == "integral":
                keys.add((spec[1], spec[2], tuple((f, d, tuple(i) if isinstance(i, list) else i) for f, d, i in spec[3])))
    assert quadrature_error(sorted(keys, key=repr), scene) < 1e-12
