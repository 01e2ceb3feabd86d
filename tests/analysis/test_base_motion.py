"""Base motion and fields (``[base]``): the root's translation and a uniform acceleration field enter the kernels
through the inputs v1, v2 and their rates (Eq. 2; generator/model/motion.py).

Evidence: a uniform field a0 acting on the beam at rest (omega3 = 0) deflects it as the uniform load rho a0 does
(the closed form, tests/oracles/beam_eigen.py). A specialised kernel keeps exactly the inputs a scene uses.
"""
from __future__ import annotations

import numpy as np
import pytest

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
