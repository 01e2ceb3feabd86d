"""The exact method's 3-D form (generator/symbolic/pointwise.py, spatial_model; templates/c/kernel/quadrature3d.c.j2):
its pointwise partials and von Karman order (check), its C and numpy kernels and their Jacobian, the planar limit
against the planar exact kernel, and its small-amplitude frequencies against the flap-lag oracle."""
from __future__ import annotations

import numpy as np
import pytest

from generator import api
from generator.model.scene import load_scene
from generator.runtime.params import parameter_values
from generator.symbolic.check_pointwise import compare_partials_3d, compare_von_karman_3d

U = np.array([2.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 9.81])


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_the_3d_pointwise_functions_pass_check():
    """Gradients and Hessians in the seven local values against central differences; the stretch and the
    curvatures reduce to the other methods' at von Karman order, and the curvatures' norm is |t'|."""
    for result in (compare_partials_3d(), compare_von_karman_3d()):
        assert result.ok, result.detail


def _twisted_scene():
    scene = load_scene("cantilever")
    EI = scene.beam.E * scene.beam.I
    return scene.replace({"modes.counts": "axial=2,lag=3,flap=3,twist=2", "beam.pitch": 30.0,
                          "section.EI_lag": 5.0 * EI, "section.EI_flap": EI, "section.GJ": 0.7 * EI,
                          "section.flap_inertia": 1e-4, "section.edge_inertia": 3e-4, "section.twist": [0.0, -10.0]})


def test_exact_3d_kernels_agree_and_the_jacobian_is_the_derivative():
    """Pitch, pre-twist, unequal stiffnesses and twist modes: every pointwise term and block in use. C and numpy
    agree to rounding, and the analytic Jacobian is the central difference of the rhs, at slopes near 0.3."""
    scene = _twisted_scene()
    counts = scene.counts.as_tuple()
    kc, kn = (api.kernel("exact", counts, backend=b) for b in ("c", "numpy"))
    par = parameter_values(kc.meta, scene)
    rng = np.random.default_rng(3)
    for _ in range(2):
        y = 0.2 * rng.standard_normal(kc.states)
        assert _rel(kc.rhs(y, U, par), kn.rhs(y, U, par)) < 1e-13
        J = kc.jac(y, U, par).reshape(kc.states, kc.states)
        assert _rel(J.ravel(), kn.jac(y, U, par)) < 1e-13
        assert _rel(kc.energy(y, U, par), kn.energy(y, U, par)) < 1e-13
        fd = np.empty_like(J)
        for j in range(kc.states):
            h = 1e-7 * max(1.0, abs(y[j]))
            e = np.zeros(kc.states)
            e[j] = h
            fd[:, j] = (kc.rhs(y + e, U, par) - kc.rhs(y - e, U, par)) / (2 * h)
        assert np.max(np.abs(fd - J)) < 1e-6 * np.max(np.abs(J))


def test_exact_3d_with_no_out_of_plane_state_is_the_planar_exact_kernel():
    """An isotropic, unpitched beam with u3 = phi = 0 and no field along the spin axis: the 3-D exact kernel's
    in-plane accelerations are the planar exact kernel's to rounding, at large slopes (0.25), and it drives no
    flap."""
    planar = load_scene("cantilever")
    spatial = planar.replace({"modes.counts": "axial=4,lag=4,flap=3"})
    k3 = api.kernel("exact", spatial.counts.as_tuple(), backend="c")
    k2 = api.kernel("exact", (4, 4, 4, 4), backend="c")
    p3, p2 = parameter_values(k3.meta, spatial), parameter_values(k2.meta, planar)
    assert k3.meta["quadrature"]["nodes"] == k2.meta["quadrature"]["nodes"]
    rng = np.random.default_rng(5)
    u = np.zeros(8)
    u[:2] = (2.0, 0.3)
    for _ in range(3):
        q = 0.05 * rng.standard_normal(8)  # slopes |u2,x| up to about 0.25
        qd = 0.3 * rng.standard_normal(8)
        y3 = np.concatenate([q, np.zeros(3), qd, np.zeros(3)])
        r3, r2 = k3.rhs(y3, u, p3), k2.rhs(np.concatenate([q, qd]), u[:6], p2)
        np.testing.assert_allclose(r3[11:19], r2[8:], rtol=0, atol=1e-12 * np.max(np.abs(r2[8:])))
        assert np.max(np.abs(r3[19:])) == 0.0  # no flap acceleration
        np.testing.assert_allclose(k3.out(y3, u, p3)[:2], k2.out(np.concatenate([q, qd]), u[:6], p2), rtol=1e-14)


def test_the_3d_slope_limit_takes_both_slopes():
    """The exact curvatures need u2,x^2 + u3,x^2 < 1: a state whose flap slope alone passes the limit, with no lag
    at all, is steep (the planar check, |u2,x|, would pass it), and the run's message names both slopes."""
    from generator.runtime.simulate import first_steep, slope_message, slope_table

    scene = _twisted_scene()
    counts = scene.counts.as_tuple()
    meta = api.kernel("exact", counts, backend="numpy").meta
    mu1, mu2 = counts[0], counts[1]
    D3 = slope_table(meta, scene, "phi3")
    limit = meta["quadrature"]["slope_limit"]
    rows = np.zeros((3, 2 * sum(counts[i] for i in (0, 1, 4, 5))))
    for k, share in enumerate((0.5, 0.9, 1.1)):  # the first flap mode, scaled so its steepest node is share x limit
        rows[k, mu1 + mu2] = share * limit / np.max(np.abs(D3[:, 0]))
    row, largest = first_steep(meta, scene, rows)
    assert row == 2 and largest == pytest.approx(1.1 * limit)
    assert first_steep(meta, scene, rows[:2])[0] is None
    assert "sqrt(u2,x^2 + u3,x^2)" in slope_message(meta, largest, True)
