"""Natural frequencies about the steady state against spin rate (generator/analysis/frequencies.py, docs/frequencies.md).

The kernels at the scenes' default counts come from generated/ (numpy backend: no compiler, no SymPy). Studies
over the mode count use the hand form (generator.model.hand_numpy.HandModel), which needs no code generation; a test
shows that it gives the kernel's frequencies to rounding. Kernels built here go to the session's private
cache (tests/conftest.py).
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import eigh

from generator import cli
from generator import api
from generator.analysis import frequencies as F
from generator.model.modes import clamped_free_beta
from generator.model.scene import Counts, builtin, with_counts

CANT, SS = builtin("cantilever"), builtin("simply-supported")


def kernel(scene, method, backend="numpy"):
    """Dynamics of the general kernel of the scene's counts, bound to the scene."""
    return F.kernel_dynamics(api.kernel_for_run(scene, method, backend=backend, specialize=False), scene)


def gamma_to_omega(scene, gamma):
    return gamma / F.scale_factor(scene)


# ------------------------------------------------------------------------------------------- at rest
def analytic_rest(scene):
    """Euler-Bernoulli bending and rod frequencies (rad/s) of the scene's supports, i = 1..5."""
    b = scene.beam
    i = np.arange(1, 6)
    if scene.supports == "cantilever":
        bending = np.array([clamped_free_beta(k) ** 2 for k in i]) * math.sqrt(b.E * b.I / (b.rho * b.L**4))
        axial = (2 * i - 1) * math.pi / (2 * b.L) * math.sqrt(b.E * b.A / b.rho)
    else:
        bending = (i * math.pi / b.L) ** 2 * math.sqrt(b.E * b.I / b.rho)
        axial = i * math.pi / b.L * math.sqrt(b.E * b.A / b.rho)
    return bending, axial


@pytest.mark.parametrize("method", ["mixed", "nnc", "hdv", "cl", "exact"])
@pytest.mark.parametrize("scene", [CANT, SS], ids=["cantilever", "simply-supported"])
def test_rest_frequencies_are_the_analytic_beam_and_rod_frequencies(scene, method):
    """At Omega = 0 the modes are the exact eigenfunctions: the Galerkin frequencies are exact (to quadrature)."""
    sp = F.spectrum(kernel(scene, method), F.steady_state(kernel(scene, method), 0.0))
    bending, axial = analytic_rest(scene)
    got_b = [w for w, k in zip(sp.frequencies, sp.kinds, strict=True) if k == "bending"]
    got_a = [w for w, k in zip(sp.frequencies, sp.kinds, strict=True) if k == "axial"]
    assert sp.state.kind == "straight" and not sp.unstable
    np.testing.assert_allclose(got_b, bending, rtol=1e-8)
    np.testing.assert_allclose(got_a, axial, rtol=1e-8)


@pytest.mark.parametrize("omega", [2.0, 6.0, 10.0])
def test_exact_frequencies_about_the_spinning_straight_state_differ_from_mixed_by_the_axial_strain(omega):
    """About the straight, stretched state of the spinning cantilever the exact and von Karman models differ only
    through terms of the relative order of the axial strain: lambda - 1 = a + b^2/2 - a b^2/2 + ..., and the
    curvature's 1/sqrt(1 - b^2) adds nothing to the linearised equations at b = 0 (docs/physics.md section 10).
    The root strain of the centrifugal tension is eps = rho Omega^2 L^2 / (2 EA) (2.1e-4 at 10 rad/s).
    Measured |f_exact / f_mixed - 1| over the first five bending modes: at most 0.7 eps (6 rad/s) to 1.4 eps
    (10 rad/s), largest for the first mode, whose stiffness is mostly centrifugal. Bound: 2 eps; and the
    models are not the same one (the first mode differs by more than eps / 100)."""
    b = CANT.beam
    eps = b.rho * omega**2 * b.L**2 / (2 * b.E * b.A)
    spectra = {}
    for method in ("mixed", "exact"):
        k = kernel(CANT, method, backend="c")
        spectra[method] = F.spectrum(k, F.steady_state(k, omega, b.L))
    bend = {m: np.array([w for w, kind in zip(s.frequencies, s.kinds, strict=True) if kind == "bending"][:5])
            for m, s in spectra.items()}
    assert all(s.state.kind == "straight" and not s.unstable for s in spectra.values())
    rel = np.abs(bend["exact"] / bend["mixed"] - 1)
    assert np.max(rel) < 2 * eps
    assert rel[0] > eps / 100


# ------------------------------------------------------------------------------------------- hand form
@pytest.mark.parametrize("scene,method,omega", [(CANT, "mixed", 6.0), (SS, "mixed", 3.0), (CANT, "hdv", 6.0)],
                         ids=["cantilever-mixed", "simply-supported-mixed-deflected", "cantilever-hdv"])
def test_hand_form_gives_the_kernel_frequencies(scene, method, omega):
    """The hand form (complex-step Jacobian) and the generated kernel agree to rounding, deflected state too."""
    a = F.spectrum(kernel(scene, method), F.steady_state(kernel(scene, method), omega, scene.beam.L))
    hd = F.hand_dynamics(scene, method, scene.counts.as_tuple())
    b = F.spectrum(hd, F.steady_state(hd, omega, scene.beam.L))
    assert a.state.kind == b.state.kind
    np.testing.assert_allclose(a.frequencies, b.frequencies, rtol=1e-10)


# ------------------------------------------------------------------------------------------- no axial coupling
@pytest.mark.parametrize("method", ["mixed", "nnc", "hdv"])
@pytest.mark.parametrize("gamma", [1.0, 5.0, 10.0])
def test_bending_block_obeys_flapwise_minus_gamma_squared(method, gamma):
    """Kernel: bending block of A at the straight state, Coriolis coupling to q1 dropped. Hand arrays: flapwise
    lambda from bending + centrifugal stiffness only. In-plane lambda^2 = lambda_flap^2 - gamma^2."""
    w = gamma_to_omega(CANT, gamma)
    dyn = kernel(CANT, method)
    lam_in = F.bending_block_frequencies(dyn, F.straight_state(dyn, w), w) * F.scale_factor(CANT)
    lam_flap, lam_in_hand = F.decoupled_bending(CANT, method, CANT.counts.as_tuple(), w)
    np.testing.assert_allclose(lam_in**2, lam_flap**2 - gamma**2, rtol=1e-9)
    np.testing.assert_allclose(lam_in, lam_in_hand, rtol=1e-9)


#: Classical flapwise lambda_1 of a uniform rotating cantilever, hub radius 0 (4-5 digits as published;
#: docs/frequencies.md says where they come from). Our hdv values converge to 3.681647 and 11.20239.
CLASSICAL_FLAP = {1.0: 3.6816, 10.0: 11.2023}


@pytest.mark.parametrize("method", ["mixed", "hdv"])
@pytest.mark.parametrize("gamma", sorted(CLASSICAL_FLAP))
def test_flapwise_frequency_matches_the_classical_value_with_ten_modes(method, gamma):
    """lambda_flap,1 with 10 modes within 1e-4 of the classical value (measured: hdv 1.4e-5, mixed 8.7e-5 at
    gamma = 10, where the mixed membrane force carries the axial stretch, O(rho Omega^2 L^2 / EA) = 4e-4)."""
    scene = with_counts(CANT, Counts(10, 10, 10, 10))
    lam, _ = F.decoupled_bending(scene, method, (10, 10, 10, 10), gamma_to_omega(CANT, gamma))
    assert lam[0] == pytest.approx(CLASSICAL_FLAP[gamma], rel=1e-4)


# ------------------------------------------------------------------------------------------- convergence
def test_bending_frequencies_converge_with_the_mode_count():
    """Full coupled model (mixed, hand form) at gamma = 10: the first two bending frequencies change less and
    less from n to n + 2 modes, and by under 2e-4 (relative) from 7 to 9 (measured: lambda_1 = 5.07448, 5.05233,
    5.04960, 5.04916; lambda_2 = 32.16644, 32.12227, 32.11939, 32.11925 for n = 3, 5, 7, 9)."""
    w = gamma_to_omega(CANT, 10.0)
    first_two = []
    for n in (3, 5, 7, 9):
        c = (n, n, n, n)
        dyn = F.hand_dynamics(with_counts(CANT, Counts(*c)), "mixed", c)
        first_two.append(F.bending(F.spectrum(dyn, F.steady_state(dyn, w)))[:2])
    change = np.abs(np.diff(first_two, axis=0)) / np.array(first_two[1:])
    assert np.all(np.diff(change, axis=0) < 0), change
    assert change[-1].max() < 2e-4, change


def test_mixed_and_hdv_agree_for_the_cantilever():
    """The cantilever's centrifugal stiffening: mixed (steady membrane force) vs hdv (K^G), Omega in 0..10.
    The first two bending frequencies agree within 1e-3 (measured on a 0.1 rad/s grid: at most 2.7e-4 for the
    first, at Omega = 7.6, and 2.1e-4 for the second, at Omega = 10)."""
    omegas = np.linspace(0.0, 10.0, 11)
    m = [F.bending(s)[:2] for s in F.spectra(kernel(CANT, "mixed"), omegas)]
    h = [F.bending(s)[:2] for s in F.spectra(kernel(CANT, "hdv"), omegas)]
    np.testing.assert_allclose(m, h, rtol=1e-3)


# ------------------------------------------------------------------------------------------- stability
def inextensible_critical_speed(n: int = 5) -> float:
    """Omega_crit of the pinned-pinned beam, axially restrained, from the inextensible membrane force.

    N' = -rho Omega^2 x with zero mean (both ends fixed: int N dx = EA [u1] = 0), so N = rho Omega^2 (L^2/6 - x^2/2).
    The straight state loses stability where K22 + Omega^2 (G - m22) is singular, G_ij = int (N/Omega^2) phi_i' phi_j'.
    Galerkin with sin(i pi x/L), by quadrature: independent of the kernel and of the axial modes.
    """
    b = SS.beam
    L = b.L
    k = np.arange(1, n + 1) * math.pi / L
    K = np.diag(b.E * b.I * k**4 * L / 2)
    m = np.eye(n) * b.rho * L / 2
    G = np.array([[quad(lambda x, ki=ki, kj=kj: b.rho * (L * L / 6 - x * x / 2) * ki * kj * math.cos(ki * x) * math.cos(kj * x), 0, L,
                        limit=200)[0] for kj in k] for ki in k])
    return float(1 / math.sqrt(eigh(m - G, K, eigvals_only=True)[-1]))


def test_simply_supported_critical_speed():
    """Bisection on the straight state: cl (no membrane stiffness) loses stability exactly at the first bending
    frequency at rest; mixed and nnc earlier, since the axially restrained outer part is in compression.
    Mixed matches the inextensible membrane-force prediction (measured 2.182237 vs 2.181994 rad/s, 1.1e-4: the
    axial stretch makes the difference). nnc gives the same speed: at the straight state its membrane force
    EA u1' lies in the mixed strain basis (constant + phi1'), so the two stiffnesses coincide."""
    w1 = analytic_rest(SS)[0][0]
    crit = {m: F.critical_speed(kernel(SS, m)) for m in ("cl", "mixed", "nnc", "hdv")}
    assert crit["cl"] == pytest.approx(w1, rel=1e-8)
    assert crit["mixed"] == pytest.approx(inextensible_critical_speed(), rel=1e-3)
    assert crit["nnc"] == pytest.approx(crit["mixed"], rel=1e-10)
    assert crit["mixed"] < 0.9 * w1
    assert crit["hdv"] is None  # K^G assumes a free outer end: tension everywhere, stable up to 20 rad/s
    dyn = kernel(SS, "mixed")
    below, above = F.steady_state(dyn, 0.99 * crit["mixed"]), F.steady_state(dyn, 1.01 * crit["mixed"], SS.beam.L)
    assert below.kind == "straight" and F.bending(F.spectrum(dyn, below))[0] < 0.2 * w1
    assert F.unstable_directions(dyn, F.straight_state(dyn, 1.01 * crit["mixed"]), 1.01 * crit["mixed"])
    assert above.kind == "deflected" and not F.spectrum(dyn, above).unstable


def test_deflected_state_is_symmetric_and_stable_at_the_paper_speed():
    """At 6 rad/s (docs/physics.md §8) the mixed beam rests deflected; the mirror state q2 -> -q2 is one too."""
    dyn = kernel(SS, "mixed")
    st = F.steady_state(dyn, 6.0, SS.beam.L)
    assert st.kind == "deflected" and st.residual < 1e-9
    assert st.mirror is not None
    np.testing.assert_allclose(st.mirror[: dyn.mu1], st.q[: dyn.mu1], atol=1e-12)
    np.testing.assert_allclose(st.mirror[dyn.mu1:], -st.q[dyn.mu1:], atol=1e-12)
    assert not F.spectrum(dyn, st).unstable


def test_cl_has_no_steady_state_above_its_critical_speed():
    """cl in the cantilever scene: unstable above the first bending frequency at rest, no deflected state."""
    st = F.steady_state(kernel(CANT, "cl"), 6.0, CANT.beam.L)
    assert st.kind == "straight-unstable"
    assert F.spectrum(kernel(CANT, "cl"), st).unstable


def test_constant_spin_runs_confirm_the_critical_speed():
    """Integration at constant spin from the straight state plus 1e-6 m of the first bending mode.
    Below Omega_crit the deflection stays at its start size; above, it grows at the straight state's real
    eigenvalue (measured 1.34288 vs 1.34336 1/s) and saturates near sqrt(2) times the deflected steady state
    (measured 1.417: the single-mode Duffing orbit from the saddle turns at sqrt(2) x the well)."""
    dyn = kernel(SS, "mixed", backend="c")  # native Radau; falls back to numpy (slower) without a compiler
    crit = F.critical_speed(dyn)
    low = F.constant_spin_run(dyn, 0.9 * crit, t_end=20.0)
    assert low.u2_max < 1.5 * low.u2_initial
    w = 1.1 * crit
    high = F.constant_spin_run(dyn, w, t_end=20.0)
    sigma = F.unstable_directions(dyn, F.straight_state(dyn, w), w)[0][0]
    assert high.growth_rate == pytest.approx(sigma, rel=1e-2)
    u_star = abs(dyn.out(dyn.full_state(F.steady_state(dyn, w, SS.beam.L).q), F.spin_inputs(w))[1])
    assert high.u2_max / u_star == pytest.approx(math.sqrt(2), rel=0.05)


def test_paper_spin_up_run_oscillates_about_the_deflected_state():
    """simulate's spin-up run of the paper (mixed, simply-supported) after T_s: u2 oscillates about the deflected
    steady state at 6 rad/s (measured mean -0.10088 m vs |u2*| = 0.10132 m) at its first frequency (measured
    FFT peak 10.46 vs 10.54 rad/s; the 15 s window resolves 2 pi/15 = 0.42 rad/s)."""
    from generator.api import simulate

    dyn = kernel(SS, "mixed", backend="c")
    st = F.steady_state(dyn, 6.0, SS.beam.L)
    u_star = dyn.out(dyn.full_state(st.q), F.spin_inputs(6.0))[1]
    r = simulate(SS, rtol=1e-8, atol=1e-11, kernel=dyn.kernel)
    assert r.ok
    late = r.table[:, 0] >= SS.motion.T_s
    u2 = r.table[late, 2]
    assert abs(u2.mean()) == pytest.approx(abs(u_star), rel=0.02)
    x = (u2 - u2.mean()) * np.hanning(len(u2))
    peak = (2 * np.pi * np.fft.rfftfreq(len(x), 0.01))[np.argmax(np.abs(np.fft.rfft(x)))]
    assert abs(peak - F.bending(F.spectrum(dyn, st))[0]) < 2 * np.pi / 15.0


# ------------------------------------------------------------------------------------------- command line
def test_command_writes_the_interface_json(tmp_path, capsys):
    out = tmp_path / "f.json"
    code = cli.main(["frequencies", "cantilever", "--omega", "0,6", "--count", "4", "--backend", "numpy",
                     "--json", str(out)])
    assert code == 0
    res = json.loads(out.read_text())
    s = F.scale_factor(CANT)
    assert res["omega"] == [0.0, 6.0]
    np.testing.assert_allclose(res["gamma"], np.array(res["omega"]) * s, rtol=1e-15)
    for w, lam in zip(res["frequencies"], res["lambda"], strict=True):
        assert len(w) == 4 and w == sorted(w)
        np.testing.assert_allclose(lam, np.array(w) * s, rtol=1e-15)
    assert "gamma" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["cantilever", "--omega", "1,x"], ["cantilever", "--omega", "-1"],
                                  ["cantilever", "--omega", "1", "--method", "fem"], ["cantilever"], []])
def test_command_rejects_bad_input_with_exit_2(argv, capsys):
    assert cli.main(["frequencies", *argv, "--backend", "numpy"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "\n" not in err
