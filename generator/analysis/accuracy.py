"""Accuracy on request: the cheapest mode counts and tolerances whose estimated error meets a target
(``simulate --accuracy``; docs/validation.md, "Accuracy on request").

The search climbs the ladder of counts (``error_estimate.LADDER``, in the scene's own shape: every nonzero count
moves with the largest displacement count) from its first rung, and at each rung the tolerances down a decade
ladder (:data:`RTOLS`, atol = rtol x 1e-3, the defaults' ratio) from the loosest: the first (counts, rtol) whose
whole estimate (``error_estimate.estimate``: modal, integration and model parts, every output, on the scale of
the peak deflection: ``ErrorEstimate.on_deflection``) is at most the target, over the whole run
(``ErrorEstimate.covers_run``: an estimate that an extra run cut short meets nothing), is the run. The modal and model parts do not depend on the tolerance, so a rung whose estimate at the
tightest tolerance exceeds the target is passed over, and a cheaper run meets it at neither a lower rung nor a
looser tolerance: the estimate decides, and no pick has an estimate above the target. Where no rung does, the
target is out of reach of the model (a von Kármán method's model part, or a slope limit) or of the ladder (the
top rung with an estimate, two rungs below COUNT_RANGE's top, is 20): the run with the
smallest estimate is returned with ``reached`` False.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..checks import COUNT_RANGE, option_number
from ..errors import InputError
from .error_estimate import LADDER, ErrorEstimate, Runner, estimate, rungs

#: The tolerances tried, loosest first (atol = rtol x ATOL_RATIO).
RTOLS: tuple[float, ...] = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
ATOL_RATIO = 1e-3


def check_accuracy(value: object, field: str = "accuracy") -> float:
    """A target share of the peak: a finite number with 0 < value < 1 (one-line InputError naming ``field``)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise InputError(f"{field}: expected a number, got {value!r}") from None
    number = option_number(field, value)
    if number >= 1:
        raise InputError(f"{field}: a share of the peak must be below 1, got {number:g}")
    return number


def shifted(counts: tuple[int, ...], n: int) -> tuple[int, ...] | None:
    """``counts`` with its largest displacement count moved to ``n`` and every other nonzero count by as much,
    or None where one would leave COUNT_RANGE."""
    n0 = max(counts[0], counts[1], counts[4] if len(counts) == 7 else 0)
    out = tuple(c + n - n0 if c else 0 for c in counts)
    low, high = COUNT_RANGE
    return out if all(c == 0 or low <= c <= high for c in out) else None


@dataclass(frozen=True)
class Choice:
    """What the search picked: ``counts``, ``rtol``, ``atol``, the pick's ``estimate``, whether it ``reached`` the
    ``target``, the ``result`` of its run, and ``tried`` (counts, rtol, worst estimate) in the search's order."""

    target: float
    counts: tuple[int, ...]
    rtol: float
    atol: float
    estimate: ErrorEstimate
    reached: bool
    result: object
    tried: tuple[tuple[tuple[int, ...], float, float], ...]

    def line(self) -> str:
        """One line: the pick and its estimate, or that the target is out of reach and the best reached."""
        what = (f"modes {','.join(map(str, self.counts))}, rtol {self.rtol:g}, atol {self.atol:g}: estimated "
                f"error {100 * self.estimate.on_deflection:.2g} % of the peak deflection")
        if self.reached:
            return f"accuracy {self.target:g}: chose {what} ({len(self.tried)} candidates estimated)"
        return (f"accuracy {self.target:g} is out of reach of the model or of the ladder of counts (up to "
                f"{max(max(c) for c, _, _ in self.tried)} modes estimated): the best reached is {what} "
                f"({len(self.tried)} candidates estimated)")

    def as_dict(self) -> dict:
        return {"target": self.target, "counts": list(self.counts), "rtol": self.rtol, "atol": self.atol,
                "reached": self.reached, "estimate": self.estimate.as_dict(),
                "tried": [[list(c), r, w] for c, r, w in self.tried], "line": self.line()}


def _fixed_share(est: ErrorEstimate) -> float:
    """The estimate's modal and model parts alone, on the scale of ``on_deflection``: what no tolerance changes."""
    shown = [n for n in est.outputs if n != "phi"]
    top = max(est.peaks[n] for n in shown)
    parts = [(est.modal[n] + est.model[n]) * (est.peaks[n] / top if n != "phi" else 1.0) for n in est.outputs]
    return max(parts) if top > 0 else float("inf")


def choose(method: str, counts: tuple[int, ...], target: float, run: Runner, t_end: float) -> Choice:
    """The cheapest (counts, tolerances) on the ladder whose estimate meets ``target`` (module docstring);
    ``counts`` gives the shape (the scene's), ``run(method, counts, rtol, atol, t_end)`` makes every run, to ``t_end`` (a
    memo makes a run that two estimates share once)."""
    memo: dict = {}

    def once(m, c, rtol, atol, end):
        key = (m, tuple(c), rtol, atol, end)
        if key not in memo:
            memo[key] = run(m, c, rtol, atol, end)
        return memo[key]

    tried = []
    best = None
    for n in LADDER:
        shape = shifted(tuple(counts), n)
        if shape is None or len(rungs(shape)) < 2:
            continue
        tightest = None
        for rtol in RTOLS:
            atol = rtol * ATOL_RATIO
            result = once(method, shape, rtol, atol, t_end)
            est = estimate(result, method, shape, rtol, atol, once)
            tried.append((shape, rtol, est.on_deflection))
            if best is None or est.on_deflection < best[0].on_deflection:
                best = (est, shape, rtol, atol, result)
            if est.on_deflection <= target and est.covers_run:  # an estimate of part of the run meets nothing
                return Choice(target, shape, rtol, atol, est, True, result, tuple(tried))
            tightest = est
            # the parts no tolerance changes already exceed the target: no tighter run of this rung meets it
            if _fixed_share(tightest) > target:
                break
    if best is None:
        raise InputError(f"accuracy: the counts {counts} have no rungs of the ladder to climb")
    est, shape, rtol, atol, result = best
    return Choice(target, shape, rtol, atol, est, False, result, tuple(tried))
