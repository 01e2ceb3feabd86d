"""The bench's summary arithmetic (generator/bench.py): which rows meet the error target, the log-log
interpolation to it, and the side-by-side re-timing's bookkeeping. No timings are asserted."""
from __future__ import annotations

import math

import pytest

from generator import bench


def _row(path, integrator, err, wall, rtol=1e-4):
    return {"path": path, "integrator": integrator, "err_max_u2": err, "wall_s": wall, "cpu_s": wall, "rtol": rtol}


def test_interpolation_is_exact_on_a_power_law_between_the_bracketing_points():
    # err = 1e-9 * wall^-2: the cost at err 1e-6 is wall = (1e-9 / 1e-6)^(1/2)
    rows = [_row("project:c", "native", 1e-9 * w ** -2, w) for w in (0.01, 0.02, 0.05, 0.1)]
    assert bench.wall_at_error(rows, 1e-6) == pytest.approx(math.sqrt(1e-3), rel=1e-12)
    assert bench.wall_at_error(rows, 1.0) is None  # outside the curve: no extrapolation


def test_the_best_row_meets_the_target_and_failed_rows_never_count():
    rows = [_row("baseline:hand-numpy", "radau", 2e-6, 0.5), _row("baseline:hand-numpy", "radau", 9e-7, 0.7),
            _row("baseline:hand-numpy", "bdf", None, 0.1), _row("project:c", "rodas", 8e-7, 0.002),
            _row("project:c", "native", 1.1e-6, 0.001)]
    assert bench._best(rows, "baseline:")["wall_s"] == 0.7
    assert bench._best(rows, "project:")["integrator"] == "rodas"
    assert bench._best(rows, "project:c", integrators=bench.COMPILED)["integrator"] == "rodas"


def test_side_by_side_alternates_the_runs_and_reports_their_counts():
    order = []
    res = bench.side_by_side(lambda: order.append("slow"), lambda: order.append("fast"), rounds=3, fast_per_round=4)
    assert order == (["slow"] + ["fast"] * 4) * 3
    assert res["slow_runs"] == 3 and res["fast_runs"] == 12
    assert res["ratio"] == pytest.approx(res["slow_wall_s"] / res["fast_wall_s"])
