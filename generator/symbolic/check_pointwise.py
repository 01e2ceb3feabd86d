"""The checks of the pointwise strain energies (the quadrature form and the exact method), three ways.

1. partials: the gradient and Hessian SymPy derives for each pointwise function (``pointwise``) against central
   differences of the function itself, at random local values;
2. von Karman order: the exact strains expanded in the size of the deformation are the paper's, symbolically:
   lambda - 1 to second order is a + b^2/2 (Eq. 9), kappa to first order is c (Eq. 10);
3. LagrangesMethod: for one mode per field and a few quadrature nodes (their mode values, weights and section
   data left as symbols), ``sympy.physics.mechanics.LagrangesMethod`` on T and the quadrature's own V gives the
   equations the quadrature form assembles by its chain rule (f_kin minus the projected stresses and the
   densities' gradients, contracted with the modes' node values), at random numbers to 1e-20.

The 3-D beam's exact functions (seven local values, ``pointwise.spatial_model``) take checks 1 and 2:
:func:`compare_partials_3d` and :func:`compare_von_karman_3d`.
"""
from __future__ import annotations

import random

import sympy as sp

from .check_result import CheckResult
from .derive import derive
from .lagranges_method import lagranges_method
from .pointwise import (FIELDS, FIELDS_3D, a, b, c, exact_axial_strain, exact_axial_strain_3d, exact_curvature,
                        exact_curvatures_3d, pointwise_model, spatial_model, von_karman_order)

POINT_SAMPLES = 20
NODES = 3


def compare_partials(method: str, seed: int = 3):
    """Derived partials against 8th-order central differences at random (a, b, c) with |b| < 0.6."""

    model = pointwise_model(method)
    functions = [p.strain for p in model.projected] + [d.function for d in model.densities]
    rng = random.Random(seed)
    worst = 0.0
    h = sp.Rational(1, 10**6)
    weights = [sp.Rational(1, 280), sp.Rational(-4, 105), sp.Rational(1, 5), sp.Rational(-4, 5), 0,
               sp.Rational(4, 5), sp.Rational(-1, 5), sp.Rational(4, 105), sp.Rational(-1, 280)]
    for _ in range(POINT_SAMPLES):
        point = {a: sp.Rational(rng.randint(-300, 300), 10**4), b: sp.Rational(rng.randint(-600, 600), 1000),
                 c: sp.Rational(rng.randint(-1000, 1000), 10**4)}
        for f in functions:
            for i, v in enumerate(FIELDS):
                fd = sum(wk * f.expr.xreplace({**point, v: point[v] + (k - 4) * h}) for k, wk in enumerate(weights) if wk)
                fd = sp.N(fd / h, 40)
                exact = sp.N(f.gradient[i].xreplace(point), 40)
                worst = max(worst, float(abs(fd - exact) / (1 + abs(exact))))
                for j, u in enumerate(FIELDS):
                    key = (min(i, j), max(i, j))
                    hij = f.hessian.get(key, sp.S.Zero)
                    g = f.gradient[i]
                    fd2 = sum(wk * g.xreplace({**point, u: point[u] + (k - 4) * h}) for k, wk in enumerate(weights) if wk)
                    fd2 = sp.N(fd2 / h, 40)
                    worst = max(worst, float(abs(fd2 - sp.N(hij.xreplace(point), 40)) / (1 + abs(sp.N(hij.xreplace(point))))))
    ok = worst < 1e-12
    return CheckResult("partials", method, (), ok, f"{POINT_SAMPLES} points, gradients and Hessians against 8th-order "
                                                   f"central differences: max rel diff {worst:.1e}")


def compare_von_karman():
    """The exact strains to von Karman order are Eqs. 9 and 10."""

    eps = sp.simplify(von_karman_order(exact_axial_strain(), 2) - (a + b**2 / 2))
    kappa = sp.simplify(von_karman_order(exact_curvature(), 1) - c)
    ok = eps == 0 and kappa == 0
    detail = ("lambda - 1 = a + b^2/2 + O(3) and kappa = c + O(3), symbolically" if ok
              else f"differences: {eps}, {kappa}")
    return CheckResult("von-Karman", "exact", (), ok, detail)


def _quadrature_V(method: str, coords):
    """V of the quadrature form at one mode per field and NODES nodes, with every node datum a symbol:
    returns (V, f_assembled_elastic (the forces Q the quadrature form subtracts), symbols)."""
    model = pointwise_model(method)
    q1, q2 = coords.q1[0], coords.q2[0]
    syms = []

    def sym(name):
        s = sp.Symbol(name, real=True)
        syms.append(s)
        return s

    nodes = []
    for g in range(NODES):
        nodes.append({"w": sym(f"w{g}"), "W_EA": sym(f"WEA{g}"), "W_EI": sym(f"WEI{g}"),
                      "Da": sym(f"Da{g}"), "Db": sym(f"Db{g}"), "Dc": sym(f"Dc{g}"),
                      "psi1": sym(f"Psi1_{g}"), "psi2": sym(f"Psi2_{g}")})
    G = {"psi1": sym("G1"), "psi2": sym("G2")}
    V = sp.S.Zero
    Q1, Q2 = sp.S.Zero, sp.S.Zero
    local = [{a: n["Da"] * q1, b: n["Db"] * q2, c: n["Dc"] * q2} for n in nodes]
    for p in model.projected:
        e = sum(n["w"] * n[f"W_{p.weight}"] * n[p.basis] * p.strain.expr.xreplace(loc) for n, loc in zip(nodes, local, strict=True))
        pj = G[p.basis] * e
        V += sp.Rational(1, 2) * e * pj
        for n, loc in zip(nodes, local, strict=True):
            N = n[f"W_{p.weight}"] * n[p.basis] * pj
            ga, gb, gc = (gr.xreplace(loc) for gr in p.strain.gradient)
            Q1 += n["w"] * N * ga * n["Da"]
            Q2 += n["w"] * N * (gb * n["Db"] + gc * n["Dc"])
    for d in model.densities:
        for n, loc in zip(nodes, local, strict=True):
            V += n["w"] * n[f"W_{d.weight}"] * d.function.expr.xreplace(loc)
            ga, gb, gc = (gr.xreplace(loc) for gr in d.function.gradient)
            Q1 += n["w"] * n[f"W_{d.weight}"] * ga * n["Da"]
            Q2 += n["w"] * n[f"W_{d.weight}"] * (gb * n["Db"] + gc * n["Dc"])
    return V, [Q1, Q2], syms


def compare_quadrature_lagranges(method: str, seed: int = 5):
    """LagrangesMethod on T and the quadrature form's V, against f_kin - Q assembled by the chain rule."""
    system = derive(method, (1, 1, 1, 1), kinetic_only=True)
    V, Q, _nodes = _quadrature_V(method, system.coords)
    M_lm, forcing = lagranges_method(system.coords, system.T - V)
    f_lm = list(forcing)
    f_assembled = [fk - Qi for fk, Qi in zip(system.f, Q, strict=True)]
    rng = random.Random(seed)
    free = set().union(*(e.free_symbols for e in f_lm + f_assembled))
    worst = 0.0
    for _ in range(3):
        vals = {s: sp.Float(rng.uniform(0.1, 0.6), 40) for s in free}
        for x, y in zip(f_lm, f_assembled, strict=True):
            xv, yv = sp.N(x.xreplace(vals), 40), sp.N(y.xreplace(vals), 40)
            worst = max(worst, float(abs(xv - yv) / max(abs(yv), sp.Float(1e-30))))
    bad_M = any(sp.simplify(M_lm[i, j] - system.M[i, j]) != 0
                for i in range(system.n) for j in range(system.n))
    ok = worst < 1e-20 and not bad_M
    return CheckResult("LagrangesMethod", method, (1, 1, 1, 1), ok,
                       f"quadrature V at {NODES} symbolic nodes: mass matrix {'differs' if bad_M else 'identical'}, "
                       f"forcing max rel diff {worst:.1e}")


#: The 3-D checks' random points: fewer than the planar ones (seven values, 28 Hessian entries per function)
SPATIAL_SAMPLES = 8


def compare_partials_3d(method: str = "exact", seed: int = 3):
    """The 3-D beam's pointwise functions (``pointwise.spatial_model``): their derived gradients and Hessians in
    the seven local values against 8th-order central differences (40 digits, mpmath) at random points with
    slopes |u2,x|, |u3,x| < 0.4 and twist |phi| < 0.3."""
    import mpmath

    model = spatial_model(method)
    fields = FIELDS_3D
    functions = [p.strain for p in model.projected] + [d.function for d in model.densities]
    rng = random.Random(seed)
    worst = 0.0
    with mpmath.workdps(40):
        weights = [mpmath.mpf(1) / 280, mpmath.mpf(-4) / 105, mpmath.mpf(1) / 5, mpmath.mpf(-4) / 5, 0,
                   mpmath.mpf(4) / 5, mpmath.mpf(-1) / 5, mpmath.mpf(4) / 105, mpmath.mpf(-1) / 280]
        h = mpmath.mpf(10) ** -6
        for fn in functions:
            value = sp.lambdify(fields, fn.expr, "mpmath")
            grad = [sp.lambdify(fields, g, "mpmath") for g in fn.gradient]
            hess = {k: sp.lambdify(fields, e, "mpmath") for k, e in fn.hessian.items()}
            for _ in range(SPATIAL_SAMPLES):
                point = [mpmath.mpf(rng.randint(-300, 300)) / 10**4, mpmath.mpf(rng.randint(-400, 400)) / 1000,
                         mpmath.mpf(rng.randint(-1000, 1000)) / 10**4, mpmath.mpf(rng.randint(-400, 400)) / 1000,
                         mpmath.mpf(rng.randint(-1000, 1000)) / 10**4, mpmath.mpf(rng.randint(-300, 300)) / 1000,
                         mpmath.mpf(rng.randint(-1000, 1000)) / 10**4]

                def central(f, i, point=point):
                    return sum(wk * f(*[p + (k - 4) * h if m == i else p for m, p in enumerate(point)])
                               for k, wk in enumerate(weights) if wk) / h

                for i in range(len(fields)):
                    want = grad[i](*point)
                    worst = max(worst, float(abs(central(value, i) - want) / (1 + abs(want))))
                    for j in range(len(fields)):
                        key = (min(i, j), max(i, j))
                        want = hess[key](*point) if key in hess else mpmath.mpf(0)
                        worst = max(worst, float(abs(central(grad[i], j) - want) / (1 + abs(want))))
    ok = worst < 1e-12
    return CheckResult("partials", f"{method} (3-D)", (), ok,
                       f"{SPATIAL_SAMPLES} points per function, gradients and Hessians in the 7 local values against "
                       f"8th-order central differences: max rel diff {worst:.1e}")


def compare_von_karman_3d():
    """The 3-D exact strains to von Karman order are the other methods' (generator/symbolic/blade.py): lambda - 1
    to second order is a + (b^2 + d^2)/2, the curvatures to first order are (u2,xx, u3,xx); and kappa_lag^2 +
    kappa_flap^2 is |t'|^2 of the unit tangent t = (sqrt(1 - b^2 - d^2), b, d), exactly."""
    d, e = FIELDS_3D[3:5]
    lag, flap = exact_curvatures_3d()
    eps = sp.simplify(von_karman_order(exact_axial_strain_3d(), 2) - (a + (b**2 + d**2) / 2))
    curv = [sp.simplify(von_karman_order(lag, 1) - c), sp.simplify(von_karman_order(flap, 1) - e)]
    t1 = sp.sqrt(1 - b**2 - d**2)
    tangent_rate = c**2 + e**2 + (b * c + d * e) ** 2 / t1**2  # |t'|^2: t1' = -(b c + d e) / t1
    norm = sp.simplify(lag**2 + flap**2 - tangent_rate)
    ok = eps == 0 and curv == [0, 0] and norm == 0
    detail = ("lambda - 1 = a + (b^2 + d^2)/2 + O(3), (kappa_lag, kappa_flap) = (c, e) + O(3), "
              "kappa_lag^2 + kappa_flap^2 = |t'|^2, symbolically" if ok else f"differences: {eps}, {curv}, {norm}")
    return CheckResult("von-Karman", "exact (3-D)", (), ok, detail)
