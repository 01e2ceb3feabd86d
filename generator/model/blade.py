"""The 3-D beam's data (scene keys ``[beam] precone, pitch`` and the out-of-plane ``[section]`` keys), numpy only.

A scene is 3-D when it sets any of these, a base acceleration along the spin axis, or flap or twist modes
(:func:`generator.model.scene.Scene.spatial`). Its section weights are the entries of the bending stiffness
matrix in frame B, K = EI_lag c c^T + EI_flap n n^T with c = (cos psi0, sin psi0), n = (-sin psi0, cos psi0),
psi0 = pitch + twist(x), and the sections' mass moments (generator/symbolic/blade.py names them):

  EI22 = EI_lag cos^2 + EI_flap sin^2,  EI33 = EI_lag sin^2 + EI_flap cos^2,  EI23 = (EI_lag - EI_flap) sin cos,
  GJ,  Ip = j_c + j_n,  Jq = j_c sin^2 + j_n cos^2,  Jds2 = (j_c - j_n) sin 2psi0,  Jdc2 = (j_c - j_n) cos 2psi0.

Each property is the beam's value (EI_flap and EI_lag default to E I, so planar scene files keep their meaning),
a polynomial in x/L like the other ``[section]`` coefficients, or a column of the section's table file, linear
between its rows as rho, EA and EI are (generator/model/section.py says why); the twist is in degrees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import MAX_MAGNITUDE, is_real, show
from ..errors import InputError

#: The out-of-plane section keys (``[section]``) and what they are
SECTION_KEYS: dict[str, str] = {
    "EI_flap": "bending stiffness for flap, about the chord (N m^2)",
    "EI_lag": "bending stiffness for lag, about the normal to the chord (N m^2)",
    "GJ": "torsional stiffness (N m^2)",
    "flap_inertia": "mass moment of inertia per length about the chord (kg m)",
    "edge_inertia": "mass moment of inertia per length about the normal to the chord (kg m)",
    "twist": "pre-twist (degrees)",
}
#: The weights of the 3-D beam's modal integrals (besides rho, EA)
WEIGHTS: tuple[str, ...] = ("EI22", "EI33", "EI23", "GJ", "Ip", "Jq", "Jds2", "Jdc2")
POSITIVE = ("EI_flap", "EI_lag", "GJ")
NON_NEGATIVE = ("flap_inertia", "edge_inertia")
MAX_COEFFICIENTS = 8


def _poly(coefficients, xi: np.ndarray) -> np.ndarray:
    out = np.zeros_like(xi)
    for c in reversed(coefficients):
        out = out * xi + c
    return out


@dataclass(frozen=True)
class Blade:
    """Precone and pitch (degrees) and the out-of-plane section properties: None (the default: EI for the bending
    stiffnesses, none for the rest), polynomial coefficients in x/L, or the ``columns`` of ``table`` (rows x/L,
    then one value per column, linear between rows; ``file`` names it, for messages)."""

    precone: float = 0.0
    pitch: float = 0.0
    EI_flap: tuple[float, ...] | None = None
    EI_lag: tuple[float, ...] | None = None
    GJ: tuple[float, ...] | None = None
    flap_inertia: tuple[float, ...] | None = None
    edge_inertia: tuple[float, ...] | None = None
    twist: tuple[float, ...] | None = None
    columns: tuple[str, ...] = ()
    table: tuple[tuple[float, ...], ...] = ()
    file: str = ""

    def key(self) -> tuple:
        key = (self.precone, self.pitch, self.EI_flap, self.EI_lag, self.GJ, self.flap_inertia, self.edge_inertia,
               self.twist)
        return key + ((self.columns, self.table),) if self.table else key  # polynomial blades keep their keys

    def sets(self, name: str) -> bool:
        """Whether the scene gives the property ``name`` (:data:`SECTION_KEYS`), as coefficients or a column."""
        return getattr(self, name) is not None or name in self.columns

    @property
    def has_twist_inertia(self) -> bool:
        return self.sets("flap_inertia") or self.sets("edge_inertia")

    def property(self, name: str, xi: np.ndarray, EI: np.ndarray) -> np.ndarray:
        if name in self.columns:
            column = self.columns.index(name) + 1
            return np.interp(xi, [r[0] for r in self.table], [r[column] for r in self.table])
        value = getattr(self, name)
        if value is None:
            if name == "twist":
                return 0.0 * xi
            return EI if name in ("EI_flap", "EI_lag") else np.zeros_like(xi)
        return _poly(value, xi)

    def weight(self, name: str, xi: np.ndarray, EI: np.ndarray) -> np.ndarray:
        """The weight ``name`` (:data:`WEIGHTS`) at the points xi = x/L, given the beam's EI there."""
        psi0 = np.radians(self.pitch + self.property("twist", xi, EI))
        c, s = np.cos(psi0), np.sin(psi0)
        if name in ("EI22", "EI33", "EI23"):
            lag, flap = self.property("EI_lag", xi, EI), self.property("EI_flap", xi, EI)
            return {"EI22": lag * c * c + flap * s * s, "EI33": lag * s * s + flap * c * c,
                    "EI23": (lag - flap) * s * c}[name]
        if name == "GJ":
            return self.property("GJ", xi, EI)
        jc, jn = self.property("flap_inertia", xi, EI), self.property("edge_inertia", xi, EI)
        return {"Ip": jc + jn, "Jq": jc * s * s + jn * c * c, "Jds2": (jc - jn) * np.sin(2 * psi0),
                "Jdc2": (jc - jn) * np.cos(2 * psi0)}[name]

    def varies(self) -> bool:
        """Whether any weight varies along the beam (a pre-twist, a polynomial of degree > 0 or a table column)."""
        return bool(self.columns) or any(v is not None and len(v) > 1 for v in (
            self.twist, self.EI_flap, self.EI_lag, self.GJ, self.flap_inertia, self.edge_inertia))


def _coefficients(key: str, value) -> tuple[float, ...]:
    if is_real(value):
        value = [value]
    if not isinstance(value, list) or not 1 <= len(value) <= MAX_COEFFICIENTS or not all(
            is_real(v) and math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in value):
        raise InputError(f"section.{key} must be a number or a list of 1 to {MAX_COEFFICIENTS} finite numbers "
                         f"(coefficients of a polynomial in x/L, each of magnitude at most {MAX_MAGNITUDE:g}), "
                         f"got {show(value)}")
    coefficients = tuple(float(v) for v in value)
    if key in POSITIVE or key in NON_NEGATIVE:
        smallest = float(np.min(_poly(coefficients, np.linspace(0.0, 1.0, 2001))))
        if key in POSITIVE and not smallest > 0:
            raise InputError(f"section.{key} must be positive along the beam, but reaches {smallest:.3g}")
        if key in NON_NEGATIVE and smallest < 0:
            raise InputError(f"section.{key} must be >= 0 along the beam, but reaches {smallest:.3g}")
    return coefficients


#: The angles' ranges in degrees: a precone of 90 degrees would lay the beam along the spin axis
ANGLE_RANGE = {"precone": (-80.0, 80.0), "pitch": (-180.0, 180.0)}


def _angle(key: str, value) -> float:
    lo, hi = ANGLE_RANGE[key]
    if not is_real(value) or not math.isfinite(value) or not lo <= value <= hi:
        raise InputError(f"beam.{key} must be an angle in degrees from {lo:g} to {hi:g}, got {show(value)}")
    return float(value)


def _check_columns(columns: tuple[str, ...], rows: tuple[tuple[float, ...], ...]) -> None:
    """The checks of :func:`_coefficients` on a table's columns (the reader has checked that they are finite)."""
    for k, row in enumerate(rows):
        for name, value in zip(columns, row[1:], strict=True):
            if name in POSITIVE and not value > 0:
                raise InputError(f"section.file row {k + 1}: {name} must be > 0, got {value!r}")
            if name in NON_NEGATIVE and not value >= 0:
                raise InputError(f"section.file row {k + 1}: {name} must be >= 0, got {value!r}")


def blade_from(beam: dict, section: dict, columns: tuple[str, ...] = (), rows: tuple[tuple[float, ...], ...] = (),
               file: str = "") -> Blade | None:
    """The Blade of a scene's ``[beam]`` and ``[section]`` tables and of the out-of-plane ``columns`` of its section
    file (``rows``: x/L, then the columns), or None where they set no out-of-plane key."""
    given = {k: section[k] for k in SECTION_KEYS if k in section}
    angles = {k: beam[k] for k in ("precone", "pitch") if k in beam}
    if not given and not angles and not columns:
        return None
    for k in given:
        if k in columns:
            raise InputError(f"section.{k}: give it as coefficients or as a column of section.file, not both")
    values = {k: _coefficients(k, v) for k, v in given.items()}
    _check_columns(columns, rows)
    table = dict(columns=columns, table=rows, file=file) if columns else {}
    return Blade(**{k: _angle(k, v) for k, v in angles.items()}, **values, **table)
