"""Varying a scene in Python (issue 25): ``Scene.replace`` takes the dotted keys of a scene file and a sweep's axes,
shares the sweep's resolution of them (model.scene.vary), and validates the result as a scene file is."""
from __future__ import annotations

from pathlib import Path

import pytest

from generator.errors import InputError
from generator.model.scene import builtin, load_file, scene_from_dict
from generator.studies.sweep.spec import point_scene, points, sweep_from_dict

RICH = {"name": "rich", "beam": {"L": 8.0, "hub_radius": 0.5}, "tip": {"mass": 1.5, "inertia": 0.2},
        "motion": {"profile": "harmonic", "Omega_0": 1.0, "amplitude": 0.5, "frequency": 0.3},
        "base": {"acceleration": [0.0, -9.81]}, "section": {"EI": [14000.0, -2000.0]},
        "modes": {"counts": [3, 3, 2, 2]}, "run": {"t_end": 4.0}}


def test_replace_sets_the_dotted_keys_and_keeps_the_rest():
    base = builtin("cantilever")
    varied = base.replace({"tip.mass": 0.6, "motion.Omega_s": 4.0})
    assert varied.tip.mass == 0.6 and varied.tip.inertia == 0.0 and varied.motion.Omega_s == 4.0
    assert base.tip is None and base.motion.Omega_s == 6.0  # the scene itself is left as it was
    assert varied.bending_family != base.bending_family  # the tip body changes the boundary condition's modes
    assert (varied.beam, varied.motion.T_s, varied.counts, varied.t_end) == (base.beam, 15.0, base.counts, 30.0)
    assert base.replace({"modes.counts": 3}).counts.as_tuple() == (3, 3, 3, 3)  # a sweep's shorthand too
    rich = scene_from_dict(RICH)
    assert rich.replace({}) == rich  # nothing changed: an equal scene, every feature kept
    assert rich.replace({"beam.hub_radius": 1.0}).hub_radius == 1.0


def test_replace_validates_as_a_scene_file_does(tmp_path: Path):
    base = builtin("cantilever")
    for key, value, toml in (("tip.mass", -1.0, "[tip]\nmass = -1.0\n"), ("beam.E", 0.0, "[beam]\nE = 0.0\n"),
                             ("tip.mas", 1.0, "[tip]\nmas = 1.0\n"), ("motion.profile", "wobble",
                                                                     '[motion]\nprofile = "wobble"\n')):
        path = tmp_path / "scene.toml"
        path.write_text(toml)
        with pytest.raises(InputError) as from_file:
            load_file(path)
        with pytest.raises(InputError) as from_python:
            base.replace({key: value})
        said = str(from_python.value)
        assert "\n" not in said and key.split(".")[-1] in said
        assert str(from_file.value) == f"{path}: {said}"  # the same check, word for word, but the file's name
    with pytest.raises(InputError, match=r"^beam\.L\.x: L is not a table of the scene$"):
        base.replace({"beam.L.x": 1.0})
    with pytest.raises(InputError, match=r"^a scene key is a dotted string such as 'tip.mass', got 3 \(integer\)$"):
        base.replace({3: 1.0})
    with pytest.raises(InputError, match=r"^replace: give a dict of scene-file keys"):
        base.replace([("tip.mass", 1.0)])


def test_a_sweep_point_is_the_base_scene_replaced():
    spec = sweep_from_dict({"scene": "cantilever", "axes": {"tip.mass": [0.0, 0.6], "motion.Omega_s": [4.0],
                                                            "modes.counts": [2]}})
    for k, point in enumerate(points(spec)):
        scene, method = point_scene(spec, point, k)
        assert method == "mixed" and scene == builtin("cantilever").replace(point)


def test_a_scene_with_table_files_is_refused_in_one_line(tmp_path: Path):
    (tmp_path / "omega.csv").write_text("t,omega\n0,0\n1,2\n2,2\n")
    (tmp_path / "scene.toml").write_text('[motion]\nprofile = "table"\nfile = "omega.csv"\n')
    with pytest.raises(InputError, match=r"^replace: .*table file"):
        load_file(tmp_path / "scene.toml").replace({"tip.mass": 1.0})
