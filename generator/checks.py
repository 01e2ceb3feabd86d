"""The one validation of user input: numbers, choices, mode counts, ranges, and the size of every file read.

Every bound a user can meet is a constant here, once (docs/cli.md, Limits, lists them). Standard library only:
this is the base layer, which the model, the runtime, the studies and the command line all read.

Two wordings, as users have always seen them:

* a field of a file (scene, sweep, table), dotted: ``beam.E must be a finite positive number, got -1.0``,
  the value as its repr (cut at 60 characters) and, for a wrong type, the type (``(string)``);
* an option or an API keyword, with a colon: ``--rtol: must be below 1, got 1``, numbers as %g so that the
  command line's 0.0 and the API's 0 read alike (:func:`option_number`).

Every problem raises :class:`generator.errors.InputError` with one line naming the field.
"""
from __future__ import annotations

import math
import numbers
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Callable, Sequence

from .errors import InputError

#: Largest magnitude of any number in a scene
MAX_MAGNITUDE = 1e15
#: Each mode count mu1, mu2, nu1, nu2 lies in this range (inclusive; nu2 <= mu2 is not required)
COUNT_RANGE: tuple[int, int] = (1, 40)
COUNT_NAMES: tuple[str, ...] = ("mu1", "mu2", "nu1", "nu2")
#: Longest run (s): a scene's run.t_end and --t-end
MAX_T_END = 1e6
#: Most output rows a run may write (each row is a few dozen bytes of CSV)
MAX_ROWS = 10_000_000
#: Largest absolute tolerance of a run (the integrator's local error on each state: the modal coordinates, in m,
#: and their rates, in m/s). The paper's deflections are below 1 m on beams of 10 and 20 m, so an atol of 1
#: controls no digit of them; above it a run only looks converged (as rtol >= 1 is refused)
MAX_ATOL = 1.0
#: Largest file read as a scene, a sweep or a table (bytes); no more than this + 1 bytes is ever read
MAX_FILE_BYTES = 1_000_000
#: Rows of a table file (a spin history, a base path, a section) at most
MAX_TABLE_ROWS = 100_000
#: Smallest step of a table's first column (t in s, x in m) from row to row: the clamped spline through a spin
#: history or a base path divides by the cube of the step, and a step of 2e-179 s gave NaN in the motion program
#: (found by tests/fuzz); at 1e-9 and numbers of at most 1e15 its coefficients stay below 1e43
MIN_TABLE_STEP = 1e-9
#: Values of one sweep axis given as {start, stop, num}
MAX_AXIS_VALUES = 100_000
#: Points of a sweep, counted before one is built. Every point's scene is built and checked before any runs, at
#: about 1 kB and 0.25 ms a point (measured, a 50 000-point grid): 10^6 points hold 1 GB for 4 minutes first
MAX_POINTS = 1_000_000
#: Threads of a sweep (``--workers``; the default is one per core)
MAX_WORKERS = 256
#: Spin rates of ``frequencies``: each in [0, MAX_SPIN_RATE] rad/s, at most MAX_SPIN_RATES of them (a steady state
#: and a spectrum each: 2.7 ms a rate at the cantilever's counts, measured, so the most take half a minute)
MAX_SPIN_RATE = 1e4
MAX_SPIN_RATES = 10_000


# ---------------------------------------------------------------------------------------------- showing
def show(value: object, width: int = 60) -> str:
    """A short, single-line rendering of a user value for an error message (its repr, cut at ``width``)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def show_option(value: object) -> str:
    """An option's value as an error shows it: a number as %g (the command line's 0.0 and the API's 0 alike),
    else its repr (an integer beyond a float's range, too)."""
    return f"{value:g}" if _as_float(value) is not None or isinstance(value, float) else show(value)


def compact(value: float) -> str:
    """A bound as the messages and the help write it: 1e4 rather than 10000 or 1e+04, 0.5 as 0.5."""
    plain, power = f"{value:g}", f"{value:.0e}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
    return power if float(power) == value and len(power) < len(plain) else plain


def type_name(value: object) -> str:
    """The TOML name of a value's type (a Python one for other types)."""
    names = {bool: "boolean", int: "integer", float: "float", str: "string", list: "array", dict: "table"}
    return names.get(type(value), type(value).__name__)


def is_real(value: object) -> bool:
    """An int or a float (numpy's float64 is one), not a boolean."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _as_float(value: object) -> float | None:
    """A real number as a finite float, or None (not a number, not finite, or an integer beyond a float's range)."""
    if not is_real(value):
        return None
    try:
        out = float(value)
    except OverflowError:
        return None
    return out if math.isfinite(out) else None


# ------------------------------------------------------------------------------------------ file fields
def number(field: str, value: object, need: str, ok: Callable[[float], bool] | None = None,
           maximum: float = MAX_MAGNITUDE) -> float:
    """``value`` as float if it is a finite real number with |value| <= maximum and ok(value), else an InputError
    ``FIELD must be NEED, got VALUE``. A check with no ``ok`` is signed and bounds the magnitude; one with ``ok``
    bounds the value."""
    if not is_real(value):
        raise InputError(f"{field} must be {need}, got {show(value)} ({type_name(value)})")
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(f"{field} must be {need}, got {show(value)}")
    if abs(value) > maximum:  # an int beyond a float's range, too
        raise InputError(f"{field} must be {need} of {'' if ok else 'magnitude '}at most {maximum:g}, "
                         f"got {show(value)}")
    if ok is not None and not ok(value):
        raise InputError(f"{field} must be {need}, got {show(value)}")
    return float(value)


def finite(field: str, value: object, maximum: float = MAX_MAGNITUDE) -> float:
    """A finite number of magnitude at most ``maximum``, as float."""
    return number(field, value, "a finite number", None, maximum)


def positive(field: str, value: object, maximum: float = MAX_MAGNITUDE) -> float:
    """A finite number > 0 and <= maximum, as float."""
    return number(field, value, "a finite positive number", lambda v: v > 0, maximum)


def non_negative(field: str, value: object, maximum: float = MAX_MAGNITUDE) -> float:
    """A finite number >= 0 and <= maximum, as float."""
    return number(field, value, "a finite number >= 0", lambda v: v >= 0, maximum)


def pair(field: str, value: object) -> tuple[float, float]:
    """A pair [x, y] of finite numbers, as a tuple of floats."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(f"{field} must be a pair [x, y] of numbers, got {show(value)}")
    return (finite(f"{field}[0]", value[0]), finite(f"{field}[1]", value[1]))


def field_vector(field: str, value: object) -> tuple[float, ...]:
    """A uniform field [gx, gy] in the plane of rotation, or [gx, gy, gz] with gz along the spin axis (the 3-D
    beam), as a tuple of floats; a zero gz is left out, so that a planar field keeps its form."""
    if not isinstance(value, (list, tuple)) or len(value) not in (2, 3):
        raise InputError(f"{field} must be [gx, gy] or [gx, gy, gz] (m/s^2), got {show(value)}")
    out = tuple(finite(f"{field}[{k}]", v) for k, v in enumerate(value))
    return out[:2] if len(out) == 3 and out[2] == 0.0 else out


def choice(field: str, value: object, allowed: Sequence[str], kind: str | None = None) -> str:
    """``value`` if it is one of ``allowed``. The error of a file's field reads ``FIELD must be one of A, B, got
    VALUE``; with ``kind`` (an option or an API keyword: a method, a form, ...) ``FIELD: unknown KIND VALUE
    (known: A, B)``."""
    if isinstance(value, str) and value in allowed:
        return value
    if kind is not None:
        raise InputError(f"{field}: unknown {kind} {show(value, 40)} (known: {', '.join(allowed)})")
    raise InputError(f"{field} must be one of {', '.join(allowed)}, got {show(value)}")


def integer(field: str, value: object, low: int, high: int, note: str = "") -> int:
    """An integer (not a boolean) in [low, high]: ``FIELD must be an integer from LOW to HIGH NOTE, got VALUE``."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise InputError(f"{field} must be an integer from {low} to {high}{note}, got {show(value)}")
    return int(value)


#: The named mode counts (``--modes axial=5,lag=5,flap=5,twist=3``), in the order of a 3-D kernel's counts
NAMED_COUNTS: tuple[str, ...] = ("axial", "lag", "stretch", "lag_strain", "flap", "twist", "flap_strain")


def spatial_counts(field: str, values) -> tuple[int, int, int]:
    """The 3-D beam's (flap, twist, flap_strain) counts: flap and its curvature basis in COUNT_RANGE, twist from 0."""
    low, high = COUNT_RANGE
    flap, twist, flap_strain = values
    return (integer(f"{field} (flap)", flap, low, high), integer(f"{field} (twist)", twist, 0, high),
            integer(f"{field} (flap_strain)", flap_strain, low, high))


def named_counts(field: str, values: dict) -> tuple[int, ...]:
    """Seven counts from named ones (:data:`NAMED_COUNTS`): axial and lag default to 5, stretch to axial,
    lag_strain to lag, flap to lag, flap_strain to flap, twist to 0."""
    unknown = [k for k in values if k not in NAMED_COUNTS]
    if unknown:
        raise InputError(f"{field}: unknown mode count {show(unknown[0], 40)} (known: {', '.join(NAMED_COUNTS)})")
    low, high = COUNT_RANGE
    got = {k: integer(f"{field} ({k})", v, 0 if k == "twist" else low, high) for k, v in values.items()}
    axial, lag = got.get("axial", 5), got.get("lag", 5)
    flap = got.get("flap", lag)
    return (axial, lag, got.get("stretch", axial), got.get("lag_strain", lag), flap, got.get("twist", 0),
            got.get("flap_strain", flap))


def counts(field: str, values: object) -> tuple[int, int, int, int]:
    """Four mode counts in COUNT_RANGE, whether they come from a scene file, the API or the command line (one
    wording)."""
    if not isinstance(values, (list, tuple)) or len(values) != 4:
        if isinstance(values, (list, tuple)):
            shown, size = show(list(values)), f"{len(values)} item{'' if len(values) == 1 else 's'}"
        else:
            shown, size = show(values), type_name(values)
        raise InputError(f"{field} must be 4 integers mu1, mu2, nu1, nu2, got {shown} ({size})")
    low, high = COUNT_RANGE
    return tuple(integer(f"{field}[{k}] ({label})", c, low, high)  # type: ignore[return-value]
                 for k, (label, c) in enumerate(zip(COUNT_NAMES, values, strict=True)))


# ---------------------------------------------------------------------------------- options and keywords
def option_number(field: str, value: object, need: str = "a finite positive number",
                  ok: Callable[[float], bool] = lambda v: v > 0, shown: str | None = None) -> float:
    """An option's (or an API keyword's) number: ``FIELD: must be NEED, got VALUE``; ``shown`` is the value as
    the user typed it, where the message quotes that."""
    number = _as_float(value)
    if number is None or not ok(number):
        raise InputError(f"{field}: must be {need}, got {shown if shown is not None else show_option(value)}")
    return number


def option_at_most(field: str, value: float, maximum: float, unit: str = "") -> float:
    """An option's number no greater than ``maximum``: ``FIELD: must be at most MAX UNIT, got VALUE``."""
    if value > maximum:
        raise InputError(f"{field}: must be at most {maximum:g}{unit}, got {value:g}")
    return value


def positive_integer(field: str, value: object) -> int:
    """An option's (or an API keyword's) integer >= 1."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InputError(f"{field}: must be a positive integer, got {show(value)}")
    return value


def spin_rates(field: str, values: object, texts: Sequence[str] | None = None) -> list[float]:
    """1 to MAX_SPIN_RATES constant spin rates (a number or a sequence of them; numpy's count), each in
    [0, MAX_SPIN_RATE] rad/s. The error quotes the bad rate as typed (``texts``, the command line's items) or
    the whole value (the API's)."""
    if is_real(values):
        items: list | None = [values]
    else:
        items = list(values) if isinstance(values, Iterable) and not isinstance(values, (str, bytes, dict)) else None
    bad = f"{field}: each spin rate must lie in [0, {compact(MAX_SPIN_RATE)}] rad/s, got "
    if not items:
        raise InputError(bad + show(values))
    if len(items) > MAX_SPIN_RATES:
        raise InputError(f"{field}: at most {MAX_SPIN_RATES} spin rates, got {len(items)}")
    out = []
    for k, w in enumerate(items):
        rate = float(w) if isinstance(w, numbers.Real) and not isinstance(w, bool) else math.nan
        if not 0 <= rate <= MAX_SPIN_RATE:  # NaN fails the comparison
            raise InputError(bad + (repr(texts[k].strip()) if texts is not None else show(values)))
        out.append(rate)
    return out


# ------------------------------------------------------------------------------------------------ files
def printable(path: str | Path) -> str:
    """A path or a name as a message shows it: as it is, or its repr where it holds characters that would break
    the line (a newline in a TOML key, say)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def read_bytes(path: Path, label: str, what: str, missing: str | None = None, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the file ``what`` (a scene file, a table file, ...) at ``path``, reading no more than
    ``limit`` + 1 of them: a larger file is refused before it is read whole. ``missing`` words a file that is not
    there (default: ``no such WHAT``)."""
    try:
        if not path.exists():
            raise InputError(f"{label}: {missing or f'no such {what}'}")
        if path.is_dir():
            raise InputError(f"{label}: is a directory, not a {what}")
        with path.open("rb") as fh:
            raw = fh.read(limit + 1)
    except (OSError, ValueError) as exc:  # a name too long, a NUL in it, no permission
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise InputError(f"{label}: cannot read {what}: {reason}") from None
    if len(raw) > limit:
        raise InputError(f"{label}: too large for a {what} (over {limit} bytes)")
    return raw


def utf8(raw: bytes, label: str) -> str:
    """``raw`` as UTF-8 text, a leading byte-order mark dropped."""
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise InputError(f"{label}: not UTF-8 text (bad byte at offset {exc.start})") from None


def read_text(path: Path, label: str, what: str, missing: str | None = None) -> str:
    """The UTF-8 text of the file ``what`` at ``path`` (:func:`read_bytes`'s cap)."""
    return utf8(read_bytes(path, label, what, missing), label)


def read_toml(path: Path, label: str, what: str, missing: str | None = None) -> dict:
    """The parsed TOML file ``what`` at ``path`` (:func:`read_bytes`'s cap; binary data, an empty file and
    malformed TOML are one-line errors). Only ``tomllib`` reads it: a file is data."""
    raw = read_bytes(path, label, what, missing)
    nul = raw.find(b"\x00")
    if nul >= 0:
        raise InputError(f"{label}: binary data (NUL byte at offset {nul}), not a TOML {what}")
    text = utf8(raw, label)
    if not text.strip():
        raise InputError(f"{label}: {what} is empty")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{label}: malformed TOML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise InputError(f"{label}: malformed TOML: nesting too deep") from None
