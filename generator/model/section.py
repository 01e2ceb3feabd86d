"""Non-uniform sections (scene table ``[section]``): rho(x), EA(x) and EI(x) along the beam, numpy only.

Each property is either left to the beam's uniform value, or given as the coefficients of a polynomial in
xi = x/L (``rho = [1.2, -0.6]`` is rho = 1.2 - 0.6 xi), or read from a table file of x (m), rho, EA, EI and
interpolated linearly between its rows. Why linear: the weak form never differentiates a section property (it
only weights the integrals), and a linear interpolant keeps positive data positive, with no overshoot between
rows. Either way a property is a :class:`Piecewise` polynomial in xi, whose breakpoints the modal quadrature
takes as panel edges (generator/model/modal.py), so every piece is smooth under its rule.

The modes stay the uniform beam's: they are a basis, not the eigenfunctions of the tapered beam, and the
frequencies converge with the mode count as in any Rayleigh-Ritz method (docs/scenes.md measures it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from itertools import pairwise

import numpy as np

from ..checks import MAX_MAGNITUDE, is_real, show
from ..errors import InputError

#: Polynomial sections hold at most this many coefficients (degree 7): the modal rule's 20 points per panel
#: integrate the mode products and a profile of this degree to rounding.
MAX_COEFFICIENTS = 8
PROPERTIES: tuple[str, ...] = ("rho", "EA", "EI")


@dataclass(frozen=True)
class Piecewise:
    """f(xi) = sum_m c[k][m] xi^m on [breaks[k], breaks[k+1]], xi = x/L in [0, 1]."""

    breaks: tuple[float, ...]
    coefficients: tuple[tuple[float, ...], ...]

    @cached_property
    def _table(self) -> np.ndarray:
        """The coefficients as one (pieces, degree + 1) array, zero-padded."""
        width = self.degree + 1
        return np.array([list(c) + [0.0] * (width - len(c)) for c in self.coefficients])

    def __call__(self, xi: np.ndarray) -> np.ndarray:
        xi = np.asarray(xi, dtype=np.float64)
        k = np.clip(np.searchsorted(self.breaks, xi, side="right") - 1, 0, len(self.coefficients) - 1)
        out = np.zeros(xi.shape)
        table = self._table
        for m in range(table.shape[1] - 1, -1, -1):  # Horner
            out = out * xi + table[k, m]
        return out

    def moment_tail(self, p: int, xi: np.ndarray) -> np.ndarray:
        """int_xi^1 f(s) s^p ds, exactly (the antiderivative of each piece), for every entry of ``xi``."""
        xi = np.asarray(xi, dtype=np.float64)

        def F(k: int, s):  # antiderivative of piece k's f(s) s^p
            return sum(c * s ** (m + p + 1) / (m + p + 1) for m, c in enumerate(self.coefficients[k]))

        pieces = len(self.coefficients)
        full = [F(k, self.breaks[k + 1]) - F(k, self.breaks[k]) for k in range(pieces)]
        tail = np.concatenate([np.cumsum(full[::-1])[::-1], [0.0]])  # int from breaks[k] to 1
        k = np.clip(np.searchsorted(self.breaks, xi, side="right") - 1, 0, pieces - 1)
        return np.array([tail[kk + 1] + F(kk, self.breaks[kk + 1]) - F(kk, x) for kk, x in zip(k.ravel(), xi.ravel(), strict=True)]
                        ).reshape(xi.shape)

    @property
    def degree(self) -> int:
        return max(len(c) for c in self.coefficients) - 1


@dataclass(frozen=True)
class Section:
    """The section properties a scene sets: each None (the beam's uniform value), a tuple of polynomial
    coefficients in x/L, or (with ``table``: rows x, rho, EA, EI) linear between rows. ``file`` names the table,
    for messages."""

    rho: tuple[float, ...] | None = None
    EA: tuple[float, ...] | None = None
    EI: tuple[float, ...] | None = None
    table: tuple[tuple[float, float, float, float], ...] = ()
    file: str = ""

    def profile(self, weight: str, L: float) -> Piecewise | None:
        """The property ``weight`` (rho, EA or EI) as a piecewise polynomial in x/L, or None where uniform."""
        if self.table:
            column = PROPERTIES.index(weight) + 1
            xi = [r[0] / L for r in self.table]
            pieces = []
            for (x0, y0), (x1, y1) in pairwise(zip(xi, (r[column] for r in self.table), strict=True)):
                slope = (y1 - y0) / (x1 - x0)
                pieces.append((y0 - slope * x0, slope))
            return Piecewise(tuple(xi), tuple(pieces))
        coefficients = getattr(self, weight)
        return None if coefficients is None else Piecewise((0.0, 1.0), (tuple(coefficients),))

    def degree(self, L: float) -> int:
        """The highest polynomial degree of the properties the section sets (1 for a table: linear pieces)."""
        return max((p.degree for p in (self.profile(w, L) for w in PROPERTIES) if p is not None), default=0)

    def breaks(self, L: float) -> tuple[float, ...]:
        """The breakpoints in x/L of every property (0 and 1 for polynomials)."""
        return tuple(r[0] / L for r in self.table) if self.table else (0.0, 1.0)

    def key(self) -> tuple:
        return (self.rho, self.EA, self.EI, self.table)


def section_from(table: dict, L: float, read_table) -> Section:
    """A validated Section from a scene's ``[section]`` table; ``read_table(path_field)`` reads a table file."""
    if "file" in table:
        for key in PROPERTIES:
            if key in table:
                raise InputError(f"section.{key}: give the section as coefficients or as a file, not both")
        rows = read_table()
        if abs(rows[0][0]) > 1e-12 * L or abs(rows[-1][0] - L) > 1e-9 * L:
            raise InputError(f"section.file: the rows must run from x = 0 to x = L = {L:g}, got "
                             f"{rows[0][0]:g} to {rows[-1][0]:g}")
        for k, row in enumerate(rows):
            for name, value in zip(PROPERTIES, row[1:], strict=True):
                if not value > 0:
                    raise InputError(f"section.file row {k + 1}: {name} must be > 0, got {value!r}")
        return Section(table=rows, file=str(table["file"]))
    values = {}
    for key in PROPERTIES:
        c = table.get(key)
        if c is None:
            continue
        if not isinstance(c, list) or not 1 <= len(c) <= MAX_COEFFICIENTS or not all(
                is_real(v) and math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in c):
            raise InputError(f"section.{key} must be a list of 1 to {MAX_COEFFICIENTS} finite numbers (coefficients "
                             f"of a polynomial in x/L, each of magnitude at most {MAX_MAGNITUDE:g}), got {show(c)}")
        poly = Piecewise((0.0, 1.0), (tuple(float(v) for v in c),))
        smallest = float(np.min(poly(np.linspace(0.0, 1.0, 2001))))
        if not smallest > 0:
            raise InputError(f"section.{key} must be positive along the beam, but its polynomial reaches "
                             f"{smallest:.3g} in 0 <= x/L <= 1")
        values[key] = tuple(float(v) for v in c)
    return Section(**values)
