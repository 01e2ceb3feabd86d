"""The committed reference curves (docs/validation/references): converged, matched to their scenes, and the
comparison that measures runs against them (generator/validation)."""
from __future__ import annotations

import dataclasses
from itertools import pairwise

import numpy as np
import pytest

from generator.model.motion import Motion
from generator.model.scene import builtin
from generator.studies.validation import DOC_SCENES, scene_by_name
from generator.validation.compare import deviation
from generator.validation.reference import (CONVERGED_REL, Reference, committed, find_committed, physics_key,
                                            reference_files)

REFERENCES = {r.name: r for r in committed() if r.u3 is None}  # the planar ones (the 3-D: test_cable3d.py)


def test_every_docs_scene_has_its_reference():
    assert set(REFERENCES) == set(DOC_SCENES)
    for name in DOC_SCENES:
        found = find_committed(scene_by_name(name))
        assert found is not None and found.name == name


@pytest.mark.parametrize("name", DOC_SCENES)
def test_reference_ladder_converges_at_second_order(name):
    """Elements and step halve together from level to level; generalized-alpha is second order in the step,
    which dominates, so successive differences fall about fourfold (measured 3.6-4.05 over the last levels)."""
    ref = REFERENCES[name]
    records = ref.record["records"]
    diffs = [r["max_du2"] for r in records[1:]]
    assert all(b < a for a, b in pairwise(diffs)), diffs
    ratios = [r["ratio_du2"] for r in records[2:]]
    assert 3.0 < ratios[-1] < 5.0
    # where the last levels refine the step alone, the mesh error of the finest step is bounded apart and added
    mesh = ref.record.get("space_error_bound", 0.0)
    assert ref.record["est_error_rel"] == pytest.approx((diffs[-1] + mesh) / ref.peak_u2, rel=1e-6)
    # converged to 1e-5 of the peak, except the 1 s spin-up: 1.95e-5 by the last difference, 6e-6 by Richardson
    bound = 2e-5 if name == "cantilever-spin-up-1s" else CONVERGED_REL
    assert ref.error_rel < bound
    assert ref.record["converged"] == (ref.error_rel < CONVERGED_REL)


@pytest.mark.parametrize("name", DOC_SCENES)
def test_reference_curves_are_whole_and_start_at_rest(name):
    ref = REFERENCES[name]
    assert len(ref.t) == 3001 and ref.t[0] == 0.0 and ref.t[-1] == pytest.approx(30.0)
    np.testing.assert_allclose(np.diff(ref.t), 0.01, atol=1e-9)
    assert np.all(np.isfinite(ref.u1)) and np.all(np.isfinite(ref.u2))
    assert abs(ref.u2[0]) < 1e-12 and abs(ref.u1[0]) < 1e-12
    assert ref.record["physics_key"] == physics_key(scene_by_name(name))


def test_physics_key_ignores_the_discretisation_and_sees_the_physics():
    c = builtin("cantilever")
    assert physics_key(dataclasses.replace(c, name="other")) == physics_key(c)
    assert physics_key(dataclasses.replace(c, counts=builtin("simply-supported").counts)) == physics_key(c)
    assert physics_key(dataclasses.replace(c, motion=Motion("spin-up", 6.0, 14.0))) != physics_key(c)
    assert physics_key(dataclasses.replace(c, output_x=5.0)) != physics_key(c)
    assert find_committed(dataclasses.replace(c, output_x=5.0)) is None


def test_written_reference_reads_back(tmp_path):
    ref = REFERENCES["cantilever"]
    for name, text in reference_files(ref).items():
        (tmp_path / name).write_text(text)
    again = committed(tmp_path)[0]
    assert again.record == ref.record
    np.testing.assert_allclose(again.u2, ref.u2, rtol=1e-12, atol=1e-15)


def test_planar_curves_have_no_u3_and_a_3d_curve_reads_back_with_its_u3(tmp_path):
    """The u3 column is optional: the planar files load as before (u3 None, header t,u1,u2 written back) and a
    3-D reference writes and reads a fourth column."""
    planar = REFERENCES["cantilever"]
    assert planar.u3 is None and planar.peak_u3 is None
    assert reference_files(planar)["cantilever.csv"].startswith("t,u1,u2\n")
    t = np.round(np.arange(0, 11) * 0.01, 10)
    ref = Reference("made-up-3d", t, 0.1 * t, -t, {"est_error_rel": 1e-6}, u3=-2.0 * np.sin(t))
    for name, text in reference_files(ref).items():
        (tmp_path / name).write_text(text)
    assert (tmp_path / "made-up-3d.csv").read_text().startswith("t,u1,u2,u3\n")
    again = committed(tmp_path)[0]
    np.testing.assert_allclose(again.u3, ref.u3, rtol=1e-12, atol=1e-15)
    assert again.peak_u3 == pytest.approx(2.0 * np.sin(0.1))
    (tmp_path / "made-up-3d.csv").write_text("t,u1,u3\n0.00,0,0\n")
    with pytest.raises(ValueError, match="header"):
        committed(tmp_path)


def test_deviation_on_a_made_up_curve():
    t = np.round(np.arange(0, 301) * 0.01, 10)
    ref = Reference("made-up", t, 0.1 * np.sin(t), -2.0 * np.sin(t), {})
    u2 = ref.u2.copy()
    u2[100] += 0.02  # 1 % of the peak |u2| = 2 m (at t = 1 s, inside the "spin-up" of 1.5 s)
    u2[250] -= 0.06  # 3 %, after it
    d = deviation("m", (1, 1, 1, 1), t, ref.u1, u2, ref, spin_up_end=1.5)
    assert d.completed and d.rel_u2 == pytest.approx(0.06 / ref.peak_u2) and d.t_of_max_du2 == pytest.approx(2.5)
    assert d.spin_up_rel_u2 == pytest.approx(0.02 / ref.peak_u2) and d.rel_u1 == 0.0
    short = deviation("m", (1, 1, 1, 1), t[:120], ref.u1[:120], u2[:120], ref, completed=True)
    assert not short.completed and short.t_last == pytest.approx(1.19) and short.rel_u2 == pytest.approx(0.01)
    bad = u2.copy()
    bad[5] = np.nan
    assert deviation("m", (1, 1, 1, 1), t, ref.u1, bad, ref).rel_u2 == np.inf
    with pytest.raises(ValueError, match="output times"):
        deviation("m", (1, 1, 1, 1), t + 0.005, ref.u1, u2, ref)


def test_a_3d_deviation_measures_u3_on_the_peak_of_u3():
    t = np.round(np.arange(0, 301) * 0.01, 10)
    ref = Reference("made-up-3d", t, 0.1 * np.sin(t), -2.0 * np.sin(t), {}, 0.5 * np.sin(t))
    u3 = ref.u3.copy()
    u3[200] += 0.01  # 2 % of the peak |u3|, 0.5 % of the peak |u2|
    d = deviation("m", (1, 1, 1, 1, 1, 0, 1), t, ref.u1, ref.u2, ref, u3=u3)
    assert d.max_du3 == pytest.approx(0.01) and d.rel_u3 == pytest.approx(0.01 / ref.peak_u3) and d.rel_u2 == 0.0
    assert deviation("m", (1, 1, 1, 1), t, ref.u1, ref.u2, ref).rel_u3 is None  # a planar run: no u3 bar


@pytest.mark.parametrize("name, precone", [("blade-gravity", 0.0), ("blade-gravity-precone", 5.0)])
def test_the_3d_references_are_found_by_their_scenes_physics(name, precone):
    """A 3-D scene's fingerprint holds its precone (and the rest of the blade), so each gravity scene finds its
    own curve, and the scene with another precone finds none."""
    scene = scene_by_name(name)
    found = find_committed(scene)
    assert found is not None and found.name == name and found.u3 is not None
    assert found.record["physics_key"] == physics_key(scene)
    other = scene.replace({"beam.precone": precone + 1.0})
    assert physics_key(other) != physics_key(scene) and find_committed(other) is None
