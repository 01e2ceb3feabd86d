"""The parameter arrays of general kernels kept on disk (runtime/params.kernel_parameters): the same numbers as
computed, one entry per kernel and scene, damaged entries computed again, warnings never hidden."""
from __future__ import annotations

import dataclasses
import json
import warnings

import numpy as np
import pytest

from generator.model.scene import Tip, builtin, load_scene
from generator.paths import generated_dir
from generator.runtime import params


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path))
    return tmp_path / params.PARAMS_DIR


def general_meta(name: str = "mixed_5_5_5_5") -> dict:
    return json.loads((generated_dir() / f"{name}.json").read_text())


def own_scene():
    return dataclasses.replace(builtin("cantilever"), name="own", tip=Tip(mass=0.5))


def test_a_repeat_reads_the_same_numbers_it_computed(cache):
    meta, scene = general_meta(), own_scene()
    first = params.kernel_parameters(meta, scene)
    entries = list(cache.iterdir())
    assert len(entries) == 1
    np.testing.assert_array_equal(first, params.parameter_values(meta, scene))
    again = params.kernel_parameters(meta, scene)
    np.testing.assert_array_equal(again, first)
    assert again.dtype == np.float64 and again.flags.c_contiguous


def test_the_entry_is_what_a_repeat_reads(cache, monkeypatch):
    meta, scene = general_meta(), own_scene()
    params.kernel_parameters(meta, scene)
    monkeypatch.setattr(params, "parameter_values", lambda *a: pytest.fail("computed again, not read"))
    params.kernel_parameters(meta, scene)


def test_another_scene_or_kernel_is_another_entry(cache):
    meta, scene = general_meta(), own_scene()
    a = params.kernel_parameters(meta, scene)
    heavier = dataclasses.replace(scene, tip=Tip(mass=0.6))
    b = params.kernel_parameters(meta, heavier)
    np.testing.assert_array_equal(b, params.parameter_values(meta, heavier))
    assert not np.array_equal(a, b)  # the tip mass is in the mass matrix's integrals
    params.kernel_parameters(general_meta("exact_5_5_5_5_quad"), scene)
    assert len(list(cache.iterdir())) == 3


def test_other_code_is_another_entry(cache, monkeypatch):
    from generator.runtime import cache as source_cache

    meta, scene = general_meta(), own_scene()
    params.kernel_parameters(meta, scene)
    monkeypatch.setattr(source_cache, "generator_fingerprint", lambda: "changed model code")
    params.kernel_parameters(meta, scene)
    assert len(list(cache.iterdir())) == 2


@pytest.mark.parametrize("damage", ["truncated", "other length", "not finite", "not an array"])
def test_a_damaged_entry_is_computed_again(cache, damage):
    meta, scene = general_meta(), own_scene()
    right = params.kernel_parameters(meta, scene)
    (entry,) = cache.iterdir()
    if damage == "truncated":
        entry.write_bytes(entry.read_bytes()[:100])
    elif damage == "other length":
        np.save(entry, right[:-1])
    elif damage == "not finite":
        np.save(entry, np.full_like(right, np.nan))
    else:
        entry.write_bytes(b"rows,of,text\n")
    np.testing.assert_array_equal(params.kernel_parameters(meta, scene), right)
    np.testing.assert_array_equal(np.load(entry), right)  # and the entry is whole again


def test_values_that_warned_are_not_kept_and_warn_every_time(cache, monkeypatch):
    computed = params.parameter_values

    def warning_values(meta, scene):
        warnings.warn("K^S (Eq. 40) has condition number 1e13; the strain basis is nearly dependent", UserWarning,
                      stacklevel=2)
        return computed(meta, scene)

    monkeypatch.setattr(params, "parameter_values", warning_values)
    for _ in range(2):
        with pytest.warns(UserWarning, match="nearly dependent"):
            params.kernel_parameters(general_meta(), own_scene())
    assert not cache.exists() or not list(cache.iterdir())


def test_a_specialised_kernel_keeps_nothing(cache):
    scene = load_scene("cantilever")
    name = next(p.stem for p in generated_dir().glob("mixed_5_5_5_5__cantilever_*.json"))
    params.kernel_parameters(general_meta(name), scene)
    assert not cache.exists()
