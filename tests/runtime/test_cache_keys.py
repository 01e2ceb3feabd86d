"""The kernel caches' keys and their damaged entries, beyond tests/runtime/test_build.py (the library cache: source,
flags, compiler, headers; damaged and concurrent builds) and test_faults.py: a changed template or derivation
feature is another kernel, and a half-written source-cache entry is regenerated, not used."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from generator import api, pipeline
from generator.contract import check_fits
from generator.errors import InputError
from generator.model.scene import scene_from_dict
from generator.runtime import build
from generator.runtime import cache as source_cache

SMALL = ("cl", (1, 1, 1, 1))  # generated in well under a second


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(pipeline, "_FRESH", {})  # nothing generated earlier in this process
    return tmp_path / "cache"


def test_a_changed_template_changes_the_source_caches_key(tmp_path, monkeypatch):
    """A source-cache entry is valid only for the code that wrote it (its fingerprint): one edited byte of a kernel
    template makes every entry stale. Checked on a copy of the package and its templates."""
    from generator.paths import PACKAGE, template_root

    package = tmp_path / "generator"
    shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    templates = tmp_path / "templates"
    shutil.copytree(template_root(), templates, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(source_cache, "PACKAGE", package)
    monkeypatch.setattr(source_cache, "template_root", lambda: templates)
    fingerprint = source_cache.generator_fingerprint.__wrapped__  # uncached
    before = fingerprint()
    template = sorted(templates.rglob("*.j2"))[0]
    template.write_text(template.read_text() + "{# edited #}\n")
    assert fingerprint() != before


def test_a_derivation_feature_is_another_kernel_with_another_library(cache):
    """A tip body's rotary inertia adds terms to T: the kernel derived with it has another name, other sources and
    another library entry, and the kernel derived without it refuses a scene that needs it."""
    plain_meta, plain, _ = api.kernel_sources(*SMALL)
    rotary_meta, rotary, _ = api.kernel_sources(*SMALL, features={"tip_inertia"})
    assert plain_meta["kernel"] == "cl_1_1" and rotary_meta["kernel"] == "cl_1_1_J"
    assert rotary_meta["features"] == ["tip_inertia"] and not plain_meta.get("features")
    assert plain["c"] != rotary["c"]
    libs = {build.build_library(s["c"], m["kernel"]) for m, s in ((plain_meta, plain), (rotary_meta, rotary))}
    assert len(libs) == 2 and len(build.entries()) == 2
    needs = scene_from_dict({"name": "rotary", "tip": {"mass": 0.5, "inertia": 0.01}})
    with pytest.raises(InputError, match="derived without tip_inertia"):
        check_fits(plain_meta, needs)
    check_fits(rotary_meta, needs)


@pytest.mark.parametrize("damage", ["no-json", "torn-json", "no-made-by", "truncated-py"])
def test_a_half_written_source_cache_entry_is_regenerated(cache, damage):
    """A process killed while it wrote a kernel's files leaves at most part of the set: the .json (written last,
    with the hashes of the others) missing or torn, the fingerprint missing, or a short file. Each is a miss; the
    kernel is generated again, stored whole, and then served from the cache."""
    meta, sources, where = api.kernel_sources(*SMALL)
    assert where == "fresh"
    name = meta["kernel"]
    folder = source_cache.source_cache_dir()
    target = {"no-json": f"{name}.json", "torn-json": f"{name}.json", "no-made-by": f"{name}.{source_cache.MADE_BY}",
              "truncated-py": f"{name}.py"}[damage]
    path = folder / target
    if damage.startswith("no-"):
        path.unlink()
    else:
        text = path.read_text()
        path.write_text(text[: len(text) // 2])
    assert source_cache.find_sources(name) is None
    pipeline._FRESH.clear()  # as a new process: nothing generated in memory
    again_meta, again, where = api.kernel_sources(*SMALL)
    assert where == "fresh" and again == sources and again_meta["kernel"] == name
    assert api.kernel_sources(*SMALL)[2] == "cache"
    k = api.kernel(*SMALL, backend="numpy")
    y = np.linspace(0.1, 0.4, k.states)
    par = np.linspace(1.0, 2.0, len(k.meta["parameters"]))
    assert np.all(np.isfinite(k.rhs(y, np.zeros(6), par, np.empty(k.states))))
