"""What a new user trips over on the first day: every output path checked the same way before any work, the
Campbell diagram of the scene given, two counts for the methods without strain counts, validate's checks before
its announcement, and the small messages (a sweep axis without num, a bad point's sweep file, no command)."""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np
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


# ------------------------------------------------------------------------------------- 1. output paths
def _sweep_file(d: Path) -> str:
    path = d / "s.toml"
    path.write_text('scene = "cantilever"\n[axes]\n"motion.T_s" = [5.0, 10.0]\n')
    return str(path)


# (command line with {file} for an existing file, {d} for the test's folder; the flag the error names)
A_FILE_AS_A_FOLDER = [
    (["sweep", "{sweep}", "--out", "{file}"], "--out"),
    (["demo", "--out", "{file}"], "--out"),
    (["stress", "--out", "{file}"], "--out"),
    (["generate", "--out", "{file}"], "--out"),
    (["frequencies", "--campbell", "{file}"], "--campbell"),
    (["validate", "cantilever", "--method", "cl", "--out", "{file}"], "--out"),
    (["validate", "cantilever", "--method", "cl", "--save-reference", "{file}"], "--save-reference"),
    (["bench", "--quick", "--out", "{file}"], "--out"),
    (["sweep", "{sweep}", "--out", "{file}/below"], "--out"),  # a folder to make inside a file
]
A_FOLDER_AS_A_FILE = [
    (["simulate", "cantilever", "--out", "{d}"], "--out"),
    (["frequencies", "cantilever", "--omega", "1", "--json", "{d}"], "--json"),
    (["bench", "--sweep", "--json", "{d}"], "--json"),
    (["simulate", "cantilever", "--out", "{d}/absent/x.csv"], "--out"),  # a file's folder must exist
    (["bench", "--build-times", "--json", "{d}/absent/x.json"], "--json"),
]


def _argv(argv: list[str], d: Path) -> list[str]:
    (d / "afile").write_text("keep me\n")
    return [a.format(file=d / "afile", d=d, sweep=_sweep_file(d)) for a in argv] + ["--quiet"]


@pytest.mark.parametrize("argv, flag", A_FILE_AS_A_FOLDER + A_FOLDER_AS_A_FILE,
                         ids=[" ".join(a[:1] + a[-2:]) for a, _ in A_FILE_AS_A_FOLDER + A_FOLDER_AS_A_FILE])
def test_every_output_path_is_checked_the_same_way_before_any_work(argv, flag, tmp_path, cache, monkeypatch,
                                                                    capsys):
    """A file where a folder is wanted, a folder where a file is wanted, a file in a folder that is not there:
    one line naming the option, exit 2, nothing run or made, the file untouched (`sweep --out afile` was a
    FileExistsError traceback; `validate --out afile` one after its whole run)."""
    monkeypatch.chdir(tmp_path)
    line = one_line(cli.main(_argv(argv, tmp_path)), capsys)
    assert line.startswith(f"error: {flag}: "), line
    assert (tmp_path / "afile").read_text() == "keep me\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "s.toml"], "something was made"
    assert not cache.exists() or not any(cache.rglob("*.so")), "a kernel was built before the check"


@pytest.mark.parametrize("options", [["--exudyn"], ["--cases", "cantilever:5,5"], ["--sizes", "x", "--kernels"],
                                     ["--cases", "nowhere:5,5,5,5"]], ids=["exudyn", "cases-two", "sizes", "scene"])
def test_bench_makes_no_folder_before_its_own_checks(options, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(reference, "exudyn_available", lambda: False)
    one_line(cli.main(["bench", *options, "--quiet"]), capsys)
    assert not (tmp_path / "bench-output").exists()


def test_campbell_makes_its_folder_as_demo_sweep_and_validate_do(tmp_path, monkeypatch, capsys):
    from generator.studies import campbell

    drawn = []
    monkeypatch.setattr(campbell, "campbell", lambda out, **kw: drawn.append((out, kw.get("scenes"))) or [])
    target = tmp_path / "new" / "figures"
    assert cli.main(["frequencies", "--campbell", str(target), "--quiet"]) == 0, capsys.readouterr().err
    assert target.is_dir() and drawn == [(target, None)]


def test_a_sweep_makes_nested_output_folders(tmp_path, capsys):
    out = tmp_path / "a" / "b"
    assert cli.main(["sweep", _sweep_file(tmp_path), "--out", str(out), "--quiet"]) == 0, capsys.readouterr().err
    assert (out / "sweep.csv").is_file()


# ------------------------------------------------------------------------------ 4. the Campbell diagram
def test_campbell_draws_the_scene_given(tmp_path, monkeypatch, capsys):
    """`frequencies my-beam.toml --campbell DIR` draws my-beam (with the methods of the paper's figure for its
    support kind, and --method), and stops there without --omega; it drew the two paper scenes, then failed."""
    from generator.studies import campbell

    (tmp_path / "my.toml").write_text(MY_BEAM)
    drawn = []
    monkeypatch.setattr(campbell, "campbell", lambda out, **kw: drawn.append(kw.get("scenes")) or [])
    assert cli.main(["frequencies", str(tmp_path / "my.toml"), "--campbell", str(tmp_path / "c"), "--method", "nnc",
                     "--quiet"]) == 0, capsys.readouterr().err
    [[(scene, methods)]] = drawn
    assert scene.name == "my-beam" and scene.beam.L == 8.0 and scene.tip.mass == 0.5
    assert methods == ("mixed", "hdv", "cl", "nnc")


def test_a_campbell_diagram_of_a_scene_has_that_scenes_frequencies(tmp_path, monkeypatch):
    """The curves drawn for a scene start at its own frequencies at rest (analysis.frequencies), not those of the
    paper's cantilever (the tip mass lowers them)."""
    from generator.analysis.frequencies import bending, kernel_dynamics, spectra
    from generator.model.scene import builtin, load_scene
    from generator.pipeline import kernel_for_run
    from generator.studies import campbell

    kept = []
    monkeypatch.setattr(campbell, "save", lambda fig, path, **kw: kept.append((fig, path)) or [path])
    (tmp_path / "my.toml").write_text(MY_BEAM)
    mine = load_scene(str(tmp_path / "my.toml"))
    campbell.campbell(tmp_path, points=3, n_bending=2, scenes=[(mine, ("mixed",))])
    [(fig, path)] = kept
    assert path.name == "campbell_my_beam.png"
    drawn = [line.get_ydata()[0] for line in fig.axes[0].lines[:2]]

    def at_rest(scene) -> list[float]:
        dyn = kernel_dynamics(kernel_for_run(scene, "mixed", specialize=False), scene)
        return bending(spectra(dyn, np.array([0.0]), scene.beam.L)[0])[:2]

    assert drawn == pytest.approx(at_rest(mine), rel=1e-9)
    assert abs(drawn[0] / at_rest(builtin("cantilever"))[0] - 1) > 0.05


# ------------------------------------------------------------------------- 5. two counts for nnc, hdv, cl
@pytest.mark.parametrize("method", ["nnc", "hdv", "cl"])
def test_methods_without_strain_counts_take_two_counts(method, tmp_path, capsys):
    """--modes 5,5 runs the kernel of --modes 5,5,5,5 (``<method>_5_5``): the same rows."""
    runs = {}
    for counts in ("5,5", "5,5,5,5"):
        out = tmp_path / f"{counts}.csv"
        rc = cli.main(["simulate", "cantilever", "--method", method, "--modes", counts, "--t-end", "0.3",
                       "--out", str(out), "--quiet"])
        assert rc == 0, capsys.readouterr().err
        runs[counts] = out.read_text()
    assert runs["5,5"] == runs["5,5,5,5"] and runs["5,5"].count("\n") == 32


def test_two_counts_stay_an_error_for_the_mixed_methods_and_the_help_says_so(capsys):
    for method in ("mixed", "exact"):
        line = one_line(cli.main(["simulate", "cantilever", "--method", method, "--modes", "5,5"]), capsys)
        assert "--modes must be 4 integers" in line
    line = one_line(cli.main(["simulate", "cantilever", "--method", "nnc", "--modes", "5,0"]), capsys)
    assert "--modes[1] (mu2)" in line
    sub = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for command in ("simulate", "frequencies", "inspect", "generate", "validate", "check"):
        page = " ".join(sub.choices[command].format_help().split())
        assert "nnc, hdv and cl use mu1, mu2 only, and take MU1,MU2 alone" in page, command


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
        name = command.__name__.rsplit(".", 1)[1].replace("_", "-")
        assert re.search(rf"^\s+{name}\b", err, re.M), f"{name} not listed"


def test_the_readme_lists_every_exit_code_of_the_cli():
    """The README's list of exit codes has those of `beamgen --help`, check's 1 among them."""
    codes = {int(c) for c in re.findall(r"^\s{2}(\d+)\s{2}", cli.EPILOG, re.M)}
    assert codes == {0, 1, 2, 3}
    readme = " ".join((ROOT / "README.md").read_text().split())
    listed = re.search(r"the exit codes \(([^)]*)\)", readme).group(1)
    assert {int(c) for c in re.findall(r"\b(\d)\b", listed)} == codes and "1 `check`" in listed


def test_the_first_hours_python_step_builds_only_what_step_3_did_not():
    """Step 3 (`simulate my-beam.toml`) compiles the general mixed kernel that my-beam runs on, so step 5's first
    run of the same scene loads it, and only its exact run compiles a kernel: the README says so."""
    readme = (ROOT / "README.md").read_text()
    steps = re.split(r"^\d\. ", readme.split("## Your first hour")[1].split("\n## ")[0], flags=re.M)
    assert "beamgen simulate my-beam.toml" in steps[3] and 'method="exact"' in steps[5]
    building = re.search(r"the first time, (?:building|compiling) ([^;]*);", steps[5]).group(1)
    assert "exact kernel" in building and "mixed" not in building, building
