"""The fuzzer on command lines and API calls (docs/cli.md: exit 0, 2 or 3; InputError from Python).

Facts, each checked on every generated case (tests/fuzz/inputs.py draws them; a case is a tame scene and tame
options, which runs in milliseconds, or has at least one broken part, which validation must stop):

* ``test_a_command_line_ends_in_0_2_or_3``: ``simulate``, ``frequencies`` and ``sweep`` run in this process
  (generator.cli.main) exit 0, 2 or 3, never raise; on 2 and 3 stderr ends in one ``error:`` line (warnings
  aside); no traceback.
* ``test_the_parser_of_every_command_refuses_in_one_line``: the other seven commands (each would run minutes of
  work if its options were valid) parse any tokens to their options or to an InputError of one line.
* ``test_an_api_call_returns_or_raises_input_error``: generator.simulate, frequencies and kernel with any Python
  values return or raise InputError of one line.
* ``test_a_process_ends_in_0_2_or_3``: a few of the command lines in a real ``python -m generator`` process: the
  same, and no crash of the interpreter (a signal), within a time limit.

A case that passes validation and would build a kernel (generate code, or compile C other than the prebuilt
general mixed 5,5,5,5 kernel, tests/fuzz/conftest.py) stops at that build, in this process (``StoppedAtBuild``):
builds are the other tests' business, and they take seconds to minutes. A hang ends the session with a traceback
dump (tests/fuzz/conftest.py) rather than holding CI.
"""
from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from fuzz.inputs import (BROKEN_TEXT, OPTIONS, SCENE_KEYS, broken_number, one_in, scene_data, sweep_data,
                         tame_sweep_data, toml_document, wild, wild_scalar)
from generator import cli
from generator.errors import InputError

ROOT = Path(__file__).resolve().parents[2]

IN_PROCESS = settings(derandomize=True, database=None, deadline=5000, max_examples=150,
                      suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                             HealthCheck.large_base_example])


class StoppedAtBuild(Exception):
    """A case passed validation and reached a kernel build (code generation, or a compile of a new kernel)."""


@pytest.fixture(scope="module", autouse=True)
def guarded(prebuilt):
    """Warms the paths up (imports, first calls: outside the deadlines), then stops every build for the module's
    cases but the prebuilt kernel's (tests/fuzz/conftest.py)."""
    from generator.codegen import emit
    from generator.runtime import build

    for argv in (["simulate", "cantilever", "--no-specialize", "--t-end", "0.02", "--quiet"],
                 ["simulate", "cantilever", "--no-specialize", "--t-end", "0.02", "--backend", "numpy", "--quiet"],
                 ["frequencies", "cantilever", "--omega", "1", "--critical", "--quiet"]):
        with contextlib.redirect_stdout(io.StringIO()):
            assert cli.main(argv) == 0
    with tempfile.TemporaryDirectory() as d:
        sweep = Path(d) / "s.toml"
        sweep.write_text(toml_document({"scene": "cantilever", "axes": {"motion.Omega_s": [1.0]},
                                        "run": {"t_end": 0.02, "integrator": "rodas"}}))
        assert cli.main(["sweep", str(sweep), "--out", str(Path(d) / "o"), "--quiet"]) == 0

    built = build.build_library

    def only_prebuilt(source, name, *args, **kwargs):
        if name != prebuilt.name:
            raise StoppedAtBuild(f"compile {name}")
        return built(source, name, *args, **kwargs)

    def no_generation(*args, **kwargs):
        raise StoppedAtBuild("generate code")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(build, "build_library", only_prebuilt)
        mp.setattr(emit, "generate", no_generation)
        yield


# ----------------------------------------------------------------------------------------- generation
@st.composite
def broken_scene_data(draw) -> dict:
    """A tame scene with one field broken (so validation must refuse it), and others wild sometimes."""
    data = draw(scene_data("tame"))
    table, key, value = draw(st.sampled_from([
        ("beam", "E", broken_number(0.0, 1e15)), ("beam", "L", broken_number(0.0, 1e15)),
        ("run", "t_end", broken_number(0.0, 1e6)), ("motion", "T_s", broken_number(0.0, 1e15)),
        ("motion", "Omega_s", broken_number(0.0, 1e15, inclusive_low=True).filter(lambda v: v != 0.0)),
        ("modes", "counts", st.one_of(st.lists(st.integers(-3, 99), max_size=6).filter(
            lambda c: len(c) != 4 or not all(1 <= k <= 40 for k in c)), wild_scalar)),
        ("supports", "kind", st.sampled_from(["free-free", "", "Cantilever"])),
        ("beam", "colour", wild), ("run", "rtol", wild),
    ]).flatmap(lambda t: st.tuples(st.just(t[0]), st.just(t[1]), t[2])))
    data.setdefault(table, {})[key] = value
    for _ in range(draw(st.integers(0, 2))):  # refused all the same: other fields may be anything
        other = draw(st.sampled_from(sorted(SCENE_KEYS)))
        other_key = draw(st.sampled_from(sorted(SCENE_KEYS[other])))
        if (other, other_key) != (table, key):  # the broken field stays
            data.setdefault(other, {})[other_key] = draw(wild)
    return data


def scene_arg(d: Path):
    """SCENE: a built-in, a tame scene file (it runs), a broken one, a missing one, or odd text."""
    def write(data: dict) -> str:
        path = d / f"scene{len(list(d.glob('scene*.toml')))}.toml"
        path.write_text(toml_document(data), encoding="utf-8")
        return str(path)

    return st.one_of(st.sampled_from(["cantilever", "simply-supported"]), scene_data("tame").map(write),
                     broken_scene_data().map(write),
                     st.sampled_from([str(d / "missing.toml"), str(d), "", "-", "a" * 5000]))


def option(name: str, broken: bool):
    tame, bad = OPTIONS[name]
    return bad if broken else tame


@st.composite
def options(draw, names: list[str]) -> tuple[list[str], bool]:
    """Some of the named options, each tame or broken; whether any is broken."""
    out, broken = [], False
    for name in names:
        kind = draw(st.sampled_from(["absent", "absent", "tame", "tame", "broken"]))
        if kind == "absent":
            continue
        broken |= kind == "broken"
        out += [name, draw(option(name, kind == "broken"))]
    return out, broken


@st.composite
def simulate_argv(draw, d: Path, subprocess_: bool = False) -> list[str]:
    scene = draw(scene_arg(d))
    names = ["--t-end", "--dt-out", "--rtol", "--atol", "--max-deflection", "--modes", "--method", "--integrator"]
    extra, broken = draw(options(names + ([] if subprocess_ else ["--form"])))  # no build in a process
    backend = draw(st.sampled_from(["numpy", "c"]))
    argv = ["simulate", scene, *extra, "--backend", backend]
    if "--t-end" not in extra:  # a built-in scene's run is 30 s: a tame case runs a few hundredths of one
        argv += ["--t-end", draw(option("--t-end", False))]
    if backend == "c":  # the prebuilt kernel (other builds stop the case)
        argv += ["--method", "mixed", "--modes", "5,5,5,5"]
    if draw(st.integers(0, 4)) or subprocess_:
        argv.append("--no-specialize")
    if draw(one_in(4)):
        argv.append("--energy")
    if draw(one_in(4)):
        argv += ["--out", draw(st.sampled_from([str(d / "out.csv"), str(d / "no" / "out.csv"), "-"]))]
    if draw(one_in(10)):
        argv.append(draw(st.sampled_from(["--frobnicate", "extra", "--t-end", "--modes=5,5", "--quiet=1"])))
    return argv + (["--quiet"] if draw(st.integers(0, 3)) else [])


@st.composite
def frequencies_argv(draw, d: Path) -> list[str]:
    argv = ["frequencies"]
    if draw(st.integers(0, 9)):
        argv.append(draw(scene_arg(d)))
    if draw(st.integers(0, 5)):
        tame = st.lists(st.floats(0.0, 10.0), min_size=1, max_size=4).map(lambda w: ",".join(map(repr, w)))
        broken = st.one_of(BROKEN_TEXT, st.lists(st.sampled_from(["1", "-1", "1e5", "x", "nan", ""]), min_size=1,
                                                 max_size=4).map(",".join).filter(lambda t: t != "1"))
        argv += ["--omega", draw(st.one_of(tame, tame, broken))]
    if draw(one_in(3)):
        argv += ["--count", draw(st.one_of(st.integers(-2, 6).map(str), BROKEN_TEXT))]
    extra, _ = draw(options(["--method", "--modes"]))
    argv += extra + ["--backend", draw(st.sampled_from(["numpy", "c"]))]
    if draw(one_in(4)):  # constant-spin runs: with the prebuilt kernel (scipy's Radau on numpy takes minutes)
        argv += ["--critical", "--backend", "c", "--method", "mixed", "--modes", "5,5,5,5"]
    if draw(one_in(5)):
        argv += ["--json", draw(st.sampled_from([str(d / "f.json"), str(d / "no" / "f.json")]))]
    if draw(one_in(8)):
        argv += ["--campbell", str(d / "no-such-dir")]
    if draw(one_in(8)):
        argv += ["--format", draw(st.sampled_from(["png", "bmp", "png,pdf", ""]))]
    return argv + ["--quiet"]


@st.composite
def sweep_argv(draw, d: Path) -> list[str]:
    (d / "base.toml").write_text(toml_document(draw(scene_data("tame"))), encoding="utf-8")
    tame = draw(st.integers(0, 2)) == 0
    data = draw(tame_sweep_data()) if tame else draw(sweep_data("base.toml"))
    path = d / "sweep.toml"
    path.write_text(toml_document(data), encoding="utf-8")
    argv = ["sweep", str(path), "--out", str(d / "out")]
    if draw(one_in(4)):
        argv += ["--workers", draw(st.sampled_from(["1", "2", "0", "-1", "257", "x"]))]
    if draw(one_in(4)):
        argv.append("--resume")
    if not tame:  # a sweep that reads and would run may be big: only tame ones run here
        argv.append("--quiet")
        return argv if _refused(path) else ["sweep", str(d / "missing.toml")]
    return argv + ["--quiet"]


def _refused(path: Path) -> bool:
    """Whether the sweep file is refused as read (so that the command stops there)."""
    from generator.studies.sweep.spec import read_sweep

    try:
        read_sweep(path)
    except InputError:
        return True
    return False


def run_main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


def check_outcome(rc: int, err: str) -> None:
    """Exit 0, 2 or 3; no traceback; on 2 and 3 one ``error:`` line, the last (warnings, and on 3 the lines that
    say which kernel ran, may precede it)."""
    assert rc in (0, 2, 3), (rc, err[-2000:])
    assert "Traceback" not in err, err[-2000:]
    lines = err.splitlines()
    errors = [line for line in lines if line.startswith("error:")]
    if rc in (2, 3):
        assert len(errors) == 1 and lines[-1] == errors[0], lines
        # a run that failed has said which kernel it ran on (simulate's notices, not with --quiet)
        assert all(line.startswith(("warning:", "error:", "running on the general kernel ", "kernel: "))
                   for line in lines), lines
        shown = re.sub(r"\S*beamgen-fuzz-\w+/", "D/", errors[0])
        event(f"exit {rc}: " + " ".join(shown.split()[1:3])[:40])
    else:
        assert not errors, lines
        event("exit 0")


@contextlib.contextmanager
def folder():
    with tempfile.TemporaryDirectory(prefix="beamgen-fuzz-") as d:
        yield Path(d)


# --------------------------------------------------------------------------------------------- tests
@IN_PROCESS
@given(which=st.sampled_from(["simulate", "simulate", "frequencies", "sweep"]), data=st.data())
@pytest.mark.slow
def test_a_command_line_ends_in_0_2_or_3(which, data):
    with folder() as d:
        argv = data.draw({"simulate": simulate_argv, "frequencies": frequencies_argv, "sweep": sweep_argv}[which](d))
        try:
            rc, _, err = run_main(argv)
        except StoppedAtBuild as stop:
            event(f"stopped at a build ({str(stop).split()[0]})")
            return
        check_outcome(rc, err)


HEAVY = ("generate", "check", "inspect", "demo", "bench", "stress", "validate")


def _option_strings(command: str) -> list[str]:
    import argparse

    parser = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    return sorted(s for a in parser._actions for s in a.option_strings if s not in ("-h", "--help"))


TOKEN = st.one_of(st.sampled_from(["cantilever", "1", "0", "-1", "nan", "x", "", "5,5,5,5", "8/2e-3,16/1e-3",
                                   "1/0", "a/b", "--", "-", "=", "png", "all", "modes", "1e400"]),
                  st.text(max_size=12).filter(lambda t: t not in ("-h", "--help", "--version")))


@settings(IN_PROCESS, max_examples=200)
@given(command=st.sampled_from(HEAVY), tokens=st.lists(st.one_of(st.sampled_from(sorted(
    {s for c in HEAVY for s in _option_strings(c)})), TOKEN), max_size=6))
# found by the fuzzer: argparse quoted a token with a carriage return as it was, over two lines
@example(command="generate", tokens=["\r0"])
def test_the_parser_of_every_command_refuses_in_one_line(command, tokens):
    try:
        cli.build_parser().parse_args([command, *tokens])
    except InputError as exc:
        assert len(str(exc).splitlines()) == 1, str(exc)
        event("refused")
        return
    event("parsed")


BROKEN_PY = st.one_of(st.sampled_from([float("nan"), float("inf"), -1.0, 0.0, -(10**400), 10**400, True, "0.1", "x",
                                       [0.1], {"a": 1}, b"1", complex(1, 1), np.float64("nan"), np.array([0.1]),
                                       np.int64(-3), object()]),
                      st.text(max_size=10), st.lists(st.floats(), max_size=3), st.dates())


@st.composite
def api_call(draw):
    """(function name, keyword arguments) of a call of the API, each keyword tame or broken."""
    func = draw(st.sampled_from(["simulate", "simulate", "frequencies", "kernel"]))
    tame = {"t_end": st.floats(0.01, 0.04), "dt_out": st.just(0.01), "rtol": st.floats(1e-8, 1e-3),
            "atol": st.floats(1e-12, 1e-6), "max_deflection": st.floats(1.0, 20.0),
            "method": st.sampled_from(["mixed", "nnc", "exact"]), "counts": st.just((5, 5, 5, 5)),
            "integrator": st.sampled_from(["rodas", "radau", "native"]), "form": st.just("auto"),
            "omega": st.lists(st.floats(0.0, 10.0), min_size=1, max_size=3), "count": st.integers(1, 5)}
    broken = {"counts": st.one_of(st.lists(st.integers(-3, 99), max_size=6).filter(
                  lambda c: len(c) not in (2, 4) or not all(1 <= k <= 40 for k in c)), BROKEN_PY),
              "method": st.one_of(st.sampled_from(["fem", ""]), BROKEN_PY),
              "integrator": st.one_of(st.sampled_from(["euler"]), BROKEN_PY),
              "form": st.one_of(st.sampled_from(["fast"]), BROKEN_PY),
              "omega": st.one_of(st.sampled_from([[], [-1.0], [1e5], "abc", None, [float("nan")]]), BROKEN_PY),
              "count": st.one_of(st.sampled_from([0, -1, 1.5, True]), BROKEN_PY)}
    keys = {"simulate": ["t_end", "dt_out", "rtol", "atol", "max_deflection", "method", "counts", "integrator", "form"],
            "frequencies": ["omega", "count", "method", "counts"], "kernel": ["method", "counts", "form"]}[func]
    kwargs = {}
    for key in keys:
        kind = draw(st.sampled_from(["absent", "tame", "tame", "broken"]))
        if kind != "absent":
            kwargs[key] = draw(tame[key] if kind == "tame" else broken.get(key, BROKEN_PY))
    if func == "frequencies":
        kwargs.setdefault("omega", 1.0)
    if func == "simulate":
        kwargs.setdefault("t_end", 0.02)
    return func, kwargs


@IN_PROCESS
@given(call=api_call())
# tracebacks on today's main (ValueError, TypeError), found while writing generator/checks.py, kept here
@example(call=("frequencies", {"omega": "abc"}))
@example(call=("simulate", {"t_end": 10**400}))
def test_an_api_call_returns_or_raises_input_error(call):
    import generator

    func, kwargs = call
    extra = {"backend": "numpy", **({"specialize": False} if func == "simulate" else {})}
    try:
        if func == "kernel":
            getattr(generator, func)(kwargs.pop("method", "mixed"), kwargs.pop("counts", (5, 5, 5, 5)), **kwargs,
                                     **extra)
        else:
            getattr(generator, func)("cantilever", **kwargs, **extra)
    except InputError as exc:
        assert len(str(exc).splitlines()) == 1, str(exc)
        event("InputError")
    except StoppedAtBuild:
        event("stopped at a build")
    else:
        event("returned")


@settings(derandomize=True, database=None, deadline=None, max_examples=8,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_a_process_ends_in_0_2_or_3(data, cache_dir):
    with folder() as d:
        argv = data.draw(st.one_of(simulate_argv(d, subprocess_=True), frequencies_argv(d)))
        env = dict(os.environ, BEAMGEN_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT))
        proc = subprocess.run([sys.executable, "-m", "generator", *argv], capture_output=True, text=True, env=env,
                              cwd=d, timeout=120)
        assert proc.returncode >= 0, f"the interpreter died of signal {-proc.returncode}: {proc.stderr[-2000:]}"
        check_outcome(proc.returncode, proc.stderr)
