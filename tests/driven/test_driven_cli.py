"""The linearize command and simulate --loads through the command line: the files, and one line for bad input."""
import json

import numpy as np
import pytest

from generator import cli


@pytest.mark.parametrize("argv, field", [
    (["--out", "m.txt"], "--out"),
    (["--out", "m.npz", "--omega", "3"], "--omega"),
    (["--out", "m.npz", "--about", "steady"], "omega"),
    (["--out", "m.npz", "--about", "sideways"], "--about"),
    (["--out", "m.npz", "--inputs", "torque"], "--inputs"),
    (["--out", "m.npz", "--outputs", "u1,zz"], "--outputs"),
    (["--out", "m.npz", "--omega", "-2", "--about", "steady"], "--omega"),
    (["--out", "m.npz", "--modes", "0,3,3,3"], "--modes"),
])
def test_bad_linearize_options_are_one_line(argv, field, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = cli.main(["linearize", "cantilever", "--quiet", "--modes", "3,3,3,3", *argv])
    out, err = capsys.readouterr()
    assert rc == 2 and "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], lines


def test_linearize_writes_the_named_model(tmp_path, capsys):
    path = tmp_path / "m.json"
    rc = cli.main(["linearize", "cantilever", "--quiet", "--modes", "3,3,3,3", "--about", "steady", "--omega", "2",
                   "--outputs", "u2,M_root", "--out", str(path)])
    assert rc == 0
    data = json.loads(path.read_text())
    assert data["outputs"] == ["u2", "M_root"] and data["inputs"] == ["omega_dot", "a1", "a2"]
    assert data["about"] == "steady" and data["omega"] == 2.0
    A = np.array(data["A"])
    assert A.shape == (14, 14) and len(data["states"]) == 14 and data["states"][6] == "theta"


def test_simulate_loads_columns(tmp_path, capsys):
    path = tmp_path / "run.csv"
    rc = cli.main(["simulate", "cantilever", "--quiet", "--loads", "--t-end", "1", "--out", str(path)])
    assert rc == 0
    header = path.read_text().splitlines()[0]
    assert header == "t,u1,u2,N_root,V_root,M_root,torque"
