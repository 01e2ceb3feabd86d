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


@dataclass(frozen=True)
class PointwiseFunction:
    """A function of (a, b, c) with its gradient and Hessian (upper triangle, (i, j) with i <= j), all SymPy."""

    expr: sp.Expr
    gradient: tuple[sp.Expr, sp.Expr, sp.Expr]
    hessian: dict[tuple[int, int], sp.Expr]

    @staticmethod
    def of(expr: sp.Expr) -> "PointwiseFunction":
        grad = tuple(sp.diff(expr, v) for v in FIELDS)
        hess = {(i, j): sp.diff(grad[i], FIELDS[j]) for i in range(3) for j in range(i, 3)}
        return PointwiseFunction(expr, grad, {k: e for k, e in hess.items() if e != 0})

    @property
    def uses(self) -> set[str]:
        """The local values the function depends on."""
        return {v.name for v in self.expr.free_symbols & set(FIELDS)}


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
        return all(sp.Poly(e, *FIELDS).is_polynomial if e.is_polynomial(*FIELDS) else False for e in funcs)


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


def von_karman_order(expr: sp.Expr, order: int) -> sp.Expr:
    """``expr`` expanded in the size of the deformation to ``order`` (a, b, c all scaled by one small t)."""
    t = sp.Symbol("t", positive=True)
    scaled = expr.xreplace({a: t * a, b: t * b, c: t * c})
    return sp.expand(sp.series(scaled, t, 0, order + 1).removeO().subs(t, 1))
