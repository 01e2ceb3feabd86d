"""Scenes: the beam, its supports, the prescribed motion, the mode counts and the run length.

A scene is a built-in (``cantilever``, ``simply-supported``: the paper's two examples, Table 1 and Eq. 42)
or a TOML file in the keys of docs/cli.md (Scene files). A scene file is data: only ``tomllib``
reads it, nothing is evaluated. Keys left out take the values of the built-in scene of the same
``[supports] kind`` (default ``cantilever``); the default output point follows the file's own L
(x = L for a cantilever, x = L/2 for a simply-supported beam).

Every problem raises :class:`generator.errors.InputError` whose message is one line naming the file and
the field in dotted form, e.g. ``scene.toml: beam.E must be a finite positive number, got -1.0``.

Limits (generator/checks.py, docs/cli.md): each mode count lies in ``COUNT_RANGE = (1, 40)``; numbers must be
finite with magnitude at most ``MAX_MAGNITUDE = 1e15``; ``run.t_end`` at most ``MAX_T_END = 1e6`` s; a scene file
and a table file at most ``MAX_FILE_BYTES``, a table at most ``MAX_TABLE_ROWS`` rows; names match
``NAME_PATTERN`` (1-64 characters of ``[A-Za-z0-9_.-]``, not starting with ``.`` or ``-``), since they may appear
in file names and C comments.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import re
import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .blade import SECTION_KEYS as BLADE_KEYS, Blade, blade_from
from ..checks import (NAMED_COUNTS, named_counts, spatial_counts as check_spatial_counts, MAX_MAGNITUDE, MAX_T_END, MAX_TABLE_ROWS, MIN_TABLE_STEP, choice, counts as check_counts,
                      finite, non_negative, printable, positive, read_text, read_toml, show, type_name)
from ..errors import InputError
from .modes import (
    BENDING_FAMILIES,
    ROD_FAMILIES,
    SUPPORT_KINDS,
    axial_family_for,
    bending_family_for,
    check_strain_basis,
    default_strain_bases,
)
from .drive import Drive, drive_from
from .motion import BASE_PROFILES, PROFILES, Base, Motion
from .section import Section, section_from

NAME_PATTERN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")

SCHEMA: dict[str, tuple[str, ...] | None] = {
    "name": None,
    "beam": ("rho", "E", "A", "I", "L", "hub_radius", "precone", "pitch"),
    "supports": ("kind",),
    "motion": ("profile", "Omega_s", "T_s", "Omega_0", "amplitude", "frequency", "file"),
    "base": ("acceleration", "profile", "amplitude", "frequency", "file"),
    "modes": ("counts", "strain_basis1", "strain_basis2", "axial", "bending"),
    "output": ("x",),
    "run": ("t_end",),
    "tip": ("mass", "inertia", "x"),
    "section": ("rho", "EA", "EI", "file") + tuple(BLADE_KEYS),
    "hub": ("inertia", "damping"),
    "drive": ("controller", "profile", "torque", "T_s", "amplitude", "frequency", "steps", "file", "kp", "kd",
              "max_torque"),
}
"""Top-level keys of a scene file; a tuple lists the keys of a table, None marks a plain value."""


# ---------------------------------------------------------------------------------------------- checks
def _check_name(value: object) -> str:
    if not isinstance(value, str) or NAME_PATTERN.fullmatch(value) is None:
        raise InputError(
            "name must be 1-64 characters of A-Z a-z 0-9 _ . - (not starting with . or -), "
            f"got {show(value)}"
        )
    return value


# ----------------------------------------------------------------------------------------- dataclasses
@dataclass(frozen=True)
class Beam:
    """Table 1: mass per length rho (kg/m), Young's modulus E (Pa), area A (m^2), second moment I (m^4), L (m)."""

    rho: float
    E: float
    A: float
    I: float  # noqa: E741 - the paper's symbol
    L: float

    FIELDS = ("rho", "E", "A", "I", "L")

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            positive(f"beam.{f.name}", getattr(self, f.name))


@dataclass(frozen=True)
class Tip:
    """A rigid body on the beam (scene table ``[tip]``): a point mass ``mass`` (kg) with rotary inertia
    ``inertia`` (kg m^2, about the spin axis direction) at the attachment point ``x`` (m; None: the free end,
    x = L). Its kinetic energy is that of the beam's point x: the mass enters every rho-weighted modal integral
    as m delta(x - x_t), the rotary inertia turns with the slope there (generator/symbolic/derive.py)."""

    mass: float = 0.0
    inertia: float = 0.0
    x: float | None = None

    def __post_init__(self) -> None:
        non_negative("tip.mass", self.mass)
        non_negative("tip.inertia", self.inertia)
        if self.x is not None:
            finite("tip.x", self.x)


#: Twist modes of a 3-D scene that sets GJ and gives planar counts
DEFAULT_TWIST_MODES = 3


@dataclass(frozen=True)
class Counts:
    """Mode counts: mu1 axial, mu2 bending (Eqs. 11-12); nu1 axial strain, nu2 curvature (Eqs. 13-14). A 3-D
    beam's (``spatial``) add mu3 flap, mu4 twist and nu3 flap curvature."""

    mu1: int
    mu2: int
    nu1: int
    nu2: int
    mu3: int = 0
    mu4: int = 0
    nu3: int = 0
    spatial: bool = False

    def __post_init__(self) -> None:
        check_counts("modes.counts", list(self.as_tuple()[:4]))
        if self.spatial:
            check_spatial_counts("modes.counts", (self.mu3, self.mu4, self.nu3))

    def as_tuple(self) -> tuple[int, ...]:
        planar = (self.mu1, self.mu2, self.nu1, self.nu2)
        return planar + (self.mu3, self.mu4, self.nu3) if self.spatial else planar

    @property
    def n(self) -> int:
        """Number of generalised coordinates q = (q1, q2[, q3, q4])."""
        return self.mu1 + self.mu2 + self.mu3 + self.mu4

    def __str__(self) -> str:
        if self.spatial:
            return ",".join(f"{k}={v}" for k, v in zip(NAMED_COUNTS, self.as_tuple(), strict=True))
        return ",".join(str(c) for c in self.as_tuple())

    def spatial_counts(self, twist: int = 0) -> Counts:
        """These counts for a 3-D scene: as they are if they are a 3-D beam's, else flap = lag and its
        curvature basis as the lag's, ``twist`` twist modes (the positional form keeps its planar meaning)."""
        if self.spatial:
            return self
        return Counts(self.mu1, self.mu2, self.nu1, self.nu2, self.mu2, twist, self.nu2, True)


def default_output_x(supports: str, L: float) -> float:
    """The paper's output point: the tip x = L (cantilever) or the midpoint x = L/2 (simply-supported)."""
    return float(L) if supports == "cantilever" else 0.5 * float(L)


@dataclass(frozen=True)
class Scene:
    """A validated scene. ``strain_basis1``/``strain_basis2`` are family names of :mod:`generator.modes`."""

    name: str
    beam: Beam
    supports: str
    motion: Motion
    counts: Counts
    strain_basis1: str
    strain_basis2: str
    output_x: float
    t_end: float
    tip: Tip | None = None
    #: The mode families phi1, phi2 where a scene names them (``[modes] axial``, ``bending``); None: the
    #: families of the boundary conditions (supports, and a tip body at a cantilever's free end)
    axial_modes: str | None = None
    bending_modes: str | None = None
    #: rho(x), EA(x), EI(x) where the scene sets them (``[section]``); the beam's values are the defaults
    section: Section | None = None
    #: the 3-D beam's precone, pitch and out-of-plane section (generator/model/blade.py); None: planar data
    blade: Blade | None = None
    #: a motor-driven hub (``[hub]``, ``[drive]``; generator/model/drive.py): the hub angle is then a coordinate,
    #: and ``motion`` is the PD controller's reference (or, for a torque profile, carries the base alone)
    drive: Drive | None = None

    def __post_init__(self) -> None:
        _check_name(self.name)
        if self.drive is not None and not isinstance(self.drive, Drive):
            raise InputError(f"drive must be a Drive, got {type_name(self.drive)}")
        if self.blade is not None and not isinstance(self.blade, Blade):
            raise InputError(f"blade must be a Blade, got {type_name(self.blade)}")
        if self.spatial and isinstance(self.counts, Counts) and not self.counts.spatial:
            twist = DEFAULT_TWIST_MODES if self.blade is not None and self.blade.sets("GJ") else 0
            object.__setattr__(self, "counts", self.counts.spatial_counts(twist))
        for field, cls in (("beam", Beam), ("motion", Motion), ("counts", Counts)):
            if not isinstance(getattr(self, field), cls):
                raise InputError(f"{field} must be a {cls.__name__}, got {type_name(getattr(self, field))}")
        choice("supports.kind", self.supports, SUPPORT_KINDS)
        check_strain_basis(self.strain_basis1, 1, "modes.strain_basis1")
        check_strain_basis(self.strain_basis2, 2, "modes.strain_basis2")
        x = finite("output.x", self.output_x)
        if not 0.0 <= x <= self.beam.L:
            raise InputError(f"output.x must lie in [0, L] = [0, {self.beam.L:g}], got {show(self.output_x)}")
        positive("run.t_end", self.t_end, MAX_T_END)
        for field, value, allowed in (("modes.axial", self.axial_modes, ROD_FAMILIES),
                                      ("modes.bending", self.bending_modes, BENDING_FAMILIES)):
            if value is not None:
                choice(field, value, allowed)
        if self.tip is not None:
            if not isinstance(self.tip, Tip):
                raise InputError(f"tip must be a Tip, got {type_name(self.tip)}")
            if not 0.0 <= self.tip_x <= self.beam.L:
                raise InputError(f"tip.x must lie in [0, L] = [0, {self.beam.L:g}], got {show(self.tip.x)}")
            # the tip body's ratios set the mode families' frequency functions: an infinite one (a tip mass on a
            # beam of rho = 5e-324) left their root scan without an end (found by tests/fuzz)
            for ratio, value in zip(("mass / (rho L)", "inertia / (rho L^3)"), self.tip_ratios, strict=True):
                if not value <= MAX_MAGNITUDE:
                    raise InputError(f"tip: the ratio {ratio} must be at most {MAX_MAGNITUDE:g}, got {value:g}")

    def replace(self, changes: dict) -> Scene:
        """This scene with scene-file keys changed, dotted as in a scene file and a sweep's axes (docs/sweeps.md):
        ``scene.replace({"tip.mass": 0.6, "motion.Omega_s": 4.0})``; ``"modes.counts": n`` means n, n, n, n. The
        result is validated as a scene file is (:func:`vary`): an InputError of one line names the key."""
        if not isinstance(changes, dict):
            raise InputError(f"replace: give a dict of scene-file keys and values such as {{'tip.mass': 0.6}}, got "
                             f"{show(changes)} ({type_name(changes)})")
        try:
            text = scene_to_toml(self)
        except ValueError:  # its tables live in files, which a scene file names: vary that file
            raise InputError(f"replace: the scene {self.name} reads a table file, which replace cannot carry; "
                             "change its scene file instead") from None
        return vary(tomllib.loads(text), changes)

    @property
    def tip_x(self) -> float:
        """Where the tip body sits (m): ``[tip] x``, by default the free end x = L."""
        return float(self.beam.L if self.tip is None or self.tip.x is None else self.tip.x)

    @property
    def tip_ratios(self) -> tuple[float, float]:
        """(mu, j) = (m_t/(rho L), J_t/(rho L^3)) of a tip body at the free end of a cantilever, which sets the
        mode families' boundary conditions; (0, 0) otherwise."""
        return tip_ratios(self.supports, self.beam, self.tip)

    @property
    def rotary_inertia(self) -> bool:
        """True when a tip body has rotary inertia: its kinetic energy adds terms in the slope (a derivation
        feature: the kernels of other scenes do not carry them)."""
        return self.tip is not None and self.tip.inertia > 0.0

    @property
    def hub_radius(self) -> float:
        """r (m): the root's distance from the spin axis, along the undeformed beam (``[beam] hub_radius``)."""
        return float(self.motion.hub_radius)

    @property
    def driven(self) -> bool:
        """A motor-driven hub: the hub angle is a coordinate (``[hub]`` and ``[drive]``; a ``[hub]`` alone is moved
        as ``[motion]`` prescribes)."""
        return self.drive is not None and self.drive.drives

    @property
    def kernel_inputs(self) -> frozenset[str]:
        """The kernel inputs that can be nonzero in a run of this scene (specialisation drops the others): the
        motion's, and with a driven hub the hub's rate of change (and the hub radius's r omega_dot in v2_dot)."""
        used = self.motion.nonzero_inputs
        if self.driven:
            used |= {"omega3", "omega3_dot"} | ({"v2", "v2_dot"} if self.motion.hub_radius else set())
        return used

    def run_inputs(self):
        """u(t) of a run of this scene as the compiled loops read it (beamgen_motion.h): the prescribed motion's
        inputs, or a driven hub's program channels as they stand (BEAMGEN_DRIVEN), as a float64 array."""
        if not self.driven:
            return self.motion.inputs
        import numpy as np

        from .motion import ProgramEvaluator

        evaluator = ProgramEvaluator(self.program())
        return lambda t: np.array(evaluator.driven_inputs(float(t)))

    def program(self):
        """The motion program a run of this scene reads: the prescribed motion's, or a driven hub's (its drive
        channel and the base's channels as they stand: generator/model/drive.py)."""
        return self.drive.program(self.motion) if self.driven else self.motion.program()

    @property
    def spatial(self) -> bool:
        """A 3-D scene: it sets an out-of-plane key (``[beam] precone, pitch``, the out-of-plane ``[section]``
        keys, a field along the spin axis, a base motion along it) or asks for flap or twist modes."""
        base = self.motion.base
        return (self.blade is not None or bool(base is not None and (base.acceleration_z or base.translates_z))
                or (isinstance(self.counts, Counts) and self.counts.spatial))

    @property
    def twist_family(self) -> str:
        """The twist modes' family: a rod fixed at a clamped root (free at a free end, fixed at a support)."""
        return "fixed-free-rod" if self.supports == "cantilever" else "fixed-fixed-rod"

    @property
    def bending_family(self) -> str:
        """Name of the bending mode family phi2 of the supports (and of a tip body at a cantilever's free end)."""
        return self.bending_modes or bending_family_for(self.supports, self.tip_ratios)

    @property
    def axial_family(self) -> str:
        """Name of the axial mode family phi1 of the supports (and of a tip body at a cantilever's free end)."""
        return self.axial_modes or axial_family_for(self.supports, self.tip_ratios)


def tip_ratios(supports: str, beam: Beam, tip: Tip | None) -> tuple[float, float]:
    """(mu, j) of a tip body at the free end of a cantilever; (0, 0) where the body does not change the
    boundary conditions of the mode families (no body, an interior body, or both ends supported)."""
    if tip is None or supports != "cantilever" or (tip.x is not None and tip.x != beam.L):
        return (0.0, 0.0)
    return (_ratio(tip.mass, beam.rho * beam.L), _ratio(tip.inertia, beam.rho * beam.L**3))


def _ratio(body: float, beam: float) -> float:
    """body / beam, infinite where the beam's product underflows to 0 (L = 5e-324: found by tests/fuzz), so that
    the bound on the ratios refuses it in one line."""
    if body == 0.0:
        return 0.0
    return body / beam if beam > 0.0 else math.inf


def with_counts(scene: Scene, counts: Counts) -> Scene:
    """The scene with other mode counts."""
    return dataclasses.replace(scene, counts=counts)


# -------------------------------------------------------------------------------------------- built-ins
def _paper_scene(name: str, L: float, counts: Counts) -> Scene:
    bases = default_strain_bases(name)
    return Scene(
        name=name,
        beam=Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=L),
        supports=name,
        motion=Motion(profile="spin-up", Omega_s=6.0, T_s=15.0),
        counts=counts,
        strain_basis1=bases[0],
        strain_basis2=bases[1],
        output_x=default_output_x(name, L),
        t_end=30.0,
    )


_BUILTINS: dict[str, Scene] = {
    "cantilever": _paper_scene("cantilever", 10.0, Counts(5, 5, 5, 5)),
    # nu1 = mu1 + 1: the default psi1 basis carries the constant membrane strain (docs/physics.md §4).
    "simply-supported": _paper_scene("simply-supported", 20.0, Counts(5, 5, 6, 5)),
}


def builtin_names() -> list[str]:
    """Names of the built-in scenes."""
    return list(_BUILTINS)


def builtin(name: str) -> Scene:
    """The built-in scene ``name`` (the paper's examples)."""
    try:
        return _BUILTINS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown built-in scene {show(name)} (known: {', '.join(_BUILTINS)})") from None


# ------------------------------------------------------------------------------------------ TOML files
def _count_item(text: str) -> int | float | str:
    """One item of ``"MU1,MU2,NU1,NU2"``: an integer or a number where it reads as one (ASCII digits only),
    else the text, so that the counts' one check words the error as for a scene file or the API."""
    if re.fullmatch(r"\s*[+-]?[0-9]{1,12}\s*", text, re.ASCII):
        return int(text)
    if re.fullmatch(r"\s*[+-]?(?:[0-9]{1,12}\.?[0-9]{0,12}|\.[0-9]{1,12})(?:[eE][+-]?[0-9]{1,3})?\s*", text, re.ASCII):
        return float(text)
    return text.strip()


def parse_counts(text: str, field: str = "--modes") -> Counts:
    """``"MU1,MU2,NU1,NU2"`` (a command-line option) as validated Counts, or the named form of the 3-D beam,
    ``"axial=5,lag=5,flap=5,twist=3"`` (checks.NAMED_COUNTS)."""
    if isinstance(text, str) and "=" in text:
        named = {}
        for part in text.split(","):
            name, sep, value = part.partition("=")
            if not sep:
                raise InputError(f"{field}: give every count as NAME=N in the named form, got {show(part, 40)}")
            named[name.strip()] = _count_item(value)
        return named_counts_of(named, field)
    items = [_count_item(p) for p in text.split(",")] if isinstance(text, str) else text
    return Counts(*check_counts(field, items))


def named_counts_of(values: dict, field: str) -> Counts:
    """Counts from named counts (checks.named_counts): always a 3-D beam's."""
    return Counts(*named_counts(field, values), spatial=True)


def counts_from(value, field: str = "counts") -> Counts:
    """Mode counts from a Counts, a sequence of four (or seven: a 3-D beam's) integers, named counts (a dict, or
    the ``"axial=5,lag=5,flap=5"`` string), or a ``"MU1,MU2,NU1,NU2"`` string (validated; an InputError names
    ``field``)."""
    if isinstance(value, Counts):
        return value
    if isinstance(value, str):
        return parse_counts(value, field)
    if isinstance(value, dict):
        return named_counts_of(value, field)
    if isinstance(value, (list, tuple)) and len(value) == 7:
        return named_counts_of(dict(zip(NAMED_COUNTS, value, strict=True)), field)
    return Counts(*check_counts(field, list(value) if isinstance(value, (list, tuple)) else value))


def _table(data: dict, section: str) -> dict:
    value = data.get(section, {})
    if not isinstance(value, dict):
        raise InputError(f"{section} must be a table ([{section}]), got {show(value)} ({type_name(value)})")
    return value


def _check_keys(data: dict) -> None:
    for key in data:
        if key not in SCHEMA:
            raise InputError(f"unknown key {show(key)} (known: {', '.join(SCHEMA)})")
        known = SCHEMA[key]
        if known is None:
            continue
        for sub in _table(data, key):
            if sub not in known:
                raise InputError(f"unknown key {show(f'{key}.{sub}')} (known: {', '.join(known)})")


def read_table(path: Path, columns: tuple[str, ...], field: str,
               optional: tuple[str, ...] = ()) -> tuple[tuple[float, ...], ...]:
    """The rows of a CSV table file of the named numeric ``columns`` (the first, t or x, must increase by at least
    MIN_TABLE_STEP from row to row), and of the ``optional`` columns that follow them, in that order (a file may
    stop after any of them). :func:`read_named_table` lets a header line choose the optional columns.

    The file is data: comma-separated numbers, one row per line; blank lines and lines starting with ``#`` are
    skipped, and so is a first line that names the columns. Every problem is an InputError naming ``field``, the
    file and the line."""
    return read_named_table(path, columns, field, optional, named=False)[1]


def read_named_table(path: Path, columns: tuple[str, ...], field: str, optional: tuple[str, ...] = (),
                     named: bool = True) -> tuple[tuple[str, ...], tuple[tuple[float, ...], ...]]:
    """(the columns' names, the rows) of a table file as :func:`read_table` reads it, except that with ``named``
    the first line may name the columns: the required ``columns`` first (as the file calls them), then any of the
    ``optional`` ones in any order, each once. Without such a line the optional columns follow in their order."""
    label = f"{field} {printable(path)}"
    text = read_text(path, label, "table file")
    rows: list[tuple[float, ...]] = []
    names: tuple[str, ...] = ()
    widths = f"{len(columns)}" if not optional else f"{len(columns)} to {len(columns) + len(optional)}"
    expected = f"{widths} numbers ({', '.join(columns + optional)})"
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            values = tuple(float(c) for c in cells)
        except ValueError:
            if not rows and not names and all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_ ]*", c) for c in cells):
                names = tuple(cells)  # a header line naming the columns
                continue
            raise InputError(f"{label} line {number}: expected {expected}, got {show(line)}") from None
        if not len(columns) <= len(values) <= len(columns) + len(optional):
            raise InputError(f"{label} line {number}: expected {expected}, got {len(values)}")
        if rows and len(values) != len(rows[0]):
            raise InputError(f"{label} line {number}: expected {len(rows[0])} numbers as on the first row, "
                             f"got {len(values)}")
        if not all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in values):
            raise InputError(f"{label} line {number}: numbers must be finite, of magnitude at most {MAX_MAGNITUDE:g}")
        if rows and not values[0] >= rows[-1][0] + MIN_TABLE_STEP:
            raise InputError(f"{label} line {number}: {columns[0]} must increase by at least {MIN_TABLE_STEP:g} "
                             f"from row to row, got {values[0]!r} after {rows[-1][0]!r}")
        rows.append(values)
        if len(rows) > MAX_TABLE_ROWS:
            raise InputError(f"{label}: more than {MAX_TABLE_ROWS} rows")
    if len(rows) < 2:
        raise InputError(f"{label}: needs at least 2 rows of {', '.join(columns)}, got {len(rows)}")
    extra = len(rows[0]) - len(columns)
    if not named or not names or not extra:
        return columns + optional[:extra], tuple(rows)
    chosen = names[len(columns):]
    if len(names) != len(rows[0]):
        raise InputError(f"{label}: the header names {len(names)} columns, the rows hold {len(rows[0])}")
    for k, name in enumerate(chosen):
        if name not in optional or name in chosen[:k]:
            raise InputError(f"{label}: column {len(columns) + k + 1} {show(name)} must be one of "
                             f"{', '.join(optional)}, each once")
    return columns + chosen, tuple(rows)


def _file(section: str, table: dict, base_dir: Path | None) -> Path:
    value = _required(section, table, "file", "table")
    if not isinstance(value, str) or not value or "\x00" in value:
        raise InputError(f"{section}.file must name a CSV file (relative to the scene file), got {show(value)}")
    path = Path(value)
    return path if path.is_absolute() or base_dir is None else base_dir / path


def _required(section: str, table: dict, key: str, profile: str):
    if key not in table:
        raise InputError(f"{section}.{key} is required with {section}.profile = {show(profile)}")
    return table[key]


def _unused(section: str, table: dict, profile: str, keys: tuple[str, ...]) -> None:
    """A key that the chosen profile does not read is an error, not a silent no-op."""
    for key in keys:
        if key in table:
            raise InputError(f"{section}.{key} is not used by {section}.profile = {show(profile)}")


def _base(table: dict, base_dir: Path | None) -> Base | None:
    if not table:
        return None
    acceleration = table.get("acceleration", (0.0, 0.0))  # Base validates the pairs
    profile = table.get("profile")
    if profile is None:
        _unused("base", table, "none", ("amplitude", "frequency", "file"))
        return Base(acceleration=acceleration)
    profile = choice("base.profile", profile, BASE_PROFILES)
    if profile == "harmonic":
        _unused("base", table, profile, ("file",))
        return Base(acceleration=acceleration, profile=profile,
                    amplitude=table.get("amplitude", (0.0, 0.0)),
                    frequency=positive("base.frequency", _required("base", table, "frequency", profile)))
    _unused("base", table, profile, ("amplitude", "frequency"))
    path = _file("base", table, base_dir)
    return Base(acceleration=acceleration, profile=profile, file=str(table["file"]),
                table=read_table(path, ("t", "X", "Y"), "base.file", optional=("Z",)))


def _motion(table: dict, base: Scene, hub_radius: float, base_motion: Base | None, base_dir: Path | None) -> Motion:
    profile = choice("motion.profile", table.get("profile", base.motion.profile), PROFILES)
    extra: dict = {}
    if profile == "harmonic":
        _unused("motion", table, profile, ("file",))
        extra = dict(Omega_0=finite("motion.Omega_0", table.get("Omega_0", 0.0)),
                     amplitude=finite("motion.amplitude", table.get("amplitude", 0.0)),
                     frequency=positive("motion.frequency", _required("motion", table, "frequency", profile)))
    elif profile == "table":
        _unused("motion", table, profile, ("Omega_0", "amplitude", "frequency"))
        extra = dict(file=str(table.get("file")),
                     table=read_table(_file("motion", table, base_dir), ("t", "omega"), "motion.file"))
    else:
        _unused("motion", table, profile, ("Omega_0", "amplitude", "frequency", "file"))
    return Motion(
        profile=profile,
        Omega_s=non_negative("motion.Omega_s", table.get("Omega_s", base.motion.Omega_s)),
        T_s=positive("motion.T_s", table.get("T_s", base.motion.T_s)),
        base=base_motion,
        hub_radius=hub_radius,
        **extra,
    )


def scene_from_dict(data: dict, base_dir: Path | None = None) -> Scene:
    """Validate the parsed TOML ``data`` and fill the keys left out from the built-in of the same supports.
    Table files (``motion.file``, ``base.file``) are read relative to ``base_dir`` (the scene file's folder)."""
    _check_keys(data)
    supports = choice("supports.kind", _table(data, "supports").get("kind", "cantilever"), SUPPORT_KINDS)
    base = _BUILTINS[supports]
    beam_t, motion_t, modes_t = _table(data, "beam"), _table(data, "motion"), _table(data, "modes")
    beam = Beam(**{k: positive(f"beam.{k}", beam_t.get(k, getattr(base.beam, k))) for k in Beam.FIELDS})
    hub_radius = non_negative("beam.hub_radius", beam_t.get("hub_radius", 0.0))
    hub_t, drive_t = _table(data, "hub"), _table(data, "drive")
    drive = drive_from(hub_t, drive_t, lambda section: read_table(_file(section, drive_t, base_dir), ("t", "torque"),
                                                                  f"{section}.file"))
    if drive is not None and drive.controller == "torque" and motion_t:
        raise InputError("motion: a hub driven by a torque profile has no prescribed motion; leave [motion] out, or "
                         "track it with [drive] controller = \"pd\"")
    if drive is not None and drive.controller == "torque":
        motion_t = {"profile": "constant", "Omega_s": 0.0}
    motion = _motion(motion_t, base, hub_radius, _base(_table(data, "base"), base_dir), base_dir)
    counts_v = modes_t.get("counts", list(base.counts.as_tuple()))
    named = isinstance(counts_v, dict) or (isinstance(counts_v, str) and "=" in counts_v)
    counts = (counts_from(counts_v, "modes.counts") if named else Counts(*check_counts("modes.counts", counts_v)))
    output_x = _table(data, "output").get("x", default_output_x(supports, beam.L))
    tip = _tip(_table(data, "tip"))

    @cache
    def section_file() -> tuple[tuple[str, ...], tuple[tuple[float, ...], ...]]:
        """(the out-of-plane columns, the rows) of section.file: x, rho, EA, EI, then any of the 3-D beam's
        columns that a header line names (or, without one, that follow in the order of BLADE_KEYS)."""
        names, rows = read_named_table(_file("section", _table(data, "section"), base_dir), ("x", "rho", "EA", "EI"),
                                       "section.file", optional=tuple(BLADE_KEYS))
        return names[4:], rows
    section_t = _table(data, "section")
    planar_section = {k: v for k, v in section_t.items() if k not in BLADE_KEYS}
    section = section_from(planar_section, beam.L, lambda: tuple(r[:4] for r in section_file()[1])
                           ) if planar_section else None
    columns, rows = section_file() if "file" in section_t else ((), ())
    blade = blade_from(beam_t, section_t, columns, tuple((r[0] / beam.L, *r[4:]) for r in rows) if columns else (),
                       str(section_t.get("file", "")))
    if blade is not None and tip is not None and tip.inertia:
        raise InputError("tip.inertia: a 3-D scene takes a tip mass only (the tip body's rotary inertia is planar)")
    axial = modes_t.get("axial")
    bending = modes_t.get("bending")
    if axial is not None:
        choice("modes.axial", axial, ROD_FAMILIES)
    if bending is not None:
        choice("modes.bending", bending, BENDING_FAMILIES)
    bases = default_strain_bases(supports, tip_ratios(supports, beam, tip), axial, bending)
    return Scene(
        name=_check_name(data.get("name", base.name)),
        beam=beam,
        supports=supports,
        motion=motion,
        counts=counts,
        strain_basis1=check_strain_basis(modes_t.get("strain_basis1", bases[0]), 1, "modes.strain_basis1"),
        strain_basis2=check_strain_basis(modes_t.get("strain_basis2", bases[1]), 2, "modes.strain_basis2"),
        output_x=finite("output.x", output_x),
        t_end=positive("run.t_end", _table(data, "run").get("t_end", base.t_end), MAX_T_END),
        tip=tip,
        axial_modes=axial,
        bending_modes=bending,
        section=section,
        blade=blade,
        drive=drive,
    )


def set_key(data: dict, dotted: str, value) -> None:
    """Set the scene-file key ``dotted`` (``"tip.mass"``) in the parsed TOML ``data``, adding its table if absent."""
    if not isinstance(dotted, str):
        raise InputError(f"a scene key is a dotted string such as 'tip.mass', got {show(dotted)} ({type_name(dotted)})")
    *tables, key = dotted.split(".")
    node = data
    for t in tables:
        node = node.setdefault(t, {})
        if not isinstance(node, dict):
            raise InputError(f"{printable(dotted)}: {printable(t)} is not a table of the scene")
    node[key] = value


def vary(data: dict, changes: dict, base_dir: Path | None = None) -> Scene:
    """The scene of the parsed TOML ``data`` (left as it is) with ``changes`` {dotted key: value} set, validated
    by :func:`scene_from_dict` as a scene file is: a sweep's points and :meth:`Scene.replace` both. An integer
    ``modes.counts`` n means n, n, n, n."""
    data = copy.deepcopy(data)
    for key, value in changes.items():
        if key == "modes.counts" and isinstance(value, int) and not isinstance(value, bool):
            value = [value] * 4
        set_key(data, key, value)
    return scene_from_dict(data, base_dir)


def _tip(table: dict) -> Tip | None:
    if not table:
        return None
    x = table.get("x")
    return Tip(mass=non_negative("tip.mass", table.get("mass", 0.0)),
               inertia=non_negative("tip.inertia", table.get("inertia", 0.0)),
               x=None if x is None else finite("tip.x", x))


def load_file(path: str | Path) -> Scene:
    """Read and validate the TOML scene file ``path``."""
    label = printable(path)
    data = read_toml(Path(path), label, "scene file",
                     f"no such scene file, and not a built-in scene (built-ins: {', '.join(_BUILTINS)})")
    if not data:
        raise InputError(f"{label}: scene file sets no keys (use a built-in name for the defaults)")
    try:
        return scene_from_dict(data, Path(path).parent)
    except InputError as exc:
        raise InputError(f"{label}: {exc}") from None


def load_scene(spec: str | Path) -> Scene:
    """A built-in scene by name, or the scene in the TOML file at path ``spec``."""
    if isinstance(spec, str) and spec in _BUILTINS:
        return _BUILTINS[spec]
    if not isinstance(spec, (str, os.PathLike)):  # simulate(123) named a file "123" that does not exist
        raise InputError(f"scene: give a built-in scene name ({', '.join(_BUILTINS)}), the path of a TOML scene "
                         f"file or a Scene, got {show(spec)} ({type_name(spec)})")
    return load_file(spec)


def _toml_list(values) -> str:
    """A TOML array of floats that read back to the same doubles."""
    return f"[{', '.join(repr(float(v)) for v in values)}]"


def scene_to_toml(scene: Scene) -> str:
    """The scene as a TOML file that :func:`load_scene` reads back to an equal Scene."""
    b, m = scene.beam, scene.motion
    if m.profile == "table" or (m.base is not None and m.base.profile == "table") or (
            scene.section is not None and scene.section.table):
        raise ValueError(f"{scene.name}: a scene with a table file cannot be written as one TOML text; copy its files")
    # a 3-D beam's counts in the named form (the positional form is planar)
    counts = f'"{scene.counts}"' if scene.counts.spatial else f"[{', '.join(map(str, scene.counts.as_tuple()))}]"
    blade = scene.blade
    lines = [f'name = "{scene.name}"', "", "[beam]"]
    lines += [f"{k} = {float(getattr(b, k))!r}" for k in ("rho", "E", "A", "I", "L")]
    if m.hub_radius:
        lines += [f"hub_radius = {float(m.hub_radius)!r}"]
    if blade is not None:
        lines += [f"precone = {float(blade.precone)!r}", f"pitch = {float(blade.pitch)!r}"]
    lines += ["", "[supports]", f'kind = "{scene.supports}"']
    lines += ["", "[motion]", f'profile = "{m.profile}"', f"Omega_s = {float(m.Omega_s)!r}", f"T_s = {float(m.T_s)!r}"]
    if m.profile == "harmonic":
        lines += [f"Omega_0 = {m.Omega_0!r}", f"amplitude = {m.amplitude!r}", f"frequency = {m.frequency!r}"]
    if m.base is not None:
        lines += ["", "[base]", f"acceleration = {_toml_list(m.base.acceleration)}"]
        if m.base.profile == "harmonic":
            a = m.base.amplitude
            lines += ['profile = "harmonic"', f"amplitude = {_toml_list(a)}",
                      f"frequency = {m.base.frequency!r}"]
    if scene.tip is not None:
        lines += ["", "[tip]", f"mass = {scene.tip.mass!r}", f"inertia = {scene.tip.inertia!r}"]
        lines += [f"x = {float(scene.tip.x)!r}"] if scene.tip.x is not None else []
    polynomials = [(k, getattr(scene.section, k)) for k in ("rho", "EA", "EI")] if scene.section is not None else []
    if blade is not None:
        polynomials += [(k, getattr(blade, k)) for k in BLADE_KEYS]
    polynomials = [(k, v) for k, v in polynomials if v is not None]
    if polynomials:
        lines += ["", "[section]"] + [f"{k} = {_toml_list(v)}" for k, v in polynomials]
    lines += ["", "[modes]", f"counts = {counts}"]
    lines += [f'axial = "{scene.axial_modes}"'] if scene.axial_modes else []
    lines += [f'bending = "{scene.bending_modes}"'] if scene.bending_modes else []
    lines += [f'strain_basis1 = "{scene.strain_basis1}"', f'strain_basis2 = "{scene.strain_basis2}"']
    lines += ["", "[output]", f"x = {float(scene.output_x)!r}", "", "[run]", f"t_end = {float(scene.t_end)!r}"]
    return "\n".join(lines) + "\n"
