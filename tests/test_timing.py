"""generator/timing.py: a child that overruns its time is killed with every process it started."""
from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

from generator.timing import run_killed_after

#: argv: PIDFILE -- start a grandchild that writes its pid to PIDFILE and sleeps, wait for the file, then sleep
CHILD = r'''
import os, subprocess, sys, time
subprocess.Popen([sys.executable, "-c",
                  "import os, sys, time; open(sys.argv[1] + '.tmp', 'w').write(str(os.getpid())); "
                  "os.replace(sys.argv[1] + '.tmp', sys.argv[1]); time.sleep(600)", sys.argv[1]],
                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # not our pipes: only the kill ends it
while not os.path.exists(sys.argv[1]):
    time.sleep(0.01)
time.sleep(600)
'''


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    stat = Path(f"/proc/{pid}/stat")
    return stat.is_file() and stat.read_text().rsplit(")", 1)[1].split()[0] == "Z"  # killed, not yet reaped


def test_a_timeout_kills_the_childs_own_children_too(tmp_path):
    """The grandchild (as a compiler driver's cc1) must not run on as an orphan once its parent is killed."""
    pidfile = tmp_path / "grandchild.pid"
    assert run_killed_after([sys.executable, "-c", CHILD, str(pidfile)], 5.0) is None
    assert pidfile.is_file(), "the grandchild did not start within 5 s"
    pid = int(pidfile.read_text())
    deadline = time.monotonic() + 10.0
    while not _gone(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    try:
        assert _gone(pid)
    finally:
        if not _gone(pid):
            os.kill(pid, signal.SIGKILL)


def test_a_child_that_finishes_in_time_gives_its_exit_code_and_output():
    done = run_killed_after([sys.executable, "-c", "import sys; print('out'); sys.exit('err')"], 60.0)
    assert (done.returncode, done.stdout, done.stderr) == (1, "out\n", "err\n")
