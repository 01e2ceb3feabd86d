"""Prescribed motion of the reference frame A and of the beam's root: Eq. 42 and the other profiles, in one place.

Every profile is compiled here into a *motion program* (:func:`Motion.program`): a flat float64 array that two
evaluators read with the same operations in the same order, :meth:`Motion.inputs` below (the numpy backend and
scipy's integrators) and ``generator/runtime/c/beamgen_motion.h`` (the compiled time loops). The program holds
channels, each a piecewise function of time made of polynomial and sinusoidal terms:

* theta(t), the angle of frame A about a3, whose derivatives give omega3 = theta' and omega3_dot = theta'';
* X(t), Y(t), the root's position in the inertial frame, where the root translates (none in the paper's scenes);
* Z(t), the root's position along the spin axis a3 (a 3-D scene's base motion; a3 does not turn, so v3 = Z' and
  v3_dot = Z'' - gz);
* a uniform acceleration field (gx, gy) in the inertial frame;
* the hub radius r: the root sits at r a1 from the spin axis, so its velocity gains omega3 r a2.

The kernel inputs are ``u = [omega3, omega3_dot, v1, v2, v1_dot, v2_dot]`` (docs/architecture.md): v = R^T X'
is the root's velocity in frame A (Eq. 2) and dv/dt = R^T (X'' - g) + omega3 (v2, -v1). beamgen_motion.h
documents the layout.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..checks import choice, field_vector, finite, non_negative, number, pair, show
from ..errors import InputError

PROFILES: tuple[str, ...] = ("spin-up", "constant", "spin-down", "harmonic", "table")
"""Known motion profiles."""

N_INPUTS = 8
#: The program format (beamgen_motion.h: BEAMGEN_MOTION_FORMAT) and its limits per segment.
FORMAT = 3
#: The format of a program with a Z channel (BEAMGEN_MOTION_FORMAT_Z): format 3's header and the channel's offset
#: in mp[9]. A program without one keeps format 3 byte for byte (the planar scenes' programs and fingerprints).
FORMAT_Z = 4
HEADER, HEADER_Z = 9, 10
MAX_POLY, MAX_TRIG = 8, 4


@dataclass(frozen=True)
class Segment:
    """f(t) = sum_j poly[j] tau^j + sum_k (a_k sin(w_k tau) + b_k cos(w_k tau)), tau = t - origin, from ``start``
    on (the first segment of a channel also applies before its start)."""

    start: float
    origin: float
    poly: tuple[float, ...]
    trig: tuple[tuple[float, float, float], ...] = ()


def spin_up_theta(Omega_s: float, T_s: float) -> tuple[Segment, ...]:
    """Eq. 42: omega3 = Omega_s/T_s (t - T_s/(2 pi) sin(2 pi t/T_s)) for 0 <= t <= T_s, Omega_s after; the frame at
    rest before t = 0. Integrated once for the angle: theta = Omega_s/T_s (t^2/2 + (T_s/2pi)^2 (cos(2 pi t/T_s) - 1))
    on the spin-up, and theta(T_s) = Omega_s T_s / 2 + Omega_s (t - T_s) after it."""
    b = Omega_s * T_s / (4.0 * math.pi**2)
    return (
        Segment(-math.inf, 0.0, (0.0,)),
        Segment(0.0, 0.0, (-b, 0.0, 0.5 * Omega_s / T_s), ((0.0, b, 2.0 * math.pi / T_s),)),
        Segment(T_s, T_s, (0.5 * Omega_s * T_s, Omega_s)),
    )


def constant_theta(Omega_s: float) -> tuple[Segment, ...]:
    """omega3 = Omega_s from t = 0 (theta = Omega_s t)."""
    return (Segment(-math.inf, 0.0, (0.0, Omega_s)),)


def _derivative_rows(poly: tuple[float, ...]) -> list[float]:
    """The coefficients of the polynomial's first, second and third derivative, one row after another: each
    evaluator then runs a short Horner chain per derivative (beamgen_motion.h)."""
    out, row = [], list(poly)
    for _ in range(3):
        row = [j * c for j, c in enumerate(row)][1:]
        out += row
    return out


def _channel(segments: tuple[Segment, ...]) -> tuple[list, list]:
    """(the channel's table part, its records) in the layout of beamgen_motion.h, record offsets relative to the
    records' start."""
    records, offsets = [], []
    for s in segments:
        if not 1 <= len(s.poly) <= MAX_POLY or len(s.trig) > MAX_TRIG:
            raise ValueError(f"segment beyond the program's limits: {len(s.poly)} coefficients, {len(s.trig)} sinusoids")
        offsets.append(len(records))
        records += [s.origin, float(len(s.poly)), float(len(s.trig)), *s.poly, *_derivative_rows(s.poly)]
        for a, b, w in s.trig:
            records += [a, b, w]
    return [float(len(segments)), *(s.start for s in segments)], (offsets, records)


def compile_program(theta: tuple[Segment, ...], X: tuple[Segment, ...] = (), Y: tuple[Segment, ...] = (),
                    field: tuple[float, ...] = (0.0, 0.0), hub_radius: float = 0.0,
                    Z: tuple[Segment, ...] = ()) -> np.ndarray:
    """The motion program of the channels (X, Y and Z may be empty: the root does not translate that way).
    ``hub_radius`` r puts the root at r a1 from the spin axis: it adds omega3 r to v2 (the root's velocity
    omega3 x r a1). A Z channel makes the program format 4 (its offset in mp[9]); without one it is format 3."""
    gz = float(field[2]) if len(field) > 2 else 0.0
    out = [float(FORMAT_Z if Z else FORMAT), 0.0, float(field[0]), float(field[1]), 0.0, 0.0, 0.0,
           float(hub_radius), gz] + ([0.0] if Z else [])
    for slot, segments in ((4, theta), (5, X), (6, Y), (9, Z)):
        if not segments:
            continue
        table, (offsets, records) = _channel(segments)
        base = len(out)
        out[slot] = float(base)
        first_record = base + len(table) + len(offsets)
        out += table + [float(first_record + o) for o in offsets] + records
    out[1] = float(len(out))
    return np.array(out, dtype=np.float64)


class ProgramEvaluator:
    """The numpy-side evaluator of a motion program: beamgen_motion.h's operations, in Python floats.

    As the compiled loops, it keeps the segment in use of each channel and reads the program again only when t
    leaves that segment's range (the cache changes no operation)."""

    def __init__(self, program: np.ndarray):
        mp = [float(v) for v in program]
        self.field = (mp[2], mp[3])
        self.hub = mp[7]
        self.gz = mp[8]
        slots = (4, 5, 6, 9) if mp[0] == FORMAT_Z else (4, 5, 6)
        self.channels = [self._read(mp, int(mp[k])) if mp[k] else None for k in slots]
        self.channels += [None] * (4 - len(self.channels))
        self.base = (self.channels[1] is not None or self.channels[2] is not None or self.field != (0.0, 0.0)
                     or self.hub != 0.0)
        self.z = self.channels[3] is not None  # the root moves along a3
        self._current = [None, None, None, None]  # per channel: (lo, hi, record)

    @staticmethod
    def _read(mp: list, o: int):
        S = int(mp[o])
        starts = mp[o + 1:o + 1 + S]
        records = []
        for k in range(S):
            r = int(mp[o + 1 + S + k])
            P, K = int(mp[r + 1]), int(mp[r + 2])
            rows, at = [], r + 3
            for n in (P, P - 1, P - 2, P - 3):
                n = max(n, 0)
                rows.append(tuple(mp[at:at + n])[::-1])  # highest power first, as Horner takes them
                at += n
            trig = tuple(tuple(mp[at + 3 * i:at + 3 * i + 3]) for i in range(K))
            records.append((mp[r], rows, trig))
        return starts, records

    def _segment(self, which: int, t: float):
        current = self._current[which]
        if current is not None and current[0] <= t < current[1]:
            return current[2]
        starts, records = self.channels[which]
        k = max(bisect.bisect_right(starts, t) - 1, 0)
        lo = -math.inf if k == 0 else starts[k]
        hi = starts[k + 1] if k + 1 < len(starts) else math.inf
        self._current[which] = (lo, hi, records[k])
        return records[k]

    @staticmethod
    def _eval(record, t: float, need0: bool, nd: int) -> tuple[float, float, float, float]:
        """A channel and its first three derivatives at t (a Horner chain per derivative, then the sinusoids),
        as beamgen_channel_eval."""
        origin, (r0, r1, r2, r3), trig = record
        tau = t - origin
        d0 = d1 = d2 = d3 = 0.0
        if need0:
            for c in r0:
                d0 = d0 * tau + c
        for c in r1:
            d1 = d1 * tau + c
        for c in r2:
            d2 = d2 * tau + c
        if nd >= 3:
            for c in r3:
                d3 = d3 * tau + c
        for a, b, w in trig:
            sn, cs = math.sin(w * tau), math.cos(w * tau)
            e0, e1 = a * sn + b * cs, a * cs - b * sn
            d0 += e0
            d1 += w * e1
            d2 -= (w * w) * e0
            if nd >= 3:
                d3 -= (w * w * w) * e1
        return d0, d1, d2, d3

    def channel(self, which: int, t: float, need0: bool = True, nd: int = 3) -> tuple[float, float, float, float]:
        """Channel ``which`` (0: theta, 1: X, 2: Y, 3: Z) and its first three derivatives at t."""
        return self._eval(self._segment(which, t), t, need0, nd)

    def spin(self, t: float) -> tuple[float, float]:
        """(omega3, omega3_dot) at t where the root does not translate: _eval's operations for nd = 2, inlined
        (scipy's integrators call this once per right-hand side)."""
        current = self._current[0]
        record = current[2] if current is not None and current[0] <= t < current[1] else self._segment(0, t)
        origin, (_, r1, r2, _), trig = record
        tau = t - origin
        d1 = d2 = 0.0
        for c in r1:
            d1 = d1 * tau + c
        for c in r2:
            d2 = d2 * tau + c
        for a, b, w in trig:
            sn, cs = math.sin(w * tau), math.cos(w * tau)
            d1 += w * (a * cs - b * sn)
            d2 -= (w * w) * (a * sn + b * cs)
        return d1, d2

    def driven_inputs(self, t: float) -> list[float]:
        """A driven hub's inputs at t, as beamgen_driven_motion_at: [drive channel, its rate, X', Y', X'' - gx,
        Y'' - gy, Z', Z'' - gz] (the channels as they stand; the kernel turns the base into frame A)."""
        th = self.channel(0, t, True, 2)
        X, Y, Z = (self.channel(k, t, False, 2) if self.channels[k] is not None else (0.0, 0.0, 0.0, 0.0)
                   for k in (1, 2, 3))
        gx, gy = self.field
        return [th[0], th[1], X[1], Y[1], X[2] - gx, Y[2] - gy, Z[1], Z[2] - self.gz]

    def inputs(self, t: float, rates: bool = False):
        """u (and du/dt with ``rates``) at t, as beamgen_motion_at."""
        nd = 3 if rates else 2
        base = self.base
        a3 = -self.gz if self.gz else 0.0  # v3_dot: the field along a3 as the opposite acceleration of the root
        v3 = z2 = j3 = 0.0
        if self.z:  # a3 does not turn: v3 = Z', v3_dot = Z'' - gz; their rates Z'' and Z'(3)
            _, v3, z2, j3 = self.channel(3, t, False, nd)
            a3 = z2 - self.gz
        if not base and not rates:
            w, wd = self.spin(t)
            return [w, wd, 0.0, 0.0, 0.0, 0.0, v3, a3]
        th = self._eval(self._segment(0, t), t, base, nd)
        if not base:
            u = [th[1], th[2], 0.0, 0.0, 0.0, 0.0, v3, a3]
            return u, [th[2], th[3], 0.0, 0.0, 0.0, 0.0, z2, j3]
        chx, chy = self.channels[1], self.channels[2]
        gx, gy = self.field
        X = self.channel(1, t, False, nd) if chx is not None else (0.0, 0.0, 0.0, 0.0)
        Y = self.channel(2, t, False, nd) if chy is not None else (0.0, 0.0, 0.0, 0.0)
        c, s, w, wd, r = math.cos(th[0]), math.sin(th[0]), th[1], th[2], self.hub
        v1, v2 = c * X[1] + s * Y[1], c * Y[1] - s * X[1]
        ax, ay = X[2] - gx, Y[2] - gy
        a1, a2 = c * ax + s * ay, c * ay - s * ax
        u = [th[1], th[2], v1, v2 + r * w, a1 + w * v2, (a2 - w * v1) + r * wd, v3, a3]
        if not rates:
            return u
        j1, j2 = c * X[3] + s * Y[3], c * Y[3] - s * X[3]
        v1d, v2d = (c * X[2] + s * Y[2]) + w * v2, (c * Y[2] - s * X[2]) - w * v1  # no field in v's rates
        ud = [th[2], th[3], v1d, v2d + r * wd, (j1 + w * a2) + wd * v2 + w * v2d,
              ((j2 - w * a1) - wd * v1 - w * v1d) + r * th[3], z2, j3]
        return u, ud


def spin_down_theta(Omega_s: float, T_s: float) -> tuple[Segment, ...]:
    """The mirror of Eq. 42: omega3 = Omega_s before t = 0, falling smoothly to rest over T_s seconds
    (omega3 = Omega_s minus Eq. 42's rate), and 0 after. theta = Omega_s t - theta_spin-up(t) on the spin-down and
    Omega_s T_s / 2 after it."""
    b = Omega_s * T_s / (4.0 * math.pi**2)
    return (
        Segment(-math.inf, 0.0, (0.0, Omega_s)),
        Segment(0.0, 0.0, (b, Omega_s, -0.5 * Omega_s / T_s), ((0.0, -b, 2.0 * math.pi / T_s),)),
        Segment(T_s, T_s, (0.5 * Omega_s * T_s,)),
    )


def harmonic_theta(Omega_0: float, amplitude: float, frequency: float) -> tuple[Segment, ...]:
    """omega3 = Omega_0 + amplitude sin(2 pi frequency t) at every t; theta(0) = 0."""
    w = 2.0 * math.pi * frequency
    return (Segment(-math.inf, 0.0, (amplitude / w, Omega_0), ((0.0, -amplitude / w, w),)),)


def clamped_spline(t: tuple[float, ...], y: tuple[float, ...]) -> list[tuple[float, ...]]:
    """The cubic spline through (t_k, y_k) with zero slope at both ends, as the ascending coefficients of each
    piece in tau = t - t_k. Why this interpolant: inside it is twice continuously differentiable, and the zero
    end slopes make it join the constant extensions before t_0 and after t_N with a continuous first derivative,
    so a tabulated rate has a continuous omega3_dot (and a tabulated position a continuous velocity) at every t.
    It passes through every sample (no smoothing), and it may overshoot between samples of a step."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(np.asarray(t, dtype=float), np.asarray(y, dtype=float), bc_type="clamped")
    return [tuple(float(spline.c[3 - j, k]) for j in range(4)) for k in range(len(t) - 1)]


def table_theta(t: tuple[float, ...], omega: tuple[float, ...]) -> tuple[Segment, ...]:
    """omega3 from a table: :func:`clamped_spline` through the samples, constant before the first and after the
    last. theta is its integral, 0 at the first sample (a quartic on each piece)."""
    pieces = clamped_spline(t, omega)
    segments = [Segment(-math.inf, t[0], (0.0, omega[0]))]
    theta = 0.0
    for k, (c0, c1, c2, c3) in enumerate(pieces):
        segments.append(Segment(t[k], t[k], (theta, c0, c1 / 2.0, c2 / 3.0, c3 / 4.0)))
        h = t[k + 1] - t[k]
        theta += h * (c0 + h * (c1 / 2.0 + h * (c2 / 3.0 + h * c3 / 4.0)))
    segments.append(Segment(t[-1], t[-1], (theta, omega[-1])))
    return tuple(segments)


def table_channel(t: tuple[float, ...], x: tuple[float, ...]) -> tuple[Segment, ...]:
    """A position channel from a table: :func:`clamped_spline` through the samples, constant outside them."""
    pieces = clamped_spline(t, x)
    return ((Segment(-math.inf, t[0], (x[0],)),) + tuple(Segment(t[k], t[k], p) for k, p in enumerate(pieces))
            + (Segment(t[-1], t[-1], (x[-1],)),))


def _amplitude(field: str, value: object) -> tuple[float, ...]:
    """[ax, ay] or [ax, ay, az] (m) of finite numbers, as a tuple of floats; a zero az is left out (a planar base)."""
    if isinstance(value, (list, tuple)) and len(value) == 3:
        out = pair(field, value[:2]) + (finite(f"{field}[2]", value[2]),)
        return out[:2] if out[2] == 0.0 else out
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(f"{field} must be [ax, ay] or [ax, ay, az] (m), got {show(value)}")
    return pair(field, value)


def _check_table(field: str, rows, widths: int | tuple[int, ...]) -> int:
    """The rows of a table built by the API (a scene file's are checked as read: scene.read_table), all of one of
    the ``widths``; returns their width."""
    if not isinstance(rows, tuple) or len(rows) < 2:
        raise InputError(f"{field} must hold at least 2 rows, got {len(rows) if isinstance(rows, tuple) else show(rows)}")
    widths = (widths,) if isinstance(widths, int) else widths
    width = len(rows[0]) if isinstance(rows[0], (tuple, list)) and len(rows[0]) in widths else widths[0]
    for k, row in enumerate(rows):
        if len(row) != width or not all(isinstance(v, float) and math.isfinite(v) for v in row):
            raise InputError(f"{field} row {k + 1} must be {width} finite numbers, got {show(row)}")
        if k and not row[0] > rows[k - 1][0]:
            raise InputError(f"{field} row {k + 1}: t must increase, got {row[0]!r} after {rows[k - 1][0]!r}")
    return width


def _check_finite(field: str, profile: str, segments: tuple[Segment, ...], numbers: str) -> None:
    """Numbers valid one by one can overflow a profile's program (T_s = 1e-300 s makes 2 pi / T_s infinite; found
    by tests/fuzz): a channel whose coefficients are not all finite is bad input, named by its numbers."""
    for s in segments:
        values = (s.origin, *s.poly, *(v for term in s.trig for v in term))
        if not all(math.isfinite(v) for v in values) or math.isnan(s.start) or s.start == math.inf:
            raise InputError(f"{field}: the {profile} profile's numbers overflow double precision ({numbers})")


BASE_PROFILES: tuple[str, ...] = ("harmonic", "table")
"""Known profiles of the root's translation."""


@dataclass(frozen=True)
class Base:
    """The root's motion in the inertial frame and a uniform acceleration field (scene table ``[base]``).

    ``acceleration`` is the field (gx, gy) in m/s^2: gravity in the plane of motion is (0, -9.81); a third
    component gz acts along the spin axis a3. ``profile`` is None (the root stays at the spin axis),
    ``"harmonic"`` (X, Y[, Z] = amplitude sin(2 pi frequency t)) or ``"table"`` (``table`` rows t, X, Y[, Z];
    :func:`clamped_spline`). ``file`` is where the table came from, for messages. Z is the root's position along
    a3 (a 3-D scene's): a zero Z amplitude and an all-zero Z column are left out, as a zero gz is, so that a
    planar base keeps its form."""

    acceleration: tuple[float, ...] = (0.0, 0.0)
    profile: str | None = None
    amplitude: tuple[float, ...] = (0.0, 0.0)
    frequency: float = 0.0
    table: tuple[tuple[float, ...], ...] = ()
    file: str = ""

    def __post_init__(self) -> None:  # the vectors are stored as validated tuples of floats (a scene file has lists)
        object.__setattr__(self, "acceleration", field_vector("base.acceleration", self.acceleration))
        object.__setattr__(self, "amplitude", _amplitude("base.amplitude", self.amplitude))
        if self.profile is None:
            return
        choice("base.profile", self.profile, BASE_PROFILES)
        if self.profile == "harmonic":
            number("base.frequency", self.frequency, "a finite number > 0", lambda v: v > 0)
            numbers = f"amplitude = {list(self.amplitude)}, frequency = {self.frequency:g}"
        else:
            field = f"base.file {self.file}".rstrip()
            if _check_table(field, self.table, (3, 4)) == 4 and not any(r[3] for r in self.table):
                # an all-zero Z column: a planar base
                object.__setattr__(self, "table", tuple(r[:3] for r in self.table))
            numbers = f"file {self.file}"
        for channel in (*self.channels(), self.channel_z()):
            _check_finite("base", self.profile, channel, numbers)

    @property
    def acceleration_z(self) -> float:
        """The field's component along the spin axis a3 (m/s^2): a 3-D scene's third component, else 0."""
        return float(self.acceleration[2]) if len(self.acceleration) > 2 else 0.0

    @property
    def translates(self) -> bool:
        """True when the root moves (v1, v2 can be nonzero)."""
        return self.profile is not None

    @property
    def translates_z(self) -> bool:
        """True when the root moves along the spin axis a3 (v3 can be nonzero: a 3-D scene's)."""
        if self.profile == "harmonic":
            return len(self.amplitude) > 2
        return self.profile == "table" and len(self.table[0]) > 3

    def channel_z(self) -> tuple[Segment, ...]:
        """The channel Z(t) of the motion program (empty where the root does not move along a3)."""
        if not self.translates_z:
            return ()
        if self.profile == "harmonic":
            return (Segment(-math.inf, 0.0, (0.0,), ((self.amplitude[2], 0.0, 2.0 * math.pi * self.frequency),)),)
        return table_channel(tuple(r[0] for r in self.table), tuple(r[3] for r in self.table))

    def channels(self) -> tuple[tuple[Segment, ...], tuple[Segment, ...]]:
        """The channels X(t), Y(t) of the motion program (empty where the root does not move that way)."""
        if self.profile == "harmonic":
            w = 2.0 * math.pi * self.frequency
            return tuple((Segment(-math.inf, 0.0, (0.0,), ((a, 0.0, w),)),) if a else () for a in self.amplitude[:2])
        if self.profile == "table":
            t = tuple(r[0] for r in self.table)
            return tuple(table_channel(t, tuple(r[c] for r in self.table)) for c in (1, 2))
        return (), ()


@dataclass(frozen=True)
class Motion:
    """The prescribed motion: the spin of frame A and, optionally, the root's translation (``base``).

    ``profile`` is ``"spin-up"`` (Eq. 42: omega3 rises smoothly from 0 to ``Omega_s`` over ``T_s`` seconds),
    ``"spin-down"`` (its mirror, from ``Omega_s`` to rest), ``"constant"`` (omega3 = ``Omega_s``), ``"harmonic"``
    (omega3 = ``Omega_0`` + ``amplitude`` sin(2 pi ``frequency`` t)) or ``"table"`` (``table`` rows t, omega3;
    :func:`clamped_spline`; ``file`` is where they came from, for messages).
    """

    profile: str
    Omega_s: float
    T_s: float
    Omega_0: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    table: tuple[tuple[float, float], ...] = ()
    file: str = ""
    base: Base | None = None
    hub_radius: float = 0.0

    def __post_init__(self) -> None:
        choice("motion.profile", self.profile, PROFILES)
        number("motion.Omega_s", self.Omega_s, "a finite number >= 0", lambda v: v >= 0)
        number("motion.T_s", self.T_s, "a finite number > 0", lambda v: v > 0)
        if self.profile == "harmonic":
            finite("motion.Omega_0", self.Omega_0)
            finite("motion.amplitude", self.amplitude)
            number("motion.frequency", self.frequency, "a finite number > 0", lambda v: v > 0)
        if self.profile == "table":
            _check_table(f"motion.file {self.file}".rstrip(), self.table, 2)
        if self.base is not None and not isinstance(self.base, Base):
            raise InputError(f"motion.base must be a Base, got {type(self.base).__name__}")
        non_negative("beam.hub_radius", self.hub_radius)
        numbers = {"harmonic": f"Omega_0 = {self.Omega_0:g}, amplitude = {self.amplitude:g}, "
                               f"frequency = {self.frequency:g}",
                   "table": f"file {self.file}"}.get(self.profile, f"Omega_s = {self.Omega_s:g}, T_s = {self.T_s:g}")
        _check_finite("motion", self.profile, self.theta(), numbers)

    @property
    def uses_omega_dot(self) -> bool:
        """True when omega3_dot can be nonzero; a constant rate has omega3_dot = 0 throughout."""
        if self.profile == "harmonic":
            return self.amplitude != 0.0
        return self.profile != "constant"

    @property
    def uses_translation(self) -> bool:
        """True when the root moves (base motion or a hub radius) or a field acts: some of v1, v2 and their rates
        can be nonzero."""
        return bool(self.nonzero_inputs & {"v1", "v2", "v1_dot", "v2_dot"})

    @property
    def nonzero_inputs(self) -> frozenset[str]:
        """The kernel inputs that can be nonzero in this motion; specialisation drops the others with their
        terms. A hub radius alone gives v2 = omega3 r and v2_dot = omega3_dot r; a field alone gives the rates;
        a root moving in the plane all four; a root moving along a3 v3 and v3_dot."""
        used = {"omega3"} | ({"omega3_dot"} if self.uses_omega_dot else set())
        if self.hub_radius:
            used |= {"v2"} | ({"v2_dot"} if self.uses_omega_dot else set())
        if self.base is not None and tuple(self.base.acceleration[:2]) != (0.0, 0.0):
            used |= {"v1_dot", "v2_dot"}
        if self.base is not None and self.base.acceleration_z:
            used |= {"v3_dot"}
        if self.base is not None and self.base.translates and (
                not self.base.translates_z or self.base.channels() != ((), ())):  # a root moving along a3 alone
            used |= {"v1", "v2", "v1_dot", "v2_dot"}                            # keeps v1 = v2 = 0
        if self.base is not None and self.base.translates_z:
            used |= {"v3", "v3_dot"}
        return frozenset(used)

    def key(self) -> tuple:
        """What the motion is, for fingerprints: the paper's (profile, Omega_s, T_s), followed by the other
        profiles' numbers and the base only where they are used (so the paper's scenes keep their fingerprints)."""
        key: tuple = (self.profile, float(self.Omega_s), float(self.T_s))
        if self.profile == "harmonic":
            key += (self.Omega_0, self.amplitude, self.frequency)
        if self.profile == "table":
            key += (self.table,)
        if self.base is not None:
            b = self.base
            key += (("base", b.acceleration, b.profile, b.amplitude, b.frequency, b.table),)
        if self.hub_radius:
            key += (("hub_radius", float(self.hub_radius)),)
        return key

    def theta(self) -> tuple[Segment, ...]:
        """The channel theta(t) of this profile."""
        if self.profile == "constant":
            return constant_theta(float(self.Omega_s))
        if self.profile == "spin-down":
            return spin_down_theta(float(self.Omega_s), float(self.T_s))
        if self.profile == "harmonic":
            return harmonic_theta(float(self.Omega_0), float(self.amplitude), float(self.frequency))
        if self.profile == "table":
            return table_theta(tuple(r[0] for r in self.table), tuple(r[1] for r in self.table))
        return spin_up_theta(float(self.Omega_s), float(self.T_s))

    def program(self) -> np.ndarray:
        """The motion program that both evaluators read (beamgen_motion.h documents the layout); compiled once
        per Motion (read-only: the loops only read it)."""
        return self._program

    @cached_property
    def _program(self) -> np.ndarray:
        return self.program_with(self.theta())

    def program_with(self, theta: tuple[Segment, ...]) -> np.ndarray:
        """A motion program (read-only) with this motion's base, field and hub radius and the angle channel
        ``theta``: its own spin's, or a driven hub's drive channel (generator/model/drive.py)."""
        if self.base is None:
            program = compile_program(theta, hub_radius=self.hub_radius)
        else:
            X, Y = self.base.channels()
            program = compile_program(theta, X, Y, field=self.base.acceleration, hub_radius=self.hub_radius,
                                      Z=self.base.channel_z())
        program.flags.writeable = False
        return program

    @cached_property
    def _evaluator(self) -> ProgramEvaluator:
        return ProgramEvaluator(self.program())

    def inputs(self, t: float) -> np.ndarray:
        """Inputs ``[omega3, omega3_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot]`` at time ``t`` (float64, length 8:
        a planar kernel takes the first six), evaluated
        from the motion program with the operations of the compiled loops (scalar arithmetic: scipy's
        integrators call this once per right-hand side)."""
        ev = self._evaluator
        if ev.base or ev.z:
            return np.array(ev.inputs(float(t)))
        out = np.zeros(N_INPUTS)
        out[0], out[1] = ev.spin(float(t))
        out[7] = -ev.gz if ev.gz else 0.0
        return out

    def inputs_many(self, t: np.ndarray) -> np.ndarray:
        """Inputs at the times ``t``, shape ``(len(t), 6)``; columns as in :meth:`inputs`."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        if t.ndim != 1:
            raise ValueError(f"t must be one-dimensional, got shape {t.shape}")
        ev = self._evaluator
        return np.array([ev.inputs(float(tk)) for tk in t]).reshape(len(t), N_INPUTS)
