"""Rodas5P: its coefficients (generator/runtime/c/beamgen_rodas5p_tableau.h, read by rosenbrock.py beside this file)
and the compiled loop (generator/runtime/c/beamgen_rodas5p.h).

The coefficients are checked against what the method must be, on problems with known solutions: the order of
the stability function and of the solution of a non-autonomous problem, L-stability, and the order of the dense
output. The compiled loop is then run on the small C systems of test_native_radau, against exact solutions and
against the compiled Radau, including the failure and bad-input codes.
"""
from __future__ import annotations

import math
import shutil
from itertools import pairwise

import numpy as np
import pytest

import rosenbrock as rb
from generator.runtime.integrators import NativeRadau, NativeRodas
from test_native_radau import (LIN_PAR, LIN_Y0, SIZES, compile_test_systems, constant, lin_exact_constant, rel_err,
                               spin_up)


# --- the method, in numpy (the form that beamgen_rodas5p_tableau.h documents) -------------------------------
def rodas_step(f, jac, dfdt, t, y, h):
    """One Rodas5P step: (y_new, k) with k the eight stage increments (complex y gives a complex step)."""
    y = np.atleast_1d(np.asarray(y))
    y = y.astype(complex if np.iscomplexobj(y) else float)
    n = y.size
    W = np.eye(n) / (h * rb.GAMMA) - np.atleast_2d(jac(t, y))
    ft = np.atleast_1d(dfdt(t, y))
    k = np.zeros((rb.STAGES, n), dtype=y.dtype)
    u = y.copy()
    for i in range(rb.STAGES):
        if 0 < i < 6:
            u = y + sum(a * k[j] for j, a in enumerate(rb.A[i]))
        elif i >= 6:
            u = u + k[i - 1]
        rhs = np.atleast_1d(f(t + rb.NODES[i] * h, u)) + h * rb.TIME_WEIGHTS[i] * ft
        rhs = rhs + sum((c / h) * k[j] for j, c in enumerate(rb.C[i]))
        k[i] = np.linalg.solve(W, rhs)
    return u + k[7], k


def dense(y, y_new, k, theta):
    g = [sum(c * k[j] for j, c in enumerate(row)) for row in rb.DENSE]
    return (1 - theta) * y + theta * (y_new + (1 - theta) * (g[0] + theta * (g[1] + theta * g[2])))


def stability_function(z: complex) -> complex:
    """R(z): one step of y' = lam y from y = 1 with h = 1, lam = z."""
    y_new, _ = rodas_step(lambda t, y: z * y, lambda t, y: np.array([[z]]), lambda t, y: np.zeros(1),
                          0.0, np.array([1.0 + 0j]), 1.0)
    return complex(y_new[0])


def test_stability_function_has_order_5_at_least():
    """R(z) - e^z = O(z^6) or smaller: halving z divides the defect by 2^6 at least (by ~2^7 here: on linear
    problems the method is more accurate than its order 5)."""
    defects = [abs(stability_function(z) - math.exp(z)) for z in (0.4, 0.2, 0.1)]
    assert all(d > 1e-13 for d in defects)  # well above rounding
    for big, small in pairwise(defects):
        assert math.log2(big / small) > 5.7, defects


def test_l_stable_a_stable_on_the_imaginary_axis_and_zero_at_infinity():
    for y in np.logspace(-3, 4, 200):
        assert abs(stability_function(1j * y)) <= 1.0 + 1e-12, y
    # L-stable: R(z) -> 0 as z -> -inf, here like c/z (the stiff modes are damped, not kept as in A-stability alone)
    tail = [abs(stability_function(x)) * -x for x in (-1e3, -1e6, -1e9, -1e12)]
    assert max(tail) < 20.0 and max(tail) / min(tail) < 1.1, tail


def _nonautonomous():
    """y' = -2 y + cos t + 2 sin t (exact y = sin t + e^{-2t} from y(0) = 1): the time weights d matter."""
    f = lambda t, y: -2.0 * y + math.cos(t) + 2.0 * math.sin(t)
    jac = lambda t, y: np.array([[-2.0]])
    dfdt = lambda t, y: np.array([-math.sin(t) + 2.0 * math.cos(t)])
    exact = lambda t: math.sin(t) + math.exp(-2.0 * t)
    return f, jac, dfdt, exact


@pytest.mark.parametrize("with_time_derivative", [True, False])
def test_a_non_autonomous_problem_converges_with_order_5_only_with_df_dt(with_time_derivative):
    f, jac, dfdt, exact = _nonautonomous()
    if not with_time_derivative:
        dfdt = lambda t, y: np.zeros(1)
    errors = []
    for steps in (20, 40):
        h, t, y = 2.0 / steps, 0.0, np.array([1.0])
        for _ in range(steps):
            y, _ = rodas_step(f, jac, dfdt, t, y, h)
            t += h
        errors.append(abs(y[0] - exact(2.0)))
    order = math.log2(errors[0] / errors[1])
    if with_time_derivative:
        assert order == pytest.approx(5.0, abs=0.4), errors
    else:
        assert order < 3.0, errors  # the d-terms are part of the method: without f_t its order drops


def test_dense_output_has_order_4_inside_the_step():
    f, jac, dfdt, exact = _nonautonomous()
    defects = []
    for h in (0.2, 0.1):
        y_new, k = rodas_step(f, jac, dfdt, 0.0, np.array([1.0]), h)
        defects.append(max(abs(dense(1.0, y_new[0], k[:, 0], th) - exact(th * h)) for th in (0.25, 0.5, 0.75)))
    assert math.log2(defects[0] / defects[1]) > 4.5, defects  # local error O(h^5) or better


# --- the compiled loop on small systems -----------------------------------------------------------------------
def _radau(lib, name: str) -> NativeRadau:
    return NativeRadau(lib, name, SIZES[name])


def _rodas(lib, name: str) -> NativeRodas:
    return NativeRodas(lib, name, SIZES[name])


@pytest.fixture(scope="module")
def lib(run_dir):
    if shutil.which("cc") is None:
        pytest.skip("needs a C compiler (cc)")
    return compile_test_systems(run_dir)


def test_constant_forcing_matches_the_analytic_solution(lib):
    """Linear stiff system (w = 1 and 1000, relaxation k = 1e6): rtol 1e-8 gives < 1e-6 relative error."""
    F = 0.7
    t_out = np.linspace(0.0, 10.0, 201)
    code, y, st = _rodas(lib, "lin").integrate(LIN_Y0, t_out, 1e-8, 1e-10, constant(F), LIN_PAR)
    assert code == 0 and st["n_done"] == t_out.size and st["t_reached"] == 10.0
    assert np.array_equal(y[0], LIN_Y0)
    assert rel_err(y, lin_exact_constant(t_out, F)) < 1e-6
    assert st["njev"] == st["n_accepted"] and st["nlu"] == st["n_accepted"] + st["n_rejected"]


def test_spin_up_forcing_agrees_with_the_compiled_radau_and_converges(lib):
    """Forced through omega3(t) of Eq. 42, so df/dt is used: the error against a tight Radau run falls with the
    tolerance, roughly in proportion, over four decades."""
    t_out = np.linspace(0.0, 6.0, 121)
    mp = spin_up(2.0, 3.0)
    _, ref, _ = _radau(lib, "lin").integrate(LIN_Y0, t_out, 1e-12, 1e-14, mp, LIN_PAR)
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8):
        code, y, _ = _rodas(lib, "lin").integrate(LIN_Y0, t_out, rtol, rtol * 1e-2, mp, LIN_PAR)
        assert code == 0
        errors.append(rel_err(y, ref))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-6 and errors[0] < 1e-1
    assert errors[0] / errors[2] > 1e2


def test_van_der_pol_mu_1000_agrees_with_the_compiled_radau(lib):
    t_out = np.linspace(0.0, 2.0, 41)
    y0, par = np.array([2.0, -0.66]), np.array([1e-6])
    _, ref, _ = _radau(lib, "vdp").integrate(y0, t_out, 1e-11, 1e-11, constant(0.0), par)
    code, y, st = _rodas(lib, "vdp").integrate(y0, t_out, 1e-7, 1e-7, constant(0.0), par)
    assert code == 0, st
    assert np.max(np.abs(y[:, 0] - ref[:, 0])) < 1e-4


def test_a_nan_rhs_fails_with_code_2_at_the_time_reached_keeping_the_rows_before(lib):
    t_out = np.linspace(0.0, 1.0, 101)
    code, y, st = _rodas(lib, "nan").integrate([1.0, 0.0, 0.0], t_out, 1e-6, 1e-9, constant(0.0), [0.5])
    assert code == 2 and st["message"] == "non-finite state"
    assert 0.45 < st["t_reached"] <= 0.5 + 1e-9
    assert len(y) == st["n_done"] and np.all(t_out[: len(y)] <= st["t_reached"]) and np.all(np.isfinite(y))
    assert np.allclose(y[:, 0], np.cos(t_out[: len(y)]), atol=1e-5)


def test_step_limit_and_bad_input_codes(lib):
    rodas = _rodas(lib, "lin")
    t_out = np.linspace(0.0, 10.0, 11)
    code, y, st = rodas.integrate(LIN_Y0, t_out, 1e-8, 1e-10, constant(0.7), LIN_PAR, max_steps=5)
    assert code == 3 and st["n_accepted"] == 5 and len(y) == st["n_done"] < len(t_out)
    assert rodas.integrate(LIN_Y0, t_out[::-1], 1e-6, 1e-9, constant(0.7), LIN_PAR)[0] == 5  # decreasing t_out
    assert rodas.integrate(LIN_Y0, t_out, -1.0, 1e-9, constant(0.7), LIN_PAR)[0] == 5  # rtol <= 0
    bad = constant(0.7)
    bad[0] = 99.0  # another program format
    assert rodas.integrate(LIN_Y0, t_out, 1e-6, 1e-9, bad, LIN_PAR)[0] == 5  # unknown motion program
    bad = constant(0.7)
    bad[1] = len(bad) + 5  # a length beyond the array it claims
    assert rodas.integrate(LIN_Y0, t_out, 1e-6, 1e-9, bad[:3], LIN_PAR)[0] == 5


def test_the_output_grid_does_not_change_the_step_sequence(lib):
    rodas = _rodas(lib, "lin")
    coarse = rodas.integrate(LIN_Y0, np.array([0.0, 5.0]), 1e-6, 1e-9, spin_up(2.0, 3.0), LIN_PAR)
    fine = rodas.integrate(LIN_Y0, np.linspace(0.0, 5.0, 501), 1e-6, 1e-9, spin_up(2.0, 3.0), LIN_PAR)
    assert coarse[2]["n_accepted"] == fine[2]["n_accepted"]
    assert np.array_equal(coarse[1][-1], fine[1][-1])
