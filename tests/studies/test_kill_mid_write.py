"""A process killed with SIGKILL in the middle of writing a file (generator/files.py, studies/sweep/run.py): the
file is the old one or the new one, never a torn one; a sweep's journal keeps whole rows, and --resume cuts the
torn last line off and completes the table.

The kill is deterministic: the command runs in a child (``python -c``) whose ``open`` is wrapped, so that the
N-th write to a file whose name matches a pattern writes half its data, flushes it to the file, says so on stdout
and waits; the test then kills the child with SIGKILL and reads the bytes on disk.
"""
from __future__ import annotations

import csv
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from generator.studies.sweep import run as R
from generator.studies.sweep.spec import read_sweep

ROOT = Path(__file__).resolve().parents[2]
MARK = "@@torn@@"

#: argv: NAME_PATTERN N COMMAND... -- the N-th write (counted over the files whose base name matches the pattern,
#: opened to write or append) writes half its data, flushes, prints MARK and sleeps until it is killed
CHILD = r'''
import builtins, io, os, re, sys, time
watch, nth, seen, real_open = re.compile(sys.argv[1]), int(sys.argv[2]), [0], io.open

class Torn:
    def __init__(self, fh):
        self._fh = fh
    def write(self, data):
        seen[0] += 1
        if seen[0] == nth:
            self._fh.write(data[: len(data) // 2])
            self._fh.flush()
            print("@@torn@@", flush=True)
            time.sleep(600)
        return self._fh.write(data)
    def __getattr__(self, name):
        return getattr(self._fh, name)
    def __enter__(self):
        return self
    def __exit__(self, *exc):
        return self._fh.__exit__(*exc)

def hooked(file, mode="r", *args, **kwargs):
    fh = real_open(file, mode, *args, **kwargs)
    name = os.readlink(f"/proc/self/fd/{fh.fileno()}") if isinstance(file, int) else os.fspath(file)
    return Torn(fh) if set(mode) & set("wax") and watch.search(os.path.basename(name)) else fh

io.open = builtins.open = hooked
from generator import cli
sys.exit(cli.main(sys.argv[3:]))
'''

pytestmark = pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="the child names its files by /proc")


def kill_mid_write(pattern: str, nth: int, argv: list[str], timeout: float = 300.0) -> None:
    """Run ``python -m generator ARGV`` in a child that stops inside its ``nth`` write to a file matching
    ``pattern``, and SIGKILL it there."""
    err = tempfile.TemporaryFile()  # not a pipe: the child's progress must not fill it and block the child
    proc = subprocess.Popen([sys.executable, "-c", CHILD, pattern, str(nth), *argv], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=err, stdin=subprocess.DEVNULL)
    try:
        while True:  # the lines before the mark, if any, are the command's own output
            ready, _, _ = select.select([proc.stdout], [], [], timeout)
            line = proc.stdout.readline() if ready else ""
            if not line or line.strip() == MARK:
                break
        if line.strip() != MARK:
            proc.kill()
            err.seek(0)
            pytest.fail(f"the child never reached write {nth} to {pattern}: exit {proc.wait()}, "
                        f"{err.read()[-2000:].decode(errors='replace')}")
        os.kill(proc.pid, signal.SIGKILL)
        assert proc.wait() == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        err.close()


def test_a_bench_killed_mid_write_leaves_the_old_json_whole(tmp_path):
    """`bench --from-json docs/bench.json --json FILE` over an earlier FILE, killed halfway through writing the new
    one: FILE is the old one, byte for byte; run to the end, it is the whole new one."""
    old = b'{"rows": []}\n'
    out = tmp_path / "out"
    out.mkdir()
    target = out / "bench.json"
    target.write_bytes(old)
    argv = ["bench", "--from-json", str(ROOT / "docs" / "bench.json"), "--out", str(out), "--json", str(target)]
    kill_mid_write(r"^\.?bench\.json", 1, argv)
    assert target.read_bytes() == old
    fresh = tmp_path / "fresh"
    assert subprocess.run([sys.executable, "-m", "generator", *argv[:3], "--out", str(fresh), "--json",
                           str(fresh / "bench.json")], cwd=ROOT, capture_output=True).returncode == 0
    new = (fresh / "bench.json").read_bytes()
    assert json.loads(new)["rows"] == json.loads((ROOT / "docs" / "bench.json").read_bytes())["rows"]


SWEEP = '''scene = "cantilever"
[axes]
"motion.Omega_s" = [2.0, 4.0]
"motion.T_s" = { start = 5.0, stop = 15.0, num = 3 }
[run]
rtol = 2e-4
atol = 2e-7
integrator = "rodas"
'''
TIMES = ("wall_s", "loop_s")


def rows_of(path: Path) -> list[dict]:
    """The table's rows, each whole: every line ends with its newline and has every column."""
    text = path.read_bytes()
    assert text.endswith(b"\n")
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert all(None not in r and None not in r.values() for r in rows)  # no short or long rows
    return [{k: v for k, v in r.items() if k not in TIMES} for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The sweep's rows from a run left alone, by point."""
    tmp = tmp_path_factory.mktemp("reference")
    (tmp / "s.toml").write_text(SWEEP)
    summary = R.run_sweep(read_sweep(tmp / "s.toml"), tmp / "out", workers=1)
    return {r["point"]: r for r in rows_of(summary["path"])}


def test_a_sweep_killed_mid_row_keeps_whole_rows_and_resume_completes_it(tmp_path, reference):
    """Killed halfway through its second row: the journal holds the header, one whole row and half a row;
    --resume cuts the half row off, runs the five points left, and the table has every point once, each row equal
    to the undisturbed run's (but for the timings)."""
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "out"
    argv = ["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--workers", "1", "--quiet"]
    kill_mid_write(r"^sweep\.csv$", 3, argv)  # write 1 is the header, 2 the first row
    journal = (out / "sweep.csv").read_bytes()
    assert journal.count(b"\n") == 2 and not journal.endswith(b"\n")  # the half row is there, torn
    again = R.run_sweep(read_sweep(tmp_path / "s.toml"), out, workers=1, resume=True)
    assert (again["ran"], again["skipped"]) == (5, 1)
    rows = rows_of(out / "sweep.csv")
    assert sorted(r["point"] for r in rows) == sorted(reference) and len(rows) == 6
    assert all(r == reference[r["point"]] for r in rows)


def test_a_sweep_killed_while_writing_its_final_table_leaves_the_whole_journal(tmp_path, reference):
    """Killed halfway through the final table's write (after every row is in the journal): sweep.csv is the
    journal, whole, with every point's row."""
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "out"
    kill_mid_write(r"^\.sweep\.csv\..*\.tmp$", 1,
                   ["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--workers", "1", "--quiet"])
    rows = rows_of(out / "sweep.csv")
    assert sorted(r["point"] for r in rows) == sorted(reference)
    assert all(r == reference[r["point"]] for r in rows)
