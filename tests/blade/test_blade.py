"""The 3-D beam (generator/symbolic/blade.py): its derivation against LagrangesMethod, its pitch-coupled flap-lag
frequencies against the independent shooting oracle (tests/oracles/blade_eigen.py), and a planar motion staying
planar."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import generator
from generator.model.scene import load_scene
from generator.symbolic.derive import derive
from generator.symbolic.lagranges_method import lagranges_method
from tests.oracles.blade_eigen import coupled_flap_lag


@pytest.mark.parametrize("method, counts", [("cl", (1, 1, 0, 0, 1, 1, 0)), ("hdv", (1, 1, 0, 0, 1, 1, 0)),
                                            ("nnc", (1, 1, 0, 0, 1, 1, 0)), ("mixed", (1, 1, 1, 1, 1, 1, 1))])
def test_the_3d_equations_are_lagranges_equations_of_their_energies(method, counts):
    """M and f of the 3-D derivation (flap, twist, precone, the propeller moment and the twist couplings) are
    what sympy.physics.mechanics.LagrangesMethod forms from the same T - V: the derivation's own Lagrange step
    (sparse polynomials, the chain rule of Eqs. 19-20 for the mixed method) adds nothing and drops nothing."""
    s = derive(method, counts)
    M, f = lagranges_method(s.coords, s.T - s.substituted_V())
    fd = s.substituted_f()
    assert all(sp.expand(M[i, j] - s.M[i, j]) == 0 for i in range(s.n) for j in range(s.n))
    assert all(sp.expand(f[i] - fd[i]) == 0 for i in range(s.n))
    assert s.n == 4 and s.spatial


PITCHED = {"modes.counts": "axial=8,lag=8,flap=8", "beam.pitch": 30.0}


def _pitched_scene():
    scene = load_scene("cantilever")
    EI = scene.beam.E * scene.beam.I
    return scene.replace({**PITCHED, "section.EI_lag": 5.0 * EI, "section.EI_flap": EI}), EI


def test_pitch_couples_flap_and_lag_as_the_shooting_oracle_says():
    """EI_lag/EI_flap = 5 at a pitch of 30 degrees, gamma = 2: the first three lambda of the 3-D model (HDV, 8 modes
    per field) against the coupled flap-lag shooting solution, within 1e-4 relative (the oracle is inextensible; the
    paper's beam is slender, L/k = 447, so its stretch moves them by less)."""
    scene, EI = _pitched_scene()
    scale = np.sqrt(scene.beam.rho * scene.beam.L**4 / EI)
    result = generator.frequencies(scene, omega=[2.0 / scale], method="hdv", count=3)
    got = np.array(result["frequencies"]).ravel()[:3] * scale
    want = np.array(coupled_flap_lag(2.0, 5.0, 30.0))
    np.testing.assert_allclose(got, want, rtol=1e-4)


def test_a_3d_scene_with_no_out_of_plane_input_stays_planar():
    """An isotropic, unpitched 3-D scene spun up with no field along the spin axis: nothing drives flap, so
    u3 stays zero to rounding, and u2 is the planar kernel's to the integration tolerance."""
    planar = load_scene("cantilever")
    spatial = planar.replace({"modes.counts": "axial=3,lag=3,flap=3"})
    assert spatial.spatial and not planar.spatial
    a = generator.simulate(spatial, method="hdv", t_end=3.0, rtol=1e-9, atol=1e-12)
    b = generator.simulate(planar, method="hdv", modes=(3, 3, 3, 3), t_end=3.0, rtol=1e-9, atol=1e-12)
    assert a.ok and b.ok
    assert np.max(np.abs(a["u3"])) <= 1e-12 * np.max(np.abs(a.u2))
    np.testing.assert_allclose(a.u2, b.u2, atol=1e-7 * np.max(np.abs(b.u2)))
