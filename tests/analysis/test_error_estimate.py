"""The error estimate (generator/analysis/error_estimate.py) against the committed references, and its ladder.

The bound of docs/validation.md, "Error estimates": on a reference scene the estimate of each output's error must
be at least the true error against the reference and at most ten times it. Checked here on the cheap scenes (the
paper's two and the hub with a tip; the exact method and the paper's mixed method, u2 and u1): the estimate comes
from runs at other counts and tolerances only, never from the reference, so a wrong estimator fails.
"""
from __future__ import annotations

import math

import pytest

from generator.analysis.accuracy import check_accuracy, shifted
from generator.analysis.error_estimate import INTEGRATION_FACTOR, modal_share, rungs
from generator.errors import InputError


def test_the_rungs_keep_the_counts_shape():
    assert rungs((5, 5, 5, 5)) == [(7, 7, 7, 7), (10, 10, 10, 10)]
    assert rungs((5, 5, 6, 5)) == [(7, 7, 8, 7), (10, 10, 11, 10)]  # the simply supported beam's nu1 = mu1 + 1
    assert rungs((5, 5, 5, 5, 5, 0, 5)) == [(7, 7, 7, 7, 7, 0, 7), (10, 10, 10, 10, 10, 0, 10)]  # no twist stays
    assert rungs((28, 28, 28, 28)) == [(40, 40, 40, 40)]  # the top of COUNT_RANGE: one rung left
    assert shifted((5, 5, 6, 5), 3) == (3, 3, 4, 3)


def test_the_modal_extrapolation_is_the_geometric_tail():
    # d1 / (1 - r) is the sum d1 (1 + r + r^2 + ...) of a geometric sequence of differences
    share, r = modal_share(1.0, 0.5)
    assert r == 0.5 and share == pytest.approx(2.0)
    share, r = modal_share(1.0, 2.0)  # no convergence observed: the ratio is capped, the share stays finite
    assert r == 0.9 and share == pytest.approx(10.0)
    assert INTEGRATION_FACTOR == pytest.approx(1 / (1 - 10 ** -0.5))


@pytest.mark.parametrize("text", ["0", "-1", "1", "2", "nan", "inf", "x"])
def test_bad_accuracy_is_one_line(text):
    with pytest.raises(InputError, match="accuracy") as info:
        check_accuracy(text)
    assert "\n" not in str(info.value)


def _truth(result, reference, name):
    import numpy as np

    k = min(len(result.t), len(reference.t))
    ref = getattr(reference, name)
    return float(np.max(np.abs(result[name][:k] - ref[:k])) / np.max(np.abs(ref)))


@pytest.mark.parametrize("scene_name, method", [("cantilever", "exact"), ("cantilever", "mixed"),
                                                ("simply-supported", "exact"), ("cantilever-hub-tip", "exact")])
def test_the_estimate_bounds_the_true_error_within_ten_times(scene_name, method):
    import generator as bg
    from generator.studies.validation import scene_by_name
    from generator.validation.reference import find_committed

    scene = scene_by_name(scene_name)
    reference = find_committed(scene)
    result = bg.simulate(scene, method=method, estimate_error=True)
    estimate = result.stats["error_estimate"]
    assert result.ok and estimate["outputs"] == ["u1", "u2"]
    for name in ("u1", "u2"):
        truth, total = _truth(result, reference, name), estimate["total"][name]
        assert truth <= total <= 10 * truth, (name, truth, total)
        parts = estimate["modal"][name] + estimate["integration"][name] + estimate["model"][name]
        assert math.isclose(total, parts)
    assert (estimate["model"]["u2"] == 0) == (method == "exact")
    assert result.summary().splitlines()[3] == estimate["line"]


def test_estimate_error_and_accuracy_conflicts_in_the_api():
    import generator as bg

    with pytest.raises(InputError, match="accuracy"):
        bg.simulate("cantilever", accuracy=1e-3, modes=(5, 5, 5, 5))
