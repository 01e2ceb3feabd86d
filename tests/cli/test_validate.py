"""The validate command end to end, against the committed references (no Exudyn run)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from generator import cli
from generator.errors import InputError
from generator.studies import validation as study
from generator.validation import reference

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, cache_dir):
    env = dict(os.environ, BEAMGEN_CACHE_DIR=cache_dir)
    return subprocess.run([sys.executable, "-m", "generator", *args], capture_output=True, text=True, cwd=ROOT,
                          env=env, timeout=600)


@pytest.mark.slow
def test_validate_writes_the_table_and_figure(tmp_path, cache_dir):
    r = _run("validate", "cantilever", "--method", "exact", "--method", "mixed", "--out", str(tmp_path),
             cache_dir=cache_dir)
    assert r.returncode == 0, r.stderr
    rows = [line for line in r.stdout.splitlines() if line.startswith("| exact") or line.startswith("| mixed")]
    assert len(rows) == 2 and "(committed)" in r.stdout
    # the exact method's share of the peak at (5,5,5,5): 0.0307 % (docs/validation.md)
    assert "0.0307 %" in next(row for row in rows if row.startswith("| exact"))
    assert (tmp_path / "cantilever.md").is_file() and (tmp_path / "cantilever.png").stat().st_size > 10_000


@pytest.mark.slow
def test_validate_names_a_scene_of_docs_validation(tmp_path, cache_dir):
    r = _run("validate", "cantilever-spin-up-1s", "--method", "exact", "--out", str(tmp_path), cache_dir=cache_dir)
    assert r.returncode == 0, r.stderr
    assert "no: stopped at t = 0.7" in r.stdout and "slope" in r.stdout


def test_validate_without_a_reference_says_what_to_do(tmp_path, cache_dir):
    scene = tmp_path / "other.toml"
    scene.write_text('name = "other"\n[motion]\nOmega_s = 5.0\n')
    r = _run("validate", str(scene), "--reference", "committed", "--out", str(tmp_path), cache_dir=cache_dir)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "no committed reference has the physics of 'other'" in r.stderr and "Traceback" not in r.stderr


def test_without_exudyn_a_new_reference_is_an_input_error(monkeypatch):
    """CI has no Exudyn: asking for a reference that is not committed names the extra to install."""
    monkeypatch.setattr(reference, "exudyn_available", lambda: False)
    scene = study.scene_by_name("cantilever")
    with pytest.raises(InputError, match=r'pip install -e "\.\[validate\]"'):
        study.find_reference(scene, "exudyn")


@pytest.mark.parametrize("args,message", [
    (["validate", "cantilever", "--levels", "8/2e-3"], "at least two levels"),
    (["validate", "cantilever", "--levels", "8:2e-3,16/1e-3"], "ELEMENTS/STEP"),
    (["validate", "cantilever", "--method", "fem"], "--method"),
    (["validate"], "give SCENE"),
])
def test_validate_bad_options_are_one_line_errors(args, message, capsys):
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
