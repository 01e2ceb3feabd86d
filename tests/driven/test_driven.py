"""The driven hub (docs/physics.md §12): its kernel against differences and the other backend, and the physics
that holds whatever the modes: the work of the torque, the conservation of energy and of the angular momentum once
the torque stops, the PD controller's limit, and the scene file's one-line errors."""
import dataclasses

import numpy as np
import pytest

from generator.errors import InputError
from generator.model.drive import Drive
from generator.model.scene import builtin, load_scene, scene_from_dict
from generator.pipeline import driven_kernel, simulate
from generator.runtime.loads import hub_functions
from generator.runtime.params import kernel_parameters

PULSE = {"name": "hub-pulse", "beam": {"L": 10.0}, "hub": {"inertia": 50.0},
         "drive": {"profile": "steps", "steps": [[0.0, 40.0], [2.0, 0.0]]}, "modes": {"counts": [5, 5, 5, 5]},
         "run": {"t_end": 8.0}}
CASES = [("mixed", (3, 3, 3, 3)), ("exact", (3, 3, 3, 3)), ("hdv", (3, 3, 0, 0))]


def _pd_scene():
    return scene_from_dict({**PULSE, "drive": {"controller": "pd", "kp": 300.0, "kd": 600.0, "max_torque": 150.0},
                            "motion": {"profile": "spin-up", "Omega_s": 2.0, "T_s": 8.0}})


@pytest.mark.parametrize("method,counts", CASES)
def test_jacobian_is_the_derivative_of_rhs(method, counts):
    """The driven Jacobian (the Schur complement's exact derivative, beamgen_driven.h) against central differences
    of the driven rhs, at a random state with a moving base (so theta turns the base's velocity and acceleration)
    and the PD controller on (its partials in theta and omega)."""
    scene = _pd_scene()
    K = driven_kernel(method, counts=counts, scene=scene)
    par = kernel_parameters(K.meta, scene)
    rng = np.random.default_rng(7)
    n = K.states
    y = rng.normal(size=n) * 1e-2
    u = np.array([0.3, 1.2, 0.1, -0.2, 0.5, 0.3, 0.0, 0.0])
    J = K.jac(y, u, par).reshape(n, n)
    fd = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-7
        fd[:, j] = (K.rhs(y + e, u, par) - K.rhs(y - e, u, par)) / 2e-7
    assert np.max(np.abs(J - fd)) < 1e-7 * np.max(np.abs(J))


@pytest.mark.parametrize("method,counts", CASES)
def test_numpy_backend_agrees_with_c(method, counts):
    scene = scene_from_dict(PULSE)
    Kc = driven_kernel(method, counts=counts, scene=scene, backend="c")
    Kn = driven_kernel(method, counts=counts, scene=scene, backend="numpy")
    par = kernel_parameters(Kc.meta, scene)
    y = np.random.default_rng(3).normal(size=Kc.states) * 1e-2
    u = np.array([0.0, 7.0, 0.2, 0.1, -0.4, 0.6, 0.0, 0.0])
    for name in ("rhs", "jac", "out", "energy"):
        c, p = getattr(Kc, name)(y, u, par), getattr(Kn, name)(y, u, par)
        assert np.allclose(c, p, rtol=1e-12, atol=1e-12 * np.max(np.abs(c))), name


@pytest.fixture(scope="module")
def pulse_run():
    scene = scene_from_dict(PULSE)
    return scene, simulate(scene, energy=True, rtol=1e-10, atol=1e-12, dt_out=0.01)


def test_energy_is_the_work_of_the_torque(pulse_run):
    """A constant torque of 40 N m for 2 s on a hub at rest does the work 40 theta(2) (J); with no damping and no
    base motion the energy T + V is that work at t = 2 s and stays it afterwards."""
    scene, r = pulse_run
    k2 = int(np.argmin(np.abs(r.t - 2.0)))
    work = 40.0 * r["theta"][k2]
    after = r["h"][r.t >= 2.0]
    assert r.ok
    assert abs(after[0] - work) < 1e-8 * work
    assert np.max(np.abs(after - work)) < 1e-8 * work


def test_angular_momentum_is_the_impulse(pulse_run):
    """The hub's and beam's angular momentum about the axis, (J_h + J) omega + h . qdot (the hub row's dL/domega,
    from the generated hub terms), is the torque's impulse int tau dt: 40 t during the pulse, 80 N m s after it."""
    scene, r = pulse_run
    K = driven_kernel("mixed", counts=(5, 5, 5, 5), scene=scene)
    par = kernel_parameters(K.meta, scene)
    hub_terms = hub_functions(K)["hub_terms"]
    n = 10
    momentum = []
    for y in r.states:
        yb = np.concatenate([y[:n], y[n + 1:2 * n + 1]])
        omega = y[2 * n + 1]
        H = hub_terms(yb, np.array([omega, 0, 0, 0, 0, 0, 0, 0.0]), par)
        momentum.append((50.0 + H[0]) * omega + H[2:] @ yb[n:])
    impulse = 40.0 * np.minimum(r.t, 2.0)
    assert np.max(np.abs(np.array(momentum) - impulse)) < 1e-7 * 80.0


def test_pd_controller_tracks_within_its_torque_limit():
    """A PD controller with a torque limit: the drive's torque (--loads) never passes the limit, the limit is
    reached during the spin-up, and the hub settles on the reference (theta_ref, omega_ref = 2 rad/s)."""
    scene = _pd_scene()
    r = simulate(scene, loads=True, t_end=30.0, rtol=1e-8, atol=1e-10)
    torque = r["torque"]
    assert r.ok
    assert np.max(np.abs(torque)) <= 150.0 * (1 + 1e-12)
    assert np.max(np.abs(torque)) > 149.0
    assert abs(r["omega"][-1] - 2.0) < 2e-3
    ref = scene.motion._evaluator.channel(0, 30.0)[0]
    assert abs(r["theta"][-1] - ref) < 2e-2


def test_prescribed_hub_torque_adds_its_inertia():
    """A hub moved as [motion] prescribes ([hub] alone): the torque --loads reports grows by J_h omega_dot."""
    base = builtin("cantilever")
    hub = dataclasses.replace(base, drive=Drive(hub_inertia=7.0, controller="prescribed"))
    a = simulate(base, loads=True, t_end=5.0)
    b = simulate(hub, loads=True, t_end=5.0)
    omega_dot = np.array([base.motion.inputs(float(t))[1] for t in a.t])
    assert np.max(np.abs(b["torque"] - a["torque"] - 7.0 * omega_dot)) < 1e-9 * np.max(np.abs(b["torque"]))
    assert np.array_equal(a.u2, b.u2)


@pytest.mark.parametrize("change,message", [
    ({"hub": {"inertia": -1.0}}, "hub.inertia must be a finite number >= 0"),
    ({"hub": {}}, "hub.inertia (kg m^2) is required"),
    ({"drive": {"profile": "steps", "steps": [[0.0, 1.0]], "torque": 3.0}}, "drive.torque is not used by"),
    ({"drive": {"profile": "spin"}}, "drive.profile must be one of"),
    ({"drive": {"profile": "steps", "steps": [[1.0, 1.0], [0.5, 2.0]]}}, "drive.steps[1]: t must increase"),
    ({"drive": {"profile": "steps", "steps": [[0.0, "a"]]}}, "drive.steps[0][1] must be a number"),
    ({"drive": {"controller": "pd"}}, "a PD controller needs kp > 0 or kd > 0"),
    ({"drive": {"controller": "pd", "kp": 1.0, "torque": 2.0}}, "drive.torque is not used by"),
    ({"drive": {"controller": "lqr"}}, "drive.controller must be one of"),
    ({"drive": {"profile": "constant"}}, "drive.torque is required"),
    ({"motion": {"profile": "constant"}}, "a hub driven by a torque profile has no prescribed motion"),
])
def test_bad_drive_is_one_line(change, message):
    data = {**PULSE, **change}
    with pytest.raises(InputError) as err:
        scene_from_dict(data)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_the_example_scene_is_the_pulse():
    """docs/scenes/driven-hub.toml is the scene of these tests (docs/scenes.md points to it)."""
    from pathlib import Path

    scene = load_scene(str(Path(__file__).parents[2] / "docs" / "scenes" / "driven-hub.toml"))
    assert scene.drive == scene_from_dict(PULSE).drive and scene.driven


def test_three_d_driven_kernel():
    """The 3-D beam on a driven hub (precone, gravity along the spin axis): its Jacobian against differences, and
    the numpy backend against C."""
    scene = scene_from_dict({**PULSE, "beam": {"L": 10.0, "precone": 5.0}, "base": {"acceleration": [0.0, 0.0, -9.81]},
                             "modes": {"counts": {"axial": 3, "lag": 3, "flap": 3}}})
    Kc = driven_kernel("mixed", scene=scene, backend="c")
    Kn = driven_kernel("mixed", scene=scene, backend="numpy")
    par = kernel_parameters(Kc.meta, scene)
    n = Kc.states
    y = np.random.default_rng(5).normal(size=n) * 1e-2
    u = np.array([0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, -9.81])
    J = Kc.jac(y, u, par).reshape(n, n)
    fd = np.stack([(Kc.rhs(y + e, u, par) - Kc.rhs(y - e, u, par)) / 2e-7 for e in np.eye(n) * 1e-7], axis=1)
    assert np.max(np.abs(J - fd)) < 1e-7 * np.max(np.abs(J))
    assert np.allclose(Kn.rhs(y, u, par), Kc.rhs(y, u, par), rtol=1e-12, atol=1e-12 * np.max(np.abs(J)))
    assert Kc.meta["states"] == 2 * 9 + 2


@pytest.mark.parametrize("backend, integrator", [("c", "rodas"), ("c", "radau"), ("numpy", "radau")])
def test_every_integrator_and_backend_agree(backend, integrator, pulse_run):
    """The pulse on Rodas5P and on scipy's Radau (C and numpy kernels) against the compiled Radau run."""
    scene, ref = pulse_run
    r = simulate(scene, backend=backend, integrator=integrator, rtol=1e-9, atol=1e-12, dt_out=0.01, t_end=3.0)
    k = len(r.t)
    assert r.ok and np.max(np.abs(r.u2 - ref.u2[:k])) < 1e-6 and np.max(np.abs(r["theta"] - ref["theta"][:k])) < 1e-7
