"""The tables form: the same equations as the unrolled form and the hand form, at any mode count.

(Its analytic Jacobian against central differences: tests/codegen/test_kernels.py, parametrised over both forms.)
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from generator.model.hand_numpy import HandModel
from generator import api
from generator.contract import kernel_name, resolve_form
from generator.errors import InputError
from generator.runtime.params import parameter_values
from generator.model.scene import Counts, builtin, with_counts
from generator.names import PAPER_METHODS as METHODS

ROOT = Path(__file__).resolve().parents[2]
COUNTS = [(1, 1, 1, 1), (3, 3, 3, 3), (2, 4, 3, 3)]
FUNCTIONS = ("rhs", "jac", "out", "energy")


def _states(rng, counts, k, size=4):
    mu1, mu2 = counts[:2]
    scale = np.r_[np.full(mu1, 1e-3), np.full(mu2, 0.5), np.full(mu1, 1e-2), np.full(mu2, 5.0)]
    return [rng.normal(size=k) * scale for _ in range(size)]


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("counts", COUNTS)
@pytest.mark.parametrize("method", METHODS)
def test_tables_and_unrolled_forms_agree(method, counts):
    scene = with_counts(builtin("cantilever"), Counts(*counts))
    ref = api.kernel(method, counts, backend="c", form="unrolled")
    tables = [api.kernel(method, counts, backend=backend, form="tables") for backend in ("c", "numpy")]
    # both forms take the same parameter array
    assert [p[0] for p in tables[0].meta["parameters"]] == [p[0] for p in ref.meta["parameters"]]
    assert sorted(map(tuple, tables[0].meta["jac_structure"])) == sorted(map(tuple, ref.meta["jac_structure"]))
    par = parameter_values(ref.meta, scene)
    rng = np.random.default_rng(sum(counts))
    for y in _states(rng, counts, ref.states):
        u = rng.normal(size=6)
        for k in tables:
            for f in FUNCTIONS:
                assert _rel(getattr(k, f)(y, u, par), getattr(ref, f)(y, u, par)) <= 1e-12, (k.backend, f)


@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
@pytest.mark.parametrize("method", METHODS)
def test_specialised_tables_agree_with_specialised_unrolled(scene_name, method):
    counts = (2, 4, 3, 3)
    scene = with_counts(builtin(scene_name), Counts(*counts))
    ref = api.kernel(method, counts, backend="c", scene=scene, specialize=True, form="unrolled")
    tab = api.kernel(method, counts, backend="c", scene=scene, specialize=True, form="tables")
    assert tab.meta["parameters"] == [] and tab.meta["form"] == "tables"
    assert tab.meta["inputs"] == ref.meta["inputs"]  # the inputs the scene lacks are dropped in both forms
    par = np.zeros(0)
    rng = np.random.default_rng(3)
    for y in _states(rng, counts, ref.states, 2):
        u = rng.normal(size=6)
        for f in FUNCTIONS:
            assert _rel(getattr(tab, f)(y, u, par), getattr(ref, f)(y, u, par)) <= 1e-12, f


@pytest.mark.slow
def test_many_mode_tables_kernel_matches_the_hand_form():
    """mu2 = nu2 = 30, mu1 = nu1 = 10 (80 states): the hand form of Eqs. 27-28 and the tables kernel agree."""
    counts = (10, 30, 10, 30)
    scene = with_counts(builtin("cantilever"), Counts(*counts))
    k = api.kernel("mixed", counts, backend="c", form="tables")
    assert k.meta["kernel"] == kernel_name("mixed", counts, form="tables") == "mixed_10_30_10_30_tables"
    par = parameter_values(k.meta, scene)
    hand = HandModel(scene, "mixed", counts)
    rng = np.random.default_rng(5)
    for y in _states(rng, counts, k.states, 3):
        u = rng.normal(size=6)
        assert _rel(k.rhs(y, u, par), hand.rhs(y, u)) <= 1e-12


def test_auto_form_switches_to_quadrature_above_the_threshold():
    """auto: unrolled up to 16 coordinates, quadrature above (the faster run, docs/benchmarks.md); exact always
    quadrature; an explicit form stands."""
    assert resolve_form("mixed", (8, 8, 8, 8)) == "unrolled"
    assert resolve_form("mixed", (8, 9, 8, 9)) == "quadrature"
    assert resolve_form("exact", (2, 2, 2, 2)) == "quadrature"
    assert resolve_form("nnc", (5, 5, 0, 0), "tables") == "tables"
    assert resolve_form("mixed", (10, 30, 10, 30), "tables") == "tables"
    with pytest.raises(ValueError, match="unknown kernel form"):
        resolve_form("mixed", (1, 1, 1, 1), "fast")


def test_tables_generation_is_identical_across_hash_seeds(tmp_path):
    code = ("import sys; from generator.codegen.emit import generate; "
            "files = generate('mixed', (2, 3, 3, 2), form='tables').files; "
            "sys.stdout.write(''.join(files[k] for k in sorted(files)))")
    outs = []
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed, BEAMGEN_CACHE_DIR=str(tmp_path / seed))
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT,
                             check=True)
        outs.append(res.stdout)
    assert outs[0] == outs[1] and "form: tables" in outs[0]


def test_numpy_tables_kernel_refuses_a_short_parameter_array():
    k = api.kernel("mixed", (1, 1, 1, 1), backend="numpy", form="tables")
    y, u = np.zeros(k.states), np.zeros(6)
    with pytest.raises(InputError, match=rf"^par: mixed_1_1_1_1_tables\.rhs takes .* {k.sizes.parameters} entries, "
                                         "got 0 entries"):
        k.rhs(y, u, np.zeros(0))


def test_generate_all_with_a_form_is_bad_input(tmp_path, capsys):
    from generator.cli import main

    assert main(["generate", "--all", "--form", "tables", "--out", str(tmp_path)]) == 2
    assert "--form" in capsys.readouterr().err and not any(tmp_path.iterdir())


def test_a_kernel_made_by_another_generator_version_is_stale(tmp_path):
    """Its sources may rely on a runtime (tables_numpy) of that version: such an entry is regenerated."""
    import json

    from generator.paths import REPO_GENERATED
    from generator.runtime import cache as kmod

    name = "mixed_5_5_5_5"
    for ext in ("c", "py", "json"):
        (tmp_path / f"{name}.{ext}").write_text((REPO_GENERATED / f"{name}.{ext}").read_text())
    assert kmod._read_valid(tmp_path, name) is not None
    meta = json.loads((tmp_path / f"{name}.json").read_text())
    meta["generator"] = "0.0.0"
    (tmp_path / f"{name}.json").write_text(json.dumps(meta))
    assert kmod._read_valid(tmp_path, name) is None


def test_a_cached_kernel_written_by_other_code_is_stale(tmp_path):
    """Templates and generator code change between versions too: a source-cache entry records the fingerprint
    of the code that wrote it, and an entry without it, or with another, is regenerated."""
    from generator.paths import REPO_GENERATED
    from generator.runtime import cache as kmod

    name = "mixed_5_5_5_5"
    for ext in ("c", "py", "json"):
        (tmp_path / f"{name}.{ext}").write_text((REPO_GENERATED / f"{name}.{ext}").read_text())
    fingerprint = kmod.generator_fingerprint()
    assert len(fingerprint) == 64
    assert kmod._read_valid(tmp_path, name, fingerprint) is None  # no record
    (tmp_path / f"{name}.{kmod.MADE_BY}").write_text("0" * 64)
    assert kmod._read_valid(tmp_path, name, fingerprint) is None  # another code's
    (tmp_path / f"{name}.{kmod.MADE_BY}").write_text(fingerprint)
    assert kmod._read_valid(tmp_path, name, fingerprint) is not None
