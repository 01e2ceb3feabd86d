"""Running a sweep: one general kernel per (method, counts, structure), each point's numbers bound as run-time
parameters, the points on all cores (threads: the compiled loops release the GIL) or on a Dask cluster, and every
row written to the table as it arrives.

A point's row holds its axes, then ``peak_abs_u2``, ``t_peak``, ``u2_end``, ``max_abs_u1`` (m, s: on the output
grid, as ``simulate`` writes it), ``status`` (ok, diverged or failed), ``message``, ``steps``, ``wall_s`` (the
columns of the sweep format, in its order), then the point's index, ``peak_u2`` (u2 where |u2| peaks, signed), the
method, the counts and the integrator's other counts. A run that fails is a row with its reason, never a lost sweep.

What a reader of ``sweep.csv`` may see. While the sweep runs the table is a journal of whole lines
(:class:`TableWriter`): the header, then each chunk's rows appended in one write of whole lines and flushed, so
Ctrl-C, a crash or a failed thread keeps every finished row. A line is a row: a line break inside a text field is
written as a space. Only a kill in the middle of a write can leave a torn last line, one without its newline;
``--resume`` cuts it off (:func:`drop_torn_line`) before it reads the points done and appends the rest. When
every point has a row, :func:`complete_table` writes the final table, its rows sorted by the point's index, in one
atomic step (files.write_atomic), so a reader sees the journal or the final table, never a mix of the two. It is the
one place the finished table is made.
"""
from __future__ import annotations

import csv
import io
import os
import threading
import time
from pathlib import Path
from typing import Callable

from ...errors import InputError
from ...files import write_atomic
from .point import EXTRA, METRICS, Kernels, Point, default_workers, error_column_names, prepare, run_points
from .spec import SweepSpec

CSV_NAME = "sweep.csv"
#: Seconds of work a thread takes at a time: long enough that a chunk's call costs little beside its points,
#: short enough that the progress moves and Ctrl-C stops the sweep soon
CHUNK_S = 0.2


def columns(spec: SweepSpec, prepared: list[Point] | None = None) -> list[str]:
    """The table's columns: the axes, the sweep format's, the others (EXTRA) and, with ``estimate_error``, the
    estimate's (u3's and phi's too where a point of ``prepared`` is a 3-D beam)."""
    extra = []
    if spec.estimate_error:
        extra = error_column_names(any(p.scene.counts.spatial for p in prepared or ()))
    return spec.axis_names + list(METRICS) + list(EXTRA) + extra


def done_points(path: Path) -> set[int]:
    """The indices of the points already in a sweep table (for ``--resume``)."""
    if not path.is_file():
        return set()
    with path.open(newline="") as fh:
        return {int(r["point"]) for r in csv.DictReader(fh) if r.get("point", "").isdigit()}


def drop_torn_line(path: Path) -> int:
    """Cut the journal ``path`` after its last newline (a kill mid-write can leave a last line without one); the
    size that remains. Reads back from the end only as far as that newline."""
    with path.open("rb+") as fh:
        end = fh.seek(0, os.SEEK_END)
        pos = end
        while pos > 0:
            start = max(0, pos - 65536)
            fh.seek(start)
            block = fh.read(pos - start)
            if pos == end and block.endswith(b"\n"):
                return end
            k = block.rfind(b"\n")
            if k >= 0:
                fh.truncate(start + k + 1)
                return start + k + 1
            pos = start
        fh.truncate(0)
        return 0


def _cell(v):
    if isinstance(v, float):
        return repr(v)
    return v.replace("\r", " ").replace("\n", " ") if isinstance(v, str) else v


class TableWriter:
    """The journal: appends the rows to the CSV table as they arrive, each chunk's whole lines in one write and a
    flush, so a crash or Ctrl-C keeps every finished row. With ``append``, an existing table is continued after
    its torn last line, if any, is cut off."""

    def __init__(self, path: Path, names: list[str], append: bool):
        path.parent.mkdir(parents=True, exist_ok=True)
        fresh = not (append and path.is_file() and drop_torn_line(path) > 0)
        self._names = names
        self._fh = path.open("w" if fresh else "a", newline="", encoding="utf-8")
        self._lock = threading.Lock()
        if fresh:
            self._append([], header=True)

    def write(self, row: dict) -> None:
        self.write_rows([row])

    def write_rows(self, rows: list[dict]) -> None:
        self._append(rows)

    def _append(self, rows: list[dict], header: bool = False) -> None:
        text = io.StringIO()
        writer = csv.DictWriter(text, fieldnames=self._names, extrasaction="ignore")
        if header:
            writer.writeheader()
        writer.writerows([{k: _cell(v) for k, v in row.items()} for row in rows])
        with self._lock:
            self._fh.write(text.getvalue())
            self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def complete_table(path: Path) -> None:
    """The finished sweep's table, made from the journal ``path`` (every point has its row): the rows sorted by
    the point's index (the journal has them in the order the chunks finished), each row's text as the journal
    has it, written over it in one atomic step."""
    with path.open(newline="", encoding="utf-8") as fh:
        header, *rows = list(csv.reader(fh))
    at = header.index("point")
    rows.sort(key=lambda row: int(row[at]))
    text = io.StringIO()
    csv.writer(text).writerows([header, *rows])  # the journal's dialect (TableWriter's csv.DictWriter)
    write_atomic(path, text.getvalue())


def run_sweep(spec: SweepSpec, out: Path, *, workers: int | None = None, resume: bool = False,
              progress: Callable[[int, int], None] | None = None, dask: str | None = None) -> dict:
    """Run every point not yet in ``out/sweep.csv`` (all of them without ``resume``) and append its row; once
    every point has run, write the final table (complete_table). Returns {"points", "ran", "skipped", "kernels",
    "wall_s", "path"}."""
    prepared = prepare(spec)
    path = out / CSV_NAME
    writer = TableWriter(path, columns(spec, prepared), append=resume)  # first: it cuts a torn last line off
    skip = done_points(path) if resume else set()
    todo = [p for p in prepared if p.index not in skip]
    kernels = Kernels()
    for p in {p.structure: p for p in todo}.values():  # built (or loaded) and bound once before the clock
        try:
            kernels.parameters(p, kernels.kernel(p))
        except InputError:
            pass  # the point's row will carry the message
    start = time.perf_counter()
    done = 0
    try:
        if dask is not None:
            from .distributed import run_on_dask

            for rows in run_on_dask(todo, spec.run, dask, kernels):
                writer.write_rows(rows)
                done += len(rows)
                if progress is not None:
                    progress(done, len(todo))
        else:
            done = _run_threads(todo, kernels, spec.run, writer, workers or default_workers(), progress)
    finally:
        writer.close()
    complete_table(path)
    return {"points": len(prepared), "ran": done, "skipped": len(skip & {p.index for p in prepared}),
            "kernels": kernels.built, "wall_s": time.perf_counter() - start, "path": path}


def chunk_size(remaining: int, threads: int, per_point: float | None) -> int:
    """How many points a thread takes next: about CHUNK_S of work (a single point while nothing has been timed),
    and at most a quarter of each thread's share of what is left, so the chunks shrink towards the end and the
    threads finish together."""
    if per_point is None:
        return 1
    return max(1, min(int(CHUNK_S / max(per_point, 1e-6)), remaining // (4 * threads)))


def _run_threads(todo: list[Point], kernels: Kernels, run: dict, writer: TableWriter, workers: int,
                 progress: Callable[[int, int], None] | None, stats: dict | None = None) -> int:
    """The points on ``workers`` threads, each taking the next chunk of points, running it in one call into the
    compiled loop (point.run_points; the call releases the GIL) and writing its rows itself: no result passes
    between threads (a hand-off cost 1.5 ms a point, measured). The calling thread is one of them where it can
    hold Ctrl-C off (runtime.integrators.ctrl_c_as_flag): starting a thread and waking the caller at its end cost
    a tenth of a one-point sweep. Ctrl-C stops the threads after their current chunk (CHUNK_S of work); the rows
    written stay, and the KeyboardInterrupt is raised once every thread has stopped. ``stats["threads"]`` is set
    to the number of threads that ran points, ``stats["chunk_s"]`` to the seconds they spent in the chunks'
    calls (run_points), summed over the threads.

    All threads start at once, even for a sweep of two points: measured side by side, two points on two threads
    took 3.4 ms against 5.1 ms on one, although the second thread's first point runs slower (its core wakes)."""
    from ...runtime.integrators import ctrl_c_as_flag

    lock, stop = threading.Lock(), threading.Event()
    state = {"next": 0, "done": 0, "points": 0, "seconds": 0.0}
    count = max(1, min(workers, len(todo)))
    if stats is not None:
        stats["threads"] = count
    finished = [threading.Event() for _ in range(count)]
    interrupted: list = []  # Ctrl-C while the calling thread runs chunks
    errors: list[BaseException] = []  # a thread's failure (a full disk, say): the sweep stops and raises it

    def worker(i: int) -> None:
        try:
            while not stop.is_set() and not interrupted:
                with lock:
                    k = state["next"]
                    per_point = state["seconds"] / state["points"] if state["points"] else None
                    size = chunk_size(len(todo) - k, count, per_point)
                    state["next"] += size
                if k >= len(todo):
                    return
                start = time.perf_counter()
                rows = run_points(todo[k:k + size], kernels, run)
                wall = time.perf_counter() - start
                writer.write_rows(rows)
                with lock:
                    state["done"] += len(rows)
                    state["points"] += len(rows)
                    state["seconds"] += wall
                    if progress is not None:  # under the lock, so that the count never goes back
                        progress(state["done"], len(todo))
        except Exception as exc:  # noqa: BLE001 -- raised again by the calling thread once every thread stopped
            errors.append(exc)
            stop.set()
        finally:
            finished[i].set()

    # Each thread sets its own event when it ends: Thread.join interrupted by Ctrl-C can report a running thread
    # as ended (CPython before 3.13), and the table must not close under a thread that still writes.
    try:
        with ctrl_c_as_flag(interrupted) as caller_works:
            for i in range(1 if caller_works else 0, count):
                threading.Thread(target=worker, args=(i,), name=f"beamgen-sweep-{i}", daemon=True).start()
            if caller_works:
                worker(0)
        if interrupted:
            raise KeyboardInterrupt
        for event in finished:
            while not event.wait(0.1):
                pass
        if errors:
            raise errors[0]
    except BaseException:  # Ctrl-C or a thread's failure: the table must not close under a thread that writes
        stop.set()
        for event in finished:
            while not event.is_set():
                try:
                    event.wait(0.1)
                except KeyboardInterrupt:
                    pass
        raise
    if stats is not None:
        stats["chunk_s"] = state["seconds"]
    return state["done"]


def read_table(path: Path) -> list[dict]:
    """The rows of a sweep table, numbers as floats, sorted by point."""
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = float(v) if v not in ("", None) and k not in ("status", "message", "method", "counts") else v
            except ValueError:
                pass
    return sorted(rows, key=lambda r: r["point"])
