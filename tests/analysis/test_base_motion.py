"""Base motion and fields (``[base]``): the root's translation and a uniform acceleration field enter the kernels
through the inputs v1, v2 and their rates (Eq. 2; generator/model/motion.py).

Evidence: a uniform field a0 acting on the beam at rest (omega3 = 0) deflects it as the uniform load rho a0 does
(the closed form, tests/oracles/beam_eigen.py). A specialised kernel keeps exactly the inputs a scene uses.
"""
from __future__ import annotations

import numpy as np
import pytest

import generator
from generator import api
from generator.model.scene import scene_from_dict
from generator.runtime.params import parameter_values
from oracles.beam_eigen import static_deflection_uniform_load


def field_scene(a0: float, method_counts=(5, 5, 5, 5)):
    return scene_from_dict({"name": "gravity", "motion": {"profile": "constant", "Omega_s": 0.0},
                            "base": {"acceleration": [0.0, -a0]}, "modes": {"counts": list(method_counts)}})


def static_state(kernel, par, u, n):
    """q with M^-1 f(q, 0, u) = 0, by Newton's method on the kernel's own rhs and Jacobian."""
    y = np.zeros(2 * n)
    for _ in range(30):
        acc = kernel.rhs(y, u, par, np.empty(2 * n))[n:]
        J = kernel.jac(y, u, par, np.empty(4 * n * n)).reshape(2 * n, 2 * n)[n:, :n]
        step = np.linalg.solve(J, -acc)
        y[:n] += step
        if np.max(np.abs(step)) < 1e-15 * max(1.0, np.max(np.abs(y))):
            break
    return y


@pytest.mark.parametrize("method", ["mixed", "exact", "hdv"])
@pytest.mark.slow
def test_a_uniform_field_deflects_the_beam_as_a_uniform_load(method):
    """a0 = 0.01 m/s^2 against the paper's cantilever (tip deflection 1.07 cm, 0.1 % of L): u2 at the tip is
    rho a0 L^4 / (8 EI), downward, within 2e-4 with 5 + 5 modes; the field needs only the rates v1_dot, v2_dot."""
    a0 = 0.01
    scene = field_scene(a0)
    kernel = api.kernel_for_run(scene, method, backend="c", specialize=True)
    assert set(kernel.meta["inputs"]) <= {"omega3", "v1_dot", "v2_dot"} and "v2_dot" in kernel.meta["inputs"]
    par = parameter_values(kernel.meta, scene)
    n = kernel.states // 2
    u = scene.motion.inputs(0.0)
    assert u[4] == 0.0 and u[5] == pytest.approx(a0)  # the field acts as the opposite acceleration of the root
    y = static_state(kernel, par, u, n)
    u1, u2 = kernel.out(y, u, par, np.empty(2))
    b = scene.beam
    expected = -static_deflection_uniform_load(b.rho * a0, b.L, b.E * b.I, b.L)
    assert u2 == pytest.approx(expected, rel=2e-4), (u2, expected)
    assert abs(u1) < 1e-2 * abs(u2)


@pytest.mark.slow
def test_a_harmonic_base_and_a_hub_keep_their_inputs_only():
    """Specialisation pays for what a scene uses: a hub radius at constant spin keeps v2 alone; a moving base
    keeps all four root inputs; the paper's scene none."""
    from generator.pipeline import kernel_sources

    hub = scene_from_dict({"name": "hub", "beam": {"hub_radius": 1.0}, "motion": {"profile": "constant"}})
    shaken = scene_from_dict({"name": "shaken", "base": {"profile": "harmonic", "amplitude": [0.0, 0.01],
                                                         "frequency": 2.0}})
    paper = scene_from_dict({"name": "cantilever"})
    inputs = {s.name: kernel_sources("mixed", scene=s, specialize=True)[0]["inputs"] for s in (hub, shaken, paper)}
    assert inputs["hub"] == ["omega3", "v2"]
    assert inputs["shaken"] == ["omega3", "omega3_dot", "v1", "v2", "v1_dot", "v2_dot"]
    assert inputs["cantilever"] == ["omega3", "omega3_dot"]


def heave_scenes(tmp_path, samples_per_period: tuple[int, ...]):
    """The paper's cantilever at rest (omega3 = 0) as a 3-D beam whose root heaves along the spin axis,
    Z = a sin(w t) with a = 1 mm and w = 0.02 of the first flap frequency, and the same motion as tables of Z
    sampled N times a period. The tables run from w t = -pi/2 to 4 pi + pi/2, where Z' = 0: the clamped spline's
    zero end slopes are then the profile's own (motion.py: clamped_spline)."""
    from oracles.beam_eigen import rotating_cantilever

    b = scene_from_dict({"name": "heave"}).beam
    EI = b.E * b.I
    w1 = rotating_cantilever(0.0, count=1)[0] * np.sqrt(EI / (b.rho * b.L**4))
    w, a = 0.02 * w1, 1e-3
    T = 2 * np.pi / w
    common = {"name": "heave", "motion": {"profile": "constant", "Omega_s": 0.0},
              "modes": {"counts": "axial=3,lag=3,flap=5"}, "run": {"t_end": 2 * T}}
    harmonic = scene_from_dict({**common, "base": {"profile": "harmonic", "amplitude": [0.0, 0.0, a],
                                                   "frequency": 1 / T}})
    tables = []
    for N in samples_per_period:
        t = np.arange(-T / 4, 2 * T + T / 4 + 1e-9 * T, T / N)
        (tmp_path / f"z{N}.csv").write_text("".join(f"{float(tk)!r}, 0.0, 0.0, {float(a * np.sin(w * tk))!r}\n"
                                                    for tk in t))
        tables.append(scene_from_dict({**common, "base": {"profile": "table", "file": f"z{N}.csv"}}, tmp_path))
    return harmonic, tables, (a, w, w1, T)


@pytest.mark.slow
def test_a_heaving_root_loads_the_beam_as_its_acceleration_does(tmp_path):
    """The root's acceleration Z'' along the spin axis loads the beam at rest as the uniform load -rho Z'' does:
    far below the first flap frequency w1 the tip's flap u3 is the static deflection rho a w^2 L^4 / (8 EI_flap) in
    the phase of -Z'' = a w^2 sin(w t), plus the free vibration that starting from rest adds. For the first mode
    (which carries the static deflection but for a few per cent) that response is S (sin w t - r sin w1 t) /
    (1 - r^2), r = w / w1 (the undamped oscillator driven from rest at q = q' = 0 relative to a root moving at
    Z'(0) = a w). Measured: within 3.3e-4 S of it at 5 flap modes; the quasi-static term alone is off by r = 2 %.
    Only v3 and v3_dot enter the specialised kernel; lag and stretch stay zero."""
    harmonic, _, (a, w, w1, T) = heave_scenes(tmp_path, ())
    assert harmonic.spatial and harmonic.motion.nonzero_inputs == {"omega3", "v3", "v3_dot"}
    run = generator.simulate(harmonic, method="hdv", rtol=1e-10, atol=1e-13, dt_out=T / 200, specialize=True)
    assert run.ok
    b = harmonic.beam
    S = b.rho * a * w * w * b.L**4 / (8 * b.E * b.I)
    t, u3 = np.asarray(run.t), np.asarray(run["u3"])
    r = w / w1
    one_mode = S * (np.sin(w * t) - r * np.sin(w1 * t)) / (1 - r * r)
    assert np.max(np.abs(u3 - one_mode)) <= 1e-3 * S
    assert np.max(np.abs(u3 - S * np.sin(w * t))) <= 1.1 * r * S  # the start's free vibration, no more
    assert np.max(np.abs(run.u2)) <= 1e-12 * S and np.max(np.abs(run.u1)) <= 1e-3 * S


@pytest.mark.slow
def test_a_z_table_of_the_harmonic_heave_gives_its_response(tmp_path):
    """The same heave as tables of Z sampled 100 and 200 times a period: the clamped spline's second derivative
    is within (3/8) h^2 max|Z''''| of Z'' (Hall & Meyer, J. Approx. Theory 16, 1976), so the load, and the
    quasi-static response, within (3/8) (w h)^2 of the harmonic's (S the static amplitude); the difference falls at
    least as h^2 from 100 to 200 samples. Measured: 8.0e-5 S and 5.1e-6 S against bounds of 1.5e-3 S and 3.7e-4 S
    (the spline's error on a sinusoid is h^2/12 Z'''', and its quick oscillation averages out of the response)."""
    harmonic, tables, (a, w, _, T) = heave_scenes(tmp_path, (100, 200))
    kw = dict(method="hdv", rtol=1e-10, atol=1e-13, dt_out=T / 200, specialize=True)
    reference = np.asarray(generator.simulate(harmonic, **kw)["u3"])
    b = harmonic.beam
    S = b.rho * a * w * w * b.L**4 / (8 * b.E * b.I)
    errors = []
    for N, table in zip((100, 200), tables, strict=True):
        h = T / N
        bound = 3 / 8 * (w * h) ** 2
        t_check = np.linspace(0.0, 2 * T, 997)
        load = np.array([table.motion.inputs(tk)[7] - harmonic.motion.inputs(tk)[7] for tk in t_check])
        assert np.max(np.abs(load)) <= bound * a * w * w
        run = generator.simulate(table, **kw)
        assert run.ok
        errors.append(np.max(np.abs(np.asarray(run["u3"]) - reference)) / S)
        assert errors[-1] <= bound, (N, errors[-1], bound)
    assert errors[1] <= errors[0] / 4
