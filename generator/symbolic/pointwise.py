"""The strain energy of each method as pointwise functions of the local field values (the quadrature form).

At a point x of the beam the deformation enters the strain energy through three local values,

    a = u1,x,   b = u2,x,   c = u2,xx      (for HDV, a is the stretch rate s,x)

so every method's V is built from pointwise functions of (a, b, c), with the section data as weights:

* **projected strains** (the mixed methods, Eqs. 13-14 and 23-24): a strain s(a, b, c) with a weight W(x) (EA or
  EI) and a basis psi: its Galerkin projection e_k = int W psi_k s dx, the strain coordinates p = G e with
  G = (int W psi psi)^-1 (Eqs. 40-41), and V = 1/2 e^T G e (Eq. 16 at the constrained state);
* **densities**: V = int sum_m W_m(x) F_m(a, b, c) dx.

SymPy differentiates each function twice in (a, b, c) here: the first partials give the generalised forces
(through the modal expansions a = sum phi1i' q1i, ...), the second the analytic Jacobian. Nothing here is a
hand-written derivative.

The methods (docs/physics.md §2 and §10):

* ``mixed``: s1 = a + b^2/2 (Eq. 17) on psi1 with EA, s2 = c (Eq. 18) on psi2 with EI;
* ``exact``: s1 = lambda - 1, the exact axial strain of the neutral axis, lambda = sqrt((1 + a)^2 + b^2), written
  as (2a + a^2 + b^2)/(lambda + 1), which does not cancel; and the bending density EI kappa^2 / 2 with the
  curvature of the tangent angle in the axially stiff limit, sin(theta) = b, kappa = c / sqrt(1 - b^2);
* ``nnc``: EA (a + b^2/2)^2 / 2 + EI c^2 / 2 (Eqs. 8-10);
* ``cl`` and ``hdv``: EA a^2 / 2 + EI c^2 / 2.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

a, b, c = sp.symbols("a b c", real=True)
FIELDS: tuple[sp.Symbol, ...] = (a, b, c)
#: the 3-D beam's local values (:func:`spatial_model`): the planar three, then d = u3,x, e = u3,xx (flap),
#: f = phi and r = phi,x (twist)
d, e, f, r = sp.symbols("d e f r", real=True)
FIELDS_3D: tuple[sp.Symbol, ...] = (a, b, c, d, e, f, r)


@dataclass(frozen=True)
class PointwiseFunction:
    """A function of the local values ``fields`` ((a, b, c), or the 3-D beam's :data:`FIELDS_3D`) with its
    gradient and Hessian (upper triangle, (i, j) with i <= j), all SymPy."""

    expr: sp.Expr
    gradient: tuple[sp.Expr, ...]
    hessian: dict[tuple[int, int], sp.Expr]
    fields: tuple[sp.Symbol, ...] = FIELDS

    @staticmethod
    def of(expr: sp.Expr, fields: tuple[sp.Symbol, ...] = FIELDS) -> "PointwiseFunction":
        grad = tuple(sp.diff(expr, v) for v in fields)
        hess = {(i, j): sp.diff(grad[i], fields[j]) for i in range(len(fields)) for j in range(i, len(fields))}
        return PointwiseFunction(expr, grad, {k: h for k, h in hess.items() if h != 0}, fields)

    @property
    def uses(self) -> set[str]:
        """The local values the function depends on."""
        return {v.name for v in self.expr.free_symbols & set(self.fields)}


@dataclass(frozen=True)
class ProjectedStrain:
    """A strain projected on a basis by the Galerkin step of Eqs. 23-24: e_k = int W psi_k s dx, p = G e."""

    name: str  # e1 or e2, as the strain projections of Eqs. 25-26
    basis: str  # the strain basis field: psi1 or psi2
    weight: str  # EA or EI
    strain: PointwiseFunction


@dataclass(frozen=True)
class Density:
    """A strain-energy density term W(x) F(a, b, c)."""

    weight: str
    function: PointwiseFunction


@dataclass(frozen=True)
class PointwiseModel:
    """The strain energy of a method as pointwise functions (the module's docstring)."""

    method: str
    projected: tuple[ProjectedStrain, ...] = ()
    densities: tuple[Density, ...] = ()
    #: the slope limit |b| < 1 of a model that describes the beam by u2(x) (exact geometry): None if none
    slope_limit: float | None = None
    notes: dict = field(default_factory=dict)
    #: the local values its functions take: (a, b, c), or the 3-D beam's :data:`FIELDS_3D`
    fields: tuple[sp.Symbol, ...] = FIELDS

    @property
    def spatial(self) -> bool:
        return self.fields == FIELDS_3D

    @property
    def uses(self) -> set[str]:
        out: set[str] = set()
        for p in self.projected:
            out |= p.strain.uses
        for d in self.densities:
            out |= d.function.uses
        return out

    @property
    def polynomial(self) -> bool:
        """Whether every function is a polynomial in (a, b, c) (the paper's four methods)."""
        funcs = [p.strain.expr for p in self.projected] + [d.function.expr for d in self.densities]
        return all(sp.Poly(e, *self.fields).is_polynomial if e.is_polynomial(*self.fields) else False for e in funcs)


def exact_axial_strain(a_: sp.Expr = a, b_: sp.Expr = b) -> sp.Expr:
    """lambda - 1 with lambda = sqrt((1 + a)^2 + b^2), as (2a + a^2 + b^2)/(lambda + 1): the same number without
    the cancellation of lambda - 1 (its rounding, times EA, would be a force noise that stalls Newton)."""
    lam = sp.sqrt((1 + a_) ** 2 + b_**2)
    return (2 * a_ + a_**2 + b_**2) / (lam + 1)


def exact_curvature(b_: sp.Expr = b, c_: sp.Expr = c) -> sp.Expr:
    """The rate of the tangent angle in the axially stiff limit: sin(theta) = u2,x, kappa = u2,xx / sqrt(1 - u2,x^2).
    What the limit drops: terms of relative order of the axial strain (about 1e-5 in the paper's scenes), which a
    stretch lambda would bring into sin(theta) = u2,x / lambda (docs/physics.md §10)."""
    return c_ / sp.sqrt(1 - b_**2)


#: the largest |u2,x| the exact model runs at: beyond it the curvature's 1/sqrt(1 - b^2) blows up, and a beam
#: described by u2(x) is near its slope limit |u2,x| = 1 (docs/physics.md §10)
SLOPE_LIMIT = 0.98


@lru_cache(maxsize=None)
def pointwise_model(method: str) -> PointwiseModel:
    """The strain energy of ``method`` as pointwise functions of (a, b, c)."""
    half = sp.Rational(1, 2)
    if method == "mixed":
        return PointwiseModel(method, projected=(
            ProjectedStrain("e1", "psi1", "EA", PointwiseFunction.of(a + half * b**2)),  # Eq. 17
            ProjectedStrain("e2", "psi2", "EI", PointwiseFunction.of(c)),  # Eq. 18
        ))
    if method == "exact":
        return PointwiseModel(
            method,
            projected=(ProjectedStrain("e1", "psi1", "EA", PointwiseFunction.of(exact_axial_strain())),),
            densities=(Density("EI", PointwiseFunction.of(half * exact_curvature() ** 2)),),
            slope_limit=SLOPE_LIMIT,
        )
    if method == "nnc":
        return PointwiseModel(method, densities=(
            Density("EA", PointwiseFunction.of(half * (a + half * b**2) ** 2)),  # Eqs. 8-9
            Density("EI", PointwiseFunction.of(half * c**2)),  # Eq. 10
        ))
    if method in ("cl", "hdv"):
        return PointwiseModel(method, densities=(
            Density("EA", PointwiseFunction.of(half * a**2)),
            Density("EI", PointwiseFunction.of(half * c**2)),
        ))
    raise ValueError(f"unknown method {method!r}")


def exact_axial_strain_3d(a_: sp.Expr = a, b_: sp.Expr = b, d_: sp.Expr = d) -> sp.Expr:
    """lambda - 1 with lambda = |r'| = sqrt((1 + a)^2 + b^2 + d^2) (both slopes, b = u2,x, d = u3,x), written as
    (2a + a^2 + b^2 + d^2)/(lambda + 1) for the reason of :func:`exact_axial_strain`."""
    lam = sp.sqrt((1 + a_) ** 2 + b_**2 + d_**2)
    return (2 * a_ + a_**2 + b_**2 + d_**2) / (lam + 1)


def exact_curvatures_3d(b_: sp.Expr = b, c_: sp.Expr = c, d_: sp.Expr = d, e_: sp.Expr = e) -> tuple[sp.Expr, sp.Expr]:
    """(kappa_lag, kappa_flap): the curvature vector t x t' of the axially stiff limit's unit tangent
    t = (sqrt(1 - b^2 - d^2), b, d) (frame B), resolved on the untwisted section axes of Hodges and Dowell's
    rotation sequence (lag zeta about b3, then flap beta, sin(beta) = d, cos(beta) sin(zeta) = b):
    kappa_lag = zeta' cos(beta) = (c (1 - d^2) + b d e) / (sqrt(1 - d^2) sqrt(1 - b^2 - d^2)) and
    kappa_flap = beta' = e / sqrt(1 - d^2). kappa_lag^2 + kappa_flap^2 = |t'|^2 whatever the axes; at d = e = 0
    kappa_lag is the planar c / sqrt(1 - b^2) (docs/physics.md §11)."""
    cos_beta = sp.sqrt(1 - d_**2)
    lag = (c_ * (1 - d_**2) + b_ * d_ * e_) / (cos_beta * sp.sqrt(1 - b_**2 - d_**2))
    return lag, e_ / cos_beta


def spatial_model(method: str) -> PointwiseModel:
    """The 3-D beam's strain energy as pointwise functions of :data:`FIELDS_3D` (the exact method only).

    * the stretch lambda - 1 (:func:`exact_axial_strain_3d`) projected on psi1 with EA, as in the plane;
    * bending 1/2 k^T K(psi) k with k = (kappa_lag, kappa_flap) of :func:`exact_curvatures_3d` and K to first
      order in the elastic twist f = phi, K(psi0) + f dK/dpsi (the Hodges-Dowell coupling of
      generator/symbolic/blade.py, dEI22/dpsi = -2 EI23, dEI33/dpsi = 2 EI23, dEI23/dpsi = EI22 - EI33),
      written per weight;
    * torsion 1/2 GJ (r + c d)^2 to third order, r = phi,x: the moderate-rotation twist rate of the other
      methods (blade.direct_strain_energy), whose exact counterpart is r + d kappa_lag / sqrt(1 - d^2).
    """
    if method != "exact":
        raise ValueError(f"the 3-D beam's pointwise form exists for the exact method only, not {method!r}")
    half = sp.Rational(1, 2)
    lag, flap = exact_curvatures_3d()

    def of(expr):
        return PointwiseFunction.of(expr, FIELDS_3D)

    return PointwiseModel(
        method,
        projected=(ProjectedStrain("e1", "psi1", "EA", of(exact_axial_strain_3d())),),
        densities=(Density("EI22", of(half * lag**2 + f * lag * flap)),
                   Density("EI33", of(half * flap**2 - f * lag * flap)),
                   Density("EI23", of(lag * flap + f * (flap**2 - lag**2))),
                   Density("GJ", of(half * r**2 + r * c * d))),
        slope_limit=SLOPE_LIMIT,
        fields=FIELDS_3D,
    )


def von_karman_order(expr: sp.Expr, order: int) -> sp.Expr:
    """``expr`` expanded in the size of the deformation to ``order`` (every local value scaled by one small t)."""
    t = sp.Symbol("t", positive=True)
    scaled = expr.xreplace({v: t * v for v in FIELDS_3D})
    return sp.expand(sp.series(scaled, t, 0, order + 1).removeO().subs(t, 1))
