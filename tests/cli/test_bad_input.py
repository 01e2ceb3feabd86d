"""A corpus of bad inputs driven through the command line (docs/cli.md, exit status 2).

Every case must exit 2 with ONE line on stderr that names the offending field, no traceback, nothing on
stdout, and must leave the kernel cache empty or holding only valid entries (no partial or corrupt kernel).
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from generator import cli
from generator.runtime import build

ROOT = Path(__file__).resolve().parents[2]

# (id, scene file text (str or bytes) or None for the built-in cantilever, extra options, field named in stderr)
SCENE_CASES = [
    ("unknown-top-key", 'colour = "red"\n', [], "colour"),
    ("unknown-beam-key", "[beam]\nEE = 7e10\n", [], "beam.EE"),
    ("mistyped-E-string", '[beam]\nE = "7e10"\n', [], "beam.E"),
    ("beam-not-table", "beam = 5\n", [], "beam"),
    ("negative-rho", "[beam]\nrho = -1.2\n", [], "beam.rho"),
    ("zero-L", "[beam]\nL = 0\n", [], "beam.L"),
    ("nan-E", "[beam]\nE = nan\n", [], "beam.E"),
    ("inf-I", "[beam]\nI = inf\n", [], "beam.I"),
    ("huge-A", "[beam]\nA = 1e300\n", [], "beam.A"),
    ("bool-L", "[beam]\nL = true\n", [], "beam.L"),
    ("counts-zero", "[modes]\ncounts = [0, 5, 5, 5]\n", [], "modes.counts[0]"),
    ("counts-negative", "[modes]\ncounts = [5, -1, 5, 5]\n", [], "modes.counts[1]"),
    ("counts-too-large", "[modes]\ncounts = [5, 5, 41, 5]\n", [], "modes.counts[2]"),
    ("counts-three", "[modes]\ncounts = [5, 5, 5]\n", [], "modes.counts"),
    ("counts-float", "[modes]\ncounts = [5, 5, 5, 5.0]\n", [], "modes.counts[3]"),
    ("counts-sql", '[modes]\ncounts = ["5; DROP"]\n', [], "modes.counts"),
    ("unknown-support", '[supports]\nkind = "free-free"\n', [], "supports.kind"),
    ("unknown-profile", '[motion]\nprofile = "wobble"\n', [], "motion.profile"),
    ("negative-Omega", "[motion]\nOmega_s = -6\n", [], "motion.Omega_s"),
    ("zero-Ts", "[motion]\nT_s = 0\n", [], "motion.T_s"),
    ("output-beyond-L", "[output]\nx = 20.0\n", [], "output.x"),
    ("t-end-huge", "[run]\nt_end = 1e9\n", [], "run.t_end"),
    ("psi2-basis-as-psi1", '[modes]\nstrain_basis1 = "bending-curvature:clamped-free"\n', [], "strain_basis1"),
    ("empty-file", "", [], "empty"),
    ("whitespace-file", "  \n\n", [], "empty"),
    ("binary-garbage", b"\x7fELF\x02\x01\x01\x00\x00\x00garbage", [], "binary"),
    ("not-utf8", b"name = \"\xff\xfe\"\n", [], "UTF-8"),
    ("malformed-toml", "[beam\nE = 1\n", [], "malformed TOML"),
    ("duplicate-key", "[beam]\nE = 1.0\nE = 2.0\n", [], "malformed TOML"),
    # strings that try to smuggle code into an expression or into the generated C
    ("name-c-comment", 'name = "x*/ system(\\"rm -rf /\\"); /*"\n', [], "name"),
    ("name-newline", 'name = "a\\nb"\n', [], "name"),
    ("name-empty", 'name = ""\n', [], "name"),
    ("basis-import", "[modes]\nstrain_basis1 = \"__import__('os')\"\n", [], "modes.strain_basis1"),
    ("E-c-injection", '[beam]\nE = "1e10); exit(0); ("\n', [], "beam.E"),
    ("key-c-injection", '[beam]\n"E); exit(0); (" = 1.0\n', [], "beam.E); exit(0); ("),
]

OPTION_CASES = [
    ("rtol-zero", ["--rtol", "0"], "--rtol"),
    ("rtol-nan", ["--rtol", "nan"], "--rtol"),
    ("rtol-one", ["--rtol", "1"], "--rtol"),
    ("rtol-word", ["--rtol", "tight"], "--rtol"),
    ("atol-negative", ["--atol", "-1e-9"], "--atol"),
    ("dt-out-negative", ["--dt-out", "-1"], "--dt-out"),
    ("dt-out-beyond-end", ["--dt-out", "100"], "--dt-out"),
    ("t-end-inf", ["--t-end", "inf"], "--t-end"),
    ("t-end-zero", ["--t-end", "0"], "--t-end"),
    ("modes-three", ["--modes", "5,5,5"], "--modes"),
    ("modes-letters", ["--modes", "a,b,c,d"], "--modes"),
    ("modes-zero", ["--modes", "0,5,5,5"], "--modes"),
    ("modes-too-large", ["--modes", "5,5,5,41"], "--modes"),
    ("modes-huge", ["--modes", "5,5,5,99999999"], "--modes"),
    ("modes-injection", ["--modes", "5,5,5,5;rm"], "--modes"),
    ("method-unknown", ["--method", "fem"], "--method"),
    ("backend-unknown", ["--backend", "fortran"], "--backend"),
    ("integrator-unknown", ["--integrator", "euler"], "--integrator"),
    ("out-missing-dir", ["--out", "/nonexistent-beamgen-dir/x.csv"], "--out"),
    ("unknown-option", ["--frobnicate"], "--frobnicate"),
]


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """A fresh, empty kernel cache for each case."""
    path = tmp_path / "cache"
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(path))
    return path


def _assert_clean_cache(cache: Path) -> None:
    for entry in build.entries():
        assert build.entry_is_valid(entry), f"invalid cache entry left behind: {entry}"
    leftovers = [p for p in cache.rglob("*") if p.name.endswith(".tmp") or p.name.startswith(".lib.")]
    assert not leftovers, f"partial files left in the cache: {leftovers}"


def _assert_one_line_error(rc: int, out: str, err: str, field: str) -> None:
    assert rc == 2, (rc, err)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {lines!r}"
    assert field in lines[0], f"{field!r} not named in {lines[0]!r}"
    assert out == ""


@pytest.mark.parametrize("case, text, extra, field", SCENE_CASES, ids=[c[0] for c in SCENE_CASES])
def test_bad_scene_file_exits_2_with_one_line(case, text, extra, field, tmp_path, cache, capsys):
    path = tmp_path / f"{case}.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    rc = cli.main(["simulate", str(path), "--quiet", *extra])
    out, err = capsys.readouterr()
    _assert_one_line_error(rc, out, err, field)
    _assert_clean_cache(cache)


@pytest.mark.parametrize("case, extra, field", OPTION_CASES, ids=[c[0] for c in OPTION_CASES])
def test_bad_option_exits_2_with_one_line(case, extra, field, cache, capsys):
    rc = cli.main(["simulate", "cantilever", "--quiet", *extra])
    out, err = capsys.readouterr()
    _assert_one_line_error(rc, out, err, field)
    _assert_clean_cache(cache)


def test_missing_scene_file_and_directory(tmp_path, cache, capsys):
    for spec, words in ((str(tmp_path / "absent.toml"), "no such scene file"), (str(tmp_path), "directory")):
        rc = cli.main(["simulate", spec, "--quiet"])
        out, err = capsys.readouterr()
        _assert_one_line_error(rc, out, err, words)


@pytest.mark.parametrize("text, extra, field", [
    ('name = "x*/ system(\\"rm -rf /\\"); /*"\n', [], "name"),
    ("[modes]\ncounts = [5, 5, 5, 41]\n", [], "modes.counts[3]"),
    (None, ["--modes", "a,b,c,d"], "--modes"),
], ids=["c-comment-name", "count-41", "modes-letters"])
def test_real_process_exit_status(text, extra, field, tmp_path):
    """The same contract for a real `python -m generator` process (exit code, stderr, nothing half-built)."""
    scene = "cantilever"
    if text is not None:
        scene = str(tmp_path / "s.toml")
        Path(scene).write_text(text)
    cache = tmp_path / "cache"
    env = dict(os.environ, BEAMGEN_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "generator", "simulate", scene, "--quiet", *extra],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    _assert_one_line_error(proc.returncode, proc.stdout, proc.stderr, field)
    assert not cache.exists() or not any(cache.iterdir())
