"""Compiled Radau IIA (order 5) time loop (generator/runtime/c/beamgen_radau5.h, called through
generator/runtime/integrators.py).

Three small test systems are written as C rhs/jac here, each in its own translation unit that includes the
integrators with its own prefix, and compiled into one shared library with a plain ``cc`` call.
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import json
import math
import os
import pathlib
import shutil
import subprocess
from itertools import pairwise

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from generator.contract import ArraySizes
from generator.model.motion import compile_program, constant_theta, spin_up_theta
from generator.paths import runtime_headers
from generator.runtime.build import headers_digest
from generator.runtime.integrators import NativeRadau

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler (cc)")

# --- test systems -----------------------------------------------------------------------------------------
# lin: two damped oscillators (w = 1 and a stiff w = 1000) and a stiff relaxation (k = 1e6), all forced by
#      u[0] = omega3 of the prescribed motion. y = [x1, v1, x2, v2, z], par = [w1, zeta1, w2, zeta2, k].
# vdp: Van der Pol, mu = 1000 in Hairer's time-scaled form y1'' = ((1 - y1^2) y1' - y1) / eps, eps = 1/mu^2.
# nan: harmonic oscillator plus a clock c' = 1; the rhs is NaN once c > par[0].
C_SYSTEMS = r"""
@@lin
void lin_rhs(const double *y, const double *u, const double *par, double *f)
{
    const double w1 = par[0], z1 = par[1], w2 = par[2], z2 = par[3], k = par[4], F = u[0];
    f[0] = y[1];
    f[1] = -2.0 * z1 * w1 * y[1] - w1 * w1 * y[0] + F;
    f[2] = y[3];
    f[3] = -2.0 * z2 * w2 * y[3] - w2 * w2 * y[2] + F;
    f[4] = -k * (y[4] - F);
}
void lin_jac(const double *y, const double *u, const double *par, double *J)
{
    const double w1 = par[0], z1 = par[1], w2 = par[2], z2 = par[3], k = par[4];
    (void)y; (void)u;
    for (int i = 0; i < 25; ++i) J[i] = 0.0;
    J[0 * 5 + 1] = 1.0;
    J[1 * 5 + 0] = -w1 * w1; J[1 * 5 + 1] = -2.0 * z1 * w1;
    J[2 * 5 + 3] = 1.0;
    J[3 * 5 + 2] = -w2 * w2; J[3 * 5 + 3] = -2.0 * z2 * w2;
    J[4 * 5 + 4] = -k;
}
@@vdp
void vdp_rhs(const double *y, const double *u, const double *par, double *f)
{
    const double eps = par[0];
    (void)u;
    f[0] = y[1];
    f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
}
void vdp_jac(const double *y, const double *u, const double *par, double *J)
{
    const double eps = par[0];
    (void)u;
    J[0] = 0.0; J[1] = 1.0;
    J[2] = (-2.0 * y[0] * y[1] - 1.0) / eps; J[3] = (1.0 - y[0] * y[0]) / eps;
}
@@nan
void nan_rhs(const double *y, const double *u, const double *par, double *f)
{
    (void)u;
    if (y[2] > par[0]) { f[0] = f[1] = f[2] = NAN; return; }
    f[0] = y[1]; f[1] = -y[0]; f[2] = 1.0;
}
void nan_jac(const double *y, const double *u, const double *par, double *J)
{
    (void)y; (void)u; (void)par;
    for (int i = 0; i < 9; ++i) J[i] = 0.0;
    J[0 * 3 + 1] = 1.0; J[1 * 3 + 0] = -1.0;
}
"""

# The output and energy functions every kernel defines (BG(sample) calls them), for each test system.
C_SAMPLED = r"""
void PREFIX_out(const double *y, const double *u, const double *par, double *out)
{
    (void)par;
    out[0] = y[0]; out[1] = u[0];
}
void PREFIX_energy(const double *y, const double *u, const double *par, double *e)
{
    (void)par;
    e[0] = y[0] * y[0]; e[1] = y[1]; e[2] = u[1];
}
"""

#: the array lengths of each test system: states and parameters
SIZES = {"lin": ArraySizes("lin", 5, 5), "vdp": ArraySizes("vdp", 2, 1), "nan": ArraySizes("nan", 3, 1)}
LIN_PAR = np.array([1.0, 0.05, 1000.0, 0.5, 1.0e6])
LIN_Y0 = np.array([0.3, -0.2, 1.0e-3, 0.5, 2.0])
VDP_EPS = 1.0e-6  # mu = 1000
VDP_Y0 = np.array([2.0, -0.66])


def constant(omega: float) -> np.ndarray:
    """The motion program of a constant rate omega3 = omega (u[0] forces the test systems)."""
    return compile_program(constant_theta(omega))


def spin_up(Om: float, Ts: float) -> np.ndarray:
    """The motion program of Eq. 42's spin-up."""
    return compile_program(spin_up_theta(Om, Ts))


def compile_test_systems(d) -> ctypes.CDLL:
    """The three test systems with both compiled loops, one translation unit each (the prefix is a macro),
    built warning-free with -Wall -Wextra into a folder of d named by the sources, headers and command. Each gets the
    output pair (y[0], omega3) and the energy triple (y[0]^2, y[1], omega3_dot) that BG(sample) evaluates per row.
    Built once per run (test_rodas.py links the same): an flock serialises the xdist workers, and the library is moved
    into place only after a clean compile."""
    texts = {}
    for part in C_SYSTEMS.split("@@")[1:]:
        prefix, body = part.split("\n", 1)
        texts[f"{prefix}.c"] = (f"#define BEAMGEN_PREFIX {prefix}\n#include <math.h>\n#include \"beamgen_support.h\"\n"
                                f"{body}\n{C_SAMPLED.replace('PREFIX', prefix)}\n#include \"beamgen_integrators.h\"\n")
    command = ["cc", "-O2", "-std=c99", "-Wall", "-Wextra", "-shared", "-fPIC", f"-I{runtime_headers()}"]
    digest = hashlib.sha256(json.dumps([command, texts, headers_digest([runtime_headers()])]).encode()).hexdigest()
    folder = pathlib.Path(d) / f"test-systems-{digest[:16]}"
    folder.mkdir(parents=True, exist_ok=True)
    so = folder / "lib.so"
    with open(folder / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not so.exists():
            for name, text in texts.items():
                (folder / name).write_text(text, encoding="utf-8")
            # one compiler per translation unit, at once (each holds both loops: ~27 s of CPU), then the link
            units = [subprocess.Popen([*command, "-c", "-o", str(folder / f"{n}.o"), str(folder / n)],
                                      stderr=subprocess.PIPE, text=True) for n in texts]
            for res in units:
                stderr = res.communicate()[1]
                assert res.returncode == 0, stderr
                assert "warning" not in stderr, stderr
            res = subprocess.run([*command, "-o", str(folder / ".lib.so"), *(str(folder / f"{n}.o") for n in texts),
                                  "-lm"], capture_output=True, text=True)
            assert res.returncode == 0 and "warning" not in res.stderr, res.stderr
            os.replace(folder / ".lib.so", so)
    return ctypes.CDLL(str(so))


@pytest.fixture(scope="module")
def lib(run_dir):
    return compile_test_systems(run_dir)


@pytest.fixture(scope="module")
def lin(lib):
    return NativeRadau(lib, "lin", SIZES["lin"])


@pytest.fixture(scope="module")
def vdp(lib):
    return NativeRadau(lib, "vdp", SIZES["vdp"])


@pytest.fixture(scope="module")
def nan(lib):
    return NativeRadau(lib, "nan", SIZES["nan"])


# --- reference solutions ----------------------------------------------------------------------------------
def spin_up_omega(t: float, Om: float, Ts: float) -> float:
    """Eq. 42 omega3, written independently of the C code."""
    if t < 0.0:
        return 0.0
    if t > Ts:
        return Om
    return Om / Ts * (t - Ts / (2.0 * math.pi) * math.sin(2.0 * math.pi * t / Ts))


def lin_fun(t, y, force):
    w1, z1, w2, z2, k = LIN_PAR
    F = force(t)
    return np.array([
        y[1], -2 * z1 * w1 * y[1] - w1 * w1 * y[0] + F,
        y[3], -2 * z2 * w2 * y[3] - w2 * w2 * y[2] + F,
        -k * (y[4] - F),
    ])


def lin_jac(t, y):
    w1, z1, w2, z2, k = LIN_PAR
    J = np.zeros((5, 5))
    J[0, 1] = 1.0
    J[1, 0], J[1, 1] = -w1 * w1, -2 * z1 * w1
    J[2, 3] = 1.0
    J[3, 2], J[3, 3] = -w2 * w2, -2 * z2 * w2
    J[4, 4] = -k
    return J


def oscillator_step_response(t, x0, v0, w, zeta, F):
    """x'' + 2 zeta w x' + w^2 x = F (constant), underdamped: (x(t), x'(t))."""
    xs = F / (w * w)
    e0 = x0 - xs
    wd = w * math.sqrt(1.0 - zeta * zeta)
    A, B = e0, (v0 + zeta * w * e0) / wd
    ex = np.exp(-zeta * w * t)
    c, s = np.cos(wd * t), np.sin(wd * t)
    x = xs + ex * (A * c + B * s)
    v = ex * ((-zeta * w * A + wd * B) * c + (-zeta * w * B - wd * A) * s)
    return x, v


def lin_exact_constant(t, F):
    """Analytic solution of the lin system for a constant forcing u[0] = F."""
    w1, z1, w2, z2, k = LIN_PAR
    t = np.asarray(t, dtype=float)
    x1, v1 = oscillator_step_response(t, LIN_Y0[0], LIN_Y0[1], w1, z1, F)
    x2, v2 = oscillator_step_response(t, LIN_Y0[2], LIN_Y0[3], w2, z2, F)
    z = F + (LIN_Y0[4] - F) * np.exp(-k * t)
    return np.stack([x1, v1, x2, v2, z], axis=1)


def rel_err(y, ref):
    """Max abs error divided by the max magnitude of each component (per component scaling)."""
    return float(np.max(np.abs(y - ref) / np.max(np.abs(ref), axis=0)))


# --- 0. motion ----------------------------------------------------------------------------------------------
def test_native_motion_matches_eq42_and_generator_motion(lin):
    """C motion equals Eq. 42 (spin-up) / a constant rate, and agrees with generator.model.motion.Motion."""
    from generator.model.motion import Motion

    Om, Ts = 3.0, 1.5
    for t in (-0.1, 0.0, 0.2, 0.75, 1.2, 1.5, 2.0, 10.0):
        u = lin.motion(t, spin_up(Om, Ts))
        ref = Motion("spin-up", Om, Ts).inputs(t)
        assert np.allclose(u, ref, rtol=1e-14, atol=1e-14), (t, u, ref)
        assert u[0] == pytest.approx(spin_up_omega(t, Om, Ts), rel=1e-14, abs=1e-14)
        assert np.array_equal(lin.motion(t, constant(Om)), [Om, 0, 0, 0, 0, 0, 0, 0])


def test_native_sample_evaluates_outputs_and_energies_row_by_row(lib, lin):
    """BG(sample) gives, for every row, the kernel's output and energy at that row's state and inputs u(t_k)."""
    Om, Ts = 3.0, 1.5
    program = spin_up(Om, Ts)
    t = np.linspace(0.0, 3.0, 13)
    rows = np.random.default_rng(7).standard_normal((t.size, 5))
    out = np.empty((t.size, 2))
    energy = np.empty((t.size, 3))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.lin_sample.restype = None
    lib.lin_sample(ctypes.c_int(5), ctypes.c_int(t.size), *(np.ascontiguousarray(a).ctypes.data_as(dp)
                   for a in (t, rows, program, LIN_PAR, out, energy)))
    u = np.array([lin.motion(tk, program) for tk in t])
    assert np.array_equal(out, np.column_stack([rows[:, 0], u[:, 0]]))
    assert np.array_equal(energy, np.column_stack([rows[:, 0] ** 2, rows[:, 1], u[:, 1]]))
    assert np.ptp(u[:, 1]) > 1.0  # the spin-up's omega3_dot varies over these rows


# --- 1. linear stiff system ---------------------------------------------------------------------------------
def test_linear_stiff_constant_forcing_matches_analytic_solution(lin):
    """rtol=1e-8 on a linear stiff system (w = 1, w = 1000, k = 1e6) gives < 1e-6 relative error vs the exact solution."""
    F = 0.7
    t_out = np.linspace(0.0, 10.0, 201)
    code, y, st = lin.integrate(LIN_Y0, t_out, 1e-8, 1e-10, constant(F), LIN_PAR)
    assert code == 0 and st["n_done"] == t_out.size and st["t_reached"] == 10.0
    err = rel_err(y, lin_exact_constant(t_out, F))
    assert err < 1e-6, err
    assert np.array_equal(y[0], LIN_Y0)


def test_linear_stiff_spin_up_forcing_matches_scipy_radau(lin):
    """With spin-up forcing u[0] = omega3(t) the native result matches scipy Radau (rtol=1e-10) to < 1e-8 relative."""
    Om, Ts = 2.0, 3.0
    t_out = np.linspace(0.0, 8.0, 161)
    force = lambda t: spin_up_omega(t, Om, Ts)  # noqa: E731
    ref = solve_ivp(lambda t, y: lin_fun(t, y, force), (0.0, 8.0), LIN_Y0, method="Radau", jac=lin_jac,
                    t_eval=t_out, rtol=1e-10, atol=1e-12)
    assert ref.success
    code, y, st = lin.integrate(LIN_Y0, t_out, 1e-10, 1e-12, spin_up(Om, Ts), LIN_PAR)
    assert code == 0 and st["n_done"] == t_out.size
    err = rel_err(y, ref.y.T)
    assert err < 1e-8, err


# --- 2. Van der Pol -----------------------------------------------------------------------------------------
def vdp_fun(t, y):
    return [y[1], ((1.0 - y[0] ** 2) * y[1] - y[0]) / VDP_EPS]


def vdp_jac(t, y):
    return [[0.0, 1.0], [(-2.0 * y[0] * y[1] - 1.0) / VDP_EPS, (1.0 - y[0] ** 2) / VDP_EPS]]


def test_van_der_pol_mu_1000_matches_scipy_radau(vdp):
    """Stiff Van der Pol (mu=1000, eps=1e-6) at rtol=atol=1e-8: native and scipy Radau agree to 1e-6 (sup norm, y2 relative)."""
    t_out = np.linspace(0.0, 2.0, 101)
    ref = solve_ivp(vdp_fun, (0.0, 2.0), VDP_Y0, method="Radau", jac=vdp_jac, t_eval=t_out, rtol=1e-8, atol=1e-8)
    assert ref.success
    code, y, st = vdp.integrate(VDP_Y0, t_out, 1e-8, 1e-8, constant(0.0), [VDP_EPS])
    assert code == 0 and st["n_done"] == t_out.size
    diff = np.max(np.abs(y - ref.y.T), axis=0)
    assert diff[0] < 1e-6 and diff[1] < 1e-6 * np.max(np.abs(ref.y[1])), diff


@pytest.mark.parametrize("tol", [1e-4, 1e-6])
def test_van_der_pol_step_counts_within_factor_2_of_scipy(vdp, tol):
    """Same algorithm: accepted steps, rhs/jac evaluations and LU counts are within a factor 2 of scipy Radau."""
    ref = solve_ivp(vdp_fun, (0.0, 2.0), VDP_Y0, method="Radau", jac=vdp_jac, rtol=tol, atol=tol)
    assert ref.success
    code, _, st = vdp.integrate(VDP_Y0, [0.0, 2.0], tol, tol, constant(0.0), [VDP_EPS])
    assert code == 0
    pairs = {
        "steps": (st["n_accepted"], ref.t.size - 1),
        "nfev": (st["nfev"], ref.nfev),
        "njev": (st["njev"], ref.njev),
        "nlu": (st["nlu"], ref.nlu),
    }
    print(f"rtol=atol={tol:g} native/scipy:", pairs)
    for name, (ours, theirs) in pairs.items():
        assert 0.5 * theirs <= ours <= 2.0 * theirs, (name, ours, theirs)


# --- 3. tolerance convergence -------------------------------------------------------------------------------
def test_error_decreases_as_tolerance_tightens_over_four_decades(lin):
    """Against the exact solution: each 10x tighter rtol lowers the error (up to 1.5x slack); 1e-4 -> 1e-8 gains >= 1e3."""
    F = 0.7
    t_out = np.linspace(0.0, 10.0, 101)
    exact = lin_exact_constant(t_out, F)
    errs = []
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        code, y, _ = lin.integrate(LIN_Y0, t_out, rtol, rtol * 1e-2, constant(F), LIN_PAR)
        assert code == 0
        errs.append(rel_err(y, exact))
    print("errors:", errs)
    for a, b in pairwise(errs):
        assert b < 1.5 * a, errs
    assert errs[-1] < errs[0] / 1e3, errs


# --- 4. non-finite rhs --------------------------------------------------------------------------------------
def test_nan_after_half_returns_code_2_at_half_with_finite_rows_before(nan):
    """A rhs that is NaN for t > 0.5 stops with code 2 at t ~ 0.5; rows with t_out <= t reached are filled and finite."""
    t_out = np.linspace(0.0, 1.0, 41)  # 0.5 is t_out[20]
    code, y, st = nan.integrate([1.0, 0.0, 0.0], t_out, 1e-8, 1e-10, constant(0.0), [0.5])
    assert code == 2, st
    assert abs(st["t_reached"] - 0.5) < 1e-9, st
    assert st["n_done"] == int(np.sum(t_out <= st["t_reached"]))
    assert 20 <= st["n_done"] <= 21
    assert y.shape == (st["n_done"], 3) and np.all(np.isfinite(y))
    tt = t_out[: st["n_done"]]
    assert np.max(np.abs(y[:, 0] - np.cos(tt))) < 1e-6
    assert np.max(np.abs(y[:, 2] - tt)) < 1e-12


# --- 5. dense output ----------------------------------------------------------------------------------------
def test_dense_output_between_steps_matches_exact_solution(lin):
    """8001 outputs on < 2000 steps: values between steps match the exact solution to the tolerance (< 1e-6 rel at rtol 1e-8)."""
    F = 0.7
    t_out = np.linspace(0.0, 10.0, 8001)
    code, y, st = lin.integrate(LIN_Y0, t_out, 1e-8, 1e-10, constant(F), LIN_PAR)
    assert code == 0
    assert st["n_accepted"] < t_out.size / 4  # most outputs lie strictly inside steps
    err = rel_err(y, lin_exact_constant(t_out, F))
    assert err < 1e-6, err


def test_output_grid_does_not_change_step_sequence(lin):
    """The final state and all counters are identical whether 2 or 2001 output times are requested."""
    F = 0.7
    dense = np.linspace(0.0, 10.0, 2001)
    c1, y1, s1 = lin.integrate(LIN_Y0, dense, 1e-8, 1e-10, constant(F), LIN_PAR)
    c2, y2, s2 = lin.integrate(LIN_Y0, [0.0, 10.0], 1e-8, 1e-10, constant(F), LIN_PAR)
    assert c1 == c2 == 0
    assert np.array_equal(y1[-1], y2[-1])
    assert {k: s1[k] for k in s1 if k != "n_done"} == {k: s2[k] for k in s2 if k != "n_done"}


def test_dense_output_matches_scipy_dense_output(vdp):
    """Native dense output at off-step times agrees with scipy Radau's dense output (rtol=atol=1e-8) to 1e-5."""
    t_out = np.linspace(0.0, 0.8, 1601)  # smooth part of the orbit before the first fast transition
    ref = solve_ivp(vdp_fun, (0.0, 0.8), VDP_Y0, method="Radau", jac=vdp_jac, rtol=1e-8, atol=1e-8,
                    dense_output=True)
    code, y, st = vdp.integrate(VDP_Y0, t_out, 1e-8, 1e-8, constant(0.0), [VDP_EPS])
    assert code == 0
    assert st["n_accepted"] < t_out.size
    assert np.max(np.abs(y[:, 0] - ref.sol(t_out)[0])) < 1e-5


# --- failure codes ------------------------------------------------------------------------------------------
def test_max_steps_returns_code_3_with_partial_rows(lin):
    """max_steps=5 stops with code 3 after 5 accepted steps; rows up to the time reached are filled."""
    t_out = np.linspace(0.0, 10.0, 11)
    code, y, st = lin.integrate(LIN_Y0, t_out, 1e-8, 1e-10, constant(0.7), LIN_PAR, max_steps=5)
    assert code == 3 and st["n_accepted"] == 5
    assert 0.0 < st["t_reached"] < 10.0
    assert st["n_done"] == int(np.sum(t_out <= st["t_reached"])) == y.shape[0]
