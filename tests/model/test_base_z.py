"""The root's motion along the spin axis in scene files (``[base] amplitude = [ax, ay, az]``, a table's fourth
column Z; generator/model/scene.py): it makes a scene 3-D, enters the inputs as v3 and v3_dot, survives
scene_to_toml and replace, and bad values are one-line input errors naming the key."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from generator.errors import InputError
from generator.model.motion import FORMAT, FORMAT_Z
from generator.model.scene import load_scene, scene_from_dict, scene_to_toml

HARMONIC = {"name": "heave", "motion": {"profile": "constant", "Omega_s": 0.0},
            "base": {"profile": "harmonic", "amplitude": [0.0, 0.0, 0.01], "frequency": 0.05}}


def test_a_z_amplitude_makes_the_scene_3d_and_gives_v3():
    scene = scene_from_dict(HARMONIC)
    assert scene.spatial and scene.counts.spatial
    assert scene.motion.program()[0] == FORMAT_Z
    assert scene.motion.nonzero_inputs == {"omega3", "v3", "v3_dot"}
    w = 2 * math.pi * 0.05
    u = scene.motion.inputs(3.0)
    assert u[6] == pytest.approx(0.01 * w * math.cos(3 * w), rel=1e-14)
    assert u[7] == pytest.approx(-0.01 * w * w * math.sin(3 * w), rel=1e-14)
    planar = scene_from_dict({**HARMONIC, "base": {**HARMONIC["base"], "amplitude": [0.0, 0.01, 0.0]}})
    assert not planar.spatial and planar.motion.program()[0] == FORMAT


def test_a_z_scene_survives_its_toml_text_and_replace(tmp_path):
    scene = scene_from_dict({**HARMONIC, "base": {**HARMONIC["base"], "acceleration": [0.0, 0.0, -9.81]}})
    path = tmp_path / "heave.toml"
    path.write_text(scene_to_toml(scene))
    assert load_scene(path) == scene
    changed = scene.replace({"base.frequency": 0.1})
    assert changed.motion.base.amplitude == (0.0, 0.0, 0.01) and changed.spatial
    assert scene.replace({"base.amplitude": [0.0, 0.02, 0.0]}).spatial  # the field's gz keeps it 3-D


def test_a_table_with_a_z_column_is_read_and_makes_the_scene_3d(tmp_path):
    rows = [(0.0, 0.0, 0.0, 0.0), (1.0, 0.001, 0.0, 0.002), (2.0, 0.0, 0.0, -0.001), (3.0, 0.0, 0.0, 0.0)]
    (tmp_path / "z.csv").write_text("t, X, Y, Z\n" + "".join(", ".join(map(repr, r)) + "\n" for r in rows))
    (tmp_path / "planar.csv").write_text("".join(", ".join(map(repr, r[:3])) + "\n" for r in rows))
    base = {"name": "z", "base": {"profile": "table", "file": "z.csv"}}
    scene = scene_from_dict(base, tmp_path)
    assert scene.spatial and scene.motion.base.table == tuple(rows)
    ev_z = scene.motion.inputs(1.0)
    assert ev_z[6] != 0.0 and scene.motion.program()[0] == FORMAT_Z
    planar = scene_from_dict({"name": "z", "base": {"profile": "table", "file": "planar.csv"}}, tmp_path)
    assert not planar.spatial and planar.motion.program()[0] == FORMAT
    np.testing.assert_array_equal(planar.motion.inputs(1.0)[:6], ev_z[:6])  # the in-plane path is the same


@pytest.mark.parametrize("amplitude, message", [
    ([0.0, 0.0, "a"], r"base.amplitude\[2\] must be a finite number"),
    ([0.0, 0.0, math.inf], r"base.amplitude\[2\]"),
    ([0.0, 0.0, 0.0, 0.0], r"base.amplitude must be \[ax, ay\] or \[ax, ay, az\]"),
])
def test_a_bad_z_amplitude_is_a_one_line_input_error(amplitude, message):
    with pytest.raises(InputError, match=message) as info:
        scene_from_dict({**HARMONIC, "base": {**HARMONIC["base"], "amplitude": amplitude}})
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("text, message", [
    ("0, 0, 0, 0\n1, 0, 0\n", "line 2: expected 4 numbers as on the first row, got 3"),
    ("0, 0, 0, 0, 0\n1, 0, 0, 0, 0\n", r"line 1: expected 3 to 4 numbers \(t, X, Y, Z\), got 5"),
    ("0, 0, 0, 0\n1, 0, 0, nan\n", "line 2: numbers must be finite"),
])
def test_a_bad_z_table_is_a_one_line_input_error(tmp_path: Path, text, message):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(InputError, match=message) as info:
        scene_from_dict({"name": "z", "base": {"profile": "table", "file": "bad.csv"}}, tmp_path)
    assert "\n" not in str(info.value) and "base.file" in str(info.value)
