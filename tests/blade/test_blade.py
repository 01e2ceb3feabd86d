"""The 3-D beam (generator/symbolic/blade.py): its derivation against LagrangesMethod, its pitch-coupled flap-lag
frequencies against the independent shooting oracle (tests/oracles/blade_eigen.py), and a planar motion staying
planar."""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import generator
from generator.checks import NAMED_COUNTS
from generator.contract import resolve_form
from generator.errors import InputError
from generator.model.scene import load_scene, scene_to_toml
from generator.runtime.params import parameter_values
from generator.symbolic.check import spatial_lagrange_counts
from generator.symbolic.derive import derive
from generator.symbolic.lagranges_method import lagranges_method
from tests.oracles.blade_eigen import HAMZA_CHERIF_TABLE2, coupled_flap_lag, static_twist, torsion_frequencies


@pytest.mark.parametrize("method", ["cl", "hdv", "nnc", "mixed"])
def test_the_3d_equations_are_lagranges_equations_of_their_energies(method):
    """M and f of the 3-D derivation (flap, twist, precone, the propeller moment and the twist couplings) are
    what sympy.physics.mechanics.LagrangesMethod forms from the same T - V: the derivation's own Lagrange step
    (sparse polynomials, the chain rule of Eqs. 19-20 for the mixed method) adds nothing and drops nothing."""
    s = derive(method, spatial_lagrange_counts(method))
    M, f = lagranges_method(s.coords, s.T - s.substituted_V())
    fd = s.substituted_f()
    assert all(sp.expand(M[i, j] - s.M[i, j]) == 0 for i in range(s.n) for j in range(s.n))
    assert all(sp.expand(f[i] - fd[i]) == 0 for i in range(s.n))
    assert s.n == 4 and s.spatial


PITCH_COUNTS = "axial=12,lag=12,flap=12"


@pytest.mark.slow
@pytest.mark.parametrize("pitch", [0.0, 30.0, 60.0, 90.0])
def test_pitch_couples_flap_and_lag_as_the_shooting_oracle_says(pitch):
    """EI_lag/EI_flap = 5 at a pitch of 0, 30, 60 and 90 degrees, gamma = 2 and 5: the first three lambda of the 3-D
    model (HDV, 12 modes per field) against the coupled flap-lag shooting solution, within 1e-4 relative.

    The oracle is inextensible, so the beam here is axially stiff (EA 100 times the paper's beam's): measured,
    the largest difference is then 9e-7 (gamma = 5); with the paper's EA it is 9.4e-5 at gamma = 5, the stretch
    the oracle lacks (and 1.5e-5 at gamma = 2)."""
    scene = load_scene("cantilever")
    EI = scene.beam.E * scene.beam.I
    scene = scene.replace({"modes.counts": PITCH_COUNTS, "beam.pitch": pitch, "beam.A": 100.0 * scene.beam.A,
                           "section.EI_lag": 5.0 * EI, "section.EI_flap": EI})
    scale = np.sqrt(scene.beam.rho * scene.beam.L**4 / EI)
    result = generator.frequencies(scene, omega=[2.0 / scale, 5.0 / scale], method="hdv", count=3)
    for gamma, got in zip((2.0, 5.0), np.array(result["frequencies"]) * scale, strict=True):
        np.testing.assert_allclose(got[:3], coupled_flap_lag(gamma, 5.0, pitch), rtol=1e-4)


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


def test_a_3d_kernel_of_a_polynomial_method_is_unrolled_or_tables():
    """The 3-D pointwise model is the exact method's alone: a 3-D kernel of another method above the unrolled
    form's size is the tables form, and an explicit quadrature form is bad input; exact is always quadrature."""
    assert resolve_form("hdv", (3, 3, 0, 0, 3, 0, 0)) == "unrolled"
    assert resolve_form("hdv", (12, 12, 0, 0, 12, 0, 0)) == "tables"
    assert resolve_form("mixed", (4, 4, 4, 4, 4, 3, 4)) == "unrolled"
    assert resolve_form("mixed", (5, 5, 5, 5, 5, 3, 5)) == "unrolled"
    assert resolve_form("mixed", (6, 6, 6, 6, 6, 3, 6)) == "tables"
    with pytest.raises(InputError, match="form quadrature"):
        resolve_form("hdv", (3, 3, 0, 0, 3, 0, 0), "quadrature")
    assert resolve_form("exact", (3, 3, 3, 3, 3, 0, 3)) == "quadrature"
    with pytest.raises(InputError, match="form unrolled"):
        resolve_form("exact", (3, 3, 3, 3, 3, 0, 3), "unrolled")


@pytest.mark.parametrize("method, counts", [("hdv", (2, 3, 0, 0, 2, 2, 0)), ("mixed", (2, 2, 2, 3, 3, 1, 2))])
def test_the_3d_tables_form_is_the_unrolled_form(method, counts):
    """rhs, Jacobian, outputs and energy of the two forms at random 3-D states and eight inputs, with pitch,
    precone, pre-twist and unequal stiffnesses and inertias bound as parameters."""
    scene = _blade_scene().replace({"modes.counts": ",".join(f"{k}={v}" for k, v in _named(counts).items())})
    ref = generator.kernel(method, counts, form="unrolled")
    tab = generator.kernel(method, counts, form="tables")
    par = parameter_values(ref.meta, scene)
    rng = np.random.default_rng(7)
    for _ in range(3):
        y = rng.normal(size=ref.states) * 1e-2
        u = rng.normal(size=8)
        for f in ("rhs", "jac", "out", "energy"):
            want = getattr(ref, f)(y, u, par)
            assert np.max(np.abs(getattr(tab, f)(y, u, par) - want)) <= 1e-12 * np.max(np.abs(want)), f


def _named(counts) -> dict[str, int]:
    return {n: c for n, c in zip(NAMED_COUNTS, counts, strict=True) if c}


def _blade_scene():
    """The paper's cantilever as a pitched, pre-twisted, preconed blade with unequal stiffnesses and inertias."""
    scene = load_scene("cantilever")
    EI = scene.beam.E * scene.beam.I
    return scene.replace({"beam.pitch": 20.0, "beam.precone": 4.0, "section.EI_lag": 3.0 * EI,
                          "section.EI_flap": EI, "section.GJ": 0.5 * EI, "section.flap_inertia": 1e-4,
                          "section.edge_inertia": 4e-4, "section.twist": [10.0, -5.0]})


def test_a_3d_scene_survives_its_toml_text_and_replace():
    """scene_to_toml writes every 3-D key (precone, pitch, the out-of-plane section, the field's third component,
    the named counts), so load_scene reads back an equal scene, and replace of another key keeps them."""
    scene = _blade_scene().replace({"base.acceleration": [0.0, 0.0, -9.81], "modes.counts": "axial=2,lag=3,flap=4"})
    path = Path(tempfile.mkdtemp()) / "blade.toml"
    path.write_text(scene_to_toml(scene))
    assert load_scene(path) == scene
    changed = scene.replace({"motion.Omega_s": 4.0})
    assert changed.blade == scene.blade and changed.counts == scene.counts
    assert changed.motion.base.acceleration_z == -9.81


@pytest.mark.slow
def test_hamza_cherif_flap_and_chord_rows_from_one_3d_scene():
    """Hamza-Cherif & Houmat (ICAS 2004) Table 2, slenderness 70: one isotropic 3-D scene gives both rows, its
    lowest lambda the chordwise lambda_1 and the next the flapwise one (HDV, 12 modes per field).

    Flap: within 1e-4 of the row (measured 8.6e-5 at most, at mu = 10). The flap modes feel the centrifugal
    tension alone, which every method carries, so the inextensible oracle gives the row too. Chord: the row is
    the extensible model's (tests/oracles/test_blade_eigen.py): the Coriolis coupling to the stretch lowers it,
    which HDV and mixed carry through u1. The 3-D model's chordwise lambda_1 is the planar HDV model's at the
    same counts (measured equal to 7 digits), 4.4e-5 to 1.5e-4 above the row, the 12 modes' truncation."""
    rows = HAMZA_CHERIF_TABLE2
    scene = load_scene("cantilever")
    b = scene.beam
    slender = scene.replace({"beam.I": b.A * (b.L / rows["slenderness"]) ** 2})
    scale = np.sqrt(b.rho * b.L**4 / (b.E * slender.beam.I))
    omega = [mu / scale for mu in rows["mu"]]
    spatial = generator.frequencies(slender.replace({"modes.counts": PITCH_COUNTS}), omega=omega, method="hdv",
                                    count=2)
    planar = generator.frequencies(slender, omega=omega, method="hdv", modes=(12, 12), count=1)
    lam3 = np.array(spatial["frequencies"]) * scale
    lam2 = np.array(planar["frequencies"]) * scale
    np.testing.assert_allclose(lam3[:, 1], rows["flap"], atol=1e-4, rtol=0)
    np.testing.assert_allclose(lam3[:, 0], lam2[:, 0], rtol=1e-9)
    assert np.all(lam3[:, 0] - np.array(rows["chord"]) < 2e-4)


def test_a_specialised_3d_kernel_name_fits_the_runtime_at_any_counts():
    """A 3-D kernel's name is long (seven counts and the form); specialised to a scene with a long name it gives
    up letters of the scene's name, never its fingerprint, and stays a name the build accepts."""
    from generator.contract import KERNEL_NAME_MAX, kernel_name, scene_tag
    from generator.runtime.build import _NAME_RE

    scene = _blade_scene().replace({"modes.counts": "axial=40,lag=40,flap=40,twist=40"})
    tag = scene_tag(scene)
    for method in ("exact", "mixed", "hdv"):
        name = kernel_name(method, scene.counts.as_tuple(), tag)
        assert len(name) <= KERNEL_NAME_MAX and _NAME_RE.match(name) and name.endswith(tag[-10:])


TORSION = {"GJ": 1.0, "flap_inertia": 1e-5, "edge_inertia": 1.6e-4}  # N m^2, kg m: the propeller term moves
SPIN = 6.0                                                                # omega_1^2 by 22 % at 6 rad/s


def _torsion_scene(pitch: float, twist_modes: int):
    return load_scene("cantilever").replace({"beam.pitch": pitch, "modes.counts": f"axial=2,lag=2,flap=2,twist={twist_modes}",
                                             **{f"section.{k}": v for k, v in TORSION.items()}})


@pytest.mark.parametrize("pitch", [0.0, 45.0, 90.0])
def test_torsional_frequencies_with_the_propeller_moment_are_the_closed_form(pitch):
    """A uniform blade at a steady 6 rad/s: omega_k^2 = (GJ/j_p)((2k-1) pi/2L)^2 + Omega^2 (j_n - j_c) cos 2 theta / j_p
    (tests/oracles/blade_eigen.py). The fixed-free twist modes are the uniform blade's own, so the first three
    are exact: each is in the 3-D model's spectrum to 1e-12 (measured 1.6e-15), about the steady state with its
    static twist; at 45 degrees the propeller term vanishes and at 0 and 90 it stiffens and softens."""
    scene = _torsion_scene(pitch, 3)
    got = np.array(generator.frequencies(scene, omega=[SPIN], method="hdv", count=20)["frequencies"]).ravel()
    want = torsion_frequencies(scene.beam.L, TORSION["GJ"], TORSION["flap_inertia"], TORSION["edge_inertia"], SPIN,
                               pitch, 3)
    for w in want:
        assert np.min(np.abs(got / w - 1.0)) < 1e-12, (w, got)


def test_the_propeller_moment_twists_a_pitched_blade_as_the_closed_form_says():
    """At a pitch of 30 degrees the propeller moment -1/2 Omega^2 (j_n - j_c) sin 2 theta twists the blade: the
    steady state's tip twist against the solution of GJ phi'' - k phi = -m0 (static_twist). The twist modes do
    not hold the uniform load's solution exactly, so it converges with their count: measured 2.3e-3 at 3 modes
    and 1.4e-4 at 8."""
    from generator.analysis.frequencies import kernel_dynamics, steady_state
    from generator.pipeline import kernel_for_run

    want = static_twist(10.0, 10.0, TORSION["GJ"], TORSION["flap_inertia"], TORSION["edge_inertia"], SPIN, 30.0)
    error = {}
    for modes in (3, 8):
        scene = _torsion_scene(30.0, modes)
        dyn = kernel_dynamics(kernel_for_run(scene, "hdv", specialize=False), scene)
        state = steady_state(dyn, SPIN, scene.beam.L)
        tip = dyn.out(dyn.full_state(state.q), dyn.inputs(SPIN))[3]
        error[modes] = abs(tip / want - 1.0)
    assert error[3] < 5e-3 and error[8] < 3e-4 and error[8] < 0.1 * error[3]
