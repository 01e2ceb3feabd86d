"""What a long step says while it runs: a one-line notice before a slow build, and a bar with the rate and the
time left for a long loop (an integration, a check, a study, a sweep).

The command line sets the reporter once per command (:func:`reporting`); code anywhere below calls
:func:`notice` and :func:`task` without knowing whether anything is shown. Used from Python without a
reporter, the library prints its build notices on stderr (a first build can take a minute) and no bars;
``with reporting(quiet=True): ...`` silences it, ``with reporting(bars=True): ...`` adds the bars.

- Notices are printed on every stream, terminal or not, unless ``quiet``.
- Bars redraw in place on a terminal, at most ten times a second. On another stream (a log file, CI) they are
  shown only when asked for (``bars=True``, the ``--progress`` option), as a full line every few seconds.
- ``quiet`` silences both.

Standard library only (the base layer of docs/architecture.md).
"""
from __future__ import annotations

import math
import shutil
import sys
import threading
import time
from contextlib import contextmanager
from typing import Iterator, TextIO

#: Seconds between two redraws of a bar on a terminal, and between two lines on another stream.
REDRAW_TTY_S = 0.1
REDRAW_LINE_S = 5.0
#: Width of the bar in characters.
BAR_WIDTH = 24
#: A build expected to take at least this long is announced (:func:`build_notice`).
NOTICE_ABOVE_S = 2.0


class Reporter:
    """Where notices and bars go, and which are shown (see the module docstring)."""

    def __init__(self, stream: TextIO | None = None, *, quiet: bool = False, bars: bool | None = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.quiet = quiet
        self.tty = _isatty(self.stream)
        self.bars = not quiet and (self.tty if bars is None else bool(bars))
        self.lock = threading.Lock()  # a sweep's threads and a build thread share the stream
        self.open_line = False  # a bar drawn with "\r" is on the line

    def write(self, text: str, *, redraw: bool = False) -> None:
        """``text`` as a line; ``redraw`` draws it in place of the previous redrawn line (terminal only), cut to
        the terminal's width (a wrapped line could not be redrawn in place)."""
        with self.lock:
            if redraw:
                width = shutil.get_terminal_size((80, 24)).columns - 1
                self.stream.write("\r" + text[:max(width, 20)] + "\x1b[K")
                self.open_line = True
            else:
                if self.open_line:
                    self.stream.write("\n")
                    self.open_line = False
                self.stream.write(text + "\n")
            self.stream.flush()


_current: Reporter | None = None
#: Per thread: the list its notices go to instead of the stream, inside :func:`held_notices`
_held = threading.local()


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


@contextmanager
def reporting(stream: TextIO | None = None, *, quiet: bool = False, bars: bool | None = None) -> Iterator[Reporter]:
    """Show notices and bars on ``stream`` (default stderr) inside the block; the previous reporter after it."""
    global _current
    previous, _current = _current, Reporter(stream, quiet=quiet, bars=bars)
    try:
        yield _current
    finally:
        _current = previous


def current() -> Reporter | None:
    """The reporter in effect, or None (nothing is shown)."""
    return _current


def notice(text: str) -> None:
    """One line before a slow step ("building kernel ... (about 30 s)"): shown unless quiet (on stderr where
    no reporter is set)."""
    held = getattr(_held, "lines", None)
    if held is not None:
        held.append(text)
        return
    reporter = _current
    if reporter is None:
        print(text, file=sys.stderr, flush=True)
    elif not reporter.quiet:
        reporter.write(text)


@contextmanager
def held_notices() -> Iterator[list[str]]:
    """Inside the block, this thread's notices go to the list it yields instead of the stream: a pool of builds
    prints them in the order of its jobs (``pipeline.kernels_for_runs``), not in the order its threads ran."""
    previous = getattr(_held, "lines", None)
    _held.lines = lines = []
    try:
        yield lines
    finally:
        _held.lines = previous


def build_notice(what: str, seconds: float) -> None:
    """``"<what> (..., about N s; cached afterwards)"`` before a build expected to take ``seconds``, when that is
    at least NOTICE_ABOVE_S. ``what`` names the build and its steps, e.g. "building kernel mixed_8_8_8_8 (first
    use: derive, generate and compile"."""
    if seconds >= NOTICE_ABOVE_S:
        notice(f"{what}, {about(seconds)}; cached afterwards)")


def end_line() -> None:
    """Clear a bar drawn in place on the terminal, so that the next line (a report, an error, a warning) starts
    on a line of its own."""
    reporter = _current
    if reporter is not None and reporter.open_line:
        with reporter.lock:
            reporter.stream.write("\r\x1b[K")
            reporter.stream.flush()
            reporter.open_line = False


def println(text: str, stream: TextIO | None = None) -> None:
    """``text`` as a line of a command's report (default stdout), after :func:`end_line`."""
    end_line()
    out = sys.stdout if stream is None else stream
    out.write(text + "\n")
    out.flush()


def about(seconds: float) -> str:
    """A rough duration for a notice: "about 3 s", "about 15 s", "about 40 s", "about 2 min"."""
    if seconds < 10:
        return f"about {max(1, round(seconds))} s"
    if seconds < 60:
        return f"about {5 * round(seconds / 5)} s"
    if seconds < 100:
        return f"about {10 * round(seconds / 10)} s"
    return f"about {max(2, round(seconds / 60))} min"


def clock_text(seconds: float) -> str:
    """Seconds as "42 s", "3:05" (min:s) or "1:02:03" (h:min:s)."""
    if not math.isfinite(seconds):
        return "?"
    if seconds < 9.95:
        return f"{seconds:.1f} s"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def bar_text(label: str, done: float, total: float, elapsed: float, unit: str, *, count_format: str = ".0f",
             rate_of: float | None = None, took: float | None = None) -> str:
    """``label [#####.......] 42% 12.6/30 s, 8.1 s/s, 3 s left``: the share of ``total`` done, the rate
    (``unit`` per wall second over ``elapsed``, counted from ``rate_of`` done at the start of the clock, default
    0) and the time left at that rate; at the end, "done in" ``took`` (default ``elapsed``) seconds."""
    share = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
    filled = int(BAR_WIDTH * share)
    base = 0.0 if rate_of is None else rate_of
    rate = (done - base) / elapsed if elapsed > 0 and done > base else 0.0
    left = (total - done) / rate if rate > 0 else math.nan
    eta = f"{clock_text(left)} left" if math.isfinite(left) else "estimating"
    if done >= total:
        eta = f"done in {clock_text(elapsed if took is None else took)}"
    rate_text = f"{rate:.3g} {unit}/s" if rate > 0 else f"- {unit}/s"
    return (f"{label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {share:4.0%} "
            f"{done:{count_format}}/{total:{count_format}} {unit}, {rate_text}, {eta}")


class Task:
    """A bar for one long loop: ``update(done)`` as it goes, ``close()`` (or leave the ``with`` block) at the end.
    Cheap to call often: it redraws at most every REDRAW_TTY_S (terminal) or REDRAW_LINE_S (other streams)."""

    def __init__(self, reporter: Reporter | None, label: str, total: float, unit: str, count_format: str) -> None:
        self.reporter = reporter if reporter is not None and reporter.bars else None
        self.label, self.total, self.unit, self.count_format = label, float(total), unit, count_format
        self.created = self.start = time.perf_counter()
        self.start_done: float | None = None  # the rate counts from the first update (after any build)
        self.last_draw = -math.inf
        self.done = 0.0
        self.closed = False

    def update(self, done: float) -> None:
        """Report ``done`` of the total; a smaller value than the last is ignored (threads may report late)."""
        self.done = max(self.done, float(done))
        if self.reporter is None:
            return
        now = time.perf_counter()
        if self.start_done is None:
            self.start, self.start_done = now, self.done
        gap = REDRAW_TTY_S if self.reporter.tty else REDRAW_LINE_S
        if now - self.last_draw < gap:
            return
        self.last_draw = now
        self._draw(now)

    def _draw(self, now: float) -> None:
        text = bar_text(self.label, self.done, self.total, now - self.start, self.unit,
                        count_format=self.count_format, rate_of=self.start_done, took=now - self.created)
        self.reporter.write(text, redraw=self.reporter.tty)

    def close(self) -> None:
        """Draw the last state and end the bar's line."""
        if self.closed:
            return
        self.closed = True
        if self.reporter is None or self.start_done is None:
            return
        self._draw(time.perf_counter())
        if self.reporter.tty:
            with self.reporter.lock:
                self.reporter.stream.write("\n")
                self.reporter.stream.flush()
                self.reporter.open_line = False

    def __enter__(self) -> "Task":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Counter:
    """A progress callback ``(done, total, *what)`` for a loop that knows its total only when it starts (check,
    generate, sweep): the bar is made on the first call, follows ``done``, and is closed at ``done >= total`` or
    by :meth:`close`."""

    def __init__(self, label: str, unit: str) -> None:
        self.label, self.unit = label, unit
        self.bar: Task | None = None

    def __call__(self, done: int, total: int, *what) -> None:
        if self.bar is None:
            self.bar = task(self.label, total, self.unit)
        self.bar.total = float(total)
        self.bar.update(done)
        if done >= total:
            self.bar.close()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def task(label: str, total: float, unit: str = "steps", count_format: str = ".0f") -> Task:
    """A bar for a loop of ``total`` ``unit`` under the current reporter (a silent one without a reporter)."""
    return Task(_current, label, total, unit, count_format)
