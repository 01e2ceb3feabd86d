"""Independent work on all cores with the output of one core: the demo's kernels (pipeline.kernels_for_runs) and the
check's comparisons (symbolic.check.run_checks)."""
from __future__ import annotations

import io
import random
import threading
import time

from generator import pipeline, progress
from generator.model.scene import load_scene
from generator.symbolic.check import run_checks


def test_kernels_for_runs_keeps_the_jobs_order_and_prints_their_notices_in_it(monkeypatch):
    """Jobs that finish in a scrambled order on the pool: the kernels come back in the jobs' order, and each job's
    notices are printed in that order, whole, after those of the jobs before it."""
    rng = random.Random(7)
    delays = [rng.uniform(0.0, 0.05) for _ in range(8)]
    delays[3] = 0.2  # a slow job in the middle: those after it finish first
    threads: set[str] = set()

    def fake_kernel_for_run(scene, method, *, backend="c"):
        k = int(method)
        progress.notice(f"building {k} (first line)")
        time.sleep(delays[k])
        progress.notice(f"building {k} (second line)")
        threads.add(threading.current_thread().name)
        return f"kernel {k} of {scene.name}"

    monkeypatch.setattr(pipeline, "kernel_for_run", fake_kernel_for_run)
    scene = load_scene("cantilever")
    out = io.StringIO()
    with progress.reporting(out):
        built = pipeline.kernels_for_runs([(scene, str(k)) for k in range(8)])
    assert [kernel for kernel, _ in built] == [f"kernel {k} of cantilever" for k in range(8)]
    assert all(seconds >= delays[k] for k, (_, seconds) in enumerate(built))
    assert out.getvalue().splitlines() == [f"building {k} ({w} line)" for k in range(8) for w in ("first", "second")]
    assert len(threads) >= 2  # the first job (the time loops of its state count) here, the others on the pool


def test_the_check_gives_the_same_report_in_parallel_as_in_one_process():
    reports = {}
    for workers in (1, 2):
        lines = []
        results = run_checks(("cl", "hdv"), (2, 2, 2, 2), workers=workers, report=lines.append)
        assert [r.ok for r in results] == [True, True]
        reports[workers] = [(r.kind, r.method, r.counts, r.ok, r.detail) for r in lines]
    assert reports[1] == reports[2] and [r[1] for r in reports[2]] == ["cl", "hdv"]
