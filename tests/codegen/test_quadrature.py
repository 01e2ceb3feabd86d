"""The quadrature form (generator/codegen/quadrature.py): pointwise functions at Gauss-Legendre nodes.

* For the paper's four methods, whose integrands are polynomials in the modes, it agrees with the unrolled and
  the tables forms to 1e-12 relative at random states, general and specialised, C and numpy.
* Its node count resolves the integrals: twice the nodes change nothing beyond rounding, and the rule's margin
  is what it takes (fewer nodes are measurably wrong).
* The exact method's C and numpy kernels agree, and its Jacobian is the derivative of its right-hand side.
* A strain's linear part is split off symbolically and projected once; what stays at the nodes is the rest.
"""
from __future__ import annotations

import numpy as np
import pytest

from generator import api
import generator.codegen.quadrature as Q
from generator.codegen.emit import generate
from generator.model.scene import Counts, builtin, with_counts
from generator.runtime.kernel import load
from generator.runtime.params import parameter_values

U = np.array([2.0, 0.3, 0.0, 0.0, 0.0, 0.0])


def _states(n_states: int, k: int = 3, size: float = 0.05) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    return [size * rng.standard_normal(n_states) for _ in range(k)]


def _deflected_states(scene, counts, slope: float, k: int = 3) -> list[np.ndarray]:
    """States shaped like the beam's: small axial coordinates (strain ~1e-4), bending amplitudes falling as 1/i^2,
    scaled so that the largest slope |u2,x| on the beam is ``slope``."""
    from generator.model.modes import family

    mu1, mu2 = counts[0], counts[1]
    fam = family(scene.bending_family, scene.beam.L)
    x = np.linspace(0.0, scene.beam.L, 401)
    D = np.stack([fam(i, x, 1) for i in range(1, mu2 + 1)], axis=1)
    rng = np.random.default_rng(11)
    out = []
    for _ in range(k):
        q1 = 1e-4 * scene.beam.L * rng.standard_normal(mu1) / np.arange(1, mu1 + 1)
        q2 = rng.standard_normal(mu2) / np.arange(1, mu2 + 1) ** 2
        q2 *= slope / np.max(np.abs(D @ q2))
        out.append(np.concatenate([q1, q2, 0.1 * q1, 0.1 * q2]))
    return out


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


CASES = [("cantilever", m, (3, 3, 3, 3)) for m in ("mixed", "nnc", "hdv", "cl")] + [
    ("simply-supported", "mixed", (5, 5, 6, 5)), ("cantilever", "mixed", (2, 4, 3, 3)),
    ("simply-supported", "nnc", (5, 5, 5, 5))]


@pytest.mark.parametrize("scene_name, method, counts", CASES)
@pytest.mark.parametrize("specialize", [False, True], ids=["general", "specialised"])
def test_quadrature_agrees_with_the_polynomial_forms(scene_name, method, counts, specialize):
    scene = with_counts(builtin(scene_name), Counts(*counts))
    kinds = {}
    for form in ("unrolled", "tables", "quadrature"):
        for backend in ("c", "numpy"):
            k = api.kernel(method, counts, scene=scene, specialize=specialize, backend=backend, form=form)
            kinds[form, backend] = (k, parameter_values(k.meta, scene))
    ref, par = kinds["unrolled", "c"]
    for y in _states(ref.states):
        r, J = ref.rhs(y, U, par), ref.jac(y, U, par)
        for (form, backend), (k, p) in kinds.items():
            assert _rel(k.rhs(y, U, p), r) < 1e-12, (form, backend)
            assert _rel(k.jac(y, U, p), J) < 1e-12, (form, backend)
            e_ref, e = ref.energy(y, U, par), k.energy(y, U, p)
            assert np.max(np.abs(e - e_ref)) < 1e-12 * np.max(np.abs(e_ref)), (form, backend)


def _quadrature_kernel(method, counts, margin, monkeypatch):
    monkeypatch.setattr(Q, "NODE_MARGIN", margin)
    g = generate(method, counts, form="quadrature")
    return load(g.meta, g.sources, "numpy"), g.meta["quadrature"]["nodes"]


@pytest.mark.parametrize("method, counts", [("mixed", (5, 5, 5, 5)), ("nnc", (5, 5, 5, 5)), ("exact", (5, 5, 5, 5)),
                                            ("exact", (8, 8, 8, 8))])
def test_the_node_count_resolves_the_integrals(method, counts, monkeypatch):
    """The rule's nodes against twice as many (the reference), at deflections with slopes up to 0.25 (the spin-up
    with T_s = 5 s reaches 0.24; the paper's, 0.08): the rhs and the Jacobian agree to 1e-12 relative; with 12
    nodes fewer, the error is at least 100 times that, so the margin is needed. (The exact method's integrands are not
    polynomials: at slopes of 0.8 the rule's error grows to about 1e-8, measured; docs/physics.md §10.)"""
    scene = with_counts(builtin("cantilever"), Counts(*counts))
    margin = Q.NODE_MARGIN
    k_rule, n_rule = _quadrature_kernel(method, counts, margin, monkeypatch)
    k_fine, n_fine = _quadrature_kernel(method, counts, margin + n_rule, monkeypatch)
    k_few, _ = _quadrature_kernel(method, counts, margin - 12, monkeypatch)
    assert n_fine >= 2 * n_rule - 1
    p_rule, p_fine, p_few = (parameter_values(k.meta, scene) for k in (k_rule, k_fine, k_few))
    worst, few = 0.0, 0.0
    for y in _deflected_states(scene, counts, 0.25):
        ref = k_fine.rhs(y, U, p_fine)
        worst = max(worst, _rel(k_rule.rhs(y, U, p_rule), ref), _rel(k_rule.jac(y, U, p_rule), k_fine.jac(y, U, p_fine)))
        few = max(few, _rel(k_few.rhs(y, U, p_few), ref))
    assert worst < 1e-12
    assert few > 100 * max(worst, 1e-14)


def test_exact_kernels_agree_and_the_jacobian_is_the_derivative():
    scene = builtin("cantilever")
    kc = api.kernel("exact", (4, 4, 4, 4), scene=with_counts(scene, Counts(4, 4, 4, 4)), backend="c")
    kn = api.kernel("exact", (4, 4, 4, 4), scene=with_counts(scene, Counts(4, 4, 4, 4)), backend="numpy")
    par = parameter_values(kc.meta, with_counts(scene, Counts(4, 4, 4, 4)))
    for y in _states(kc.states, size=0.2):
        assert _rel(kc.rhs(y, U, par), kn.rhs(y, U, par)) < 1e-13
        J = kc.jac(y, U, par).reshape(kc.states, kc.states)
        assert _rel(J.ravel(), kn.jac(y, U, par)) < 1e-13
        fd = np.empty_like(J)
        for j in range(kc.states):
            h = 1e-7 * max(1.0, abs(y[j]))
            e = np.zeros(kc.states)
            e[j] = h
            fd[:, j] = (kc.rhs(y + e, U, par) - kc.rhs(y - e, U, par)) / (2 * h)
        assert np.max(np.abs(fd - J)) < 1e-6 * np.max(np.abs(J))


def test_exact_and_mixed_agree_for_small_deformation():
    """The exact strains agree with the von Karman ones to second order: at deflections of 1e-4 m their elastic
    forces agree to about that relative size."""
    counts = (4, 4, 4, 4)
    scene = with_counts(builtin("cantilever"), Counts(*counts))
    ke, km = (api.kernel(m, counts, form="quadrature", backend="numpy") for m in ("exact", "mixed"))
    pe, pm = parameter_values(ke.meta, scene), parameter_values(km.meta, scene)
    for y in _states(ke.states, size=1e-4):
        y[ke.states // 2:] = 0.0
        assert _rel(ke.rhs(y, U, pe), km.rhs(y, U, pm)) < 1e-3


def test_linear_parts_are_split_off_and_only_the_rest_goes_through_the_nodes():
    """The mixed method: s1 = a + b^2/2 (Eq. 17) keeps b^2/2 at the nodes and projects a once (E_0 over q1);
    s2 = c (Eq. 18) is all linear (E_1 over q2, nothing at the nodes), so b is the one field the kernel
    evaluates. The exact method's strains have no constant partial and are not split."""
    import sympy as sp

    from generator.symbolic.pointwise import pointwise_model

    a, b, c = sp.symbols("a b c", real=True)
    counts = (4, 3, 5, 2)
    mixed = Q.strain_plans(pointwise_model("mixed"), counts)
    assert [p.terms for p in mixed] == [(("a", 1.0),), (("c", 1.0),)]
    assert sp.simplify(mixed[0].nodal.expr - b**2 / 2) == 0 and mixed[1].nodal is None
    assert [(p.lo, p.hi) for p in mixed] == [(0, 4), (4, 7)]
    assert Q.nodal_uses(pointwise_model("mixed"), mixed) == {"b"}
    exact = Q.strain_plans(pointwise_model("exact"), counts)
    assert all(not p.terms and p.nodal is p.strain.strain for p in exact)
    # the kernel reads the blocks it needs only: E0 and E1, no Psi1 and no node tables of a or c
    src = generate("mixed", counts, form="quadrature").sources["c"]
    assert "E0_OF" in src and "E1_OF" in src and "Psi1_OF" not in src and "D_a_OF" not in src and "D_c_OF" not in src
