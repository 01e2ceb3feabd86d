"""What a new user trips over on the first day: every output path checked the same way before any work, the
Campbell diagram of the scene given, two counts for the methods without strain counts, validate's checks before
its announcement, and the small messages (a sweep axis without num, a bad point's sweep file, no command)."""
from __future__ import annotations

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
