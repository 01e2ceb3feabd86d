"""Non-uniform sections (``[section]``, generator/model/section.py): rho(x), EA(x), EI(x) as polynomials in x/L or
tables, taken by the modal quadrature.

* The quadrature resolves the profile: the modal integrals, HDV's H integrals included, against scipy's adaptive
  quadrature of the same integrands, and a linear table against the same polynomial.
* A tapered cantilever's first frequencies against the published values and the shooting solution of the
  variable-coefficient eigenproblem (tests/oracles/beam_eigen.py), converging with the (uniform beam's) modes.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from generator.analysis import frequencies as F
from generator.errors import InputError
from generator.model.modal import ModalEvaluator, quadrature_error
from generator.model.modes import family
from generator.model.scene import load_scene, scene_from_dict
from oracles.beam_eigen import tapered_cantilever

RHO, EA, EI, L = 1.2, 2.8e7, 1.4e4, 10.0


def tapered(tb: float, n: int = 5, **extra):
    return scene_from_dict({"name": "taper", "section": {"rho": [RHO, -tb * RHO], "EI": [EI, -tb * EI]},
                            "modes": {"counts": [n, n, n, n]}, "motion": {"profile": "constant", "Omega_s": 0.0},
                            **extra})


def bending_lambdas(scene, count=3):
    hd = F.hand_dynamics(scene, "mixed", scene.counts.as_tuple())
    spectrum = F.spectrum(hd, F.steady_state(hd, 0.0, scene.beam.L))
    return np.array([f for f, k in zip(spectrum.frequencies, spectrum.kinds, strict=True) if k == "bending"][:count]) \
        * F.scale_factor(scene)


@pytest.mark.parametrize("tb,published", [(0.4, 4.09698), (0.8, 5.39759)])
def test_a_tapered_cantilevers_frequencies_match_the_published_and_the_shooting_values(tb, published):
    """rho and EI taper as (1 - tb x/L) (Ozdemir Ozgumus & Kaya's double-tapered beam with th = 0): lambda1 to
    the five printed digits, lambda1..3 within 1e-5 of the shooting solution at 10 modes, and the error falls with
    the mode count (measured at tb = 0.8, lambda1: 1.2e-6, 1.8e-8, 6.2e-10 at 5, 10, 20 modes)."""
    ref = np.array(tapered_cantilever((1.0, -tb), (1.0, -tb), 3))
    errors = {n: np.abs(bending_lambdas(tapered(tb, n)) / ref - 1) for n in (5, 10, 20)}
    assert round(bending_lambdas(tapered(tb, 10))[0], 5) == published
    assert np.all(errors[10] < 1e-5)
    assert np.all(errors[20] < errors[10]) and np.all(errors[10] < errors[5])


def _scipy_integral(scene, weight_fn, factors, xpow=0):
    fams = {"phi1": family(scene.axial_family, L), "phi2": family(scene.bending_family, L)}

    def f(x):
        v = weight_fn(x) * x**xpow
        for field, deriv, i in factors:
            v *= float(fams[field](i, np.array([x]), deriv)[0])
        return v
    return quad(f, 0.0, L, limit=400, epsabs=0.0, epsrel=1e-12)[0]


def test_the_modal_quadrature_resolves_polynomial_and_tabulated_sections(tmp_path):
    """Integrals with a cubic rho(x) and with a tabulated EI(x) (linear between 7 uneven rows) against scipy's
    adaptive quadrature, to 1e-11 of the integral's scale; halving every panel changes nothing beyond rounding."""
    cubic = [1.2, -0.9, 0.5, -0.2]
    rows = [(0.0, 1.2, EA, EI), (1.0, 1.1, EA, 0.9 * EI), (2.5, 1.0, EA, 0.75 * EI), (4.0, 0.9, EA, 0.7 * EI),
            (6.5, 0.8, EA, 0.5 * EI), (8.0, 0.7, EA, 0.4 * EI), (10.0, 0.6, EA, 0.3 * EI)]
    (tmp_path / "s.csv").write_text("x, rho, EA, EI\n" + "\n".join(", ".join(repr(v) for v in r) for r in rows) + "\n")
    (tmp_path / "s.toml").write_text('name = "table"\n[section]\nfile = "s.csv"\n')
    poly = scene_from_dict({"name": "cubic", "section": {"rho": cubic}})
    table = load_scene(str(tmp_path / "s.toml"))
    xs, eis = [r[0] for r in rows], [r[3] for r in rows]
    cases = [(poly, "rho", lambda x: np.polyval(cubic[::-1], x / L), [("phi2", 0, 3), ("phi2", 0, 4)], 1),
             (poly, "rho", lambda x: np.polyval(cubic[::-1], x / L), [("phi1", 0, 2)], 0),
             (table, "EI", lambda x: np.interp(x, xs, eis), [("phi2", 2, 2), ("phi2", 2, 5)], 0),
             (table, "EI", lambda x: np.interp(x, xs, eis), [("phi2", 2, 1), ("phi2", 2, 1)], 0)]
    for scene, weight, fn, factors, xpow in cases:
        key = (weight, xpow, tuple(factors))
        got = ModalEvaluator(scene).integral(key)
        ref = _scipy_integral(scene, fn, factors, xpow)
        scale = _scipy_integral(scene, lambda x, fn=fn: abs(fn(x)), [(f, d, i) for f, d, i in factors], xpow) or 1.0
        assert abs(got - ref) < 1e-11 * max(abs(scale), abs(ref)), (key, got, ref)
        assert quadrature_error([key], scene) < 1e-13


def test_hdvs_foreshortening_integrals_take_the_section():
    """int rho(x) x^p H_jk(x) dx with H_jk = int_0^x phi2j' phi2k': the exact tail int_x^L rho s^p ds of the
    section against a nested adaptive quadrature."""
    cubic = [1.2, -0.9, 0.5]
    scene = scene_from_dict({"name": "cubic", "section": {"rho": cubic}})
    phi = family(scene.bending_family, L)

    def H(x):
        return quad(lambda s: float(phi(2, np.array([s]), 1)[0] * phi(3, np.array([s]), 1)[0]), 0.0, x,
                    epsabs=1e-15, epsrel=1e-12)[0]
    for p in (0, 1):
        ref = quad(lambda x, p=p: np.polyval(cubic[::-1], x / L) * x**p * H(x), 0.0, L, epsabs=0.0, epsrel=1e-12,
                   limit=200)[0]
        got = ModalEvaluator(scene).integral(("rho", p, (("H2", 0, (2, 3)),)))
        assert got == pytest.approx(ref, rel=1e-10)


def test_a_linear_table_is_the_same_section_as_its_polynomial(tmp_path):
    """A table sampling a linear taper at 11 rows and the polynomial of that taper give the same integrals."""
    lines = ["x, rho, EA, EI"] + [f"{x!r}, {RHO * (1 - 0.04 * x)!r}, {EA * (1 - 0.04 * x)!r}, {EI * (1 - 0.04 * x)!r}"
                                  for x in np.linspace(0.0, L, 11).tolist()]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "t.toml").write_text('name = "t"\n[section]\nfile = "t.csv"\n')
    table = load_scene(str(tmp_path / "t.toml"))
    poly = scene_from_dict({"name": "p", "section": {"rho": [RHO, -0.4 * RHO], "EA": [EA, -0.4 * EA],
                                                      "EI": [EI, -0.4 * EI]}})
    for key in (("rho", 0, (("phi2", 0, 1), ("phi2", 0, 2))), ("EA", 0, (("phi1", 1, 3), ("phi1", 1, 3))),
                ("EI", 0, (("phi2", 2, 4), ("phi2", 2, 4))), ("rho", 1, (("H2", 0, (1, 2)),))):
        assert ModalEvaluator(table).integral(key) == pytest.approx(ModalEvaluator(poly).integral(key), rel=1e-12)


@pytest.mark.parametrize("section,message", [
    ({"rho": [1.2, -1.5]}, "section.rho must be positive along the beam"),
    ({"EI": []}, "section.EI must be a list of 1 to 8 finite numbers"),
    ({"EA": [1.0] * 9}, "section.EA must be a list of 1 to 8"),
    ({"rho": [1.0], "file": "x.csv"}, "section.rho: give the section as coefficients or as a file, not both"),
    ({"file": "missing.csv"}, "section.file"),
])
def test_bad_sections_are_one_line_errors_naming_the_field(section, message):
    with pytest.raises(InputError) as err:
        scene_from_dict({"name": "bad", "section": section})
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_table_must_span_the_beam(tmp_path):
    (tmp_path / "s.csv").write_text("x, rho, EA, EI\n0, 1, 1, 1\n5, 1, 1, 1\n")
    (tmp_path / "s.toml").write_text('name = "s"\n[section]\nfile = "s.csv"\n')
    with pytest.raises(InputError, match="the rows must run from x = 0 to x = L = 10"):
        load_scene(str(tmp_path / "s.toml"))


def test_quadrature_kernels_follow_a_tabulated_section_only_when_specialised(tmp_path):
    """The exact method (quadrature form) specialised to a tabulated section puts panel edges at the rows, and
    its run agrees with the same taper given as a polynomial; the general kernel, whose nodes cannot follow the
    rows, refuses the scene with a one-line error."""
    from generator import api

    lines = ["x, rho, EA, EI"] + [f"{x!r}, {RHO * (1 - 0.04 * x)!r}, {EA * (1 - 0.04 * x)!r}, {EI * (1 - 0.04 * x)!r}"
                                  for x in np.linspace(0.0, L, 6).tolist()]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "t.toml").write_text('name = "t"\n[modes]\ncounts = [3, 3, 3, 3]\n[run]\nt_end = 5.0\n'
                                     '[section]\nfile = "t.csv"\n')
    table = load_scene(str(tmp_path / "t.toml"))
    poly = scene_from_dict({"name": "p", "modes": {"counts": [3, 3, 3, 3]}, "run": {"t_end": 5.0},
                            "section": {"rho": [RHO, -0.4 * RHO], "EA": [EA, -0.4 * EA], "EI": [EI, -0.4 * EI]}})
    a = api.simulate(table, method="exact", rtol=1e-9, atol=1e-12)
    b = api.simulate(poly, method="exact", rtol=1e-9, atol=1e-12)
    assert a.ok and b.ok
    assert np.max(np.abs(a.u2 - b.u2)) < 1e-7 * np.max(np.abs(b.u2))
    with pytest.raises(InputError, match="a tabulated section needs a kernel specialised to the scene"):
        api.simulate(table, method="exact", specialize=False)
