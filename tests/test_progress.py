"""What long steps say while they run (generator.progress): notices, bars, and the options that select them."""
from __future__ import annotations

import io
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from generator import cli, progress
from generator.contract import BUILD_TIMES, build_seconds, build_times

DOCS = Path(__file__).resolve().parents[1] / "docs"


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_notices_show_on_any_stream_unless_quiet_and_on_stderr_without_a_reporter(capsys):
    progress.notice("building kernel y (about 9 s; cached afterwards)")
    assert capsys.readouterr().err == "building kernel y (about 9 s; cached afterwards)\n"  # the library's default
    log = io.StringIO()
    with progress.reporting(log):
        progress.notice("building kernel x (about 3 s; cached afterwards)")
    with progress.reporting(log, quiet=True):
        progress.notice("silenced")
    assert log.getvalue() == "building kernel x (about 3 s; cached afterwards)\n"
    assert progress.current() is None  # the block restores the reporter before it


def test_bars_redraw_in_place_on_a_terminal_and_are_off_elsewhere_unless_asked(monkeypatch):
    ticks = itertools.count(0.0, 0.5)  # every update half a second after the last
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(ticks))
    tty, log, forced = Terminal(), io.StringIO(), io.StringIO()
    for stream, bars in ((tty, None), (log, None), (forced, True)):
        with progress.reporting(stream, bars=bars):
            with progress.task("simulate", 30.0, "s", count_format=".2f") as bar:
                for t in (0.0, 6.0, 12.0, 30.0):
                    bar.update(t)
    assert log.getvalue() == ""
    drawn = tty.getvalue()
    assert drawn.count("\r") == 5 and drawn.endswith("\n")  # the first, three updates, and the last state
    assert "done in" in drawn.split("\r")[-1]
    # another stream gets whole lines, at most one every REDRAW_LINE_S (5 s): the first and the last here
    lines = forced.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in forced.getvalue()
    assert lines[0].startswith("simulate [") and "0.00/30.00 s" in lines[0]


def test_bar_text_gives_the_share_the_rate_and_the_time_left():
    text = progress.bar_text("sweep", 100, 400, 4.0, "points")
    assert " 25% 100/400 points" in text
    assert "25 points/s" in text and "12 s left" in text
    # the rate counts from where the clock started (after a kernel build, say)
    assert "20 points/s" in progress.bar_text("sweep", 100, 400, 4.0, "points", rate_of=20)
    assert "done in 4.0 s" in progress.bar_text("sweep", 400, 400, 4.0, "points")
    assert progress.clock_text(185) == "3:05" and progress.clock_text(3723) == "1:02:03"
    assert progress.about(2.4) == "about 2 s" and progress.about(38) == "about 40 s"
    assert progress.about(14.5) == "about 15 s" and progress.about(64.6) == "about 60 s"
    assert progress.about(158) == "about 3 min"


def test_a_report_line_clears_a_bar_drawn_on_the_terminal(capsys):
    tty = Terminal()
    with progress.reporting(tty):
        with progress.task("check", 4, "checks") as bar:
            bar.update(1)
            progress.println("ok   exact  cl  1,1")
            assert not progress.current().open_line
    assert tty.getvalue().count("\r\x1b[K") == 1
    assert capsys.readouterr().out == "ok   exact  cl  1,1\n"


def _measured(form: str) -> dict[int, tuple[float, float]]:
    """{n: (generate_s, compile_s)} of ``form`` as the committed JSON says (bench --build-times, bench --kernels)."""
    name, rows = ("kernels-forms.json", "generation") if form == "tables" else ("build-times.json", "rows")
    table = [r for r in json.loads((DOCS / name).read_text())[rows] if r["form"] == form]
    assert len({r["n"] for r in table}) == len(table) >= 3, f"{form}: one row per n, three at least"
    return {r["n"]: (r["generate_s"], r["compile_s"]) for r in table}


@pytest.mark.parametrize("form", ("unrolled", "tables", "quadrature"))
def test_build_estimates_are_the_committed_measurements_interpolated_log_log(form):
    measured = _measured(form)
    assert set(BUILD_TIMES) == {"unrolled", "tables", "quadrature"}
    for n, times in measured.items():
        assert build_seconds(form, (n, n, n, n)) == pytest.approx(times, rel=1e-12)
    nodes = sorted(measured)
    for n0, n1 in itertools.pairwise(nodes):
        n = (n0 + n1) / 2  # the mean count of (n0, n1, n0, n1)
        expected = [measured[n0][k] * (n / n0) ** (math.log(measured[n1][k] / measured[n0][k]) / math.log(n1 / n0))
                    for k in (0, 1)]
        assert build_seconds(form, (n0, n1, n0, n1)) == pytest.approx(expected, rel=1e-12)
    # below the smallest count: its figures; beyond the largest: along the last segment
    assert build_seconds(form, (1, 1, 1, 1)) == pytest.approx(measured[nodes[0]], rel=1e-12)
    far = build_seconds(form, (2 * nodes[-1],) * 4)
    n0, n1 = nodes[-2:]
    for k in (0, 1):
        slope = math.log(measured[n1][k] / measured[n0][k]) / math.log(n1 / n0)
        assert far[k] == pytest.approx(measured[n1][k] * 2 ** slope, rel=1e-12)


def test_two_counts_and_an_unknown_form_and_the_read_is_lazy():
    # the methods without strain counts give two counts; an unknown form takes the quadrature numbers
    assert build_seconds("unrolled", (5, 5)) == pytest.approx(_measured("unrolled")[5], rel=1e-12)
    assert build_seconds("other", (20, 20)) == build_seconds("quadrature", (20, 20, 20, 20))
    assert build_times("quadrature") == tuple(sorted(_measured("quadrature").items()))
    # importing the contract (and loading the runtime) reads no JSON: the tables are read on the first estimate
    code = ("import generator.contract as c, generator.runtime.kernel, generator.pipeline; "
            "print(c.build_times.cache_info().currsize)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "0"


def test_a_kernel_built_on_first_use_is_announced_with_its_duration(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "cache"))
    from generator import pipeline

    monkeypatch.setattr(pipeline, "_FRESH", {})
    # this kernel builds in about a second, below the notice's threshold: lower the threshold to see it
    monkeypatch.setattr(progress, "NOTICE_ABOVE_S", 0.5)
    run = ["simulate", "cantilever", "--method", "cl", "--backend", "numpy", "--t-end", "0.05", "--integrator",
           "radau", "--kernel", "specialised"]
    assert cli.main(run + ["--modes", "2,3,2,3", "--out", str(tmp_path / "a.csv")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and err[0].startswith("building kernel cl_2_3__cantilever_")
    assert "(first use: derive and generate, about 1 s; cached afterwards)" in err[0]
    assert err[1].startswith("kernel: cl_2_3__cantilever_") and err[1].endswith(" (specialised)")  # what ran
    # the second run finds it in the cache: nothing to say but what ran
    assert cli.main(run + ["--modes", "2,3,2,3", "--out", str(tmp_path / "b.csv")]) == 0
    assert capsys.readouterr().err.splitlines() == [err[1]]
    # at the threshold of a real build (about 2 s) a one-second build says nothing
    monkeypatch.setattr(progress, "NOTICE_ABOVE_S", 2.0)
    monkeypatch.setattr(pipeline, "_FRESH", {})
    assert cli.main(run + ["--modes", "3,2,3,2", "--out", str(tmp_path / "c.csv")]) == 0
    assert [line for line in capsys.readouterr().err.splitlines() if not line.startswith("kernel: ")] == []


def test_quiet_silences_everything_progress_forces_bars_and_the_two_exclude_each_other(tmp_path, capsys):
    run = ["simulate", "cantilever", "--backend", "numpy", "--integrator", "radau", "--t-end", "0.2",
           "--out", str(tmp_path / "x.csv")]
    assert cli.main(run + ["--progress"]) == 0
    err = capsys.readouterr().err
    assert "simulate mixed 5,5,5,5 [" in err and "0.20/0.20 s" in err
    assert cli.main(run + ["--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert cli.main(run + ["--quiet", "--progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--progress" in err[0] and "--quiet" in err[0]


def test_every_command_takes_quiet_and_progress():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, command in sub.choices.items():
        flags = {f for action in command._actions for f in action.option_strings}
        assert {"--quiet", "--progress"} <= flags, name


def test_the_compiled_loop_draws_the_bar_to_the_end_of_the_run(tmp_path, capsys):
    """The native Radau loop reports every 256 steps through its callback; the bar ends on the time reached."""
    assert cli.main(["simulate", "cantilever", "--progress", "--out", str(tmp_path / "x.csv")]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("simulate mixed 5,5,5,5 [")]
    assert lines and "30.00/30.00 s" in lines[-1] and "done in" in lines[-1]
    assert len(lines) >= 2 and "0.00/30.00" not in lines[0]  # the first line comes from the loop, mid-run


def test_a_bar_fits_the_terminal_never_goes_back_and_gives_way_to_an_error(monkeypatch, capsys):
    monkeypatch.setattr(progress.shutil, "get_terminal_size", lambda fallback: os.terminal_size((40, 24)))
    tty = Terminal()
    with progress.reporting(tty):
        bar = progress.task("sweep", 1000, "points")
        bar.update(998)
        bar.update(1000)
        bar.update(997)  # a thread reporting late
        assert bar.done == 1000
        assert all(len(part.removesuffix("\x1b[K")) <= 39 for part in tty.getvalue().split("\r")[1:])
        progress.end_line()
        assert tty.getvalue().endswith("\r\x1b[K") and not progress.current().open_line


def test_ctrl_c_in_a_compiled_run_exits_130_with_the_rows_so_far(tmp_path):
    """SIGINT during a long native run: the loop stops at its next progress check, the CSV holds the rows up to
    then, and the command exits 130 with one line naming the time."""
    out = tmp_path / "long.csv"
    root = Path(__file__).resolve().parents[1]
    # the kernel built and cached first, so that the signal reaches the loop and not the compiler's first use
    subprocess.run([sys.executable, "-m", "generator", "simulate", "cantilever", "--t-end", "0.1", "--out",
                    str(tmp_path / "warm.csv")], check=True, capture_output=True, cwd=root)
    # SIGINT as a terminal delivers it: the default disposition, whatever the test runner's process has
    proc = subprocess.Popen([sys.executable, "-m", "generator", "simulate", "cantilever", "--t-end", "1e6",
                             "--dt-out", "10", "--out", str(out)], stderr=subprocess.PIPE, text=True, cwd=root,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(3.0)  # start-up and kernel load take about a second; the run takes about 20 s
    proc.send_signal(signal.SIGINT)
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 130, err
    line = err.strip().splitlines()[-1]
    assert line.startswith("interrupted at t = ") and "rows written" in line
    rows = out.read_text().splitlines()
    t_stop = float(line.split("t = ")[1].split(" s")[0])
    assert rows[0].startswith("t,u1,u2") and 2 <= len(rows) - 1 == int(line.split("(")[1].split()[0])
    assert float(rows[-1].split(",")[0]) <= t_stop < 1e6
