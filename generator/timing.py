"""The deadline helpers: a call that gives up once a time budget is spent (studies and stress runs), and a child
process that is killed, with every process it started, once its time is up (the compiler, a stress build)."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from typing import Callable, Sequence


class DeadlineExceeded(Exception):
    """Raised by a function wrapped with :func:`with_deadline` once its budget is spent."""


def with_deadline(fun: Callable, seconds: float, clock: Callable[[], float] = time.process_time,
                  what: str = "CPU-time cap") -> Callable:
    """``fun`` that raises DeadlineExceeded when called more than ``seconds`` (by ``clock``) after the wrapper
    was made. The default clock is this process's CPU time: on a shared machine, waiting for a core is not work."""
    deadline = clock() + seconds

    def call(*args, **kwargs):
        if clock() > deadline:
            raise DeadlineExceeded(f"{what} {seconds:g} s exceeded")
        return fun(*args, **kwargs)

    return call


def run_killed_after(cmd: Sequence[str], seconds: float, env: dict | None = None) -> subprocess.CompletedProcess | None:
    """Run ``cmd`` (no shell, stdin empty, output captured as text) and wait up to ``seconds`` of wall time; None
    if it was not done by then. It runs in a session of its own, so that a timeout kills its whole process group:
    a compiler driver's cc1 and as, a child's compiler, not just the process started here. OSError if it cannot
    start."""
    proc = subprocess.Popen(list(cmd), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:  # the whole group ended in the meantime
            pass
        proc.communicate()
        return None
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)
