"""Which kernel a run uses (pipeline.choose_specialize): the specialised kernel where it is ready, else the general
one where it can run the scene, with one notice; the two agree to the integration tolerance."""
from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from generator import api, pipeline, progress
from generator.errors import InputError
from generator.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "docs" / "scenes"
OWN_SCENE = """name = "{name}"
[beam]
L = 8.0
hub_radius = 0.5
[motion]
profile = "spin-up"
Omega_s = 4.0
T_s = 10.0
[tip]
mass = 0.5
[modes]
counts = [{n}, {n}, {n}, {n}]
[run]
t_end = 2.0
"""


def own_scene(tmp_path: Path, name: str, n: int = 5) -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(OWN_SCENE.format(name=name, n=n))
    return path


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    """A kernel cache of its own: nothing in it is ready, but what generated/ holds."""
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(pipeline, "_FRESH", {})
    monkeypatch.setattr(pipeline, "_NOTIFIED", set())
    return tmp_path / "cache"


def choose(scene, **kw) -> tuple[bool, list[str]]:
    """choose_specialize's answer and the notice lines it printed."""
    out = io.StringIO()
    with progress.reporting(out):
        picked = pipeline.choose_specialize(scene, **kw)
    return picked, out.getvalue().splitlines()


def test_a_paper_scene_runs_on_its_committed_specialised_kernel(empty_cache):
    assert choose(load_scene("cantilever")) == (True, [])
    assert choose(load_scene("simply-supported"), method="hdv") == (True, [])


def test_a_new_scene_runs_on_the_general_kernel_with_one_notice(empty_cache, tmp_path):
    scene = load_scene(str(own_scene(tmp_path, "fresh-beam")))
    picked, lines = choose(scene)
    assert picked is False
    assert len(lines) == 1 and lines[0].startswith("running on the general kernel mixed_5_5_5_5; the one specialised "
                                                   "to fresh-beam is not built yet: --kernel specialised")
    assert f"{pipeline.SPECIALISED_RUN_RATIO:.2f}x the time" in lines[0]
    assert choose(scene) == (False, [])  # once per process and scene
    # the paper's scene at counts it has no committed kernel of: not ready either
    assert choose(load_scene("cantilever"), counts=(3, 3, 3, 3))[0] is False


def test_once_the_specialised_kernel_is_built_auto_uses_it(empty_cache, tmp_path):
    scene = load_scene(str(own_scene(tmp_path, "built-beam", n=2)))
    assert choose(scene)[0] is False
    api.kernel_sources("mixed", scene=scene, specialize=True)  # generated and stored in the (empty) cache
    pipeline._FRESH.clear()  # found in the cache, as a later process finds it
    assert choose(scene) == (True, [])


def test_explicit_choices_are_kept(empty_cache, tmp_path):
    scene = load_scene(str(own_scene(tmp_path, "told-beam")))
    assert choose(scene, specialize=True) == (True, [])
    assert choose(load_scene("cantilever"), specialize=False) == (False, [])
    with pytest.raises(InputError, match="specialize: True, False or 'auto'"):
        pipeline.choose_specialize(scene, specialize="sometimes")


def test_a_scene_the_general_kernel_cannot_run_gets_its_specialised_kernel(empty_cache):
    """A tabulated section in the quadrature form (the exact method's only form): the general kernel's nodes do not
    follow the table's rows, so auto builds the specialised kernel, and the run says so."""
    scene = load_scene(str(SCENES / "section-table.toml"))
    assert choose(scene, method="exact") == (True, [])
    assert choose(scene, method="mixed")[0] is False  # the unrolled form takes a section as integrals: general
    result = api.simulate(scene, method="exact", counts=(2, 2, 2, 2), backend="numpy", t_end=0.2)
    assert result.ok and result.stats["kernel_kind"] == "specialised"
    assert result.stats["kernel"].startswith("exact_2_2_2_2_quad__section_table_")


def test_the_general_kernel_agrees_with_the_specialised_one_to_the_integration_tolerance(tmp_path):
    """Same equations, the scene's numbers folded in or bound at run time: the two runs differ by rounding and the
    step sequence it perturbs, far below the error the tolerance allows each (rtol of the peak)."""
    rtol = 1e-6
    for scene in (load_scene("cantilever"), load_scene(str(own_scene(tmp_path, "agree-beam", n=3)))):
        general = api.simulate(scene, specialize=False, rtol=rtol, t_end=10.0)
        special = api.simulate(scene, specialize=True, rtol=rtol, t_end=10.0)
        assert general.ok and special.ok
        assert general.stats["kernel_kind"] == "general" and "__" not in general.stats["kernel"]
        assert special.stats["kernel_kind"] == "specialised" and "__" in special.stats["kernel"]
        peak = np.max(np.abs(special.u2))
        assert peak > 0.1  # the spin-up bends the beam: a real comparison
        assert np.max(np.abs(general.u2 - special.u2)) <= rtol * peak
        assert np.max(np.abs(general.u1 - special.u1)) <= rtol * np.max(np.abs(special.u1))


def test_the_command_line_says_which_kernel_ran(tmp_path):
    scene = own_scene(tmp_path, "cli-beam")
    env = dict(os.environ, BEAMGEN_CACHE_DIR=str(tmp_path / "cache"))
    base = [sys.executable, "-m", "generator", "simulate", str(scene), "--backend", "numpy", "--t-end", "0.05",
            "--out", str(tmp_path / "out.csv")]
    proc = subprocess.run(base, capture_output=True, text=True, env=env, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert lines[0].startswith("running on the general kernel mixed_5_5_5_5; the one specialised to cli-beam")
    assert lines[-1] == "kernel: mixed_5_5_5_5 (general)"
    quiet = subprocess.run(base + ["--quiet"], capture_output=True, text=True, env=env, cwd=ROOT)
    assert quiet.returncode == 0 and quiet.stderr == ""
    told = subprocess.run(base + ["--kernel", "general"], capture_output=True, text=True, env=env, cwd=ROOT)
    assert told.stderr.splitlines() == ["kernel: mixed_5_5_5_5 (general)"]
    both = subprocess.run(base + ["--kernel", "specialised", "--no-specialize"], capture_output=True, text=True,
                          env=env, cwd=ROOT)
    assert both.returncode == 2 and len(both.stderr.splitlines()) == 1 and "--no-specialize" in both.stderr
