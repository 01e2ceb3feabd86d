"""The compiled Radau loop's PI step-size controller against scipy's predictive one (generator/studies/bench/
loop_variants.py builds the same kernel with each): on the paper's cantilever the predictive controller grows the
step on every low error estimate and is rejected on the next attempt; PI.4.2 damps those swings."""
from generator.studies.bench import loop_variants as lv

VARIANTS = {name: lv.VARIANTS[name] for name in ("default", "scipy-controller")}


def test_pi_controller_rejects_fewer_attempts_at_the_same_accuracy():
    rows = lv.study(repeats=1, cases=[("cantilever", (5, 5, 5, 5))], rtols=(2e-4, 1e-4), variants=VARIANTS)
    by = {(r["variant"], r["rtol"]): r for r in rows}
    for rtol in (2e-4, 1e-4):
        pi, scipy = by["default", rtol], by["scipy-controller", rtol]
        assert pi["ok"] and scipy["ok"]
        # measured 14 against 107 rejected attempts at 2e-4, 16 against 76 at 1e-4
        assert pi["rejected"] < 0.5 * scipy["rejected"], (rtol, pi, scipy)
        # the same tolerance buys about the same tip error (measured within 1.3x): the controller moves steps,
        # it does not loosen the error control
        assert pi["err_m"] < 2.0 * scipy["err_m"] and scipy["err_m"] < 2.0 * pi["err_m"], (rtol, pi, scipy)
        # and fewer factorisations: every rejection refactors
        assert pi["nlu"] < scipy["nlu"], (rtol, pi, scipy)
