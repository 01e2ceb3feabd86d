"""A run's error, estimated from a few more runs: its modal truncation, its integration and, for the von Kármán
methods, its model (docs/validation.md, "Error estimates").

The run's error in each output (u1, u2; u3 and phi in 3-D) is max_t |u(t) - u_true(t)| over the rows it has, as a
share of that output's peak over the run. It is split into three parts, each from runs of the same scene:

* **integration**: the same counts at a tenth of the tolerances. The difference d to the run is the change of
  the global error from tol to tol/10; with the global error proportional to tol^a (tolerance proportionality),
  the run's own error is d / (1 - 10^-a). :data:`INTEGRATION_FACTOR` is that factor for a = 0.5, below every
  order measured on the references (docs/validation.md).
* **modal truncation**: the exact method at the next two rungs of :data:`LADDER` (5 -> 7 and 10 modes), at the
  tight tolerances. With the differences d1 = |u(n0) - u(n1)| and d2 = |u(n1) - u(n2)| and the observed ratio
  r = d2 / d1, the error of n0 is d1 times a tail factor (:func:`tail_factor`, Richardson's extrapolation with
  the observed rate): the larger of a geometric convergence's, 1 / (1 - r), and an algebraic one's,
  1 / (1 - (n0/n1)^p) with p fitted to r on the rungs (which are not evenly spaced: 3 -> 5 is 1.67x, 5 -> 7
  1.4x, so a 1/n rate shows r = 0.43 on 3, 5, 7, and the geometric tail alone was 0.70x the cantilever's true
  error at 3 modes), times Roache's safety factor :data:`SAFETY`, since a fitted extrapolation is sharp, not a
  bound. Every output is a function of the same coordinates, so r is the slowest ratio observed on any output
  (the exact method's u1 converges as 1/n, r = 0.75 on 5, 7, 10, and its error feeds u2's tail: with u2's own
  ratio, 0.3, the hub with a tip's u2 was underestimated by 0.87x). A ratio near 1 is no observed convergence:
  r is capped at :data:`MAX_RATIO`, and the estimate says so.
* **model**: a method whose strains are von Kármán's (mixed, nnc, hdv) or linear (cl) differs from the
  geometrically exact beam (docs/physics.md §10) by its model, which no count or tolerance removes. Its part is
  the difference to the ``exact`` method at the same counts and the tight tolerances; for ``exact`` it is 0.

The total is the sum of the parts, by the triangle inequality: u(n0, tol) - u_true = [u(n0, tol) - u(n0, tol/10)]
+ [u(n0) - u_exact(n0)] + [u_exact(n0) - u_true], the last the exact method's truncation at the run's counts
(the modal part, which for a von Kármán method is measured on the exact method). So the estimate can be loose
only where a method is better than the exact method at its counts: hdv's u1, which it builds from u2's
foreshortening, is 30-60 times closer to the reference than the exact method's u1 at 5 modes. The
peak each output is divided by is the best-resolved run's (the finest rung, or the exact method's for a model
part), so that a diverged run is not measured by its own blown-up peak.

This module drives no kernel: :func:`estimate` takes a ``run(method, counts, rtol, atol, t_end)`` callable, which
``pipeline.simulate`` gives (kernels on a miss are generated and cached there, as for any run).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..checks import COUNT_RANGE

#: The ladder of counts: the rungs a modal estimate climbs (each about 1.4x the one before; 3, 5, 7, 10 are the
#: rungs of docs/validation.md's convergence tables).
LADDER: tuple[int, ...] = (3, 5, 7, 10, 14, 20, 28, 40)
#: The tolerances of the integration part's run, as a share of the run's.
TIGHTER = 0.1
#: d / (1 - 10^-a) for a global error proportional to tol^a with a = 0.5: 1 / (1 - 10^-0.5) = 1.46.
INTEGRATION_ORDER = 0.5
INTEGRATION_FACTOR = 1.0 / (1.0 - TIGHTER ** INTEGRATION_ORDER)
#: The largest observed ratio d2 / d1 the modal extrapolation uses: d1 / (1 - r) is at most 10 d1.
MAX_RATIO = 0.9
#: The safety factor on the extrapolated modal error: Roache's for a grid convergence index whose order is observed
#: on three grids (P. J. Roache, Verification and Validation in Computational Science and Engineering, 1998: the
#: GCI's Fs = 1.25). An extrapolation that fits the rate is sharp, not a bound: the cantilever's u1 at 3 modes
#: converges as exactly 1/n, and the fitted tail is 0.99x its true error.
SAFETY = 1.25
#: The methods whose model is the geometrically exact beam (no model part).
EXACT_METHODS = ("exact",)
#: The outputs an estimate covers, where the run has them.
OUTPUTS = ("u1", "u2", "u3", "phi")

Runner = Callable[..., object]  # run(method, counts, rtol, atol, t_end) -> runtime.simulate.SimResult


def max_count(counts: tuple[int, ...]) -> int:
    """The largest displacement count of ``counts``: mu1, mu2 and a 3-D beam's flap mu3 (the ladder's rung)."""
    return max(counts[0], counts[1], counts[4] if len(counts) == 7 else 0)


def rungs(counts: tuple[int, ...], extra: int = 2) -> list[tuple[int, ...]]:
    """The next ``extra`` rungs of the ladder above ``counts``: its largest displacement count n0 (mu1, mu2 and a
    3-D beam's flap mu3) goes to the next ladder values n1, n2, and every nonzero count grows by the same n_k - n0
    (so a simply supported beam's nu1 = mu1 + 1 stays so, and a count of 0, a 3-D beam without twist, stays 0).
    Fewer rungs where the ladder ends at COUNT_RANGE's top."""
    n0 = max_count(counts)
    top = COUNT_RANGE[1]
    out = []
    for n in [n for n in LADDER if n > n0][:extra]:
        step = n - n0
        grown = tuple(c + step if c else 0 for c in counts)
        if max(grown) <= top:
            out.append(grown)
    return out


@dataclass(frozen=True)
class ErrorEstimate:
    """A run's estimated error, per output, as shares of the output's peak: ``modal``, ``integration``, ``model``
    and their sum ``total``; ``ratio`` is the observed modal ratio d2 / d1 per output (:data:`MAX_RATIO` where it
    was capped), ``converged`` whether every ratio was below the cap; ``rungs`` the counts of the modal runs,
    ``t_end`` the last time the comparison covers (every part over the rows all the runs have; ``covers_run``
    False where an extra run stopped before the run did), ``extra_runs`` and
    ``extra_cpu_s`` what it cost."""

    outputs: tuple[str, ...]
    modal: dict[str, float]
    integration: dict[str, float]
    model: dict[str, float]
    total: dict[str, float]
    peaks: dict[str, float]
    ratio: dict[str, float]
    converged: bool
    rungs: tuple[tuple[int, ...], ...]
    t_end: float
    extra_runs: int = 0
    extra_wall_s: float = 0.0
    notes: tuple[str, ...] = field(default_factory=tuple)
    #: whether the estimate covers every row of the run (False: an extra run stopped sooner, at ``t_end``)
    covers_run: bool = True

    @property
    def worst(self) -> float:
        """The largest total share over the outputs, each of its own peak."""
        return max(self.total.values())

    @property
    def on_deflection(self) -> float:
        """The largest total over the outputs as a share of the peak deflection: the displacements' (u1, u2, u3)
        errors over the largest of their peaks (docs/validation.md's bar, where u1 is on u2's scale), phi's over
        its own peak. What ``simulate --accuracy`` holds to its target."""
        shown = [n for n in self.outputs if n != "phi"]
        top = max(self.peaks[n] for n in shown)
        out = [self.total[n] * self.peaks[n] / top if top > 0 else math.inf for n in shown]
        return max(out + ([self.total["phi"]] if "phi" in self.outputs else []))

    def as_dict(self) -> dict:
        """Plain data (JSON-ready): what ``SimResult.stats["error_estimate"]`` holds."""
        return {"outputs": list(self.outputs), "modal": dict(self.modal), "integration": dict(self.integration),
                "model": dict(self.model), "total": dict(self.total), "peaks": dict(self.peaks),
                "ratio": dict(self.ratio), "converged": self.converged, "worst": self.worst,
                "on_deflection": self.on_deflection,
                "rungs": [list(r) for r in self.rungs], "t_end": self.t_end, "covers_run": self.covers_run,
                "extra_runs": self.extra_runs,
                "extra_wall_s": self.extra_wall_s, "notes": list(self.notes), "line": self.line()}

    def line(self) -> str:
        """One line: each output's total and its parts, as percentages of its peak."""
        parts = []
        for name in self.outputs:
            split = f"modal {_pct(self.modal[name])}, integration {_pct(self.integration[name])}"
            if any(self.model.values()):
                split += f", model {_pct(self.model[name])}"
            parts.append(f"{name} {_pct(self.total[name])} ({split})")
        tail = "" if self.converged else "; modal convergence not observed: the modal part is a guess"
        if not self.covers_run:
            tail += f"; covers t <= {self.t_end:g} s only (an extra run stopped there)"
        return "error estimate (share of each peak): " + "; ".join(parts) + tail


def _pct(x: float) -> str:
    return f"{100 * x:.2g} %" if math.isfinite(x) else "inf"


def _common(a, b) -> int:
    return min(len(a.t), len(b.t))


def max_difference(a, b, name: str, rows: int | None = None) -> float:
    """max |a - b| of one output over the rows both runs have, at most the first ``rows`` (inf where either is
    not finite)."""
    k = _common(a, b) if rows is None else min(_common(a, b), rows)
    if k == 0:
        return math.inf
    d = np.abs(a[name][:k] - b[name][:k])
    return float(np.max(np.where(np.isfinite(d), d, np.inf)))


def modal_share(d1: float, d2: float) -> tuple[float, float]:
    """(the extrapolated modal error d1 / (1 - r), the ratio r = d2 / d1 used, capped at MAX_RATIO)."""
    if d1 == 0.0:
        return (0.0 if d2 == 0.0 else d2 / (1.0 - MAX_RATIO)), (0.0 if d2 == 0.0 else MAX_RATIO)
    r = min(d2 / d1, MAX_RATIO)
    return d1 / (1.0 - r), r


def algebraic_factor(r: float, levels: tuple[int, int, int]) -> float:
    """The tail factor e(n0) / d1 of an algebraic convergence e(n) = C n^-p through the rungs ``levels`` (n0, n1,
    n2) whose differences have the ratio r = d2 / d1: p solves (n1^-p - n2^-p) / (n0^-p - n1^-p) = r (bisection;
    the left side falls from ln(n2/n1) / ln(n1/n0) at p = 0 to 0), and e(n0) / d1 = 1 / (1 - (n0/n1)^p). Capped
    at 1 / (1 - MAX_RATIO), where no algebraic rate fits (r at or above the p = 0 limit)."""
    n0, n1, n2 = (float(n) for n in levels)
    cap = 1.0 / (1.0 - MAX_RATIO)

    def g(p: float) -> float:
        return (n1 ** -p - n2 ** -p) / (n0 ** -p - n1 ** -p)

    if r <= 0.0:
        return 1.0
    if r >= math.log(n2 / n1) / math.log(n1 / n0):
        return cap
    low, high = 1e-9, 60.0
    if g(high) >= r:  # faster than any rate that matters: d1 is the whole error
        return 1.0
    for _ in range(100):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if g(mid) > r else (low, mid)
    return min(1.0 / (1.0 - (n0 / n1) ** low), cap)


def tail_factor(r: float, levels: tuple[int, int, int]) -> float:
    """e(n0) / d1 for the ratio r, times :data:`SAFETY`: the larger of the geometric tail 1 / (1 - r) and the
    algebraic one (:func:`algebraic_factor`). The rate's kind is not known: the rungs are not evenly spaced in n (3 -> 5 is a
    step of 1.67x, 5 -> 7 of 1.4x), so a 1/n rate, the exact method's u1, shows r = 0.43 on 3, 5, 7, whose
    geometric tail is 0.70x the true one (docs/validation.md, "Error estimates")."""
    return SAFETY * max(1.0 / (1.0 - min(r, MAX_RATIO)), algebraic_factor(r, levels))


def estimate(result, method: str, counts: tuple[int, ...], rtol: float, atol: float, run: Runner) -> ErrorEstimate:
    """The error estimate of ``result``, a run of ``method`` at ``counts`` and tolerances ``rtol``, ``atol``;
    ``run(method, counts, rtol, atol, t_end)`` makes the extra runs (to the time ``result`` reached)."""
    import time

    outputs = tuple(n for n in OUTPUTS if n in result.columns)
    t_end = float(result.t[-1]) if len(result.t) else 0.0
    start = time.perf_counter()
    tight = (rtol * TIGHTER, atol * TIGHTER)
    ladder = rungs(tuple(counts))
    base_tight = run(method, counts, *tight, t_end)
    exact = base_tight if method in EXACT_METHODS else run("exact", counts, *tight, t_end)
    higher = [run("exact", c, *tight, t_end) for c in ladder]
    # the rows every run has: an extra run that stopped sooner (the exact method's slope limit) bounds what the
    # estimate can say, and every part is measured over the same rows
    covered = min(len(r.t) for r in (result, base_tight, exact, *higher))
    best = higher[-1] if higher else exact
    modal, integration, model, total, ratio, peaks = {}, {}, {}, {}, {}, {}
    converged = len(higher) == 2
    if len(higher) == 2:
        diffs = {n: (max_difference(exact, higher[0], n, covered), max_difference(higher[0], higher[1], n, covered))
                 for n in outputs}
        ratio = {n: modal_share(d1, d2)[1] for n, (d1, d2) in diffs.items()}
        converged = all(d1 == 0.0 or d2 / d1 < MAX_RATIO for d1, d2 in diffs.values())
        # every output is a function of the same modal coordinates: the slowest ratio observed on any of them
        # governs the tail of each (the exact method's u1, converging as 1/n, feeds u2's error)
        slowest = max(ratio.values())
        factor = tail_factor(slowest, (max_count(counts), max_count(ladder[0]), max_count(ladder[1])))
    for name in outputs:
        peak = float(np.max(np.abs(best[name][:covered]))) if covered else 0.0
        if len(higher) == 2:
            d1, d2 = diffs[name]
            err = d1 * factor
            # the true peak is at least the best run's less that run's error (at most d2 times the tail factor)
            peak -= d2 * factor
        elif len(higher) == 1:  # the top of the ladder: one rung, its difference at the capped ratio
            err, ratio[name] = max_difference(exact, higher[0], name, covered) / (1 - MAX_RATIO), MAX_RATIO
        else:
            err, ratio[name] = math.inf, math.nan
        peaks[name] = peak
        def share(x: float, peak: float = peak) -> float:  # a peak below its own error: no share to give
            return x / peak if peak > 0 else (0.0 if x == 0.0 else math.inf)

        modal[name] = share(err)
        integration[name] = share(INTEGRATION_FACTOR * max_difference(result, base_tight, name, covered))
        model[name] = 0.0 if exact is base_tight else share(max_difference(base_tight, exact, name, covered))
        total[name] = modal[name] + integration[name] + model[name]
    notes = []
    if covered < len(result.t):
        notes.append(f"an extra run stopped at t = {result.t[covered - 1]:g} s: the estimate covers t <= "
                     f"{result.t[covered - 1]:g} s only")
    if len(higher) < 2:
        notes.append("the counts are near the top of the ladder: the modal part is one difference at the capped "
                     "ratio" if higher else "no higher rung: the modal part is unknown")
    extra = 1 + (exact is not base_tight) + len(higher)
    t_covered = float(result.t[covered - 1]) if covered else 0.0
    return ErrorEstimate(outputs, modal, integration, model, total, peaks, ratio, converged, tuple(ladder),
                         t_covered, extra, time.perf_counter() - start, tuple(notes), covered >= len(result.t))


#: The suffixes of an output's parts in :func:`flat`: modal truncation, integration (time), model.
PART_KEYS = (("modal", "modal"), ("time", "integration"), ("model", "model"))


def flat(estimate: dict, prefix: str = "") -> dict[str, float]:
    """An estimate's shares as flat keys (``ErrorEstimate.as_dict()`` in): per output NAME, ``NAME`` its total
    and ``NAME_modal``, ``NAME_time`` (integration) and ``NAME_model`` its parts, each with ``prefix`` in front
    (``simulate --summary`` writes them bare, a sweep's rows as ``err_u2``, ...)."""
    out = {}
    for name in estimate["outputs"]:
        out[prefix + name] = estimate["total"][name]
        for suffix, part in PART_KEYS:
            out[f"{prefix}{name}_{suffix}"] = estimate[part][name]
    return out
