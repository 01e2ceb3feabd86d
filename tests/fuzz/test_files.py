"""The fuzzer on the files a user gives: scene files, the table files they name, sweep files (read, never run).

Facts, each checked on every generated case (tests/fuzz/inputs.py draws them):

* ``test_a_scene_file_is_a_scene_or_a_one_line_error``: any bytes as a scene file give a Scene or an InputError of
  one line that starts with the file's name; a Scene's motion (the kernel's inputs over the run) is finite, and a
  scene without table files reads back equal from its own TOML (scene_to_toml).
* ``test_a_table_file_is_read_or_refused_in_one_line``: a scene naming a table file of any bytes (a spin history, a
  base path, a section) gives the same; the rows of a table read hold finite numbers with t increasing.
* ``test_a_valid_scene_runs_to_a_result``: a scene that loads runs (the general mixed 5,5,5,5 kernel, compiled
  loop, a few hundredths of a second and at most a few thousand steps) to a result, ok or failed with its reason,
  or is refused with an InputError of one line; a result's rows are finite up to where it stopped.
* ``test_a_sweep_file_is_a_sweep_or_a_one_line_error``: any sweep file gives a sweep or a one-line InputError; its
  point count is that of the points built, and each point's scene is built or refused in one line.

Nothing here raises but InputError, and every case ends within the deadline (hypothesis reports a slow one).
"""
from __future__ import annotations

import contextlib
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from fuzz.inputs import scene_bytes, scene_data, sweep_data, table_bytes, toml_document
from generator.checks import MAX_FILE_BYTES, printable
from generator.errors import InputError
from generator.model.scene import Scene, load_scene, scene_to_toml

# a case's time limit: 5 s, as the command lines' (a valid scene's 0.05 s run took 3.1 s at a load of 10 on the
# 2-core machine)
FILES = settings(derandomize=True, database=None, deadline=5000, max_examples=300,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                        HealthCheck.large_base_example])


@contextlib.contextmanager
def folder():
    path = Path(tempfile.mkdtemp(prefix="beamgen-fuzz-"))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def one_line(exc: InputError, label: str | None = None) -> str:
    message = str(exc)
    assert len(message.splitlines()) == 1 and message == message.strip(), repr(message)
    if label is not None:
        assert message.startswith(label + ": "), (label, message)
        rest = re.sub(r"\S*table\.csv( line \d+)?:?", "", message[len(label) + 2:])
        event("refused: " + " ".join(rest.split()[:3]))
    return message


def check_scene(scene: Scene, d: Path) -> None:
    """What a validated scene must be: finite kernel inputs (the prescribed motion) over the run, and (without table
    files) its own TOML."""
    assert isinstance(scene, Scene)
    program = scene.motion.program()
    assert not np.any(np.isnan(program)) and not np.any(program == np.inf), scene.motion  # -inf: a first segment
    assert np.all(np.isfinite(scene.motion.inputs_many(np.linspace(0.0, scene.t_end, 9)))), scene.motion
    try:
        text = scene_to_toml(scene)
    except ValueError:  # a scene with a table file has no one-file TOML
        return
    again = d / "again.toml"
    again.write_text(text, encoding="utf-8")
    assert load_scene(str(again)) == scene


@FILES
@given(content=scene_bytes())
def test_a_scene_file_is_a_scene_or_a_one_line_error(content):
    with folder() as d:
        path = d / "scene.toml"
        path.write_bytes(content)
        try:
            scene = load_scene(str(path))
        except InputError as exc:
            one_line(exc, printable(path))
            return
        event("a valid scene")
        check_scene(scene, d)


@settings(FILES, max_examples=200)
@given(data=scene_data())
# found by the fuzzer: a beam's numbers that overflow its modes or integrals were an OverflowError or a LinAlgError
@example(data={"beam": {"L": 1e-300}})
@example(data={"beam": {"E": 5e-324}})
# found by the fuzzer: T_s = 5e-324 s overflowed the spin-up's program, and the run failed with no row
@example(data={"motion": {"T_s": 5e-324}})
# found by the fuzzer: a tip mass on a beam of rho = 5e-324 made an infinite mass ratio, and the scan for its
# modes' roots never ended
@example(data={"beam": {"rho": 5e-324}, "tip": {"mass": 0.01}, "run": {"t_end": 0.01}})
# found by the fuzzer: a tip body on a beam of L = 5e-324, whose L^3 underflows to 0, divided by zero
@example(data={"beam": {"L": 5e-324}, "tip": {"mass": 1.0}})
@pytest.mark.slow
def test_a_valid_scene_runs_to_a_result(data, prebuilt):
    from generator.model.scene import Counts, scene_from_dict, with_counts
    from generator.runtime.simulate import run

    try:
        scene = scene_from_dict(data)
    except InputError as exc:
        one_line(exc)
        event("refused")
        return
    if scene.rotary_inertia:
        event("not run: rotary inertia needs a kernel of its own")
        return
    scene = with_counts(scene, Counts(5, 5, 5, 5))
    try:
        result = run(prebuilt, scene, integrator="native", t_end=min(scene.t_end, 0.05), dt_out=0.01, max_steps=5000)
    except InputError as exc:
        one_line(exc)
        event("refused when run: " + " ".join(str(exc).split()[:3]))
        return
    assert len(result.t) and np.all(np.isfinite(result.table)), result.message
    assert result.ok or result.message
    event("ran: ok" if result.ok else "ran: failed, " + " ".join(result.message.split()[:3]))


TABLE_SCENES = {
    2: {"motion": {"profile": "table", "file": "table.csv"}},
    3: {"base": {"profile": "table", "file": "table.csv"}},
    4: {"section": {"file": "table.csv"}},
}


@FILES
@given(case=st.sampled_from(sorted(TABLE_SCENES)).flatmap(lambda c: st.tuples(st.just(c), table_bytes(c))))
# found by the fuzzer: rows 2e-179 s apart were read, and the spline through them put NaN in the motion program
@example(case=(2, b"0.0,1.0\n2.1437541142039244e-179,2.0"))
def test_a_table_file_is_read_or_refused_in_one_line(case):
    columns, content = case
    with folder() as d:
        (d / "table.csv").write_bytes(content)
        path = d / "scene.toml"
        path.write_text(toml_document(TABLE_SCENES[columns]), encoding="utf-8")
        try:
            scene = load_scene(str(path))
        except InputError as exc:
            one_line(exc, printable(path))
            assert len(content) <= MAX_FILE_BYTES or "too large" in str(exc)
            return
        rows = scene.motion.table or (scene.motion.base.table if scene.motion.base else ()) or scene.section.table
        assert len(rows) >= 2 and all(len(r) == columns and np.all(np.isfinite(r)) for r in rows)
        assert all(b[0] > a[0] for a, b in zip(rows, rows[1:], strict=False))
        event("a valid table")
        check_scene(scene, d)


@FILES
@given(base=scene_data(), sweep=sweep_data("base.toml"))
# found by the fuzzer: an axis name with a newline broke the message over two lines (at read and per point)
@example(base={}, sweep={"scene": "cantilever", "axes": {"a\nb": {"start": 1.0, "stop": 2.0}}})
@example(base={}, sweep={"scene": "cantilever", "axes": {"motion.Omega_s": [1.0], "a\nb": [1.0]}})
# found by the fuzzer: an axis below a number (motion.Omega_s.x) was refused without naming the point
@example(base={}, sweep={"scene": "cantilever", "axes": {"motion.Omega_s": [1.0], "motion.Omega_s.x": [1.0]}})
@pytest.mark.slow
def test_a_sweep_file_is_a_sweep_or_a_one_line_error(base, sweep):
    from generator.studies.sweep.point import prepare
    from generator.studies.sweep.spec import point_count, points, read_sweep

    with folder() as d:
        (d / "base.toml").write_text(toml_document(base), encoding="utf-8")
        path = d / "sweep.toml"
        path.write_text(toml_document(sweep), encoding="utf-8")
        try:
            spec = read_sweep(path)
        except InputError as exc:
            one_line(exc, printable(path))
            return
        count = point_count(spec)
        if count > 200:
            return  # prepare builds every point's scene: the size check before it is what counts here
        assert len(points(spec)) == count
        try:
            prepared = prepare(spec)
        except InputError as exc:
            assert one_line(exc).startswith(f"{printable(path)}: point ")  # the sweep file named
            return
        assert len(prepared) == count
        event(f"a valid sweep of {min(count, 3)}{'+' if count > 3 else ''} points")
        for p in prepared[:3]:
            check_scene(p.scene, d)
