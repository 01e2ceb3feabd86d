"""Motion programs (generator/model/motion.py): every profile is written once, compiled into a program that the
numpy side and the compiled loops (generator/runtime/c/beamgen_motion.h) evaluate alike.

* The two evaluators agree bit for bit, on the paper's spin-up and on a program that uses every feature
  (polynomial and sinusoidal segments, root translation, a uniform field).
* The inputs are derivatives of each other: omega3_dot of omega3, and du/dt (the Rodas5P loop's df/dt) of u,
  including the rotated root velocity and acceleration.
* Eq. 42 is what the program gives, before, during and after the spin-up.
* A malformed program is refused by the C check before any loop reads it.
* The root's motion along the spin axis (a Z channel, format 4) gives v3 = Z' and v3_dot = Z'' - gz, bit for bit
  in both evaluators; a base without one keeps format 3 byte for byte.
"""
from __future__ import annotations

import ctypes
import math
import shutil
import subprocess

import numpy as np
import pytest

from generator.model.motion import (FORMAT, FORMAT_Z, N_INPUTS, Base, Motion, ProgramEvaluator, Segment,
                                    compile_program, spin_up_theta)
from generator.runtime.integrators import program_valid
from generator.paths import runtime_headers

C_EVAL = r"""
#define BEAMGEN_PREFIX mt
#include "beamgen_support.h"
#include "beamgen_motion.h"
void mt_eval(double t, const double *mp, double *u, double *ud) { beamgen_motion_eval(t, mp, u, ud); }
int mt_valid(const double *mp) { return beamgen_motion_valid(mp); }
"""


@pytest.fixture(scope="module")
def c_motion(tmp_path_factory):
    if shutil.which("cc") is None:
        pytest.skip("needs a C compiler (cc)")
    d = tmp_path_factory.mktemp("motion")
    (d / "motion.c").write_text(C_EVAL)
    so = d / "motion.so"
    subprocess.run(["cc", "-O2", "-std=c99", "-ffp-contract=off", "-shared", "-fPIC", f"-I{runtime_headers()}",
                    "-o", str(so), str(d / "motion.c"), "-lm"], check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(so))
    lib.mt_eval.argtypes = [ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.mt_valid.argtypes = [ctypes.c_void_p]
    lib.mt_valid.restype = ctypes.c_int

    def evaluate(t, program):
        u, ud = np.zeros(N_INPUTS), np.zeros(N_INPUTS)
        lib.mt_eval(float(t), program.ctypes.data, u.ctypes.data, ud.ctypes.data)
        return u, ud

    return evaluate, lambda program: bool(lib.mt_valid(program.ctypes.data))


def everything_program(z: bool = False) -> np.ndarray:
    """A spin-up with a harmonic wobble, a root moving on polynomial and sinusoidal pieces, a hub radius and
    gravity; with ``z`` the root moves along a3 too."""
    theta = spin_up_theta(4.0, 3.0)[:2] + (Segment(3.0, 3.0, (6.0, 4.0, 0.01), ((0.2, -0.1, 1.7),)),)
    X = (Segment(-math.inf, 0.0, (0.0, 0.3, -0.05, 0.004)), Segment(2.0, 2.0, (0.3, 0.1), ((0.02, 0.0, 5.0),)))
    Y = (Segment(-math.inf, 0.0, (0.0,), ((0.01, 0.0, 2.0 * math.pi * 2.0),)),)
    Z = (Segment(-math.inf, 0.0, (0.0, -0.2, 0.03, -0.002)), Segment(1.5, 1.5, (0.1, 0.05), ((0.01, 0.02, 3.0),)))
    return compile_program(theta, X, Y, field=(0.0, -9.81, -3.5), hub_radius=0.75, Z=Z if z else ())


Z_ROWS = ((0.0, 0.0, 0.0, 0.0), (0.5, 0.0, 0.0, 0.01), (1.0, 0.0, 0.0, -0.02), (2.0, 0.0, 0.0, 0.005))


TIMES = np.concatenate([np.linspace(-1.0, 8.0, 181), [0.0, 2.0, 3.0, 1e-9, 3.0 - 1e-12]])


def _profiles() -> dict[str, np.ndarray]:
    from generator.model.motion import Base

    table = tuple((float(t), float(6.0 * min(t / 4.0, 1.0))) for t in np.linspace(0.0, 6.0, 13))
    base = Base(acceleration=(0.0, -9.81), profile="harmonic", amplitude=(0.0, 0.01), frequency=2.0)
    return {"spin-up": Motion("spin-up", 6.0, 15.0).program(), "constant": Motion("constant", 2.5, 1.0).program(),
            "spin-down": Motion("spin-down", 6.0, 3.0).program(),
            "harmonic": Motion("harmonic", 0.0, 1.0, Omega_0=6.0, amplitude=0.5, frequency=0.2).program(),
            "table": Motion("table", 0.0, 1.0, table=table).program(),
            "hub-and-base": Motion("spin-up", 6.0, 3.0, base=base, hub_radius=1.0).program(),
            "every-feature": everything_program(),
            "z-harmonic": Motion("spin-up", 6.0, 3.0, base=Base(acceleration=(0.0, 0.0, -9.81), profile="harmonic",
                                                                amplitude=(0.0, 0.0, 0.02), frequency=1.5)).program(),
            "z-table": Motion("constant", 2.0, 1.0, base=Base(profile="table", table=Z_ROWS)).program(),
            "every-feature-z": everything_program(z=True)}


@pytest.mark.parametrize("program", list(_profiles().values()), ids=list(_profiles()))
def test_the_numpy_and_the_compiled_evaluator_agree_bit_for_bit(c_motion, program):
    evaluate, valid = c_motion
    assert valid(program) and program_valid(program)
    ev = ProgramEvaluator(program)
    for t in TIMES:
        u_c, ud_c = evaluate(t, program)
        u_p, ud_p = ev.inputs(float(t), rates=True)
        assert np.array_equal(u_c, u_p) and np.array_equal(ud_c, ud_p), t
        assert np.array_equal(u_c, ev.inputs(float(t))), t  # the path of scipy's right-hand sides


@pytest.mark.parametrize("z", [False, True])
def test_the_rates_are_the_derivatives_of_the_inputs(z):
    """du/dt of every input against a central difference of u (h = 1e-6 s), away from the segment joins."""
    ev = ProgramEvaluator(everything_program(z))
    h = 1e-6
    for t in (0.37, 1.4, 2.6, 4.2, 7.9):
        u, ud = (np.array(v) for v in ev.inputs(t, rates=True))
        fd = (np.array(ev.inputs(t + h)) - np.array(ev.inputs(t - h))) / (2 * h)
        np.testing.assert_allclose(ud, fd, rtol=1e-6, atol=1e-7)
        assert u[1] == pytest.approx(ud[0], rel=1e-15)  # omega3_dot is the rate of omega3


def test_root_velocity_and_acceleration_are_the_frame_components():
    """The root sits at P = X + r a1 (hub radius r = 0.75 m). v = R^T P' and dv/dt - omega (v2, -v1) =
    R^T (P'' - g): the combinations the equations of motion contain are the frame-A components of the root's
    velocity and of its acceleration relative to the field. P' and P'' are written here from the channels."""
    program = everything_program()
    ev = ProgramEvaluator(program)
    r = 0.75
    for t in (0.5, 2.5, 6.0):
        th, w, wd, _ = ev.channel(0, t)
        x, y = ev.channel(1, t), ev.channel(2, t)
        c, s = math.cos(th), math.sin(th)
        R = np.array([[c, -s], [s, c]])  # frame A -> inertial
        P1 = np.array([x[1], y[1]]) + r * w * np.array([-s, c])
        P2 = np.array([x[2], y[2]]) + r * (wd * np.array([-s, c]) - w * w * np.array([c, s]))
        w_, _, v1, v2, v1d, v2d, v3, v3d = ev.inputs(t)
        assert (v3, v3d) == (0.0, 3.5)  # no translation along a3; the field along it as the opposite acceleration
        assert w_ == w
        np.testing.assert_allclose([v1, v2], R.T @ P1, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose([v1d - w * v2, v2d + w * v1], R.T @ (P2 - [0.0, -9.81]), rtol=1e-13, atol=1e-13)


def _rates(m: Motion, t: float, h: float = 1e-6) -> tuple[float, float, float]:
    """omega3, omega3_dot and a central difference of omega3 at t."""
    u = m.inputs(t)
    return u[0], u[1], (m.inputs(t + h)[0] - m.inputs(t - h)[0]) / (2 * h)


def test_the_spin_down_is_eq_42_mirrored():
    """spin-down: omega3 = Omega_s - (Eq. 42's omega3) over [0, T_s], Omega_s before, 0 after."""
    Om, Ts = 6.0, 15.0
    up, down = Motion("spin-up", Om, Ts), Motion("spin-down", Om, Ts)
    for t in np.linspace(-2.0, 20.0, 221):
        d, u = down.inputs(t), up.inputs(t)
        assert d[0] == pytest.approx(Om - u[0], abs=1e-12) and d[1] == pytest.approx(-u[1], abs=1e-12)
    assert down.inputs(-1.0)[0] == Om and down.inputs(16.0)[0] == 0.0


def test_the_harmonic_spin_is_its_formula():
    """harmonic: omega3 = Omega_0 + a sin(2 pi f t), omega3_dot its derivative."""
    m = Motion("harmonic", 0.0, 1.0, Omega_0=6.0, amplitude=0.5, frequency=0.2)
    for t in np.linspace(0.0, 20.0, 97):
        w, wd, fd = _rates(m, t)
        assert w == pytest.approx(6.0 + 0.5 * math.sin(2 * math.pi * 0.2 * t), rel=1e-14)
        assert wd == pytest.approx(0.5 * 2 * math.pi * 0.2 * math.cos(2 * math.pi * 0.2 * t), abs=1e-13)
        assert wd == pytest.approx(fd, abs=1e-7)


def test_a_tabulated_spin_passes_its_samples_with_a_continuous_rate():
    """table: the clamped cubic spline passes through every sample; omega3_dot is the derivative of omega3 and
    continuous at every knot and at both ends (where the constant extensions join)."""
    t = np.array([0.0, 1.0, 2.5, 4.0, 7.0, 10.0])
    omega = np.array([0.0, 0.4, 1.9, 3.5, 5.6, 6.0])
    m = Motion("table", 0.0, 1.0, table=tuple(zip(t.tolist(), omega.tolist(), strict=True)))
    for tk, wk in zip(t, omega, strict=True):
        assert m.inputs(tk)[0] == pytest.approx(wk, abs=1e-12)
        left, right = m.inputs(tk - 1e-9)[1], m.inputs(tk + 1e-9)[1]
        assert left == pytest.approx(right, abs=1e-6), tk
    assert m.inputs(-3.0)[:2].tolist() == [0.0, 0.0] and m.inputs(12.0)[:2].tolist() == [6.0, 0.0]
    for tq in (0.5, 3.3, 8.8):
        w, wd, fd = _rates(m, tq)
        assert wd == pytest.approx(fd, rel=1e-6, abs=1e-8)
    # theta is the integral of omega3: the angle at the end against the trapezoid sum on a fine grid
    ev = ProgramEvaluator(m.program())
    grid = np.linspace(0.0, 10.0, 200001)
    w_grid = np.array([ev.channel(0, g)[1] for g in grid])
    assert ev.channel(0, 10.0)[0] == pytest.approx(np.trapezoid(w_grid, grid), rel=1e-9)


def test_a_tabulated_base_path_passes_its_samples():
    """base table: X(t), Y(t) pass through the samples, the velocity is continuous, constant outside."""
    from generator.model.motion import Base

    rows = ((0.0, 0.0, 0.0), (0.5, 0.01, -0.02), (1.0, 0.03, 0.0), (2.0, 0.0, 0.01))
    ev = ProgramEvaluator(Motion("constant", 0.0, 1.0, base=Base(profile="table", table=rows)).program())
    for t, x, y in rows:
        assert ev.channel(1, t)[0] == pytest.approx(x, abs=1e-15) and ev.channel(2, t)[0] == pytest.approx(y, abs=1e-15)
        assert ev.channel(1, t - 1e-9)[1] == pytest.approx(ev.channel(1, t + 1e-9)[1], abs=1e-7)
    assert ev.channel(1, 5.0)[:2] == (0.0, 0.0)


def test_the_spin_up_program_is_eq_42():
    """omega3 = Omega_s/T_s (t - T_s/(2 pi) sin(2 pi t/T_s)) on the spin-up, Omega_s after it, 0 before t = 0,
    with the rate Omega_s/T_s (1 - cos(2 pi t/T_s)); to rounding of the program's own form."""
    Om, Ts = 6.0, 15.0
    m = Motion("spin-up", Om, Ts)
    for t in np.linspace(-2.0, 30.0, 321):
        u = m.inputs(t)
        if t < 0:
            assert u[0] == 0.0 and u[1] == 0.0
        elif t <= Ts:
            p = 2 * math.pi * t / Ts
            assert u[0] == pytest.approx(Om / Ts * (t - Ts / (2 * math.pi) * math.sin(p)), rel=1e-13, abs=1e-14)
            assert u[1] == pytest.approx(Om / Ts * (1 - math.cos(p)), rel=1e-12, abs=1e-14)
        else:
            assert u[0] == Om and u[1] == 0.0


@pytest.mark.parametrize("damage", ["format", "length", "offset", "poly", "nan", "hub", "z-offset", "z-nan"])
def test_a_malformed_program_is_refused_by_the_compiled_check(c_motion, damage):
    _, valid = c_motion
    program = everything_program(z=damage.startswith("z"))
    theta = int(program[4])
    bad = program.copy()
    if damage == "format":
        bad[0] = 1.0  # the format before the hub radius slot
    elif damage == "length":
        bad[1] = 3.0
    elif damage == "offset":
        bad[theta + 2] = 1e9  # the record offset of the first segment points far outside
    elif damage == "poly":
        bad[int(bad[theta + 1 + int(bad[theta])]) + 1] = 99.0  # 99 polynomial coefficients
    elif damage == "hub":
        bad[7] = math.inf
    elif damage == "z-offset":
        bad[9] = 5.0  # the Z channel's offset inside the header
    elif damage == "z-nan":
        oz = int(bad[9])
        bad[int(bad[oz + 1 + int(bad[oz])]) + 3] = math.nan  # the Z channel's first coefficient
    else:
        bad[int(bad[theta + 1 + int(bad[theta])]) + 3] = math.nan
    assert valid(program) and program_valid(program)
    assert not valid(bad) and not program_valid(bad)


def test_the_root_moving_along_the_spin_axis_gives_v3_and_its_rate():
    """Z = az sin(2 pi f t) with gz = -9.81 under a spin-up: v3 = Z', v3_dot = Z'' - gz (a3 does not turn, so no
    term of omega3 enters), and the in-plane inputs stay zero (a root moving along a3 alone)."""
    az, f, gz = 0.02, 1.5, -9.81
    m = Motion("spin-up", 6.0, 3.0, base=Base(acceleration=(0.0, 0.0, gz), profile="harmonic",
                                             amplitude=(0.0, 0.0, az), frequency=f))
    w = 2 * math.pi * f
    assert m.program()[0] == FORMAT_Z and m.nonzero_inputs == {"omega3", "omega3_dot", "v3", "v3_dot"}
    for t in np.linspace(-1.0, 5.0, 61):
        u = m.inputs(t)
        assert u[6] == pytest.approx(az * w * math.cos(w * t), rel=1e-14, abs=1e-15)
        assert u[7] == pytest.approx(-az * w * w * math.sin(w * t) - gz, rel=1e-14)
        assert u[2:6].tolist() == [0.0] * 4


def test_a_base_without_z_motion_keeps_its_format_3_program_byte_for_byte():
    """A zero Z amplitude or an all-zero Z column is the planar base: the same program (format 3) as without it,
    so planar scenes keep their programs and fingerprints."""
    planar = Base(profile="harmonic", amplitude=(0.0, 0.01), frequency=2.0)
    zero = Base(profile="harmonic", amplitude=(0.0, 0.01, 0.0), frequency=2.0)
    rows3 = tuple(r[:3] for r in Z_ROWS[:2]) + ((1.0, 0.01, 0.0), (2.0, 0.0, 0.02))
    rows4 = tuple((*r, 0.0) for r in rows3)
    for a, b in ((planar, zero), (Base(profile="table", table=rows3), Base(profile="table", table=rows4))):
        pa, pb = (Motion("spin-up", 6.0, 3.0, base=x).program() for x in (a, b))
        assert a == b and pa.tobytes() == pb.tobytes() and pa[0] == FORMAT
        assert not b.translates_z


@pytest.mark.parametrize("base, message", [
    (dict(profile="harmonic", amplitude=(0.0, 0.0, math.nan), frequency=1.0), r"base.amplitude\[2\]"),
    (dict(profile="harmonic", amplitude=(0.0, 0.0, 0.0, 1.0), frequency=1.0), r"base.amplitude must be \[ax, ay\]"),
    (dict(profile="table", table=((0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0))), "row 2 must be 4 finite numbers"),
    (dict(profile="table", table=((0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, math.inf))), "row 2 must be 4 finite"),
])
def test_bad_z_motion_is_a_one_line_input_error(base, message):
    from generator.errors import InputError

    with pytest.raises(InputError, match=message) as info:
        Base(**base)
    assert "\n" not in str(info.value)
