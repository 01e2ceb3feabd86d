"""The 3-D references (generator/validation/exudyn_cable3d.py, docs/validation.md "The 3-D references"): the
committed curves of docs/validation/references/blade-gravity*.csv without Exudyn, and the model itself against the
planar reference and a closed form where Exudyn is installed (CI has no Exudyn: those are skipped there)."""
from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest

from generator.paths import REPO_REFERENCES
from generator.validation.exudyn_cable3d import beam_from_scene_file
from generator.validation.reference import committed, exudyn_available

SCENES = REPO_REFERENCES.parent / "scenes"
REFERENCES_3D = {r.name: r for r in committed() if r.u3 is not None}
NAMES = ("blade-gravity", "blade-gravity-precone")
needs_exudyn = pytest.mark.skipif(not exudyn_available(), reason="Exudyn is not installed (the validate extra)")


def test_the_3d_references_are_committed_with_their_scenes():
    assert set(REFERENCES_3D) == set(NAMES)
    for name in NAMES:
        assert (SCENES / f"{name}.toml").is_file()
        assert REFERENCES_3D[name].record["scene_file"] == f"docs/validation/scenes/{name}.toml"


@pytest.mark.parametrize("name", NAMES)
def test_3d_reference_is_the_model_of_its_scene_file(name):
    """The record's beam is the one the scene file gives (read with tomllib, as the reference run did)."""
    ref = REFERENCES_3D[name]
    beam, t_end, scene_name = beam_from_scene_file(SCENES / f"{name}.toml")
    rec = ref.record["beam"]
    assert scene_name == name and t_end == ref.record["t_end"] == 30.0
    assert (rec["rho"], rec["EA"], rec["EI"], rec["L"], rec["output_x"]) == (beam.rho, beam.EA, beam.EI, beam.L,
                                                                           beam.output_x)
    assert rec["precone_deg"] == pytest.approx(math.degrees(beam.precone)) and tuple(rec["gravity"]) == beam.gravity
    assert rec["precone_deg"] == pytest.approx(5.0 if name.endswith("precone") else 0.0)


@pytest.mark.parametrize("name", NAMES)
def test_3d_reference_curve_is_whole_and_starts_at_rest(name):
    ref = REFERENCES_3D[name]
    assert len(ref.t) == 3001 and ref.t[0] == 0.0 and ref.t[-1] == pytest.approx(30.0)
    np.testing.assert_allclose(np.diff(ref.t), 0.01, atol=1e-9)
    for u in (ref.u1, ref.u2, ref.u3):
        assert np.all(np.isfinite(u)) and abs(u[0]) < 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_3d_reference_ladder_converges(name):
    """Elements and step halve together; every component's difference to the previous level falls from level to
    level, and the last one is below 1e-4 of that component's peak (the issue's aim, 0.01 %; measured 5.9e-5 and
    5.8e-5 in u2, 2.8e-5 in u3)."""
    rec = REFERENCES_3D[name].record
    levels = rec["records"]
    for c in ("u2", "u3"):
        diffs = [r[f"max_d{c}"] for r in levels[1:]]
        assert all(b < a for a, b in pairwise(diffs)), (c, diffs)
    last = levels[-1]
    peak = max(last["peak_abs_u2"], last["peak_abs_u3"])
    assert rec["est_error_rel"] == pytest.approx(max(last[f"max_d{c}"] for c in ("u1", "u2", "u3")) / peak)
    assert last["max_du2"] < 1e-4 * last["peak_abs_u2"] and last["max_du3"] < 1e-4 * last["peak_abs_u3"]
    ref = REFERENCES_3D[name]
    assert max(ref.peak_u2, ref.peak_u3) == pytest.approx(peak, rel=1e-12)


def clamped_free_tip_response(t: np.ndarray, g: float, rho: float, EI: float, L: float,
                              modes: int = 20) -> np.ndarray:
    """w(L, t) of a linear Euler-Bernoulli cantilever released straight and at rest at t = 0 under the uniform
    field g: sum over the clamped-free modes phi_k (cos b cosh b + 1 = 0) of
    g Gamma_k phi_k(L) (1 - cos w_k t) / w_k^2, Gamma_k = int phi_k / int phi_k^2, w_k = (b_k / L)^2 sqrt(EI/rho)."""
    xi = np.linspace(0.0, 1.0, 4001)
    out = np.zeros_like(t)
    for k in range(1, modes + 1):
        b = (k - 0.5) * math.pi
        for _ in range(50):  # Newton on cos b + 1 / cosh b = 0
            b -= (math.cos(b) + 1.0 / math.cosh(b)) / (-math.sin(b) - math.tanh(b) / math.cosh(b))
        one_minus_sigma = (math.sin(b) - math.cos(b) - math.exp(-b)) / (math.sinh(b) + math.sin(b))
        sigma = 1.0 - one_minus_sigma
        # cosh(b xi) - sigma sinh(b xi) written without the cancellation of the large exponentials
        phi = (0.5 * (one_minus_sigma * np.exp(b * xi) + (1.0 + sigma) * np.exp(-b * xi))
               - np.cos(b * xi) + sigma * np.sin(b * xi))
        w = (b / L) ** 2 * math.sqrt(EI / rho)
        gamma = np.trapezoid(phi, xi) / np.trapezoid(phi ** 2, xi)
        out += g * gamma * phi[-1] / w ** 2 * (1.0 - np.cos(w * t))
    return out


def test_modal_sum_gives_the_static_sag():
    """The helper below, at its first mode's half period (the linear peak, twice the static deflection, mostly
    mode 1): close to 2 rho g L^4 / (8 EI)."""
    w1 = (1.8751040687 / 10.0) ** 2 * math.sqrt(1.4e4 / 1.2)
    peak = clamped_free_tip_response(np.array([math.pi / w1]), -9.81, 1.2, 1.4e4, 10.0)[0]
    assert peak == pytest.approx(-2 * 1.2 * 9.81 * 1e4 / (8 * 1.4e4), rel=0.02)


@pytest.mark.parametrize("name", NAMES)
def test_released_beam_follows_linear_modal_theory_while_its_deflection_is_small(name):
    """Over the first 0.2 s the tip falls 0.28 m (a slope under 0.04: geometric nonlinearity of order 1e-3) and
    the hub has turned less than 1e-5 rad: the reference's u3 is the linear modal response to the field's
    component g cos(beta) along b3 (within 1e-3 of it)."""
    ref = REFERENCES_3D[name]
    rec = ref.record["beam"]
    beta = math.radians(rec["precone_deg"])
    t = ref.t[1:21]
    linear = clamped_free_tip_response(t, -9.81 * math.cos(beta), rec["rho"], rec["EI"], rec["L"])
    np.testing.assert_allclose(ref.u3[1:21], linear, rtol=1e-3)


# ------------------------------------------------------------------------------------------ with Exudyn
@needs_exudyn
@pytest.mark.slow
def test_3d_cable_without_gravity_and_precone_is_the_planar_reference():
    """beta = 0, no gravity: the 3-D cable is the planar one; at 32 elements and step 5e-4 s (the planar
    ladder's level 3, 2.5e-6 m from its finest) it reproduces the committed reference of the paper's spin-up
    (cantilever) to 1e-5 m, and stays in the plane (u3 = 0)."""
    from generator.model.scene import builtin
    from generator.validation.exudyn_cable3d import Cable3DBeam, solve
    from generator.validation.reference import ProgramAngle, find_committed

    scene = builtin("cantilever")
    ref = find_committed(scene)
    b = scene.beam
    beam = Cable3DBeam(b.rho, b.E * b.A, b.E * b.I, b.L, float(scene.output_x),
                       angle=ProgramAngle(scene.motion.program()))
    sol = solve(beam, float(scene.t_end), 0.01, 32, 5e-4)
    np.testing.assert_allclose(sol["t"], ref.t, atol=1e-9)
    assert np.max(np.abs(sol["u2"] - ref.u2)) < 1e-5
    assert np.max(np.abs(sol["u1"] - ref.u1)) < 1e-5
    assert np.max(np.abs(sol["u3"])) < 1e-12


@needs_exudyn
def test_geometrically_exact_3d_beam_gives_the_torsional_frequency():
    """ObjectBeamGeometricallyExact (rigid-body nodes): the first torsional frequency of a clamped-free steel
    shaft against sqrt(G / rho) / (4 L), converging at second order in the element length."""
    from generator.validation.exudyn_cable3d import torsion_frequency

    coarse, fine = torsion_frequency(elements=8), torsion_frequency(elements=16)
    assert fine["share"] > 0.99
    assert abs(fine["rel_error"]) < 1e-3
    assert 3.5 < coarse["rel_error"] / fine["rel_error"] < 4.5


def test_docs_page_holds_the_3d_section_of_the_committed_references():
    """docs/validation.md's section is the one the committed records give (validation_docs.cable3d_section)."""
    from generator.studies.validation_docs import cable3d_section

    lines = cable3d_section()
    assert all(any(line.startswith(f"| {name} |") for line in lines) for name in NAMES)
    page = (REPO_REFERENCES.parent.parent / "validation.md").read_text()
    assert "\n".join(lines) in page
