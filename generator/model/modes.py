"""Mode families on [0, L]: the shape functions phi1 (axial), phi2 (bending) of Eqs. 11-12 and the strain
bases psi1, psi2 of Eqs. 13-14 (numpy + scipy.optimize only).

Every family is called as ``fam(i, x, deriv)`` with a 1-based index ``i``, vectorised over ``x``, and returns
the ``deriv``-th x-derivative (any ``deriv >= 0``). For a strain basis ``deriv`` differentiates psi itself.

Family names:

* bending (phi2): ``clamped-free`` (cantilever modes, in a numerically stable form), ``pinned-pinned``
  (sin(i pi x/L)), ``clamped-mass`` (the modes of a cantilever that carries a tip body: mass ratio
  mu = m_t/(rho L), rotary inertia ratio j = J_t/(rho L^3), in the same stable form);
* axial (phi1): ``fixed-free-rod`` (sin((2i-1) pi x/(2L))), ``fixed-fixed-rod`` (sin(i pi x/L)),
  ``fixed-mass-rod`` (sin(beta_i x) with beta L tan(beta L) = 1/mu: the rod with a tip mass, whose end strain
  carries the mass's axial force);
* axial strain (psi1): ``axial-derivative:<rod>`` (psi_k = phi1_k'), ``constant+axial-derivative:<rod>``
  (psi_1 = 1, psi_k = phi1_{k-1}'; it can hold a uniform membrane strain, docs/physics.md §4);
* bending strain (psi2): ``bending-curvature:<bending>`` (psi_k = phi2_k'');
* either strain: ``legendre`` (shifted Legendre P_{k-1}(2x/L - 1)), ``monomial`` ((x/L)^{k-1}, ill
  conditioned at high degree on purpose, for stress tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.polynomial import legendre as _leg

from ..errors import InputError

BENDING_FAMILIES: tuple[str, ...] = ("clamped-free", "pinned-pinned", "clamped-mass")
ROD_FAMILIES: tuple[str, ...] = ("fixed-free-rod", "fixed-fixed-rod", "fixed-mass-rod")
POLYNOMIAL_BASES: tuple[str, ...] = ("legendre", "monomial")
STRAIN1_BASES: tuple[str, ...] = tuple(
    f"{prefix}:{rod}" for prefix in ("axial-derivative", "constant+axial-derivative") for rod in ROD_FAMILIES
) + POLYNOMIAL_BASES
STRAIN2_BASES: tuple[str, ...] = tuple(f"bending-curvature:{b}" for b in BENDING_FAMILIES) + POLYNOMIAL_BASES
KNOWN_FAMILIES: tuple[str, ...] = BENDING_FAMILIES + ROD_FAMILIES + tuple(
    dict.fromkeys(STRAIN1_BASES + STRAIN2_BASES)
)

_SUPPORTS = {
    # supports kind: (bending family, axial family, (psi1 basis, psi2 basis))
    "cantilever": ("clamped-free", "fixed-free-rod", ("axial-derivative:fixed-free-rod", "bending-curvature:clamped-free")),
    "simply-supported": (
        "pinned-pinned",
        "fixed-fixed-rod",
        ("constant+axial-derivative:fixed-fixed-rod", "bending-curvature:pinned-pinned"),
    ),
}
SUPPORT_KINDS: tuple[str, ...] = tuple(_SUPPORTS)


@runtime_checkable
class ModeFamily(Protocol):
    """A family of functions on [0, L] indexed from 1."""

    name: str
    L: float

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray: ...

    def wavenumber(self, i: int) -> float:
        """Highest spatial wavenumber (rad/m) of member ``i``; used to size quadrature rules."""
        ...


# ----------------------------------------------------------------------------------------------- helpers
def _index(i: int) -> int:
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or i < 1:
        raise InputError(f"mode index must be an integer >= 1, got {i!r:.40}")
    return int(i)


def _order(deriv: int) -> int:
    if isinstance(deriv, bool) or not isinstance(deriv, (int, np.integer)) or deriv < 0:
        raise ValueError(f"deriv must be an integer >= 0, got {deriv!r}")
    return int(deriv)


def _elementwise(fn, z: np.ndarray) -> np.ndarray:
    """``fn`` (a ``math`` function) applied to every entry of ``z``.

    Not numpy's ufuncs: numpy picks its exp, sin and cos by the CPU (its AVX-512 builds differ from libm in
    the last bit), and the modal integrals are printed into the committed kernels, which must come out byte
    for byte the same on every machine. The C library's functions do not depend on numpy's CPU dispatch.
    """
    z = np.asarray(z, dtype=np.float64)
    return np.fromiter(map(fn, z.ravel().tolist()), dtype=np.float64, count=z.size).reshape(z.shape)


def _sin(z: np.ndarray) -> np.ndarray:
    return _elementwise(math.sin, z)


def _cos(z: np.ndarray) -> np.ndarray:
    return _elementwise(math.cos, z)


def _sin_deriv(k: int, z: np.ndarray) -> np.ndarray:
    """k-th derivative of sin evaluated at z, without adding k*pi/2 to the phase."""
    return (_sin, _cos, lambda v: -_sin(v), lambda v: -_cos(v))[k % 4](z)


def _cos_deriv(k: int, z: np.ndarray) -> np.ndarray:
    """k-th derivative of cos evaluated at z."""
    return (_cos, lambda v: -_sin(v), lambda v: -_cos(v), _sin)[k % 4](z)


def _as_x(x: np.ndarray) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


# ------------------------------------------------------------------------------------- clamped-free modes
def _sech(z: float) -> float:
    e = math.exp(-abs(z))
    return 2.0 * e / (1.0 + e * e)


def clamped_free_beta(i: int) -> float:
    """beta_i * L (dimensionless) of the i-th clamped-free mode: the i-th positive root of 1 + cos z cosh z = 0.

    Solved as cos z + 1/cosh z = 0 (no overflow) by brentq in [(2i-1) pi/2 - pi/4, (2i-1) pi/2 + pi/4],
    to full double precision. Values: 1.8751040687, 4.6940911330, 7.8547574382, ...
    """
    return _clamped_free_root(_index(i))


@lru_cache(maxsize=None)
def _clamped_free_root(i: int) -> float:
    from scipy.optimize import brentq  # imported here: keeps scipy off the import path of a ready run

    centre = (2 * i - 1) * math.pi / 2.0
    return float(
        brentq(
            lambda z: math.cos(z) + _sech(z),
            centre - math.pi / 4.0,
            centre + math.pi / 4.0,
            xtol=1e-300,
            rtol=4.0 * np.finfo(float).eps,
            maxiter=200,
        )
    )


@lru_cache(maxsize=None)
def _clamped_free_coefficients(i: int) -> tuple[float, float, float, float]:
    """(lambda, sigma, a, c) with phi = a e^{-z} + c e^{z - lambda} - cos z + sigma sin z, z = beta x.

    sigma = (cosh l + cos l)/(sinh l + sin l) and the coefficient of e^{z} are rewritten in e^{-l} only,
    so no term of the sum exceeds O(1) and nothing cancels catastrophically.
    """
    lam = _clamped_free_root(i)
    e = math.exp(-lam)
    s, c = math.sin(lam), math.cos(lam)
    denom = 1.0 - e * e + 2.0 * s * e  # 2 e^{-l} (sinh l + sin l)
    sigma = (1.0 + e * e + 2.0 * c * e) / denom
    a = 0.5 * (1.0 + sigma)
    growth = (s - c - e) / denom  # (1 - sigma)/2 * e^{l}
    return lam, sigma, a, growth


def _sine_mode(w: float, x, k: int) -> np.ndarray:
    """d^k/dx^k sin(w x)."""
    return w**k * _sin_deriv(k, w * _as_x(x))


def _stable_mode(coefficients: tuple[float, float, float, float], L: float, x, k: int) -> np.ndarray:
    """d^k/dx^k of a clamped beam mode a e^{-z} + c e^{z - lambda} - cos z + sigma sin z, z = beta x, from its
    (lambda, sigma, a, c): no term exceeds O(1), so nothing cancels catastrophically (docs/physics.md §6)."""
    lam, sigma, a, growth = coefficients
    beta = lam / L
    z = beta * _as_x(x)
    sign = -1.0 if k % 2 else 1.0
    decay, rise = _elementwise(math.exp, -z), _elementwise(math.exp, z - lam)
    value = sign * a * decay + growth * rise - _cos_deriv(k, z) + sigma * _sin_deriv(k, z)
    return beta**k * value


@dataclass(frozen=True)
class ClampedFree:
    """Cantilever bending modes phi = cosh bx - cos bx - sigma (sinh bx - sin bx), int_0^L phi^2 dx = L.

    Evaluated in the stable form a e^{-z} + c e^{z-bL} - cos z + sigma sin z (docs/physics.md §6).
    """

    L: float
    name: str = "clamped-free"

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        return _stable_mode(_clamped_free_coefficients(_index(i)), self.L, x, _order(deriv))

    def wavenumber(self, i: int) -> float:
        return clamped_free_beta(i) / self.L


# ------------------------------------------------------------------------------ modes with a tip body
def _tip_frequency_function(z: float, mu: float, j: float) -> float:
    """The frequency function of a cantilever carrying a tip body, divided by cosh z (bounded):
    1 + cos z cosh z + z mu (cos z sinh z - sin z cosh z) - z^3 j (sin z cosh z + cos z sinh z)
    + z^4 mu j (1 - cos z cosh z) = 0, from the tip conditions at x = L (z = beta L): the moment
    phi_zz = z^3 j phi_z and the shear phi_zzz = -z mu phi."""
    c, s, sech, th = math.cos(z), math.sin(z), _sech(z), math.tanh(z)
    return sech + c + z * mu * (c * th - s) - z**3 * j * (s + c * th) + z**4 * mu * j * (sech - c)


@lru_cache(maxsize=None)
def _sign_change_roots(kind: str, mu: float, j: float, count: int) -> tuple[float, ...]:
    """The lowest ``count`` positive roots of a tip-body frequency function: a scan in steps of pi/64 for sign
    changes (the roots are about pi apart), each refined by brentq to full precision."""
    from scipy.optimize import brentq  # imported here: keeps scipy off the import path of a ready run

    if kind == "bending":
        fn = lambda z: _tip_frequency_function(z, mu, j)  # noqa: E731
    else:  # the rod: z tan z = 1/mu, written mu z sin z - cos z (bounded)
        fn = lambda z: mu * z * math.sin(z) - math.cos(z)  # noqa: E731
    roots, step, a = [], math.pi / 64.0, 1e-9
    fa = fn(a)
    while len(roots) < count:
        if a > (count + 2) * math.pi:  # a root every pi or so: none left means the ratios broke the function
            raise InputError(f"tip: the mode family's frequency function has no {count} roots (mass ratio {mu:g}, "
                             f"rotary inertia ratio {j:g})")
        b = a + step
        fb = fn(b)
        if fa == 0.0 or fa * fb < 0.0:
            roots.append(float(brentq(fn, a, b, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=200)))
        a, fa = b, fb
    return tuple(roots)


#: Roots found by one scan of a tip-body frequency function: every mode count a scene allows, and a strain basis's
#: one more
TIP_ROOTS = 41


def _tip_root(kind: str, mu: float, j: float, i: int) -> float:
    """The i-th root of a tip-body frequency function, from one cached scan of the first TIP_ROOTS (or i)."""
    return _sign_change_roots(kind, mu, j, max(i, TIP_ROOTS))[i - 1]


@lru_cache(maxsize=None)
def _clamped_mass_coefficients(i: int, mu: float, j: float) -> tuple[float, float, float, float]:
    """(lambda, sigma, a, c) of phi = a e^{-z} + c e^{z - lambda} - cos z + sigma sin z for the cantilever with a
    tip body: phi = (cosh - cos) - sigma (sinh - sin) with sigma from the moment condition at z = lambda,
    rewritten in e^{-lambda} only (as :func:`_clamped_free_coefficients`)."""
    lam = _tip_root("bending", mu, j, i)
    e = math.exp(-lam)
    s, c = math.sin(lam), math.cos(lam)
    k = lam**3 * j
    denom = (1.0 - e * e + 2.0 * s * e) - k * (1.0 + e * e - 2.0 * c * e)  # 2 e^{-l} (S'' - k S')
    sigma = ((1.0 + e * e + 2.0 * c * e) - k * (1.0 - e * e + 2.0 * s * e)) / denom
    growth = ((s - c - e) - k * (e - c - s)) / denom  # (1 - sigma)/2 * e^{l}
    return lam, sigma, 0.5 * (1.0 + sigma), growth


@dataclass(frozen=True)
class ClampedMass:
    """Bending modes of a cantilever carrying a tip body (mass ratio ``mu``, rotary inertia ratio ``j``):
    phi = cosh bx - cos bx - sigma (sinh bx - sin bx), evaluated in :class:`ClampedFree`'s stable form. With
    mu = j = 0 they are the clamped-free modes."""

    L: float
    mu: float = 0.0
    j: float = 0.0
    name: str = "clamped-mass"

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        return _stable_mode(_clamped_mass_coefficients(_index(i), self.mu, self.j), self.L, x, _order(deriv))

    def wavenumber(self, i: int) -> float:
        return _clamped_mass_coefficients(_index(i), self.mu, self.j)[0] / self.L


@dataclass(frozen=True)
class FixedMassRod:
    """Axial modes of a rod fixed at 0 with a tip mass at L: sin(beta_i x), beta L tan(beta L) = 1/mu
    (mu = m_t/(rho L)). Unlike the fixed-free rod's, their slope at L is not zero, so psi1 = phi1' can carry
    the axial force N(L) of the tip mass. mu = 0 gives the fixed-free rod."""

    L: float
    mu: float = 0.0
    name: str = "fixed-mass-rod"

    def wavenumber(self, i: int) -> float:
        i = _index(i)
        if self.mu == 0.0:
            return (i - 0.5) * math.pi / self.L
        return _tip_root("rod", self.mu, 0.0, i) / self.L

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        return _sine_mode(self.wavenumber(i), x, _order(deriv))


# ----------------------------------------------------------------------------------------- sine families
@dataclass(frozen=True)
class Sine:
    """sin(w_i x) with w_i = (i - offset) pi / L: pinned-pinned and fixed-fixed-rod (offset 0),
    fixed-free-rod (offset 1/2, i.e. w_i = (2i-1) pi / (2L))."""

    L: float
    name: str
    offset: float = 0.0

    def wavenumber(self, i: int) -> float:
        return (_index(i) - self.offset) * math.pi / self.L

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        return _sine_mode(self.wavenumber(i), x, _order(deriv))


# ------------------------------------------------------------------------------------------ strain bases
@dataclass(frozen=True)
class AxialDerivative:
    """psi_k = d/dx phi1_k (Eq. 13 with the paper's choice); with ``constant`` psi_1 = 1, psi_k = phi1_{k-1}'."""

    rod: ModeFamily
    constant: bool
    name: str
    L: float = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "L", self.rod.L)

    def _rod_index(self, k: int) -> int | None:
        k = _index(k)
        if not self.constant:
            return k
        return None if k == 1 else k - 1

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        m, j = _order(deriv), self._rod_index(i)
        if j is None:
            x = _as_x(x)
            return np.full(x.shape, 1.0 if m == 0 else 0.0)
        return self.rod(j, x, m + 1)

    def wavenumber(self, i: int) -> float:
        j = self._rod_index(i)
        return 0.0 if j is None else self.rod.wavenumber(j)


@dataclass(frozen=True)
class BendingCurvature:
    """psi_k = d2/dx2 phi2_k (Eq. 14 with the paper's choice)."""

    bending: ModeFamily
    name: str
    L: float = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "L", self.bending.L)

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        return self.bending(i, x, _order(deriv) + 2)

    def wavenumber(self, i: int) -> float:
        return self.bending.wavenumber(i)


@dataclass(frozen=True)
class Legendre:
    """psi_k = P_{k-1}(2x/L - 1), shifted Legendre polynomials (orthogonal: int psi_k^2 = L/(2k-1))."""

    L: float
    name: str = "legendre"

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        n, m = _index(i) - 1, _order(deriv)
        poly = _leg.Legendre.basis(n, domain=[0.0, self.L])
        return np.asarray(poly.deriv(m)(_as_x(x)) if m else poly(_as_x(x)), dtype=np.float64)

    def wavenumber(self, i: int) -> float:
        """A degree-d polynomial is resolved like a sine with d half-waves: d pi / L."""
        return (_index(i) - 1) * math.pi / self.L


@dataclass(frozen=True)
class Monomial:
    """psi_k = (x/L)^{k-1}; deliberately ill conditioned at high degree."""

    L: float
    name: str = "monomial"

    def __call__(self, i: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        n, m = _index(i) - 1, _order(deriv)
        x = _as_x(x)
        if m > n:
            return np.zeros(x.shape)
        return math.perm(n, m) / self.L**m * _elementwise(lambda v: v ** (n - m), x / self.L)

    def wavenumber(self, i: int) -> float:
        """Same sizing rule as :class:`Legendre`: (k-1) pi / L."""
        return (_index(i) - 1) * math.pi / self.L


# ---------------------------------------------------------------------------------------------- lookup
def _known() -> str:
    return ", ".join(KNOWN_FAMILIES)


def family(name: str, L: float, tip: tuple[float, float] = (0.0, 0.0)) -> ModeFamily:
    """The mode family or strain basis called ``name`` on [0, L]; InputError (one line) if unknown. ``tip`` is
    the tip body's (mu, j) = (m_t/(rho L), J_t/(rho L^3)), which the tip families use."""
    if isinstance(L, bool) or not isinstance(L, (int, float)) or not math.isfinite(L) or L <= 0:
        raise InputError(f"beam length L must be a finite positive number, got {L!r:.40}")
    L = float(L)
    if not isinstance(name, str) or name not in KNOWN_FAMILIES:
        raise InputError(f"unknown mode family {str(name)!r:.60} (known: {_known()})")
    if name == "clamped-free":
        return ClampedFree(L)
    if name in ("pinned-pinned", "fixed-fixed-rod"):
        return Sine(L, name)
    if name == "fixed-free-rod":
        return Sine(L, name, offset=0.5)
    if name == "clamped-mass":
        return ClampedMass(L, float(tip[0]), float(tip[1]))
    if name == "fixed-mass-rod":
        return FixedMassRod(L, float(tip[0]))
    if name == "legendre":
        return Legendre(L)
    if name == "monomial":
        return Monomial(L)
    prefix, inner = name.split(":", 1)
    if prefix == "bending-curvature":
        return BendingCurvature(family(inner, L, tip), name)
    return AxialDerivative(family(inner, L, tip), prefix.startswith("constant+"), name)


def check_strain_basis(name: object, which: int, label: str | None = None) -> str:
    """Return ``name`` if it is a known basis for psi1 (``which=1``) or psi2 (``which=2``), else InputError."""
    label = label or f"strain_basis{which}"
    allowed = STRAIN1_BASES if which == 1 else STRAIN2_BASES
    if not isinstance(name, str):
        raise InputError(f"{label} must be a string naming a strain basis, got {name!r:.60}")
    if name not in allowed:
        what = "unknown strain basis" if name not in KNOWN_FAMILIES else f"not a psi{which} strain basis:"
        raise InputError(f"{label}: {what} {name!r:.60} (known: {', '.join(allowed)})")
    return name


def _supports(supports: str) -> tuple[str, str, tuple[str, str]]:
    try:
        return _SUPPORTS[supports]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown supports kind {str(supports)!r:.60} (known: {', '.join(SUPPORT_KINDS)})"
        ) from None


def bending_family_for(supports: str, tip: tuple[float, float] = (0.0, 0.0)) -> str:
    """Bending modes phi2 of the supports kind: clamped-free (cantilever) or pinned-pinned (simply-supported);
    clamped-mass for a cantilever whose free end carries a tip body (``tip`` = (mu, j) not zero)."""
    name = _supports(supports)[0]
    return "clamped-mass" if name == "clamped-free" and any(tip) else name


def axial_family_for(supports: str, tip: tuple[float, float] = (0.0, 0.0)) -> str:
    """Axial modes phi1 of the supports kind: fixed-free-rod (cantilever) or fixed-fixed-rod (simply-supported);
    fixed-mass-rod for a cantilever whose free end carries a tip mass."""
    name = _supports(supports)[1]
    return "fixed-mass-rod" if name == "fixed-free-rod" and tip[0] else name


def default_strain_bases(supports: str, tip: tuple[float, float] = (0.0, 0.0), axial: str | None = None,
                         bending: str | None = None) -> tuple[str, str]:
    """(psi1, psi2) defaults: the derivative of the axial modes and the curvature of the bending modes, of the
    families a scene names or else those of its boundary conditions. The simply-supported psi1 includes the
    constant (docs/physics.md §4)."""
    psi1, psi2 = _supports(supports)[2]
    rod, beam = _supports(supports)[1], _supports(supports)[0]
    psi1 = psi1.replace(rod, axial or axial_family_for(supports, tip))
    psi2 = psi2.replace(beam, bending or bending_family_for(supports, tip))
    return psi1, psi2


def table(fam: ModeFamily, count: int, x: np.ndarray, deriv: int = 0) -> np.ndarray:
    """Members 1..count of ``fam`` at ``x``: array of shape (count, *x.shape)."""
    x = _as_x(x)
    return np.stack([fam(i, x, deriv) for i in range(1, count + 1)]) if count else np.zeros((0, *x.shape))
