"""Root loads (runtime/loads.py): the reaction route against the elastic stress resultants and against statics,
and the inverse-forward round trip of issue 28 (a prescribed spin-up's torque drives a hub back onto it)."""
import dataclasses

import numpy as np
import pytest

from generator.model.drive import Drive
from generator.model.scene import builtin
from generator.pipeline import simulate
from generator.runtime.loads import elastic_root_loads

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    scene = builtin("cantilever")
    out = {}
    for counts in ((5, 5, 5, 5), (10, 10, 10, 10)):
        r = simulate(scene, counts=counts, loads=True, rtol=1e-8, atol=1e-10)
        out[counts] = (r, elastic_root_loads({"counts": list(counts), "method": "mixed"}, scene, r.states))
    return scene, out


def _relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


def test_reaction_converges_to_the_elastic_resultants(runs):
    """The reaction route (the hub row and dp/dt) and the elastic one (EA eps from the mixed method's strain basis,
    EI u2,xx, -EI u2,xxx at x = 0) agree better with more modes: the axial force closely (the strain basis), the
    moment within a few per mille at 10 modes, the shear (a third derivative of the modes) slowly."""
    _, out = runs
    diff = {c: {k: _relative(r[k], e[k]) for k in ("N_root", "M_root", "V_root")} for c, (r, e) in out.items()}
    low, high = diff[(5, 5, 5, 5)], diff[(10, 10, 10, 10)]
    assert high["N_root"] < 2e-4 and high["M_root"] < 6e-3 and high["V_root"] < 0.15
    for key in ("N_root", "M_root", "V_root"):
        assert high[key] < 0.7 * low[key], key


def test_torque_is_the_root_moment_and_the_spin_tension_is_centrifugal(runs):
    """With no hub radius the drive's torque is the moment the root takes (M_root = -torque); at the end of the
    spin-up (Omega = 6 rad/s held since 15 s) the axial force is the centrifugal pull rho A Omega^2 L^2 / 2 of the
    stretched beam, to the small share of its stretch and vibration."""
    scene, out = runs
    r, _ = out[(10, 10, 10, 10)]
    assert np.array_equal(r["M_root"], -r["torque"])
    b = scene.beam
    pull = b.rho * 6.0 ** 2 * b.L ** 2 / 2  # rho is per unit length in the paper's beam
    assert abs(r["N_root"][-1] - pull) < 2e-3 * pull


@pytest.mark.parametrize("hub_inertia, extra", [(5.0, {}), (500.0, {}),
                                                (5.0, {"beam.hub_radius": 0.5, "tip.mass": 1.0, "tip.inertia": 0.2})])
def test_inverse_and_forward_dynamics_agree(hub_inertia, extra):
    """Issue 28's round trip: a prescribed spin-up of a hub of inertia J_h reports the torque it takes (--loads);
    driving the same hub with that torque (a table every 2 ms) gives back the prescribed hub angle and tip, to
    1e-6 m at rtol 1e-8; also with a hub radius and a tip body with rotary inertia (their terms in the hub row)."""
    base = builtin("cantilever").replace(extra) if extra else builtin("cantilever")
    prescribed = dataclasses.replace(base, drive=Drive(hub_inertia=hub_inertia, controller="prescribed"))
    run = simulate(prescribed, loads=True, rtol=1e-8, atol=1e-10, dt_out=0.002, t_end=20.0)
    table = tuple((float(t), float(tau)) for t, tau in zip(run.t, run["torque"], strict=True))
    driven = dataclasses.replace(base, drive=Drive(hub_inertia=hub_inertia, controller="torque", torque="table",
                                                   table=table, file="torque.csv"))
    back = simulate(driven, rtol=1e-8, atol=1e-10, dt_out=0.002, t_end=20.0)
    theta = np.array([base.motion._evaluator.channel(0, float(t))[0] for t in back.t])
    assert back.ok
    assert np.max(np.abs(back.u2 - run.u2)) < 1e-6
    assert np.max(np.abs(back.u1 - run.u1)) < 1e-6
    assert np.max(np.abs(back["theta"] - theta)) * base.beam.L < 1e-6
