"""Kernels specialised to a scene agree with the general ones, and drop only exact zeros."""
import itertools

import numpy as np
import pytest

from generator import api
from generator.runtime.params import parameter_values
from generator.model.scene import builtin
from generator.names import PAPER_METHODS as METHODS


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene_name", ["cantilever", "simply-supported"])
def test_specialised_kernel_agrees_with_general(scene_name, method):
    scene = builtin(scene_name)
    counts = scene.counts.as_tuple()
    general = api.kernel(method, counts, backend="c")
    special = api.kernel(method, counts, backend="c", scene=scene, specialize=True)
    pg, ps = parameter_values(general.meta, scene), parameter_values(special.meta, scene)
    assert ps.size == 0  # every number folded in
    assert special.meta["ops"]["rhs"] < general.meta["ops"]["rhs"]
    rng = np.random.default_rng(3)
    for _ in range(5):
        y = rng.normal(size=general.states) * 0.1
        u = np.zeros(6)
        u[:2] = rng.normal(size=2)  # the paper's scenes have no base translation: v = 0 is folded in
        for fn in ("rhs", "jac", "out", "energy"):
            a = getattr(general, fn)(y, u, pg)
            b = getattr(special, fn)(y, u, ps)
            assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a)), fn


def test_dropped_quartic_integrals_are_exactly_the_symmetry_zeros():
    """For sine modes int (phi_i' phi_j' phi_k' phi_l') vanishes unless some +-i +-j +-k +-l = 0: the
    specialiser must drop exactly those, and nothing else."""
    scene = builtin("simply-supported")
    special = api.kernel("nnc", scene.counts.as_tuple(), backend="numpy", scene=scene, specialize=True)
    dropped = {d for d in special.meta["dropped"] if d.startswith("D2222_")}
    n = scene.counts.mu2
    expected = set()
    for idx in itertools.combinations_with_replacement(range(1, n + 1), 4):
        if not any(sum(s * i for s, i in zip(signs, idx, strict=True)) == 0 for signs in itertools.product((1, -1), repeat=4)):
            expected.add("D2222_" + "_".join(map(str, idx)))
    assert dropped == expected and expected


def test_dropped_mass_terms_are_off_diagonal_orthogonality_zeros():
    scene = builtin("cantilever")
    special = api.kernel("mixed", scene.counts.as_tuple(), backend="numpy", scene=scene, specialize=True)
    mass = [d for d in special.meta["dropped"] if d.startswith(("m11_", "m22_"))]
    assert mass and all(d.split("_")[1] != d.split("_")[2] for d in mass)
    assert len(mass) == 2 * (5 * 4 // 2)  # every off-diagonal pair of both blocks
