"""Expression printers and CSE: the printed C and numpy code evaluate to SymPy's values, deterministically."""

from __future__ import annotations

import math
import os
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import sympy as sp

from generator.runtime import build
from generator.runtime.abi import ADDRESS, address, c_function
from generator.codegen.printing import (
    KernelCPrinter,
    KernelNumpyPrinter,
    count_ops,
    cse_assignments,
    lambdify_cse,
)

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]

x, y, z = sp.symbols("x y z")


@pytest.mark.parametrize(
    "expr, c_text, py_text",
    [
        (x**2, "x*x", "x*x"),
        (x**3, "x*x*x", "x*x*x"),
        (x**4, "x*x*x*x", "x*x*x*x"),
        (x**-1, "1.0/x", "1.0/x"),
        (x**-2, "1.0/(x*x)", "1.0/(x*x)"),
        (x**-4, "1.0/(x*x*x*x)", "1.0/(x*x*x*x)"),
        (sp.sqrt(x), "sqrt(x)", "numpy.sqrt(x)"),
        (x**0.5, "sqrt(x)", "numpy.sqrt(x)"),
        (1 / sp.sqrt(x), "1.0/sqrt(x)", "1.0/numpy.sqrt(x)"),
        ((x + y) ** 2, "(x + y)*(x + y)", "(x + y)*(x + y)"),
        (sp.sin(x) ** 3, "sin(x)*sin(x)*sin(x)", "numpy.sin(x)*numpy.sin(x)*numpy.sin(x)"),
    ],
)
def test_small_integer_powers_and_square_roots_print_without_pow(expr, c_text, py_text):
    assert KernelCPrinter().doprint(expr) == c_text
    assert KernelNumpyPrinter().doprint(expr) == py_text


@pytest.mark.parametrize(
    "expr, c_text, py_text",
    [
        (x**5, "pow(x, 5.0)", "x**5.0"),
        (x**-5, "pow(x, -5.0)", "x**(-5.0)"),
        (x ** sp.Rational(1, 3), "pow(x, 0.3333333333333333)", "x**0.3333333333333333"),
        (x ** sp.Rational(11, 2), "pow(x, 5.5)", "x**5.5"),
        (x**y, "pow(x, y)", "x**y"),
    ],
)
def test_other_powers_print_as_pow(expr, c_text, py_text):
    assert KernelCPrinter().doprint(expr) == c_text
    assert KernelNumpyPrinter().doprint(expr) == py_text


@pytest.mark.parametrize(
    "expr, c_text, py_text",
    [
        (x ** sp.Rational(3, 2), "(x*sqrt(x))", "x**1.5"),
        (x ** sp.Rational(-3, 2), "(1.0/(x*sqrt(x)))", "x**(-1.5)"),
        (3 / x ** sp.Rational(5, 2), "3.0/(x*x*sqrt(x))", "3.0/x**2.5"),
        (-(x ** sp.Rational(3, 2)), "-(x*sqrt(x))", "-x**1.5"),
        (y * (x + y) ** sp.Rational(9, 2), "y*((x + y)*(x + y)*(x + y)*(x + y)*sqrt(x + y))", "y*(x + y)**4.5"),
    ],
)
def test_half_odd_powers_print_in_c_as_a_square_root_and_products(expr, c_text, py_text):
    assert KernelCPrinter().doprint(expr) == c_text
    assert KernelNumpyPrinter().doprint(expr) == py_text
    values = {x: 1.7, y: 0.3}
    printed_value = eval(c_text.replace("sqrt", "math.sqrt"), {"math": math}, {str(s): v for s, v in values.items()})
    assert printed_value == pytest.approx(float(expr.subs(values)), rel=1e-15)


@pytest.mark.parametrize(
    "expr, text",
    [
        (y / x**2, "y/(x*x)"),
        (-2 * x / y**3, "-2.0*x/(y*y*y)"),  # SymPy's own Mul printer would give -2.0*x/y*y*y here
        (x / (y**2 * z**3), "x/((y*y)*(z*z*z))"),
        (-(x**2), "-(x*x)"),
        (3 * x**2 * y, "3.0*(x*x)*y"),
    ],
)
def test_powers_printed_as_products_are_parenthesised_like_products(expr, text):
    assert KernelCPrinter().doprint(expr) == text
    assert KernelNumpyPrinter().doprint(expr) == text
    values = {x: 1.7, y: 0.3, z: 2.9}
    printed_value = eval(text, {}, {str(s): v for s, v in values.items()})
    assert printed_value == pytest.approx(float(expr.subs(values)), rel=1e-15)


@pytest.mark.parametrize(
    "value",
    [0.1, 1 / 3, 2 / 3, 1e-300, 6.02214076e23, -2.5e-7, 123456.789, 5e-324, 1.7976931348623157e308, 0.7853981633974483],
)
def test_floats_print_as_literals_that_round_trip_exactly(value):
    for printer in (KernelCPrinter(), KernelNumpyPrinter()):
        text = printer.doprint(sp.Float(value))
        assert float(text) == value
        assert "." in text or "e" in text  # a double literal in C, never an int


def test_high_precision_floats_print_their_nearest_double_deterministically():
    f = sp.Float("0.12345678901234567890123456789", 40)
    text = KernelCPrinter().doprint(f)
    assert float(text) == float(f)
    assert text == KernelCPrinter().doprint(sp.Float("0.12345678901234567890123456789", 40)) == "0.12345678901234568"


def test_integers_rationals_and_constants_print_as_double_literals():
    c = KernelCPrinter()
    assert c.doprint(2 * x) == "2.0*x"
    assert c.doprint(sp.Integer(7)) == "7.0"
    assert c.doprint(x - 1) == "x - 1.0"
    assert c.doprint(sp.Rational(1, 2) * x) == "0.5*x"
    assert float(c.doprint(sp.Rational(1, 3))) == 1 / 3
    assert float(c.doprint(sp.Rational(-22, 7)).strip("()")) == -22 / 7
    assert c.doprint(sp.pi) == repr(np.pi)  # no M_PI: not ISO C99
    assert c.doprint(sp.E) == repr(np.e)
    assert "M_" not in c.doprint(sp.sqrt(2) * x + sp.log(2) + 1 / sp.pi)


def test_symbol_map_turns_coordinates_and_coefficients_into_array_reads():
    q1_1, q2_1, m11_1_1, omega3 = sp.symbols("q1_1 q2_1 m11_1_1 omega3")
    t0 = sp.Symbol("t0")
    mapping = {q1_1: "y[0]", q2_1: "y[1]", m11_1_1: "par[3]", omega3: "u[0]"}
    expr = m11_1_1 * q1_1**2 + omega3 * sp.cos(q2_1) + t0
    assert KernelCPrinter(mapping).doprint(expr) == "par[3]*(y[0]*y[0]) + u[0]*cos(y[1]) + t0"
    assert KernelNumpyPrinter(mapping).doprint(expr) == "par[3]*(y[0]*y[0]) + u[0]*numpy.cos(y[1]) + t0"


# A random-ish kernel: every printing rule, no cancellation on the sample box (all y in [0.5, 1.5]).
Y = sp.symbols("y0:3")
P = sp.symbols("p0:2")


def sample_exprs():
    y0, y1, y2 = Y
    p0, p1 = P
    return [
        (p0 * y0**2 + sp.Rational(1, 3) * y1**3) / (1 + y2**2) + sp.sqrt(y0 * y1) * sp.cos(y2) ** 2 + sp.pi / y0**2,
        sp.exp(-(y1**2) / 2) * sp.sin(y0 * y2) ** 4 / y1**3 + p1 * y2 ** sp.Rational(3, 2)
        + sp.Float("0.1234567890123456789", 30) * y0**5,
        10 - 2 * y0 / y1**3 + 3 * y2 / y0**4 + y0 * y1 ** sp.Rational(-5, 2) + sp.sin(y0 * y2) ** 2 / sp.sqrt(y1) + (y0 * y1) ** 2,
        sp.log(1 + y0**2 * y1**2) * sp.exp(y0 * y1) + 1 / (y0 + y1 * y2) ** 3,
    ]


SYMBOL_MAP = {**{s: f"y[{i}]" for i, s in enumerate(Y)}, **{s: f"par[{i}]" for i, s in enumerate(P)}}


def sample_points(n=6):
    rng = np.random.default_rng(20240611)
    return rng.uniform(0.5, 1.5, size=(n, 3)), rng.uniform(0.5, 1.5, size=(n, 2))


def reference(exprs, yv, pv):
    """SymPy's value at the exact binary inputs, with 30 digits."""
    values = {s: sp.Float(float(v), 30) for s, v in zip(Y + P, list(yv) + list(pv), strict=True)}
    return np.array([float(e.xreplace(values).evalf(30)) for e in exprs])


def c_kernel_source(exprs):
    temporaries, outputs = cse_assignments(exprs)
    printer = KernelCPrinter(SYMBOL_MAP)
    lines = ["#include <math.h>", "void sample(const double *y, const double *par, double *out) {"]
    lines += [f"    const double {lhs} = {printer.doprint(rhs)};" for lhs, rhs in temporaries]
    lines += [f"    out[{i}] = {printer.doprint(rhs)};" for i, rhs in enumerate(outputs)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def test_printed_c_compiled_with_build_matches_sympy_evalf_to_1e_14(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("BEAMGEN_CFLAGS", raising=False)
    exprs = sample_exprs()
    source = c_kernel_source(exprs)
    assert "pow(" in source and "sqrt(" in source and "*" in source
    lib = build.load_library(build.build_library(source, "printing_sample"))
    kernel = c_function(lib, "sample", [ADDRESS] * 3)
    out = np.empty(len(exprs))
    ys, ps = sample_points()
    for yv, pv in zip(ys, ps, strict=True):
        yv, pv = np.ascontiguousarray(yv), np.ascontiguousarray(pv)
        kernel(address(yv, "y", yv.shape, "sample"), address(pv, "par", pv.shape, "sample"),
               address(out, "out", out.shape, "sample", writable=True))
        np.testing.assert_allclose(out, reference(exprs, yv, pv), rtol=1e-14, atol=0)


def test_numpy_printer_through_lambdify_with_cse_matches_sympy_evalf_to_1e_14():
    exprs = sample_exprs()
    f = sp.lambdify([Y, P], exprs, modules="numpy", printer=KernelNumpyPrinter, cse=lambdify_cse)
    ys, ps = sample_points()
    for yv, pv in zip(ys, ps, strict=True):
        np.testing.assert_allclose(np.array(f(yv, pv), dtype=float), reference(exprs, yv, pv), rtol=1e-14, atol=0)
    # vectorised over sample points too
    batch = np.array(f(ys.T, ps.T), dtype=float)
    np.testing.assert_allclose(batch[:, 0], reference(exprs, ys[0], ps[0]), rtol=1e-14, atol=0)


def test_numpy_printer_source_with_symbol_map_matches_sympy_evalf_to_1e_14():
    exprs = sample_exprs()
    temporaries, outputs = cse_assignments(exprs)
    printer = KernelNumpyPrinter(SYMBOL_MAP)
    body = [f"    {lhs} = {printer.doprint(rhs)}" for lhs, rhs in temporaries]
    body.append("    return [" + ", ".join(printer.doprint(rhs) for rhs in outputs) + "]")
    source = "import numpy\ndef sample(y, par):\n" + "\n".join(body) + "\n"
    namespace = {}
    exec(compile(source, "<sample>", "exec"), namespace)
    ys, ps = sample_points()
    for yv, pv in zip(ys, ps, strict=True):
        np.testing.assert_allclose(np.array(namespace["sample"](yv, pv)), reference(exprs, yv, pv), rtol=1e-14, atol=0)


def test_cse_assignments_number_temporaries_in_order_and_reconstruct_the_inputs():
    q = sp.Symbol("q")
    shared = sp.sin(q) * sp.cos(q)
    exprs = [shared + q**2, shared * 2, sp.exp(shared)]
    temporaries, reduced = cse_assignments(exprs)
    assert [str(lhs) for lhs, _rhs in temporaries] == [f"t{i}" for i in range(len(temporaries))]
    assert len(temporaries) >= 1
    rebuilt = list(reduced)
    for lhs, rhs in reversed(temporaries):
        rebuilt = [e.xreplace({lhs: rhs}) for e in rebuilt]
    assert [sp.simplify(a - b) for a, b in zip(rebuilt, exprs, strict=True)] == [0, 0, 0]


def test_cse_temporaries_skip_names_already_used_in_the_expressions():
    t0 = sp.Symbol("t0")
    temporaries, _ = cse_assignments([sp.sin(x * y) + t0, sp.sin(x * y) * t0])
    assert t0 not in [lhs for lhs, _rhs in temporaries]


def test_count_ops_sums_sympy_count_ops_over_right_hand_sides_and_drops_with_cse():
    a, b = sp.symbols("a b")
    assert count_ops([(a, x * y + z), (b, sp.sin(x))]) == 3  # one MUL, one ADD, one SIN
    assert count_ops([(a, x**2)]) == 1  # one POW, although printed as x*x
    shared = sp.sin(x * y + z)
    exprs = [shared * x, shared * y, shared * z]
    naive = count_ops(list(enumerate(exprs)))
    temporaries, reduced = cse_assignments(exprs)
    assert count_ops(temporaries + list(enumerate(reduced))) < naive


GENERATION_SCRIPT = textwrap.dedent(
    """\
    import sympy as sp
    from generator.codegen.printing import KernelCPrinter, KernelNumpyPrinter, cse_assignments, count_ops
    q = sp.symbols("q1_1:4"); qd = sp.symbols("qd1_1:4"); w = sp.Symbol("omega3"); A = sp.symbols("A1:10")
    strain = [A[k] * q[k % 3] + A[(k + 2) % 9] * q[k % 3] * q[(k + 1) % 3] / 2 for k in range(6)]
    rhs = [w**2 * strain[k] * sp.cos(q[k % 3]) + qd[k % 3] * strain[(k + 1) % 6] ** 2
           - sp.sin(w * strain[k]) / (1 + strain[k] ** 2) for k in range(6)]
    jac = sp.Matrix(rhs).jacobian(list(q) + list(qd))
    temporaries, outputs = cse_assignments(rhs + list(jac))
    mapping = {s: f"y[{i}]" for i, s in enumerate(q + qd)}
    mapping.update({s: f"par[{i}]" for i, s in enumerate(A)})
    mapping[w] = "u[0]"
    for printer in (KernelCPrinter(mapping), KernelNumpyPrinter(mapping)):
        for lhs, value in temporaries:
            print(lhs, "=", printer.doprint(value))
        for i, value in enumerate(outputs):
            print(f"out[{i}] =", printer.doprint(value))
    print("ops", count_ops(temporaries + list(enumerate(outputs))))
    """
)


def test_cse_and_printing_are_byte_identical_across_pythonhashseed_values():
    outputs = []
    for seed in ("1", "2", "12345"):
        env = dict(os.environ, PYTHONPATH=str(REPO_ROOT), PYTHONHASHSEED=seed)
        proc = subprocess.run([sys.executable, "-c", GENERATION_SCRIPT], env=env, capture_output=True, check=True)
        outputs.append(proc.stdout)
    assert outputs[0].count(b"\n") > 50  # a real generation, with temporaries
    assert b"t10 =" in outputs[0]
    assert outputs[0] == outputs[1] == outputs[2]
