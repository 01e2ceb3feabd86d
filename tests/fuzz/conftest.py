"""What the fuzzer's modules share: the one kernel its cases may run, built once, and a guard against a hang."""
from __future__ import annotations

import faulthandler

import pytest

#: Seconds a fuzz module's cases may take in all before faulthandler dumps every thread's stack and ends the
#: process: a case that never ends fails the run instead of holding CI (the deadline only reports cases that end)
HANG_S = 600

#: The general kernel the cases run (compiled once per session; every other build stops a case)
PREBUILT = ("mixed", (5, 5, 5, 5))


@pytest.fixture(scope="session")
def prebuilt():
    """The general mixed 5,5,5,5 kernel, compiled C (from generated/, into the session's kernel cache)."""
    from generator.pipeline import kernel

    return kernel(*PREBUILT, backend="c")


@pytest.fixture(scope="module", autouse=True)
def hang_guard():
    faulthandler.dump_traceback_later(HANG_S, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()
