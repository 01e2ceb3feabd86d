"""The driven hub's independent check (generator/symbolic/check_hub.py) passes, and fails on a wrong hub row."""
import pytest

from generator.symbolic import check_hub, hub


@pytest.mark.parametrize("method", ["mixed", "hdv"])
def test_hub_rows_match_lagranges_method(method):
    result = check_hub.compare_hub_lagranges(method, (2, 2))
    assert result.ok, result.detail


def test_a_wrong_turning_rule_fails(monkeypatch):
    """The base's velocity turned the wrong way in the hub row (dw/dtheta with the opposite sign): the check sees it."""
    right = hub.turn
    monkeypatch.setattr(hub, "turn", lambda p: -right(p))
    result = check_hub.compare_hub_lagranges("mixed", (1, 1))
    assert not result.ok
