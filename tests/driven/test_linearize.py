"""Linear models (analysis/linearize.py): against frequencies, against the closed-form hub-on-beam solution and its
limits, the zeros' physics, the nonlinear response to a small torque, the files and the named StateSpace."""
import dataclasses
import json

import numpy as np
import pytest
from oracles.hub_beam import clamped_free_roots, hub_beam_frequencies, pinned_free_roots, tip_zeros

from generator.errors import InputError
from generator.model.drive import Drive
from generator.model.scene import builtin
from generator.pipeline import frequencies, linearize, simulate


def _free_hub(J_h: float, **drive):
    base = builtin("cantilever")
    return dataclasses.replace(base, drive=Drive(hub_inertia=J_h, controller="torque", torque="constant", value=0.0,
                                                 **drive))


def _frequencies(model) -> np.ndarray:
    w = np.sort(np.abs(model.poles().imag))
    return w[w > 1e-6][::2]


@pytest.mark.parametrize("about,omega", [("rest", None), ("steady", 6.0)])
def test_poles_are_the_frequencies(about, omega):
    """A prescribed motion's model: its poles are the beam's natural frequencies about the same state (and the
    hub's double zero, theta and omega)."""
    scene = builtin("cantilever")
    model = linearize(scene, about=about, omega=omega, counts=(5, 5, 5, 5))
    spectrum = frequencies(scene, omega=[0.0 if omega is None else omega], counts=(5, 5, 5, 5))["frequencies"][0]
    assert np.allclose(_frequencies(model), spectrum, rtol=1e-9)
    assert np.sum(np.abs(model.poles()) < 1e-9) == 2


@pytest.mark.slow
@pytest.mark.parametrize("ratio", [0.1, 1.0, 10.0])
def test_hub_on_beam_matches_the_frequency_equation(ratio):
    """The driven hub at rest: the clamped beam on a free hub of inertia J_h = ratio rho A L^3, against the roots of
    its frequency equation (tests/oracles/hub_beam.py), within 1e-5 at 12 modes (the bending ones; the axial
    modes do not couple at rest)."""
    scene = _free_hub(0.0)
    b = scene.beam
    J_h = ratio * b.rho * b.L ** 3
    model = linearize(_free_hub(J_h), method="cl", counts=(12, 12))
    reference = hub_beam_frequencies(b.E * b.I, b.rho, b.L, J_h, 5)
    found = _frequencies(model)
    nearest = np.array([found[np.argmin(np.abs(found - w))] for w in reference])
    assert np.max(np.abs(nearest - reference) / reference) < 1e-5


def test_the_frequency_equation_has_the_clamped_and_pinned_limits():
    """The oracle's own limits: a heavy hub clamps the root (cos b cosh b = -1), a hub of no inertia on its fixed
    axis pins it (tan b = tanh b): a beam free to turn but not to move at its root, not a free-free beam."""
    rhoA, L, EI = 1.0, 1.0, 1.0
    heavy = hub_beam_frequencies(EI, rhoA, L, 1e9, 3)
    light = hub_beam_frequencies(EI, rhoA, L, 1e-9, 3)
    assert np.allclose(np.sqrt(heavy), clamped_free_roots(3), rtol=1e-6)
    assert np.allclose(np.sqrt(light), pinned_free_roots(3), rtol=1e-6)


def test_models_tend_to_the_limits():
    """The model itself: a heavy hub gives the clamped-free beam's frequencies, a light one the pinned-free."""
    scene = _free_hub(0.0)
    b = scene.beam
    scale = np.sqrt(b.E * b.I / b.rho) / b.L ** 2
    heavy = _frequencies(linearize(_free_hub(1e9), counts=(6, 6, 6, 6)))
    light = _frequencies(linearize(_free_hub(1e-9), counts=(6, 6, 6, 6)))
    for found, roots in ((heavy, clamped_free_roots(2)), (light, pinned_free_roots(2))):
        for root in roots:
            assert np.min(np.abs(found - root ** 2 * scale)) < 1e-4 * root ** 2 * scale


def test_zeros_collocated_and_not():
    """From the hub torque: to the hub angle (collocated) the zeros are on the imaginary axis at the clamped-free
    beam's frequencies, interlacing the poles (minimum phase); to the tip's position they include a real pair
    +-sigma, a right-half-plane zero, at the root of the zero dynamics (y(0) = y(L) = y''(L) = y'''(L) = 0)."""
    scene = _free_hub(400.0)
    b = scene.beam
    model = linearize(scene, counts=(8, 8, 8, 8))
    z_theta = model.zeros("torque", "theta")
    assert np.max(np.abs(z_theta.real)) < 1e-6 * np.max(np.abs(z_theta))
    clamped = np.array(clamped_free_roots(3)) ** 2 * np.sqrt(b.E * b.I / b.rho) / b.L ** 2
    imag = np.sort(np.abs(z_theta.imag))
    for w in clamped:
        assert np.min(np.abs(imag - w)) < 1e-4 * w
    poles = _frequencies(model)
    assert clamped[0] < poles[0] < clamped[1] < poles[1]  # interlacing: pole above each collocated zero
    z_tip = model.zeros("torque", "tip")
    real = np.sort(z_tip[np.abs(z_tip.imag) < 1e-9 * np.max(np.abs(z_tip))].real)
    sigma = tip_zeros(b.E * b.I, b.rho, b.L, 1)[0]
    assert np.min(np.abs(real - sigma)) < 1e-5 * sigma
    assert np.min(np.abs(real + sigma)) < 1e-5 * sigma


def test_small_torque_response_is_second_order_close():
    """A small torque eps sin(2 pi t / 2 s): the linear model's response (scipy.signal.lsim) and simulate's nonlinear
    one differ by O(eps^2). u1's is eps^2 exactly (the linear model has no axial response at rest; the nonlinear
    beam shortens as it bends): doubling eps multiplies it by 4. u2 is odd in eps (the mirror image of the
    motion), so its difference is O(eps^3): doubling eps multiplies it by 8."""
    from scipy.signal import lsim

    def difference(eps: float) -> tuple[float, float, float]:
        scene = dataclasses.replace(_free_hub(50.0), drive=Drive(hub_inertia=50.0, controller="torque",
                                                                 torque="harmonic", amplitude=eps, frequency=0.5))
        r = simulate(scene, rtol=1e-11, atol=1e-14, dt_out=0.001, t_end=3.0)
        model = linearize(scene, inputs="torque", outputs="u1,u2")
        tau = eps * np.sin(2 * np.pi * 0.5 * r.t)
        _, y, _ = lsim(model.state_space(), tau[:, None], r.t)
        return (float(np.max(np.abs(y[:, 0] - r.u1))), float(np.max(np.abs(y[:, 1] - r.u2))),
                float(np.max(np.abs(r.u2))))

    u1_small, u2_small, peak = difference(20.0)
    u1_large, u2_large, _ = difference(40.0)
    assert u2_small < 1e-3 * peak
    assert 3.6 < u1_large / u1_small < 4.4
    assert 7.0 < u2_large / u2_small < 9.0


def test_files_hold_the_model(tmp_path):
    model = linearize(_free_hub(50.0), counts=(3, 3, 3, 3), inputs="torque", outputs="tip,theta,M_root")
    for suffix in (".npz", ".json", ".mat"):
        path = tmp_path / f"m{suffix}"
        model.write(path)
        if suffix == ".npz":
            data = np.load(path)
            names = [str(s) for s in data["outputs"]]
            A = data["A"]
        elif suffix == ".json":
            data = json.loads(path.read_text())
            names, A = data["outputs"], np.array(data["A"])
        else:
            from scipy.io import loadmat

            data = loadmat(path)
            names, A = [str(s).strip() for s in np.ravel(data["outputs"])], data["A"]
            names = [n.strip("[]'") for n in names]
        assert names == ["tip", "theta", "M_root"]
        assert np.array_equal(A, model.A)


def test_named_control_state_space():
    control = pytest.importorskip("control")
    model = linearize(_free_hub(50.0), counts=(3, 3, 3, 3))
    sys = model.control()
    assert isinstance(sys, control.StateSpace)
    assert sys.input_labels == model.inputs and sys.output_labels == model.outputs
    assert sys.state_labels == model.states


@pytest.mark.parametrize("kwargs,message", [
    ({"about": "moving"}, "about: 'moving' is not one of rest, steady"),
    ({"about": "rest", "omega": 2.0}, "the rest state has no spin rate"),
    ({"about": "steady"}, "needs the spin rate"),
    ({"inputs": "torque"}, "torque drives a hub"),
    ({"outputs": "u9"}, "'u9' is not one of"),
    ({"inputs": "a1,a1"}, "give each name once"),
])
def test_bad_options_are_one_line(kwargs, message):
    with pytest.raises(InputError) as err:
        linearize(builtin("cantilever"), counts=(3, 3, 3, 3), **kwargs)
    assert message in str(err.value) and "\n" not in str(err.value)
