"""A tip body (``[tip]``): a point mass with rotary inertia on the beam.

* The mode families of a cantilever carrying it (generator/model/modes.py: clamped-mass, fixed-mass-rod) meet its
  boundary conditions, and their frequencies are the roots of the analytic frequency equation
  (tests/oracles/beam_eigen.py).
* At rest, the model's frequencies with those modes are the analytic ones; with the uniform beam's modes, which
  do not meet the tip conditions, the error falls with the mode count (reported at 5, 10 and 20 modes).
* The mass enters every rho-weighted integral as m delta(x - x_t); the rotary inertia is a derivation feature
  that the symbolic check covers, exactly and through LagrangesMethod, and that a hand form without it fails.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from generator.analysis import frequencies as F
from generator.model.modal import ModalEvaluator
from generator.model.modes import family
from generator.model.scene import scene_from_dict
from oracles.beam_eigen import cantilever_tip_body

RHO, L = 1.2, 10.0
MU, J = 0.2, 0.01  # m_t = 2.4 kg, J_t = 12 kg m^2


def tip_scene(n: int, **modes):
    return scene_from_dict({"name": "tip", "tip": {"mass": MU * RHO * L, "inertia": J * RHO * L**3},
                            "modes": {"counts": [n, n, n, n], **modes},
                            "motion": {"profile": "constant", "Omega_s": 0.0}})


def bending_lambdas(scene, count=3):
    hd = F.hand_dynamics(scene, "mixed", scene.counts.as_tuple())
    spectrum = F.spectrum(hd, F.steady_state(hd, 0.0, scene.beam.L))
    bending = [f for f, k in zip(spectrum.frequencies, spectrum.kinds, strict=True) if k == "bending"]
    return np.array(bending[:count]) * F.scale_factor(scene)


@pytest.mark.parametrize("mu,j", [(0.2, 0.0), (0.2, 0.01), (1.0, 0.05), (0.0, 0.02)])
def test_clamped_mass_modes_meet_the_tip_conditions(mu, j):
    """phi'' = beta^4 j phi' and phi''' = -beta^4 mu phi at x = L (L = 1), to rounding, up to mode 40 (where a
    plain cosh/sinh form has lost every digit), and beta^2 are the roots of the frequency equation."""
    fam = family("clamped-mass", 1.0, (mu, j))
    for i in (1, 2, 5, 20, 40):
        b = fam.wavenumber(i)
        w = [float(fam(i, np.array([1.0]), k)[0]) for k in range(4)]
        assert abs(w[2] - j * b**4 * w[1]) < 1e-11 * b**2
        assert abs(w[3] + mu * b**4 * w[0]) < 1e-11 * b**3
        assert abs(float(fam(i, np.array([0.0]), 0)[0])) < 1e-13 and abs(float(fam(i, np.array([0.0]), 1)[0])) < 1e-12 * b
    ref = cantilever_tip_body(mu, j, 3)
    np.testing.assert_allclose([fam.wavenumber(i) ** 2 for i in (1, 2, 3)], ref, rtol=1e-12)


def test_fixed_mass_rod_modes_carry_the_tip_force():
    """sin(beta x) with beta L tan(beta L) = 1/mu: EA u'(L) = m_t omega^2 u(L) for each mode, so psi1 = phi1'
    does not vanish at the tip; mu = 0 gives the fixed-free rod."""
    for mu in (0.05, 0.2, 1.0):
        rod = family("fixed-mass-rod", 1.0, (mu, 0.0))
        for i in (1, 2, 7):
            b = rod.wavenumber(i)
            assert b * math.tan(b) == pytest.approx(1.0 / mu, rel=1e-10)
            assert abs(float(rod(i, np.array([1.0]), 1)[0])) > 1e-3 * b
    free = family("fixed-free-rod", 1.0)
    assert family("fixed-mass-rod", 1.0, (0.0, 0.0)).wavenumber(3) == free.wavenumber(3)


def test_rest_frequencies_with_the_tip_modes_are_the_analytic_ones():
    """The tip families are the eigenfunctions at rest: lambda1..3 to 1e-12 at every count."""
    ref = np.array(cantilever_tip_body(MU, J, 3))
    for n in (5, 10):
        np.testing.assert_allclose(bending_lambdas(tip_scene(n)), ref, rtol=1e-12)


def test_with_the_uniform_beams_modes_the_error_falls_with_the_mode_count():
    """The clamped-free modes have phi'' = 0 at the tip, where the rotary inertia needs a moment: the error falls
    slowly. Measured (lambda1, lambda2): 5 modes 2.6e-4, 3.9e-2; 10 modes 9.1e-5, 1.9e-2; 20 modes 3.8e-5,
    9.3e-3: a rate of about n^-1.3 for lambda1 and n^-1 for lambda2."""
    ref = np.array(cantilever_tip_body(MU, J, 3))
    errors = {n: np.abs(bending_lambdas(tip_scene(n, axial="fixed-free-rod", bending="clamped-free")) / ref - 1)
              for n in (5, 10, 20)}
    assert errors[5][0] < 5e-4 and errors[20][1] < 2e-2
    for k in (0, 1):
        assert errors[20][k] < errors[10][k] < errors[5][k]
        rate = math.log(errors[5][k] / errors[20][k]) / math.log(4.0)
        assert rate > 0.9, (k, rate)


def test_the_tip_mass_is_a_point_weight_in_the_mass_integrals():
    """int rho dx = rho L + m_t, int rho x dx = rho L^2/2 + m_t x_t, m11 gains m_t phi1_i(x_t) phi1_j(x_t); an
    interior body (x_t = L/2) leaves the mode families those of the supports."""
    scene = scene_from_dict({"name": "tip", "tip": {"mass": 2.4, "x": 5.0}})
    assert scene.axial_family == "fixed-free-rod" and scene.bending_family == "clamped-free"
    ev = ModalEvaluator(scene)
    assert ev.integral(("rho", 0, ())) == pytest.approx(RHO * L + 2.4, rel=1e-14)
    assert ev.integral(("rho", 1, ())) == pytest.approx(RHO * L**2 / 2 + 2.4 * 5.0, rel=1e-14)
    phi = family("fixed-free-rod", L)
    key = ("rho", 0, (("phi1", 0, 1), ("phi1", 0, 2)))
    bare = ModalEvaluator(scene_from_dict({"name": "bare"})).integral(key)
    assert ev.integral(key) - bare == pytest.approx(2.4 * phi(1, np.array([5.0]))[0] * phi(2, np.array([5.0]))[0],
                                                    rel=1e-12)


@pytest.mark.parametrize("method", ["mixed", "nnc", "hdv", "cl"])
def test_the_rotary_inertia_terms_pass_the_symbolic_checks(method):
    """derive(..., features={"tip_inertia"}) against the hand form with its -omega3_dot Jt2 term (exactly) and against
    LagrangesMethod on the same T and V; the hand form without the term differs."""
    import sympy as sp

    from generator.symbolic.check import compare_exact, compare_lagranges_method
    from generator.symbolic.derive import derive
    from generator.symbolic.hand import hand_equations

    assert compare_exact(method, (2, 2, 2, 2), rotary=True).ok
    assert compare_lagranges_method(method, (1, 1, 1, 1), rotary=True).ok
    system = derive(method, (2, 2, 2, 2), features={"tip_inertia"})
    plain = hand_equations(method, system.counts if method == "mixed" else (2, 2, 0, 0))
    assert any(sp.expand(a - b) != 0 for a, b in zip(system.substituted_f(), plain, strict=True))
