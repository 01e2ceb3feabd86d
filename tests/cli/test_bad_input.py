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
    # a driven hub ([hub], [drive]: docs/scenes.md, "A driven hub")
    ("hub-negative-inertia", '[hub]\ninertia = -1\n[drive]\nprofile = "constant"\ntorque = 1\n', [], "hub.inertia"),
    ("hub-no-inertia", '[hub]\ndamping = 1\n', [], "hub.inertia"),
    ("hub-unknown-key", '[hub]\ninertia = 1\nmass = 2\n', [], "hub.mass"),
    ("drive-unknown-profile", '[hub]\ninertia = 1\n[drive]\nprofile = "ramp"\n', [], "drive.profile"),
    ("drive-with-motion", '[hub]\ninertia = 1\n[drive]\ntorque = 1\n[motion]\nprofile = "constant"\n', [],
     "motion"),
    ("drive-steps-word", '[hub]\ninertia = 1\n[drive]\nprofile = "steps"\nsteps = "up"\n', [], "drive.steps"),
    ("drive-pd-no-gains", '[hub]\ninertia = 1\n[drive]\ncontroller = "pd"\n', [], "kp > 0 or kd > 0"),
    ("drive-pd-negative-limit", '[hub]\ninertia = 1\n[drive]\ncontroller = "pd"\nkp = 1\nmax_torque = -3\n', [],
     "drive.max_torque"),
    ("drive-table-missing", '[hub]\ninertia = 1\n[drive]\nprofile = "table"\nfile = "none.csv"\n', [], "drive.file"),
    ("drive-torque-nan", '[hub]\ninertia = 1\n[drive]\ntorque = nan\n', [], "drive.torque"),
]

OPTION_CASES = [
    ("accuracy-zero", ["--accuracy", "0"], "--accuracy"),
    ("accuracy-negative", ["--accuracy", "-1e-3"], "--accuracy"),
    ("accuracy-above-one", ["--accuracy", "2"], "--accuracy"),
    ("accuracy-word", ["--accuracy", "tight"], "--accuracy"),
    ("accuracy-nan", ["--accuracy", "nan"], "--accuracy"),
    ("accuracy-with-modes", ["--accuracy", "1e-3", "--modes", "5,5,5,5"], "--accuracy"),
    # the search picks the tolerances: an explicit one is refused, even where it equals the default
    ("accuracy-with-rtol", ["--accuracy", "1e-3", "--rtol", "1e-6"], "--rtol"),
    ("accuracy-with-atol", ["--accuracy", "1e-3", "--atol", "1e-10"], "--atol"),
    ("accuracy-with-energy", ["--accuracy", "1e-3", "--energy"], "--energy"),
    ("accuracy-with-form", ["--accuracy", "1e-3", "--form", "unrolled"], "--form"),
    ("accuracy-with-kernel", ["--accuracy", "1e-3", "--kernel", "general"], "--kernel"),
    ("summary-stdout-beside-csv", ["--summary", "-"], "--summary"),
    ("summary-missing-dir", ["--summary", "/nonexistent-beamgen-dir/s.json"], "--summary"),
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


# ------------------------------------------------------------------------------------ sizes before work
def _one_line(rc: int, err: str) -> str:
    assert rc == 2 and "Traceback" not in err, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_a_sweep_of_ten_billion_points_is_refused_at_once(tmp_path, capsys):
    """Two axes of 100 000 values: 10^10 points, counted as the product of the axes without building one. The
    bound is generous for a loaded machine; building the points instead ran for more than 30 s, memory climbing."""
    import time

    path = tmp_path / "big.toml"
    path.write_text('scene = "cantilever"\n[axes]\n"motion.Omega_s" = { start = 1.0, stop = 6.0, num = 100000 }\n'
                    '"motion.T_s" = { start = 5.0, stop = 20.0, num = 100000 }\n')
    start = time.perf_counter()
    rc = cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    seconds = time.perf_counter() - start
    line = _one_line(rc, capsys.readouterr().err)
    assert "10000000000 points, more than" in line
    assert seconds < 5.0, seconds
    assert not (tmp_path / "out").exists()


def test_a_sweeps_run_options_are_checked_before_any_point_runs(tmp_path, capsys):
    """A bad [run] option is bad input of the sweep file (exit 2, no table), not a failed row per point."""
    path = tmp_path / "s.toml"
    path.write_text('scene = "cantilever"\n[axes]\n"motion.T_s" = [5.0, 10.0]\n[run]\nrtol = 2.0\n')
    line = _one_line(cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]), capsys.readouterr().err)
    assert line.endswith("run.rtol: must be below 1, got 2")
    assert not (tmp_path / "out" / "sweep.csv").exists()


class _CountingReads:
    """Counts the bytes read through pathlib (Path.open, which read_bytes and read_text use too)."""

    def __init__(self, monkeypatch):
        import pathlib

        self.read: dict[str, int] = {}
        opened = pathlib.Path.open
        counter = self

        def counting_open(path, mode="r", *args, **kwargs):
            fh = opened(path, mode, *args, **kwargs)
            if "r" not in mode:
                return fh
            read = fh.read

            def counted(size=-1):
                data = read(size)
                counter.read[path.name] = counter.read.get(path.name, 0) + len(data)
                return data

            fh.read = counted
            return fh

        monkeypatch.setattr(pathlib.Path, "open", counting_open)


@pytest.mark.parametrize("case", ["scene", "motion-table", "base-table", "section-table", "sweep", "sweep-scene"])
def test_an_oversized_file_is_refused_without_reading_it_whole(case, tmp_path, monkeypatch, capsys):
    """Every file a scene or a sweep names is capped before it is read: no more than the cap + 1 bytes."""
    from generator.checks import MAX_FILE_BYTES

    big = tmp_path / "big.dat"
    big.write_bytes(b"0,0\n" * (3 * MAX_FILE_BYTES // 4))  # 3 MB of valid-looking rows
    scene_text = {"scene": None,
                  "motion-table": '[motion]\nprofile = "table"\nfile = "big.dat"\n',
                  "base-table": '[base]\nprofile = "table"\nfile = "big.dat"\n',
                  "section-table": '[section]\nfile = "big.dat"\n',
                  "sweep": None, "sweep-scene": None}[case]
    if case in ("sweep", "sweep-scene"):
        sweep = big if case == "sweep" else tmp_path / "s.toml"
        if case == "sweep-scene":
            sweep.write_text('scene = "big.dat"\n[axes]\n"motion.T_s" = [5.0]\n')
        argv = ["sweep", str(sweep), "--out", str(tmp_path / "out")]
    else:
        scene = big if scene_text is None else tmp_path / "s.toml"
        if scene_text is not None:
            scene.write_text(scene_text)
        argv = ["simulate", str(scene)]
    reads = _CountingReads(monkeypatch)
    line = _one_line(cli.main([*argv, "--quiet"]), capsys.readouterr().err)
    assert f"(over {MAX_FILE_BYTES} bytes)" in line
    assert reads.read.get("big.dat", 0) <= MAX_FILE_BYTES + 1, reads.read


def _bound_cases():
    from generator import checks

    return [
        ("table-rows", lambda d: ["simulate", _table_scene(d, checks.MAX_TABLE_ROWS + 1)],
         f"more than {checks.MAX_TABLE_ROWS} rows"),
        ("axis-values", lambda d: ["sweep", _sweep(d, '"motion.T_s" = { start = 1.0, stop = 2.0, num = '
                                                     f'{checks.MAX_AXIS_VALUES + 1} }}\n')],
         f"num must be an integer from 1 to {checks.MAX_AXIS_VALUES}"),
        ("lhs-points", lambda d: ["sweep", _sweep(d, '"motion.T_s" = { start = 1.0, stop = 2.0 }\n',
                                                  f'[sample]\nkind = "lhs"\nn = {checks.MAX_POINTS + 1}\n')],
         f"sample.n must be an integer from 1 to {checks.MAX_POINTS}"),
        ("grid-points", lambda d: ["sweep", _sweep(d, f'"motion.T_s" = {{ start = 1.0, stop = 2.0, num = '
                                                      f'{checks.MAX_AXIS_VALUES} }}\n"motion.Omega_s" = {{ start = '
                                                      f'1.0, stop = 2.0, num = {checks.MAX_POINTS // checks.MAX_AXIS_VALUES + 1} }}\n')],
         f"more than {checks.MAX_POINTS}"),
        ("workers", lambda d: ["sweep", _sweep(d, '"motion.T_s" = [5.0]\n'), "--workers", str(checks.MAX_WORKERS + 1)],
         f"--workers: must be from 1 to {checks.MAX_WORKERS}"),
        ("spin-rates", lambda d: ["frequencies", "cantilever", "--omega", ",".join(["1"] * (checks.MAX_SPIN_RATES + 1))],
         f"--omega: at most {checks.MAX_SPIN_RATES} spin rates"),
        ("spin-rate", lambda d: ["frequencies", "cantilever", "--omega", str(checks.MAX_SPIN_RATE * 2)],
         f"must lie in [0, {checks.compact(checks.MAX_SPIN_RATE)}] rad/s"),
        ("count", lambda d: ["frequencies", "cantilever", "--omega", "1", "--count", "0"],
         "--count: must be a positive integer, got 0"),
        ("magnitude", lambda d: ["simulate", _scene(d, f"[tip]\nmass = 1.0\nx = {-10 * checks.MAX_MAGNITUDE!r}\n")],
         f"tip.x must be a finite number of magnitude at most {checks.MAX_MAGNITUDE:g}"),
    ]


def _scene(d: Path, text: str) -> str:
    (d / "s.toml").write_text(text)
    return str(d / "s.toml")


def _table_scene(d: Path, rows: int) -> str:
    (d / "spin.csv").write_text("".join(f"{k},1\n" for k in range(rows)))
    return _scene(d, '[motion]\nprofile = "table"\nfile = "spin.csv"\n')


def _sweep(d: Path, axes: str, extra: str = "") -> str:
    (d / "w.toml").write_text(f'scene = "cantilever"\n{extra}[axes]\n{axes}')
    return str(d / "w.toml")


@pytest.mark.parametrize("case, argv, bound", _bound_cases(), ids=[c[0] for c in _bound_cases()])
def test_each_bound_is_stated_in_its_error(case, argv, bound, tmp_path, cache, capsys):
    """Beyond each documented bound: one line, exit 2, the bound in the message, nothing built."""
    line = _one_line(cli.main([*argv(tmp_path), "--quiet"]), capsys.readouterr().err)
    assert bound in line, line
    _assert_clean_cache(cache)


def test_docs_cli_md_states_every_bound_as_the_code_has_it():
    """The Limits table of docs/cli.md against the constants: each row naming a constant states its value."""
    import re

    from generator import checks
    from generator.model.section import MAX_COEFFICIENTS

    def grouped(n: int) -> str:  # 100 000, as the docs write numbers of five digits and more
        return f"{n:,}".replace(",", " ") if n >= 10_000 else str(n)

    expected = {
        "MAX_MAGNITUDE": checks.compact(checks.MAX_MAGNITUDE),
        "COUNT_RANGE": f"{checks.COUNT_RANGE[0]} to {checks.COUNT_RANGE[1]}",
        "MAX_T_END": checks.compact(checks.MAX_T_END),
        "MAX_ROWS": checks.compact(checks.MAX_ROWS),
        "MAX_ATOL": f"0 < A ≤ {checks.compact(checks.MAX_ATOL)}",
        "MAX_FILE_BYTES": grouped(checks.MAX_FILE_BYTES),
        "MAX_TABLE_ROWS": f"2 to {grouped(checks.MAX_TABLE_ROWS)}",
        "MIN_TABLE_STEP": f"at least {checks.compact(checks.MIN_TABLE_STEP)}",
        "MAX_COEFFICIENTS": f"1 to {MAX_COEFFICIENTS}",
        "MAX_AXIS_VALUES": f"1 to {grouped(checks.MAX_AXIS_VALUES)}",
        "MAX_POINTS": f"1 to {grouped(checks.MAX_POINTS)}",
        "MAX_WORKERS": f"1 to {checks.MAX_WORKERS}",
        "MAX_SPIN_RATE": f"[0, {checks.compact(checks.MAX_SPIN_RATE)}]",
        "MAX_SPIN_RATES": f"at most {grouped(checks.MAX_SPIN_RATES)}",
    }
    text = (ROOT / "docs" / "cli.md").read_text()
    table = text[text.index("## Limits"):text.index("## Scene files")]
    rows = {name: line for line in table.splitlines() for name in re.findall(r"`([A-Z_]+)`", line)}
    for name, value in expected.items():
        assert name in rows, f"docs/cli.md, Limits: no row names {name}"
        assert value in rows[name], f"docs/cli.md, Limits: the row of {name} does not state {value!r}: {rows[name]}"


@pytest.mark.parametrize("atol", [2.0, 1e300])
def test_atol_has_an_upper_bound_with_one_message_by_both_routes(atol, cache, capsys):
    """An absolute tolerance above MAX_ATOL (m, m/s) controls no digit of the deflections: refused by the API and
    the command line alike, word for word but for the field's name, before any kernel is looked for."""
    import generator
    from generator.checks import MAX_ATOL
    from generator.errors import InputError

    rest = f": must be at most {MAX_ATOL:g}, got {atol:g}"
    with pytest.raises(InputError) as raised:
        generator.simulate("cantilever", atol=atol)
    assert str(raised.value) == "atol" + rest
    rc = cli.main(["simulate", "cantilever", "--quiet", "--atol", repr(atol)])
    out, err = capsys.readouterr()
    assert (rc, out, err) == (2, "", f"error: --atol{rest}\n")
    assert not cache.exists()
