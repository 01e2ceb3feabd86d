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
from generator.analysis.error_estimate import (INTEGRATION_FACTOR, SAFETY, algebraic_factor, modal_share, rungs,
                                               tail_factor)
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


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 4.0])
@pytest.mark.parametrize("levels", [(3, 5, 7), (5, 7, 10), (10, 14, 20)])
def test_the_algebraic_tail_recovers_an_exact_power_law(p, levels):
    # e(n) = n^-p through the rungs: the factor fitted to r = d2 / d1 must give e(n0) back from d1
    e = [n ** -p for n in levels]
    d1, d2 = e[0] - e[1], e[1] - e[2]
    assert algebraic_factor(d2 / d1, levels) * d1 == pytest.approx(e[0], rel=1e-6)
    # the tail used is never below either model's, and never below the power law's own
    assert tail_factor(d2 / d1, levels) * d1 >= SAFETY * e[0] * (1 - 1e-6)


def test_a_1_over_n_rate_on_3_5_7_is_underestimated_by_the_geometric_tail():
    # why the algebraic tail is there: the rungs 3 -> 5 -> 7 are unevenly spaced, and 1/n shows r = 0.43
    e = [1 / 3, 1 / 5, 1 / 7]
    d1, d2 = e[0] - e[1], e[1] - e[2]
    geometric, _ = modal_share(d1, d2)
    assert geometric / e[0] == pytest.approx(0.7, abs=0.01)
    assert tail_factor(d2 / d1, (3, 5, 7)) * d1 / e[0] == pytest.approx(SAFETY, rel=1e-6)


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


@pytest.mark.parametrize("scene_name, method, options", [
    ("cantilever", "exact", {}), ("cantilever", "mixed", {}), ("simply-supported", "exact", {}),
    ("cantilever-hub-tip", "exact", {}),
    # the first --accuracy pick, once underestimated (0.70x: the geometric tail of a 1/n rate on 3, 5, 7)
    ("cantilever", "exact", {"modes": (3, 3, 3, 3), "rtol": 1e-4, "atol": 1e-7})])
def test_the_estimate_bounds_the_true_error_within_ten_times(scene_name, method, options):
    import generator as bg
    from generator.studies.validation import scene_by_name
    from generator.validation.reference import find_committed

    scene = scene_by_name(scene_name)
    reference = find_committed(scene)
    result = bg.simulate(scene, method=method, estimate_error=True, **options)
    estimate = result.stats["error_estimate"]
    assert result.ok and estimate["outputs"] == ["u1", "u2"] and estimate["covers_run"]
    for name in ("u1", "u2"):
        truth, total = _truth(result, reference, name), estimate["total"][name]
        assert truth <= total <= 10 * truth, (name, truth, total)
        parts = estimate["modal"][name] + estimate["integration"][name] + estimate["model"][name]
        assert math.isclose(total, parts)
    assert (estimate["model"]["u2"] == 0) == (method == "exact")
    assert result.summary().splitlines()[3] == estimate["line"]


def test_estimate_error_and_accuracy_conflicts_in_the_api():
    import generator as bg

    for option in ({"modes": (5, 5, 5, 5)}, {"energy": True}, {"form": "unrolled"}, {"specialize": False}):
        with pytest.raises(InputError, match=f"accuracy.*{next(iter(option))}"):
            bg.simulate("cantilever", accuracy=1e-3, **option)


def test_the_docs_page_holds_the_sections_of_the_committed_records():
    """docs/validation.md's "Error estimates" and "Accuracy on request" are the ones the studies' committed records
    give (validation_docs.estimate_sections, which `validate --docs` writes too), and the committed measurement
    keeps the bound's lower side: no estimate below the true error, on any reference, method or output."""
    import json
    from pathlib import Path

    from generator.studies.validation_docs import ESTIMATE_RECORD, estimate_sections

    docs = Path(__file__).resolve().parents[2] / "docs"
    lines = estimate_sections(docs / "validation")
    assert lines[0] == "## Error estimates" and "## Accuracy on request" in lines
    assert "\n".join(lines).strip() in (docs / "validation.md").read_text()
    rows = json.loads((docs / "validation" / ESTIMATE_RECORD).read_text())
    below = [(r["scene"], r["method"], n) for r in rows for n, x in r["ratio"].items() if not x >= 1.0]
    assert below == []
    assert {r["scene"] for r in rows} >= {"cantilever", "simply-supported", "cantilever-hub-tip", "blade-gravity"}
