"""Set the derived equations against the hand-derived form, three ways.

1. exact: the difference of f (derive) and f (hand, Eqs. 27-28 corrected) expands to zero;
2. numeric: both evaluated at random coefficients, states and inputs agree to 1e-12 relative;
3. independent route: ``sympy.physics.mechanics.LagrangesMethod`` applied to the same T and V gives the same
   mass matrix and forcing (one- and two-mode cases; the 3-D beam's one mode per field, its only route, as it
   has no hand form; and the driven hub's rows with the hub angle a coordinate, check_hub.py).
"""
from __future__ import annotations

import contextlib
import functools
import os
import random

import sympy as sp

from .check_result import CheckResult
from .derive import DerivedSystem, derive
from ..contract import NO_FEATURES, STRAIN_COUNT_METHODS
from .hand import hand_equations
from .lagranges_method import lagranges_method
from ..names import PAPER_METHODS as METHODS
from .symbols import INPUTS

EXACT_COUNTS = [(1, 1, 1, 1), (2, 2, 2, 2), (2, 3, 3, 2), (2, 2, 3, 2)]  # (2,2,3,2): nu1 = mu1 + 1, as with the constant
NUMERIC_COUNTS = [(5, 5, 5, 5), (10, 10, 10, 10)]
LAGRANGE_COUNTS = [(1, 1, 1, 1), (2, 2, 2, 2)]
NUMERIC_RTOL = 1e-12


ROTARY_NOTE = " (with a tip body's rotary inertia)"
TIP_INERTIA = frozenset({"tip_inertia"})


def compare_exact(method: str, counts, rotary: bool = False) -> CheckResult:
    system = derive(method, counts, features=TIP_INERTIA if rotary else NO_FEATURES)
    derived = system.substituted_f()
    hand = hand_equations(method, system.counts if method == "mixed" else (counts[0], counts[1], 0, 0),
                          rotary=rotary)
    bad = [i for i, (a, b) in enumerate(zip(derived, hand, strict=True)) if sp.expand(a - b) != 0]
    detail = f"{len(derived)} equations, difference expands to 0" if not bad else f"equations {bad} differ"
    return CheckResult("exact", method, tuple(counts), not bad, detail + (ROTARY_NOTE if rotary else ""))


def _random_values(symbols, rng: random.Random) -> dict:
    return {s: sp.Float(rng.uniform(-1.0, 1.0), 30) for s in sorted(symbols, key=lambda s: s.name)}


def _evaluate_derived(system: DerivedSystem, values: dict) -> list:
    vals = dict(values)
    for sym, expr in system.aux:
        vals[sym] = expr.xreplace(vals)
    return [fi.xreplace(vals) for fi in system.f]


def compare_numeric(method: str, counts, seed: int = 1, trials: int = 2) -> CheckResult:
    system = derive(method, counts)
    hand = hand_equations(method, system.counts if method == "mixed" else (counts[0], counts[1], 0, 0))
    rng = random.Random(seed)
    free = set(system.parameters()) | set(system.coords.y) | set(INPUTS)
    for h in hand:
        free |= h.free_symbols
    worst = 0.0
    for _ in range(trials):
        vals = _random_values(free, rng)
        a = [float(v) for v in _evaluate_derived(system, vals)]
        b = [float(h.xreplace(vals)) for h in hand]
        scale = max(abs(x) for x in b)
        worst = max(worst, max(abs(x - y) for x, y in zip(a, b, strict=True)) / scale)
    ok = worst <= NUMERIC_RTOL
    return CheckResult("numeric", method, tuple(counts), ok, f"{len(hand)} equations, {trials} random states: max rel diff {worst:.2e}")


def compare_lagranges_method(method: str, counts, rotary: bool = False) -> CheckResult:
    """The third route: sympy.physics.mechanics.LagrangesMethod on the same T and V."""
    system = derive(method, counts, features=TIP_INERTIA if rotary else NO_FEATURES)
    M_lm, f_lm = lagranges_method(system.coords, system.T - system.substituted_V())
    bad_M = any(sp.expand(M_lm[i, j] - system.M[i, j]) != 0 for i in range(system.n) for j in range(system.n))
    f_derived = system.substituted_f()
    bad_f = [i for i in range(system.n) if sp.expand(f_lm[i] - f_derived[i]) != 0]
    ok = not bad_M and not bad_f
    detail = "mass matrix and forcing identical" if ok else f"mass matrix differs: {bad_M}; forcing rows differ: {bad_f}"
    return CheckResult("LagrangesMethod", method, tuple(counts), ok, detail + (ROTARY_NOTE if rotary else ""))


def spatial_lagrange_counts(method: str) -> tuple[int, ...]:
    """The 3-D beam (generator/symbolic/blade.py) has no hand form: its check is the LagrangesMethod route on one
    mode per field (mu1, mu2, nu1, nu2, mu3 flap, mu4 twist, nu3; the strain counts for the mixed methods only),
    which holds every 3-D term (flap, twist, precone, the propeller moment, the twist couplings, gravity)."""
    strain = 1 if method in STRAIN_COUNT_METHODS else 0
    return (1, 1, strain, strain, 1, 1, strain)


def _long(job) -> bool:
    fn, args = job
    return fn is compare_numeric and max(args[1]) >= 10


def _run(job) -> CheckResult:
    fn, args = job
    return fn(*args)


def run_checks(methods=METHODS, counts=None, quick: bool = False, progress=None, report=None,
               workers: int | None = None) -> list[CheckResult]:
    """The checks of ``methods``: the paper's four against the hand form (three routes), and the pointwise
    strain energies of the quadrature form (``check_pointwise``; the exact method has only those).
    ``progress(done, total, what)`` is called before each check and once at the end, ``report(result)`` after
    each, in the order of the checks.

    The checks are independent, and SymPy holds the GIL: they run in ``workers`` processes (default one per core,
    os.cpu_count(); 1 runs them in this process), the longest first, and are reported in their order, so the
    report is the same however they ran."""
    from .check_hub import HUB_COUNTS, compare_hub_lagranges
    from .check_pointwise import (compare_partials, compare_partials_3d, compare_quadrature_lagranges,
                                  compare_von_karman, compare_von_karman_3d)

    jobs = []
    for method in methods:
        # the driven hub's row (generator/symbolic/hub.py), every method: its kinetic energy with theta a coordinate
        # (at its own counts: a check at given counts compares those alone)
        if counts is None:
            jobs += [(compare_hub_lagranges, (method, cnt)) for cnt in HUB_COUNTS[: 1 if quick else None]]
        if method == "exact":
            jobs += [(compare_partials, ("exact",)), (compare_von_karman, ()),
                     (compare_quadrature_lagranges, ("exact",)), (compare_partials_3d, ("exact",)),
                     (compare_von_karman_3d, ())]
            continue
        if counts is not None:
            jobs.append((compare_exact, (method, counts)) if max(counts) <= 3 else (compare_numeric, (method, counts)))
            continue
        jobs += [(compare_exact, (method, cnt)) for cnt in EXACT_COUNTS]
        jobs += [(compare_numeric, (method, cnt)) for cnt in NUMERIC_COUNTS[: 1 if quick else None]
                 if not (method == "nnc" and cnt[1] > 5 and quick)]
        jobs += [(compare_lagranges_method, (method, cnt)) for cnt in LAGRANGE_COUNTS]
        jobs += [(compare_exact, (method, (2, 2, 2, 2), True)), (compare_lagranges_method, (method, (1, 1, 1, 1), True))]
        jobs += [(compare_partials, (method,)), (compare_quadrature_lagranges, (method,))]
        if not quick:  # (tests/blade/test_blade.py runs the same four in the test suite)
            jobs.append((compare_lagranges_method, (method, spatial_lagrange_counts(method))))
    workers = min(len(jobs), os.cpu_count() or 1) if workers is None else workers
    results = []
    with contextlib.ExitStack() as stack:
        if workers > 1:
            from concurrent.futures import ProcessPoolExecutor

            pool = stack.enter_context(ProcessPoolExecutor(max_workers=workers))
            # the longest first (the numeric comparisons at n = 10: 8-9 s of CPU each, a quarter of the whole),
            # so that they run side by side and the short ones fill in after them
            first = sorted(range(len(jobs)), key=lambda k: not _long(jobs[k]))
            futures = {k: pool.submit(_run, jobs[k]) for k in first}  # submitted in that order
            outcome = (futures[k].result for k in range(len(jobs)))
        else:
            outcome = (functools.partial(_run, job) for job in jobs)
        for k, ((fn, args), get) in enumerate(zip(jobs, outcome, strict=True)):
            if progress is not None:
                progress(k, len(jobs), f"{fn.__name__}{args}")
            results.append(get())
            if report is not None:
                report(results[-1])
    if progress is not None:
        progress(len(jobs), len(jobs), "")
    return results
