"""What a new user trips over on the first day: every output path checked the same way before any work, the
Campbell diagram of the scene given, two counts for the methods without strain counts, validate's checks before
its announcement, and the small messages (a sweep axis without num, a bad point's sweep file, no command)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from generator import cli
from generator.validation import reference

ROOT = Path(__file__).resolve().parents[2]
MY_BEAM = 'name = "my-beam"\n[beam]\nL = 8.0\n[tip]\nmass = 0.5\n'


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    path = tmp_path / "cache"
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(path))
    return path


def one_line(rc: int, capsys) -> str:
    out, err = capsys.readouterr()
    assert rc == 2 and "Traceback" not in err, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


# ------------------------------------------------------------------------------ 6. validate without Exudyn
def test_validate_without_exudyn_checks_before_it_announces(tmp_path, monkeypatch, capsys):
    """A scene with no committed reference, and no Exudyn: one line, no 'computing the Exudyn reference' first,
    and no folder made."""
    monkeypatch.setattr(reference, "exudyn_available", lambda: False)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my.toml").write_text(MY_BEAM)
    line = one_line(cli.main(["validate", "my.toml", "--method", "cl"]), capsys)
    assert "Exudyn is not installed" in line
    assert not (tmp_path / "validation").exists()


# ------------------------------------------------------------------------------------- 7. small messages
def test_a_sweep_axis_without_num_says_what_is_missing(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('scene = "cantilever"\n[axes]\n"motion.T_s" = { start = 1.0, stop = 2.0 }\n')
    line = one_line(cli.main(["sweep", str(path), "--out", str(tmp_path / "o")]), capsys)
    assert line == f'error: {path}: axes."motion.T_s".num is missing: a range is a table {{start, stop, num}}'
    assert "None" not in line


def test_a_bad_key_in_a_sweeps_point_names_the_sweep_file(tmp_path, capsys):
    path = tmp_path / "my-sweep.toml"
    path.write_text('scene = "cantilever"\n[axes]\n"beam.EE" = [1.0, 2.0]\n')
    line = one_line(cli.main(["sweep", str(path), "--out", str(tmp_path / "o")]), capsys)
    assert line.startswith(f"error: {path}: point 0 (beam.EE = 1.0): unknown key 'beam.EE'"), line


def test_no_command_lists_the_commands_and_exits_2(capsys):
    rc = cli.main([])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and "Traceback" not in err
    for command in cli.COMMANDS:
        name = command.__name__.rsplit(".", 1)[1]
        assert re.search(rf"^\s+{name}\b", err, re.M), f"{name} not listed"


def test_the_readme_lists_every_exit_code_of_the_cli():
    """The README's list of exit codes has those of `beamgen --help`, check's 1 among them."""
    codes = {int(c) for c in re.findall(r"^\s{2}(\d+)\s{2}", cli.EPILOG, re.M)}
    assert codes == {0, 1, 2, 3}
    readme = " ".join((ROOT / "README.md").read_text().split())
    listed = re.search(r"the exit codes \(([^)]*)\)", readme).group(1)
    assert {int(c) for c in re.findall(r"\b(\d)\b", listed)} == codes and "1 `check`" in listed


def test_the_first_hours_python_step_builds_only_what_step_3_did_not():
    """Step 3 (`simulate my-beam.toml`) builds the mixed kernel of my-beam, so step 5's first run of the same scene
    loads it, and only its exact run builds a kernel."""
    readme = (ROOT / "README.md").read_text()
    steps = re.split(r"^\d\. ", readme.split("## Your first hour")[1].split("\n## ")[0], flags=re.M)
    assert "beamgen simulate my-beam.toml" in steps[3] and 'method="exact"' in steps[5]
    building = re.search(r"the first time, building ([^;]*);", steps[5]).group(1)
    assert "exact kernel" in building and "mixed" not in building.split(":")[0], building
