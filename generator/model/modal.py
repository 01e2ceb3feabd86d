"""Numerical values of the modal integrals (Eqs. 29-34, 40-41 and those of NNC and HDV), numpy only.

Integrals are identified by the keys of :mod:`generator.integrals` (plain tuples, so this module needs no
SymPy). They are computed by composite Gauss-Legendre quadrature: the panel count is set from the sum of the
wavenumbers of the factors, so that every panel holds less than ``PANEL_PHASE`` radians of the fastest
oscillation, where a 20-point rule is exact to rounding. :func:`quadrature_error` gives the shown accuracy
check: the largest change when every panel is halved.

HDV's H_jk(x) = int_0^x phi2j,xi phi2k,xi dxi enters only through int rho x^p H_jk dx; integration by parts
gives int_0^L (L^(p+1) - x^(p+1))/(p+1) phi2j,x phi2k,x dx, a plain integral again.
"""
from __future__ import annotations

import math
import re
import warnings
from functools import lru_cache
from itertools import pairwise

import numpy as np

from ..errors import BeamgenWarning, InputError
from .blade import WEIGHTS as BLADE_WEIGHTS
from .modes import ModeFamily, family

#: The order of the fields in a canonical integral key (symbolic/integrals.py makes the keys).
FIELD_ORDER = {"phi1": 0, "phi2": 1, "psi1": 2, "psi2": 3, "H2": 4, "phi3": 5, "phi4": 6, "psi3": 7, "H3": 8}


def factor_sort_key(factor: tuple) -> tuple:
    """Sort key of a shape factor ``(field, deriv, index)`` in a canonical integral key."""
    field, deriv, index = factor
    idx = index if isinstance(index, tuple) else (index,)
    return (FIELD_ORDER[field], deriv, idx)


GAUSS_POINTS = 20
PANEL_PHASE = 2.0  # radians of the fastest factor product per panel


def field_family_name(scene, field: str) -> str:
    """The mode family that a field symbol stands for in a scene."""
    return {
        "phi1": scene.axial_family,
        "phi2": scene.bending_family,
        "psi1": scene.strain_basis1,
        "psi2": scene.strain_basis2,
        "phi3": scene.bending_family,  # the 3-D beam: flap as lag,
        "psi3": scene.strain_basis2,
        "phi4": scene.twist_family,  # twist as a rod
    }[field]


_TRIG = re.compile(r"(.+?)(?:cb(\d+))?(?:sb(\d+))?")


def split_weight(weight: str) -> tuple[str, int, int]:
    """(base weight, a, b) of a weight times cos(beta)^a sin(beta)^b (generator/symbolic/blade.py writes them)."""
    m = _TRIG.fullmatch(weight)
    return m.group(1), int(m.group(2) or 0), int(m.group(3) or 0)


def precone_factor(scene, cos_power: int, sin_power: int) -> float:
    if not cos_power and not sin_power:
        return 1.0
    beta = math.radians(scene.blade.precone if scene.blade is not None else 0.0)
    return math.cos(beta) ** cos_power * math.sin(beta) ** sin_power


def weight_value(scene, weight: str) -> float:
    """The uniform beam's value of a weight: rho, EA, EI, or J (the distributed rotary inertia: none), or one of
    the 3-D beam's (generator/model/blade.py) at mid-span where it is uniform."""
    b = scene.beam
    if weight in BLADE_WEIGHTS:
        EI = np.array([b.E * b.I])
        if scene.blade is None:
            return {"EI22": b.E * b.I, "EI33": b.E * b.I}.get(weight, 0.0)
        return float(scene.blade.weight(weight, np.array([0.5]), EI)[0])
    return {"rho": b.rho, "EA": b.E * b.A, "EI": b.E * b.I, "J": 0.0}[weight]


class BladeProfile:
    """A 3-D weight along the beam (callable on xi = x/L), where it varies or the section sets EI."""

    def __init__(self, scene, weight: str):
        self.scene, self.weight = scene, weight
        L = scene.beam.L
        self.EI = scene.section.profile("EI", L) if scene.section is not None else None

    def __call__(self, xi):
        xi = np.asarray(xi, dtype=np.float64)
        b = self.scene.beam
        EI = self.EI(xi) if self.EI is not None else np.full(xi.shape, b.E * b.I)
        if self.scene.blade is None:
            return {"EI22": EI, "EI33": EI}.get(self.weight, np.zeros_like(xi))
        return self.scene.blade.weight(self.weight, xi, EI)


def weight_profile(scene, weight: str):
    """The section's profile of a weight (generator/model/section.py: a Piecewise polynomial in x/L), or None
    where the weight is the beam's uniform value."""
    if weight in BLADE_WEIGHTS:
        sectioned = scene.section is not None and scene.section.profile("EI", scene.beam.L) is not None
        if sectioned or (scene.blade is not None and scene.blade.varies()):
            return BladeProfile(scene, weight)
        return None
    if scene.section is None or weight not in ("rho", "EA", "EI"):
        return None
    return scene.section.profile(weight, scene.beam.L)


def point_weight(scene, weight: str) -> tuple[float, float] | None:
    """(amount, x) of a point weight: the tip body's mass in rho, its rotary inertia in J; None if none."""
    tip = scene.tip
    if tip is None:
        return None
    amount = {"rho": tip.mass, "J": tip.inertia}.get(weight, 0.0)
    return (float(amount), scene.tip_x) if amount else None


def scene_family(scene, field: str) -> ModeFamily:
    """The mode family of a field in a scene, with the tip body's ratios where the family uses them."""
    return family(field_family_name(scene, field), scene.beam.L, scene.tip_ratios)


@lru_cache(maxsize=8)
def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n-point Gauss-Legendre rule on [-1, 1], nodes and weights correctly rounded.

    Newton's method on the three-term recurrence in 40-digit arithmetic (mpmath, which comes with SymPy),
    rather than numpy's ``leggauss``, whose eigenvalue solver runs in the CPU's own BLAS kernels and whose
    end weights are off by some 300 ulp: the rule feeds the constants printed into the committed kernels,
    which must be the same bits on every machine.
    """
    import mpmath  # imported here: only generation computes a rule

    def legendre(t):  # (P_{n-1}(t), P_n(t)) by the three-term recurrence
        p0, p1 = mpmath.mpf(1), t
        for k in range(2, n + 1):
            p0, p1 = p1, ((2 * k - 1) * t * p1 - (k - 1) * p0) / k
        return p0, p1

    with mpmath.workdps(40):
        tol = mpmath.mpf(10) ** -36
        nodes, weights = [], []
        for i in range(n):
            t = mpmath.cos(mpmath.pi * (i + mpmath.mpf(0.75)) / (n + mpmath.mpf(0.5)))
            for _ in range(100):
                p0, p1 = legendre(t)
                step = p1 * (t * t - 1) / (n * (t * p1 - p0))  # P_n / P_n'
                t -= step
                if abs(step) < tol:
                    break
            p0, _ = legendre(t)
            nodes.append(float(-t))
            weights.append(float(2 * (1 - t * t) / (n * p0) ** 2))  # at a root, P_n' = n P_{n-1} / (1 - t^2)
    return np.array(nodes), np.array(weights)


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n-point Gauss-Legendre rule on [-1, 1] (nodes ascending), correctly rounded (see _gauss)."""
    t, w = _gauss(n)
    order = np.argsort(t)
    return t[order], w[order]


def composite_rule(a: float, b: float, panels: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the composite Gauss-Legendre rule on [a, b]."""
    t, w = _gauss(GAUSS_POINTS)
    edges = np.linspace(a, b, panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    nodes = (mid[:, None] + half[:, None] * t[None, :]).ravel()
    weights = (half[:, None] * w[None, :]).ravel()
    return nodes, weights


class ModalEvaluator:
    """Evaluates integral keys for one scene; mode values at the nodes are computed once and reused."""

    def __init__(self, scene, refine: int = 1):
        self.scene = scene
        self.L = scene.beam.L
        self.refine = refine
        self._families: dict[str, ModeFamily] = {}
        self._tables: dict[tuple, np.ndarray] = {}
        self._rules: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._profiles: dict[str, object] = {}
        self._section_degree = scene.section.degree(self.L) if scene.section is not None else 0
        if scene.blade is not None and scene.blade.varies():  # a pre-twist: smooth, not polynomial
            self._section_degree += 4

    def _profile(self, weight: str):
        """weight_profile, built once per weight (a table's pieces are made from its rows)."""
        if weight not in self._profiles:
            self._profiles[weight] = weight_profile(self.scene, weight)
        return self._profiles[weight]

    def _family(self, field: str) -> ModeFamily:
        if field not in self._families:
            self._families[field] = scene_family(self.scene, field)
        return self._families[field]

    def _wavenumber(self, factor) -> float:
        field, _, index = factor
        if field in ("H2", "H3"):
            slope = self._family("phi2" if field == "H2" else "phi3")
            return slope.wavenumber(index[0]) + slope.wavenumber(index[1])
        return self._family(field).wavenumber(index)

    def _panels(self, factors) -> int:
        k = sum(self._wavenumber(f) for f in factors) + (1.0 + self._section_degree) / self.L
        return self.refine * max(2, math.ceil(k * self.L / PANEL_PHASE))

    def _rule(self, panels: int):
        """The composite rule of ``panels`` panels; with a section, its breakpoints are panel edges (each
        piece gets panels in proportion to its length, at least one)."""
        if panels not in self._rules:
            section = self.scene.section
            breaks = section.breaks(self.L) if section is not None else (0.0, 1.0)
            parts = [composite_rule(a * self.L, b * self.L, max(1, math.ceil(panels * (b - a))))
                     for a, b in pairwise(breaks)]
            self._rules[panels] = (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))
        return self._rules[panels]

    def _values(self, panels: int, field: str, deriv: int, index) -> np.ndarray:
        key = (panels, field, deriv, index)
        if key not in self._tables:
            nodes, _ = self._rule(panels)
            self._tables[key] = self._family(field)(index, nodes, deriv)
        return self._tables[key]

    def integral(self, key) -> float:
        return self.integral_with_bound(key)[0]

    def integral_with_bound(self, key) -> tuple[float, float]:
        """(value, rounding bound): the bound is 64 eps * sum |w f|, the size of the quadrature sum's own
        rounding error. A computed value inside it is indistinguishable from zero."""
        weight, xpow, factors = key
        weight, cos_power, sin_power = split_weight(weight)
        trig = precone_factor(self.scene, cos_power, sin_power)
        scale = weight_value(self.scene, weight) * trig
        profile = self._profile(weight)
        factors = [tuple(f) for f in factors]
        h_factors = [f for f in factors if f[0] in ("H2", "H3")]
        if h_factors:
            if len(factors) != 1:
                raise ValueError(f"HDV integral with more than H_jk: {key}")
            j, k = h_factors[0][2]
            slope = "phi2" if h_factors[0][0] == "H2" else "phi3"
            factors = [(slope, 1, j), (slope, 1, k)]
            panels = self._panels(factors)
            nodes, w = self._rule(panels)
            p1 = xpow + 1
            if profile is None:
                kernel = (self.L**p1 - nodes**p1) / p1
            else:  # int_x^L rho(s) s^p ds, exactly from the section's pieces
                kernel = self.L**p1 * profile.moment_tail(xpow, nodes / self.L)
                scale, profile = trig, None
        else:
            panels = self._panels(factors)
            nodes, w = self._rule(panels)
            kernel = nodes**xpow if xpow else np.ones_like(nodes)
        integrand = w * kernel
        if profile is not None:  # a section: the weight's value at each node
            integrand = integrand * profile(nodes / self.L)
            scale = trig
        for field, deriv, index in factors:
            integrand = integrand * self._values(panels, field, deriv, tuple(index) if isinstance(index, list) else index)
        value, bound = scale * float(np.sum(integrand)), scale * 64 * np.finfo(float).eps * float(np.sum(np.abs(integrand)))
        point = point_weight(self.scene, weight)
        if point is not None:  # a tip body: amount * delta(x - x_t) in the weight
            amount, xt = point
            amount *= trig
            if h_factors:
                j, k = h_factors[0][2]
                term = xt**xpow * self.point(h_factors[0][0], 0, (j, k), xt)
            else:
                term = xt**xpow
                for field, deriv, index in factors:
                    term *= self.point(field, deriv, tuple(index) if isinstance(index, list) else index, xt)
            value += amount * term
            bound += 64 * np.finfo(float).eps * abs(amount * term)
        return value, bound

    def point(self, field: str, deriv: int, index, x0: float) -> float:
        """A shape function (or H_jk) at x0."""
        if field in ("H2", "H3"):
            j, k = index
            fam = self._family("phi2" if field == "H2" else "phi3")
            panels = self._panels([("phi2", 1, j), ("phi2", 1, k)])
            nodes, w = composite_rule(0.0, x0, panels)
            return float(np.sum(w * fam(j, nodes, 1) * fam(k, nodes, 1)))
        return float(self._family(field)(index, np.array([x0]), deriv)[0])


def evaluate_integrals(keys, scene, refine: int = 1) -> np.ndarray:
    ev = ModalEvaluator(scene, refine)
    return np.array([ev.integral(k) for k in keys])


def quadrature_error(keys, scene) -> float:
    """Largest change of any integral when every panel is halved (the accuracy check).

    Each change is measured relative to the largest integral of the same weight and factor count, so that
    integrals that vanish by orthogonality are judged on the scale of their non-vanishing siblings.
    """
    keys = list(keys)
    a = evaluate_integrals(keys, scene, refine=1)
    b = evaluate_integrals(keys, scene, refine=2)
    groups: dict[tuple, list[int]] = {}
    for i, (weight, xpow, factors) in enumerate(keys):
        groups.setdefault((weight, xpow, len(factors)), []).append(i)
    worst = 0.0
    for idx in groups.values():
        scale = max(np.max(np.abs(b[idx])), 1e-300)
        worst = max(worst, float(np.max(np.abs(a[idx] - b[idx]))) / scale)
    return worst


# ------------------------------------------------------------------------------------ Gram matrices
#: Gram matrices worse conditioned than this trigger a warning (the strain basis is nearly dependent).
CONDITION_WARNING = 1e10


#: The inverse Gram matrices of the strain bases by name: (basis field, Galerkin weight, label). GS, GB are the
#: paper's (Eqs. 40-41); the 3-D beam's lag and flap curvature bases GL, GF are weighted by the bending
#: stiffnesses EI22, EI33 (generator/symbolic/blade.py).
INVERSES: dict[str, tuple[str, str, str]] = {
    "GS": ("psi1", "EA", "K^S (Eq. 40)"), "GB": ("psi2", "EI", "K^B (Eq. 41)"),
    "GL": ("psi2", "EI22", "K^B of the lag curvature"), "GF": ("psi3", "EI33", "K^B of the flap curvature"),
}


def gram_key(field: str, i: int, j: int, weight: str | None = None) -> tuple:
    """The integral key of the Gram matrix entry K^S_ij (psi1, Eq. 40) or K^B_ij (psi2, Eq. 41), or of another
    ``weight``."""
    weight = weight or ("EA" if field == "psi1" else "EI")
    return (weight, 0, ((field, 0, i), (field, 0, j)))


_FIELDS = {"K^S": "modes.strain_basis1", "K^B": "modes.strain_basis2", "M": "modes.counts"}


def stable_inverse(K: np.ndarray, label: str, warn=True) -> tuple[np.ndarray, float]:
    """Inverse of a symmetric positive definite Gram matrix, with Jacobi scaling; returns (inverse, cond).

    A basis whose Gram matrix is not positive definite in floating point is bad input (InputError naming the
    scene field): the strain basis is numerically dependent at that count.
    """
    d = 1.0 / np.sqrt(np.diag(K))
    Ks = K * d[:, None] * d[None, :]
    w, V = np.linalg.eigh(Ks)
    if not w[0] > 0:
        field = _FIELDS.get(label.split()[0], "modes")
        raise InputError(f"{field}: {label} is not positive definite in floating point (smallest scaled "
                         f"eigenvalue {w[0]:.3g}): the basis is numerically dependent at this count")
    cond = float(w[-1] / w[0])
    if warn and cond > CONDITION_WARNING:
        warnings.warn(f"{label} has condition number {cond:.3g}; the strain basis is nearly dependent",
                      BeamgenWarning, stacklevel=2)
    inv = (V / w) @ V.T
    return inv * d[:, None] * d[None, :], cond
