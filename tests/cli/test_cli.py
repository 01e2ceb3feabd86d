"""The check and inspect commands end to end (the bad-input corpus is in test_bad_input.py)."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(*args):
    return subprocess.run([sys.executable, "-m", "generator", *args], capture_output=True, text=True, cwd=ROOT)


def test_check_command_reports_agreement_and_exits_zero():
    r = _run("check", "--method", "cl", "--method", "hdv", "--quick")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 failed" in r.stdout and "FAIL" not in r.stdout
    assert "LagrangesMethod" in r.stdout and "exact" in r.stdout and "numeric" in r.stdout


def test_inspect_prints_equations_in_the_papers_terms():
    r = _run("inspect", "cantilever", "--modes", "1,1,1,1")
    assert r.returncode == 0, r.stderr
    # the strain projection of Eq. 25 and the q1 equation of Eq. 27
    assert "e1_1 = A11_1_1*q1_1 + A122_1_1_1*q2_1**2/2" in r.stdout
    assert "m11_1_1*qdd1_1 =" in r.stdout
    latex = _run("inspect", "cantilever", "--modes", "1,1,1,1", "--format", "latex")
    assert r"A^{122}_{1 1 1}" in latex.stdout and r"\ddot{q}_{11}" in latex.stdout


def test_inspect_ops_reports_general_and_specialised_counts():
    spec = _run("inspect", "simply-supported", "--method", "hdv", "--ops")
    gen = _run("inspect", "simply-supported", "--method", "hdv", "--ops", "--no-specialize")
    parse = lambda out: {line.split()[1]: int(line.split()[2]) for line in out.strip().splitlines()}
    s, g = parse(spec.stdout), parse(gen.stdout)
    assert set(s) == set(g) == {"rhs", "jac", "out", "energy"}
    assert s["rhs"] < g["rhs"] and s["jac"] < g["jac"]


def test_a_reader_that_stops_early_gets_no_traceback(tmp_path):
    """``simulate ... | head -1``: the CSV is far larger than a pipe holds, and the reader leaves after a line."""
    proc = subprocess.Popen([sys.executable, "-m", "generator", "simulate", "cantilever", "--method", "cl",
                             "--backend", "numpy", "--integrator", "radau", "--t-end", "20", "--dt-out", "1e-4"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    assert proc.stdout.readline().startswith(b"t,u1,u2")
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 141 and "Traceback" not in err and "BrokenPipe" not in err, err


@pytest.mark.parametrize("options", [["--sweep", "--kernels"], ["--derive", "0", "--specialization"],
                                     ["--kernels", "--sizes", "x", "--from-json", "docs/bench.json"]])
def test_two_bench_studies_at_once_are_one_line_exit_2_and_nothing_runs(options, capsys):
    """Each study option runs one study instead of the work-precision study: two of them are bad input (before,
    one was picked in silence, or a check of the one picked answered), not a run of one."""
    from generator import cli

    assert cli.main(["bench", *options]) == 2
    err = capsys.readouterr().err
    assert "not allowed with argument" in err and err.count("\n") == 1 and "Traceback" not in err
