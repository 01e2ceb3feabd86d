"""Backends: C against numpy against the hand form, the analytic Jacobian, golden files, determinism."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from generator.codegen.golden import generate_all
from generator.model.hand_numpy import HandModel
from generator import api
from generator.paths import REPO_GENERATED
from generator.runtime.params import parameter_values
from generator.model.scene import Counts, builtin, with_counts
from generator.names import PAPER_METHODS as METHODS

COUNTS = [(1, 1, 1, 1), (3, 3, 3, 3), (5, 5, 5, 5), (2, 4, 3, 3)]
ROOT = Path(__file__).resolve().parents[2]


def _states(rng, counts, k):
    """Random states of the size a spinning beam reaches: axial ~1e-3 m, lateral ~0.5 m, rates ~10x."""
    mu1, mu2 = counts[:2]
    scale = np.r_[np.full(mu1, 1e-3), np.full(mu2, 0.5), np.full(mu1, 1e-2), np.full(mu2, 5.0)]
    return [rng.normal(size=k) * scale for _ in range(4)]


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("counts", COUNTS)
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
def test_c_numpy_and_hand_agree(scene_name, method, counts):
    scene = with_counts(builtin(scene_name), Counts(*counts))
    kc = api.kernel(method, counts, backend="c")
    kn = api.kernel(method, counts, backend="numpy")
    par = parameter_values(kn.meta, scene)
    hand = HandModel(scene, method, counts)
    rng = np.random.default_rng(sum(counts))
    for y in _states(rng, counts, kn.states):
        u = rng.normal(size=6)
        a, b, h = kc.rhs(y, u, par), kn.rhs(y, u, par), hand.rhs(y, u)
        assert _rel(a, b) <= 1e-12
        assert _rel(b, h) <= 1e-12
        assert _rel(kc.jac(y, u, par), kn.jac(y, u, par)) <= 1e-12
        assert _rel(kc.energy(y, u, par), kn.energy(y, u, par)) <= 1e-12
        assert _rel(kc.out(y, u, par), kn.out(y, u, par)) <= 1e-12


@pytest.mark.parametrize("form", ["unrolled", "tables"])
@pytest.mark.parametrize("counts", [(3, 3, 3, 3), (2, 4, 3, 3)])
@pytest.mark.parametrize("method", METHODS)
def test_analytic_jacobian_matches_central_differences(method, counts, form):
    scene = with_counts(builtin("simply-supported"), Counts(*counts))
    k = api.kernel(method, counts, backend="c", form=form)
    par = parameter_values(k.meta, scene)
    n2 = k.states
    rng = np.random.default_rng(7)
    for y in _states(rng, counts, n2)[:2]:
        u = rng.normal(size=6)
        J = k.jac(y, u, par).reshape(n2, n2)
        fd = np.empty_like(J)
        for j in range(n2):
            h = 1e-6 * max(1.0, abs(y[j]))
            e = np.zeros(n2)
            e[j] = h
            fd[:, j] = (k.rhs(y + e, u, par) - k.rhs(y - e, u, par)) / (2 * h)
        # central differences carry O(h^2) truncation and O(eps/h) rounding: 1e-6 of the Jacobian's scale
        assert np.max(np.abs(J - fd)) <= 1e-6 * np.max(np.abs(J))
        # the declared sparsity holds: entries outside the structure are exactly zero
        mask = np.zeros((n2, n2), bool)
        for r, c in k.meta["jac_structure"]:
            mask[r, c] = True
        assert np.all(J[~mask] == 0.0)


@pytest.mark.slow
def test_generated_directory_is_up_to_date_byte_for_byte():
    """The golden-file test: regenerating generated/ gives identical bytes (update: generate --update)."""
    files = generate_all()
    on_disk = {p.name: p.read_text() for p in REPO_GENERATED.iterdir() if p.is_file()}
    assert sorted(files) == sorted(on_disk)
    for name, text in files.items():
        assert text == on_disk[name], f"{name} differs from a fresh generation"


_GEN = "from generator.codegen.emit import generate; import sys; f = generate({m!r}, {c!r}).files; sys.stdout.write(''.join(f[x] for x in sorted(f)))"


@pytest.mark.parametrize("method,counts", [("mixed", (2, 3, 3, 2)), ("nnc", (3, 2, 0, 0))])
def test_generation_is_identical_across_hash_seeds(method, counts):
    outs = []
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        r = subprocess.run([sys.executable, "-c", _GEN.format(m=method, c=counts)], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
        outs.append(r.stdout)
    assert outs[0] == outs[1] and len(outs[0]) > 1000


def test_generated_numpy_kernels_import_only_json_numpy_and_runtime():
    """The numpy kernels (lambdify output) run on the ready path: no SymPy, nothing but json, numpy and the
    runtime package (which the import-rule test keeps free of SymPy and jinja2)."""
    import ast

    for path in sorted(REPO_GENERATED.glob("*.py")):
        if path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text())
        modules = {a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
        modules |= {node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                    and not node.module.startswith("generator.runtime.")}
        assert modules <= {"json", "numpy"}, (path.name, modules)
        text = path.read_text()
        if "form: quadrature" in text:  # lambdify's kinetic and pointwise functions, assembled by the runtime
            assert "def _fkin(" in text and "def _point_rhs(" in text and "QuadratureKernel(" in text
        else:
            assert "def _rhs(" in text and "def _jac(" in text  # lambdify's functions
