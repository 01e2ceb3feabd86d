"""A quick subset of the stress cases of ``python -m generator stress`` (docs/stress.md), as facts.

Kernels used: the general mixed 5,5,5,5 and 5,5,6,5 kernels that generated/ holds, and three small tables-form
kernels (5,5,5,5), (5,10,5,10), (5,15,5,15) that the many-modes ladder generates (about 2 s each).
"""
from __future__ import annotations

import dataclasses
import re
from itertools import pairwise

import numpy as np
import pytest

from generator.studies import stress
from generator.model.motion import Motion


@pytest.fixture(scope="module", autouse=True)
def _cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("BEAMGEN_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def scene():
    return stress._scene()


@pytest.fixture(scope="module")
def kernel(scene):
    return stress._kernel(scene, (5, 5, 5, 5))


def test_twenty_clamped_free_modes_stay_orthonormal_and_well_conditioned(scene):
    """The stable form of the cantilever modes (no cosh - cos cancellation) keeps mode 20 exact."""
    q = stress.mode_quality(scene, (5, 20, 5, 20))
    assert q["ortho_phi2"] < 1e-10 and q["ortho_phi1"] < 1e-10
    assert q["boundary"] < 1e-10  # phi(0), phi'(0), phi''(L), phi'''(L), scaled by beta^k
    cond, warning = stress.conditions(scene, (5, 20, 5, 20))
    # psi2 = phi2'' are orthogonal too (clamped-free modes are self-adjoint eigenfunctions), psi1 = phi1'
    assert cond["GB"] < 1 + 1e-8 and cond["GS"] < 1 + 1e-8 and warning == ""


@pytest.mark.slow
def test_spin_up_converges_with_the_bending_mode_count(scene, kernel):
    """mu2 = nu2 = 5 -> 10 -> 15 at mu1 = nu1 = 5: the change of the tip deflection over the 30 s spin-up must
    shrink (measured 3.4e-5 m, then 2.3e-6 m), every run finite, M, K^S, K^B as well conditioned as at n = 10."""
    rungs = stress.spin_up_ladder(scene, stress.MODES_LADDER_QUICK)
    assert [r.failure for r in rungs] == ["", "", ""]
    assert all(r.run.ok and np.isfinite(r.run.y).all() for r in rungs)
    first, second = rungs[1].diff, rungs[2].diff
    assert second < first / 4, (first, second)
    # the differences stand far above the integration error at rtol 1e-8 (about 4e-11 m, tolerance sweep)
    assert second > 1e3 * 4e-11
    for r in rungs:
        assert r.cond["M"] == pytest.approx(2.0, rel=1e-9)
        assert r.cond["GS"] < 1 + 1e-8 and r.cond["GB"] < 1 + 1e-8 and r.warning == ""
    # tables form (generated here) and unrolled form (generated/) are the same equations
    unrolled = stress.run_case(kernel, scene, 30.0, 0.01, rtol=stress.MODES_RTOL, atol=stress.MODES_ATOL)
    assert np.abs(unrolled.table[:, 2] - rungs[0].run.table[:, 2]).max() < 1e-9


def test_kernel_build_guard_stops_a_build_that_overruns():
    """The hang guard of the many-modes case: a child that is not done within its wall limit is killed and
    reported, not waited for (0.05 s is less than the interpreter needs to start)."""
    build_s, message = stress.build_kernel_guarded((5, 5, 5, 5), "tables", wall_s=0.05)
    assert build_s is None and message.startswith("too slow")


def test_mass_matrix_condition_is_the_ratio_of_the_mode_norms(scene, kernel):
    """M = rho diag(L/2 I (rod modes), L I (bending modes)) for orthogonal modes: cond(M) = 2 exactly."""
    cond, _ = stress.conditions(scene, (5, 5, 5, 5), kernel.meta)
    assert cond["M"] == pytest.approx(2.0, rel=1e-9)


def test_fast_spin_up_is_never_a_silent_success(scene, kernel):
    """Ts = 1 s (omega_dot up to 12 rad/s^2: a quasi-static tip deflection of 9.4 m, about L, docs/stress.md)
    leaves the model's range while the hub still accelerates. The run must end as diverged, within the step
    cap, naming the output time at which |u2| passed L (measured: 0.72 s), and keep the rows before that time,
    all finite and within L; never an 'ok' result."""
    harsh = dataclasses.replace(scene, motion=Motion("spin-up", 6.0, 1.0))
    run = stress.run_case(kernel, harsh, 30.0, 0.01, max_steps=200_000)
    assert not run.ok
    said = re.fullmatch(r"DIVERGED: \|u2\| > L from t = (\S+) s", run.message)
    assert said, run.message
    t_diverged = float(said.group(1))
    assert 0.2 < t_diverged < 1.0  # during the spin-up, after its resolved start
    assert run.t[-1] == pytest.approx(t_diverged - 0.01)  # every row up to the output time before it
    assert np.isfinite(run.table).all() and np.abs(run.table[:, 2]).max() <= scene.beam.L
    # the first 0.2 s (omega still small) are resolved and finite
    early = run.t <= 0.2
    assert early.sum() == 21 and np.isfinite(run.y[early]).all()


def test_fast_omega_within_von_karman_range(scene, kernel):
    """Omega_s = 20 rad/s over Ts = 15 s: centrifugal stiffening keeps the slope moderate (< 0.3 rad)."""
    s = dataclasses.replace(scene, motion=Motion("spin-up", 20.0, 15.0))
    run = stress.run_case(kernel, s, 30.0, 0.01)
    assert run.ok and np.isfinite(run.y).all()
    assert stress._slope_max(s, (5, 5, 5, 5), run.y) < stress.VON_KARMAN_SLOPE


def test_native_tolerance_sweep_converges_monotonically(scene, kernel):
    ref = stress.run_case(kernel, scene, 5.0, 0.01, "native", 1e-12, 1e-15).table[:, 2]
    errs = []
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7):
        run = stress.run_case(kernel, scene, 5.0, 0.01, "native", rtol, rtol * 1e-3)
        assert run.ok
        errs.append(np.abs(run.table[:, 2] - ref).max())
    assert all(b < a for a, b in pairwise(errs)), errs
    assert errs[-1] < 1e-3 * errs[0]  # three decades of rtol buy (at least) three decades of error
    assert all(e < rtol * np.abs(ref).max() for e, rtol in zip(errs, (1e-4, 1e-5, 1e-6, 1e-7), strict=True))


@pytest.mark.parametrize("integrator", ["native", "rodas"])
def test_jacobi_integral_drift_shrinks_with_the_tolerance(scene, kernel, integrator):
    """At constant omega the Jacobi integral h = T2 - T0 + V is conserved (y0 = 0 is not an equilibrium). Neither
    compiled loop (Radau IIA, Rodas5P) conserves it by construction, so its drift measures their accuracy."""
    s = dataclasses.replace(scene, motion=Motion("constant", 6.0, 15.0))
    drift = []
    for rtol in (1e-4, 1e-7):
        h = stress.run_case(kernel, s, 2.0, 0.1, integrator, rtol, rtol * 1e-3, energy=True).table[:, 5]
        drift.append(np.abs(h - h[0]).max() / abs(h[0]))
    assert drift[1] < 1e-2 * drift[0] and drift[1] < 1e-10


def test_long_run_about_the_steady_state_conserves_the_jacobi_integral(scene, kernel):
    """A single-mode vibration about the stretched state at constant omega: 100 s, native and scipy Radau.

    The drift is far below the tolerance and falls with it. Both are Radau IIA; the native loop's PI step-size
    controller (generator/runtime/c/beamgen_radau5.h) takes its steps more evenly than scipy's, and drifts no more
    (measured 8.9e-11 against 6.2e-10 at rtol 1e-4)."""
    s = dataclasses.replace(scene, motion=Motion("constant", stress.STEADY_OMEGA, 15.0))
    y0 = stress.steady_start(s, (5, 5, 5, 5))
    assert abs(y0[5] - stress.STEADY_BUMP) < 1e-15 and np.all(y0[:5] > -1e-3)  # q2_1 bump, axial stretched
    drift = {}
    for integrator, rtol in (("native", 1e-4), ("native", 1e-5), ("radau", 1e-4)):
        run = stress.run_case(kernel, s, 100.0, 0.1, integrator, rtol, rtol * 1e-3, energy=True, y0=y0)
        assert run.ok, run.message
        h = run.table[:, 5]
        drift[integrator, rtol] = np.abs(h - h[0]).max() / abs(h[0])
    assert drift["native", 1e-5] < 0.2 * drift["native", 1e-4] < 1e-8
    assert drift["radau", 1e-4] < 1e-8 and drift["native", 1e-4] < 2.0 * drift["radau", 1e-4]


def test_monomial_strain_basis_is_detected_and_warned(scene, capsys):
    for nu1, warned in ((8, False), (12, True)):
        cond, warning = stress.conditions(dataclasses.replace(scene, strain_basis1="monomial"), (5, 5, nu1, 5))
        assert (cond["GS"] > 1e10) == warned and ("condition number" in warning) == warned
        legendre, _ = stress.conditions(dataclasses.replace(scene, strain_basis1="legendre"), (5, 5, nu1, 5))
        assert legendre["GS"] < 1 + 1e-8
    # nu1 = 14: K^S is not positive definite in floating point; reported as cond = inf, not raised
    cond, warning = stress.conditions(dataclasses.replace(scene, strain_basis1="monomial"), (5, 5, 14, 5))
    assert cond["GS"] == np.inf and "not positive definite" in warning


def test_monomial_and_legendre_bases_give_the_same_mixed_result(scene):
    """Same span (polynomials of degree < nu1), so Eqs. 23-24 give the same strains: results agree."""
    k = stress._kernel(scene, (5, 5, 6, 5))
    u2 = {b: stress.run_case(k, dataclasses.replace(scene, strain_basis1=b), 2.0, 0.01, "native", 1e-6, 1e-9)
          for b in ("monomial", "legendre")}
    assert u2["monomial"].ok and u2["legendre"].ok
    assert np.abs(u2["monomial"].table[:, 2] - u2["legendre"].table[:, 2]).max() < 1e-9
