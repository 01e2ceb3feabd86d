"""The exact method, and the paper's, against the committed geometrically exact references (no Exudyn needed).

The bar (docs/validation.md): max |Δu2| over 0..30 s as a share of the reference's peak |u2|. Every bound below
is the issue's target, or a measured figure with its margin; the measured values are in the comments and in
docs/validation.md. Runs use the validation's tolerances (rtol 1e-8).
"""
from __future__ import annotations

import pytest

from generator.studies.validation import find_reference, run_method, scene_by_name


def _run(scene_name: str, method: str, n: int | None = None):
    from generator.studies.validation import counts_for

    scene = scene_by_name(scene_name)
    reference, source = find_reference(scene, "committed")
    assert source == "committed"
    counts = None if n is None else counts_for(scene, n)
    return run_method(scene, method, reference, counts).deviation


@pytest.mark.parametrize("scene,target", [("cantilever", 1e-3), ("simply-supported", 1e-3),
                                          ("cantilever-spin-10", 3e-3), ("cantilever-spin-up-5s", 3e-3)])
@pytest.mark.slow
def test_exact_meets_its_targets_at_ten_modes(scene, target):
    """Targets: 0.1 % on the paper's scenes, 0.3 % at Omega_s = 10 rad/s and at T_s = 5 s, at counts of at most
    (10, 10, 11, 10). Measured: 7.5e-6, 1.8e-4, 7.6e-5, 9.7e-5."""
    d = _run(scene, "exact", 10)
    assert d.completed
    assert d.rel_u2 < target


def test_exact_at_the_default_counts_is_ten_times_closer_than_the_paper_on_the_cantilever():
    """At (5, 5, 5, 5): exact 3.1e-4 of the peak, the paper's mixed method 4.07e-3 (the issue measured 0.41 %).
    That the paper's model is the worse one is a fact of the models (its von Karman truncation), so it is a
    comparison between the two methods, not a floor under the mixed method's error."""
    exact, mixed = _run("cantilever", "exact"), _run("cantilever", "mixed")
    assert exact.rel_u2 < 1e-3  # measured 3.1e-4
    assert mixed.rel_u2 < 5e-3  # measured 4.07e-3
    assert mixed.rel_u2 > 10 * exact.rel_u2


@pytest.mark.slow
def test_exact_completes_the_two_second_spin_up_where_von_karman_diverges():
    """T_s = 2 s: the tip lags 6.2 m and is pulled in 2.6 m. Targets: within 0.2 % during the spin-up and 2 % over
    0..30 s. Measured at (10, 10, 10, 10): 8.8e-4 and 1.81e-2; at 5 modes 2.3e-3 and 2.84e-2: both fall with
    the mode count. The paper's mixed method diverges (stopped near t = 1.5 s)."""
    ten, five = _run("cantilever-spin-up-2s", "exact", 10), _run("cantilever-spin-up-2s", "exact", 5)
    assert ten.completed and five.completed
    assert ten.spin_up_rel_u2 < 2e-3 and ten.rel_u2 < 2e-2
    assert ten.spin_up_rel_u2 < five.spin_up_rel_u2 and ten.rel_u2 < five.rel_u2
    assert 6.1 < ten.peak_u2 < 6.3
    mixed = _run("cantilever-spin-up-2s", "mixed")
    assert not mixed.completed and mixed.t_last < 2.0


def test_exact_stops_at_its_slope_limit_in_the_one_second_spin_up():
    """T_s = 1 s: the reference's tip lags 8.5 m at 0.87 s, its slope passes 1 (the beam turns through more than
    90 degrees). A model that describes the beam by u2(x) cannot follow: the run ends with the slope message,
    keeping the rows before it, which agree with the reference (measured 6.2e-3 of the peak at 5 modes, up to
    t = 0.72 s)."""
    d = _run("cantilever-spin-up-1s", "exact", 5)
    assert not d.completed and 0.5 < d.t_last < 1.0
    assert "slope" in d.message and "docs/physics.md" in d.message
    assert d.rel_u2 < 1.5e-2


@pytest.mark.slow
def test_exact_converges_toward_the_reference_with_the_mode_count():
    """On the cantilever at T_s = 5 s (measured 1.05e-3, 2.8e-4, 9.7e-5 at 5, 7 and 10 modes): the error falls
    with every step in n, unlike the "complete" curvature measure whose error grew (docs/physics.md §10)."""
    errors = [_run("cantilever-spin-up-5s", "exact", n).rel_u2 for n in (5, 7, 10)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[2] > 5


@pytest.mark.slow
def test_a_hub_and_a_tip_mass_against_the_reference_need_the_tip_mass_rod_modes():
    """The paper's spin-up with hub radius 1 m and a tip mass of 20 % of the beam (2.4 kg), peak lag 0.990 m.
    With the modes of its boundary conditions (the fixed-mass rod, whose psi1 = phi1' carries the tip mass's
    axial force) exact is within 0.05 % at 5 modes (measured 3.2e-4) and converges (7 modes 1.1e-4, 10 modes
    5.9e-5). With the uniform beam's fixed-free rod it is 3.7 % off, too flexible: psi1 vanishes at the tip."""
    import dataclasses

    from generator.studies.validation import counts_for

    scene = scene_by_name("cantilever-hub-tip")
    assert scene.axial_family == "fixed-mass-rod" and scene.hub_radius == 1.0
    reference, source = find_reference(scene, "committed")
    assert source == "committed"
    five = run_method(scene, "exact", reference).deviation
    seven = run_method(scene, "exact", reference, counts_for(scene, 7)).deviation
    uniform = dataclasses.replace(scene, axial_modes="fixed-free-rod", bending_modes="clamped-free",
                                  strain_basis1="axial-derivative:fixed-free-rod",
                                  strain_basis2="bending-curvature:clamped-free")
    free_rod = run_method(uniform, "exact", reference).deviation
    assert five.completed and five.rel_u2 < 5e-4  # measured 3.2e-4
    assert seven.rel_u2 < five.rel_u2
    assert free_rod.rel_u2 > 10 * five.rel_u2  # the wrong rod modes against the right ones: measured 3.7e-2


@pytest.mark.parametrize("name", ["blade-gravity", "blade-gravity-precone"])
def test_the_3d_exact_method_follows_the_3d_reference_under_gravity(name):
    """The 3-D beam released straight under gravity along the spin axis (tip swing 2.1 m), against Exudyn's 3-D
    cable over the first 8 s, at the committed general kernels' 5 modes per field: exact within 1e-3 of the peaks of
    u2 and u3 (measured 3.9e-4, 3.2e-4 without precone; 6.8e-4, 3.8e-4 with 5 degrees), the paper's mixed method
    ten times farther at least (measured 7 % to 22 %: its von Karman strains at slopes near 0.3). At 10 modes and
    over the whole 30 s, exact is within 0.07 % (docs/blade.md)."""
    import generator
    from generator.validation.compare import deviation

    full = scene_by_name(name)
    reference, source = find_reference(full, "committed")
    assert source == "committed" and reference.u3 is not None
    scene = full.replace({"run.t_end": 8.0})
    dev = {}
    for method in ("exact", "mixed"):
        kernel = generator.kernel(method, scene.counts.as_tuple())  # generated/ holds it
        r = generator.simulate(scene, method=method, kernel=kernel, rtol=1e-8, atol=1e-10, dt_out=0.01)
        assert r.ok
        dev[method] = deviation(method, scene.counts.as_tuple(), r.t, r.u1, r.u2, reference, u3=r["u3"])
    assert dev["exact"].rel_u2 < 1e-3 and dev["exact"].rel_u3 < 1e-3
    assert min(dev["mixed"].rel_u2, dev["mixed"].rel_u3) > 10 * max(dev["exact"].rel_u2, dev["exact"].rel_u3)
