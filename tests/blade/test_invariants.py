"""Invariants of the 3-D beam that need no reference (issue 27): the Jacobi integral under a constant spin with
gravity along the spin axis, and the pitch that turns the section by 90 degrees with its stiffnesses and inertias
swapped, which is the same physical beam."""
from __future__ import annotations

import numpy as np
import pytest

import generator
from tests.blade.test_blade import _blade_scene

COUNTS = "axial=2,lag=3,flap=2,twist=2"     # the kernel tests/blade/test_blade.py builds, with twist


@pytest.fixture(scope="module")
def gravity_scene():
    """The pitched, preconed, pre-twisted blade with gravity -9.81 m/s^2 along the spin axis, released straight."""
    return _blade_scene().replace({"modes.counts": COUNTS, "base.acceleration": [0.0, 0.0, -9.81]})


def test_jacobi_integral_is_conserved_under_gravity_along_the_spin_axis(gravity_scene):
    """At a constant spin the field along a3 is constant in frame A, so h = T2 - T0 + V (V with gravity's
    potential) is conserved while the blade swings 1.6 m in flap. Measured over 20 s (HDV): drift 5.9e-7 J at
    rtol 1e-6 and 1.7e-9 J at 1e-8 against an exchange of 795 J in T; the bound is 50 rtol times the exchange,
    and the tighter tolerance must cut the drift tenfold (measured 356x)."""
    scene = gravity_scene.replace({"motion.profile": "constant", "motion.Omega_s": 3.0})
    runs = {rtol: generator.simulate(scene, method="hdv", rtol=rtol, atol=1e-2 * rtol, t_end=10.0, dt_out=0.05,
                                     energy=True) for rtol in (1e-6, 1e-8)}
    drift = {}
    for rtol, r in runs.items():
        assert r.ok and r.columns == ["t", "u1", "u2", "u3", "phi", "T", "V", "h"]
        exchange = float(np.ptp(r["T"]))
        drift[rtol] = float(np.max(np.abs(r["h"] - r["h"][0])))
        assert drift[rtol] < 50 * rtol * exchange
        assert np.ptp(r["u3"]) > 1.0 and np.ptp(r["phi"]) > 0.0     # gravity swings flap; pitch couples twist
        assert np.ptp(r["T"] + r["V"]) > 1e3 * drift[rtol]             # the drive works: only h is conserved
    assert drift[1e-8] < 0.1 * drift[1e-6]


def test_pitch_plus_90_degrees_with_swapped_stiffnesses_and_inertias_is_the_same_beam(gravity_scene):
    """Turning the section by 90 degrees maps the chord c to the normal n: EI_lag c c^T + EI_flap n n^T and the
    mass moments j_c, j_n describe the same section when the two stiffnesses and the two inertias are swapped.
    The spin-up with gravity gives the same u1, u2, u3, phi to rounding (measured 1.6e-14 of the peak |u3|)."""
    blade = gravity_scene.blade
    swapped = gravity_scene.replace({
        "beam.pitch": blade.pitch + 90.0, "section.EI_lag": list(blade.EI_flap),
        "section.EI_flap": list(blade.EI_lag), "section.flap_inertia": list(blade.edge_inertia),
        "section.edge_inertia": list(blade.flap_inertia)})
    assert swapped.blade != blade
    a, b = (generator.simulate(s, method="hdv", t_end=4.0, rtol=1e-8, atol=1e-10) for s in (gravity_scene, swapped))
    assert a.ok and b.ok
    for name in ("u1", "u2", "u3", "phi"):
        peak = np.max(np.abs(a[name]))
        assert peak > 0.0
        assert np.max(np.abs(a[name] - b[name])) <= 1e-11 * peak, name
