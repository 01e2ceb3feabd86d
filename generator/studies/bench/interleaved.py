"""Whole runs side by side: each case's run in turn, ``repeats`` rounds, so that every case sees the same machine
state; the median CPU time of each (the machine is shared, and waiting for a core is not a run's cost)."""
from __future__ import annotations

import statistics
import time
from typing import Callable


def median_runs(cases: dict[str, Callable[[], object]], repeats: int,
                what: str = "") -> tuple[dict[str, float], dict[str, object]]:
    """({case: median CPU seconds}, {case: its last result}) of calling each case's run ``repeats`` times (at least
    once), interleaved. A run that returns a result with ``ok`` false raises RuntimeError naming ``what``, the case
    and the result's message."""
    cpu: dict[str, list[float]] = {k: [] for k in cases}
    last: dict[str, object] = {}
    for _ in range(max(repeats, 1)):
        for k, run in cases.items():
            start = time.process_time()
            result = run()
            cpu[k].append(time.process_time() - start)
            if not getattr(result, "ok", True):
                raise RuntimeError(f"{what}{k}: {result.message}")
            last[k] = result
    return {k: statistics.median(v) for k, v in cpu.items()}, last
