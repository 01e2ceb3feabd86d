"""simulate --estimate-error, --accuracy and --summary FILE: the JSON contract of docs/cli.md, "simulate"."""
from __future__ import annotations

import json
import math

from generator import cli


def _parts_add_up(shares: dict, outputs) -> None:
    for name in outputs:
        parts = shares[f"{name}_modal"] + shares[f"{name}_time"] + shares[f"{name}_model"]
        assert math.isclose(shares[name], parts), name
        assert min(shares[f"{name}_modal"], shares[f"{name}_time"], shares[f"{name}_model"]) >= 0


def test_estimate_error_writes_the_shares_to_the_summary_file(tmp_path, capsys):
    out, summary = tmp_path / "run.csv", tmp_path / "run.json"
    rc = cli.main(["simulate", "cantilever", "--method", "mixed", "--t-end", "3", "--estimate-error",
                   "--summary", str(summary), "--out", str(out), "--quiet"])
    assert rc == 0
    data = json.loads(summary.read_text())
    shares = data["error_estimate"]
    _parts_add_up(shares, ("u1", "u2"))
    assert shares["u2_model"] > 0  # mixed is von Kármán's: it differs from the exact method at its counts
    assert data["counts"] == [5, 5, 5, 5] and data["rtol"] == 1e-6 and data["atol"] == 1e-9
    assert data["accuracy"] is None and data["ok"] is True
    rows = out.read_text().splitlines()
    assert data["t_end"] == float(rows[-1].split(",")[0])
    peak = max(abs(float(r.split(",")[2])) for r in rows[1:])
    assert math.isclose(abs(data["peaks"]["u2"]["value"]), peak, rel_tol=1e-6)
    assert capsys.readouterr().out == ""  # the CSV went to its file, the summary to its own


def test_accuracy_records_its_pick_and_meets_it_by_the_estimate(tmp_path):
    summary = tmp_path / "run.json"
    rc = cli.main(["simulate", "cantilever", "--method", "exact", "--t-end", "3", "--accuracy", "1e-2",
                   "--summary", str(summary), "--out", str(tmp_path / "run.csv"), "--quiet"])
    data = json.loads(summary.read_text())
    picked = data["accuracy"]
    assert rc == 0 and picked["met"] is True and picked["target"] == 1e-2
    assert picked["estimate"] <= picked["target"]  # never a pick whose estimate exceeds the target
    assert (picked["counts"], picked["rtol"], picked["atol"]) == (data["counts"], data["rtol"], data["atol"])
    assert picked["estimate"] == data["error_estimate"]["on_deflection"]
    _parts_add_up(data["error_estimate"], ("u1", "u2"))
    assert data["error_estimate"]["u2_model"] == 0  # the exact method has no model part


def test_summary_to_stdout_beside_a_csv_file(tmp_path, capsys):
    rc = cli.main(["simulate", "cantilever", "--t-end", "1", "--summary", "-", "--out", str(tmp_path / "r.csv"),
                   "--quiet"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0 and data["error_estimate"] is None and data["method"] == "mixed"
