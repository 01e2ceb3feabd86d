"""A motor-driven hub (scene tables ``[hub]`` and ``[drive]``): the hub's inertia and damping, and what drives it.

The hub angle theta is then a coordinate of the equations (generator/symbolic/hub.py, docs/physics.md §12). The
drive is a torque profile, or a PD controller that tracks the scene's ``[motion]`` as a reference angle:

    tau = kp (theta_ref - theta) + kd (omega_ref - omega), limited to |tau| <= max_torque where one is given.

A torque profile (``[drive] profile``) takes the spin profiles' forms (generator/model/motion.py) with a torque
(N m) for the rate: ``constant`` (``torque``), ``spin-up`` (Eq. 42's smooth rise from 0 to ``torque`` over
``T_s``), ``steps`` (``steps = [[t0, tau0], [t1, tau1], ...]``: tau_k from t_k on, 0 before t0), ``harmonic``
(``torque`` + ``amplitude`` sin(2 pi ``frequency`` t)) and ``table`` (``file``: a CSV of t, torque; a clamped
cubic spline). Its motion
program's angle channel holds the integral of the torque, so the channel's rate is the torque
(generator/runtime/c/beamgen_motion.h, BEAMGEN_DRIVEN).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
import numpy as np

from ..checks import finite, non_negative, positive, show, type_name
from ..errors import InputError
from .motion import (Motion, Segment, _check_finite, _check_table, constant_theta, harmonic_theta, spin_up_theta,
                     table_theta)

#: The torque profiles of ``[drive] profile``, and the keys each reads (``torque``: the constant, final or mean
#: value in N m)
TORQUE_PROFILES: tuple[str, ...] = ("constant", "spin-up", "steps", "harmonic", "table")
TORQUE_KEYS: dict[str, tuple[str, ...]] = {"constant": ("torque",), "spin-up": ("torque", "T_s"), "steps": ("steps",),
                                           "harmonic": ("torque", "amplitude", "frequency"), "table": ("file",)}
#: The controllers of ``[drive] controller``; "prescribed" is a hub without a drive table, moved as ``[motion]``
#: says (its inertia and damping enter the torque the drive must supply: ``simulate --loads``)
CONTROLLERS: tuple[str, ...] = ("torque", "pd")
PRESCRIBED = "prescribed"
#: At most this many steps in a ``steps`` profile (the program is bounded before work starts)
MAX_STEPS = 10_000


@dataclass(frozen=True)
class Drive:
    """The hub and its drive. ``controller`` is ``"torque"`` (the profile ``torque`` with its numbers) or ``"pd"``
    (gains ``kp`` in N m/rad and ``kd`` in N m s/rad, tracking the scene's motion; ``max_torque`` in N m, 0 for no
    limit)."""

    hub_inertia: float
    damping: float = 0.0
    controller: str = "torque"
    torque: str = "constant"
    value: float = 0.0
    T_s: float = 1.0
    amplitude: float = 0.0
    frequency: float = 1.0
    steps: tuple[tuple[float, float], ...] = ()
    table: tuple[tuple[float, float], ...] = ()
    file: str = ""
    kp: float = 0.0
    kd: float = 0.0
    max_torque: float = 0.0

    def __post_init__(self) -> None:
        non_negative("hub.inertia", self.hub_inertia)
        non_negative("hub.damping", self.damping)
        if self.controller == PRESCRIBED:
            return
        if self.controller not in CONTROLLERS:
            raise InputError(f"drive.controller must be one of {', '.join(CONTROLLERS)}, got {show(self.controller)}")
        if self.controller == "pd":
            non_negative("drive.kp", self.kp)
            non_negative("drive.kd", self.kd)
            non_negative("drive.max_torque", self.max_torque)
            if self.kp == 0.0 and self.kd == 0.0:
                raise InputError("drive: a PD controller needs kp > 0 or kd > 0")
            return
        if self.torque not in TORQUE_PROFILES:
            raise InputError(f"drive.profile must be one of {', '.join(TORQUE_PROFILES)}, got {show(self.torque)}")
        finite("drive.torque", self.value)
        positive("drive.T_s", self.T_s)
        finite("drive.amplitude", self.amplitude)
        positive("drive.frequency", self.frequency)
        if self.torque == "steps":
            if not isinstance(self.steps, tuple) or not 1 <= len(self.steps) <= MAX_STEPS:
                raise InputError(f"drive.steps must hold 1 to {MAX_STEPS} pairs [t, torque], got {show(self.steps)}")
            for k, row in enumerate(self.steps):
                if (not isinstance(row, tuple) or len(row) != 2
                        or not all(isinstance(v, float) and math.isfinite(v) for v in row)):
                    raise InputError(f"drive.steps[{k}] must be [t (s), torque (N m)], got {show(row)}")
                if k and not row[0] > self.steps[k - 1][0]:
                    raise InputError(f"drive.steps[{k}]: t must increase, got {row[0]!r} after {self.steps[k - 1][0]!r}")
        if self.torque == "table":
            _check_table(f"drive.file {self.file}".rstrip(), self.table, 2)
        _check_finite("drive", self.torque, self.torque_channel(), f"torque {self.torque}")

    def torque_channel(self) -> tuple[Segment, ...]:
        """The angle channel whose rate is the torque profile: its integral, 0 at t = 0."""
        if self.torque == "constant":
            return constant_theta(float(self.value))
        if self.torque == "spin-up":
            return spin_up_theta(float(self.value), float(self.T_s))
        if self.torque == "harmonic":
            return harmonic_theta(float(self.value), float(self.amplitude), float(self.frequency))
        if self.torque == "table":
            return table_theta(tuple(r[0] for r in self.table), tuple(r[1] for r in self.table))
        segments, angle, t_prev, tau_prev = [Segment(-math.inf, 0.0, (0.0,))], 0.0, None, 0.0
        for t, tau in self.steps:
            if t_prev is not None:
                angle += tau_prev * (t - t_prev)
            segments.append(Segment(t, t, (angle, tau)))
            t_prev, tau_prev = t, tau
        return tuple(segments)

    @property
    def drives(self) -> bool:
        """Whether the hub angle is a coordinate (a torque profile or a controller), not a prescribed motion."""
        return self.controller != PRESCRIBED

    def key(self) -> tuple:
        """What the drive is, for fingerprints and the reference curves' match."""
        if self.controller == PRESCRIBED:
            return (PRESCRIBED, self.hub_inertia, self.damping)
        if self.controller == "pd":
            return ("pd", self.hub_inertia, self.damping, self.kp, self.kd, self.max_torque)
        return ("torque", self.hub_inertia, self.damping, self.torque, self.value, self.T_s, self.amplitude,
                self.frequency, self.steps, self.table)

    def program(self, motion: Motion) -> np.ndarray:
        """The motion program of a driven scene with this drive and ``motion``: the drive channel (the torque's
        integral, or the PD controller's reference angle, ``motion``'s own) with ``motion``'s base and field.
        Compiled once per motion: a scene with other counts (``with_counts``) shares both, and a long torque table
        takes a while to compile."""
        kept = self.__dict__.setdefault("_programs", {})
        key = id(motion)
        if key not in kept or kept[key][0] is not motion:
            channel = motion.theta() if self.controller == "pd" else self.torque_channel()
            kept[key] = (motion, motion.program_with(channel))
        return kept[key][1]

    def scalars(self, hub_radius: float) -> np.ndarray:
        """The drive's scalars of a driven kernel's parameters (contract.DRIVE_SCALARS)."""
        return np.array([self.hub_inertia, self.damping, hub_radius, self.kp, self.kd, self.max_torque,
                         1.0 if self.controller == "pd" else 0.0])


def drive_from(hub_t: dict, drive_t: dict, table_reader) -> Drive | None:
    """The Drive of a scene file's ``[hub]`` and ``[drive]`` tables (None when it has neither);
    ``table_reader(field)`` reads ``drive.file``."""
    if not hub_t and not drive_t:
        return None
    if "inertia" not in hub_t:
        raise InputError("hub.inertia (kg m^2) is required with [hub] or [drive]")
    common = dict(hub_inertia=_number("hub.inertia", hub_t["inertia"]),
                  damping=_number("hub.damping", hub_t.get("damping", 0.0)))
    if not drive_t:  # a hub moved as [motion] says: its inertia and damping count in the torque --loads reports
        return Drive(controller=PRESCRIBED, **common)
    controller = drive_t.get("controller", "torque")
    profile_keys = ("profile", "torque", "T_s", "amplitude", "frequency", "steps", "file")
    if controller == "pd":
        _unused(drive_t, "drive.controller = \"pd\"", profile_keys)
        return Drive(controller="pd", kp=_number("drive.kp", drive_t.get("kp", 0.0)),
                     kd=_number("drive.kd", drive_t.get("kd", 0.0)),
                     max_torque=_number("drive.max_torque", drive_t.get("max_torque", 0.0)), **common)
    if controller != "torque":
        raise InputError(f"drive.controller must be one of {', '.join(CONTROLLERS)}, got {show(controller)}")
    _unused(drive_t, "a torque profile", ("kp", "kd", "max_torque"))
    profile = drive_t.get("profile", "constant")
    if profile not in TORQUE_PROFILES:
        raise InputError(f"drive.profile must be one of {', '.join(TORQUE_PROFILES)}, got {show(profile)}")
    used = TORQUE_KEYS[profile]
    _unused(drive_t, f"drive.profile = {show(profile)}", tuple(k for k in profile_keys[1:] if k not in used))
    for key in used:
        if key not in drive_t and key not in ("amplitude",):
            raise InputError(f"drive.{key} is required with drive.profile = {show(profile)}")
    numbers = {k: _number(f"drive.{k}", drive_t[k]) for k in ("T_s", "amplitude", "frequency") if k in drive_t}
    if "torque" in drive_t:
        numbers["value"] = _number("drive.torque", drive_t["torque"])
    extra: dict = {}
    if profile == "steps":
        steps = drive_t["steps"]
        if not isinstance(steps, list) or not 1 <= len(steps) <= MAX_STEPS:
            raise InputError(f"drive.steps must be a list of 1 to {MAX_STEPS} pairs [t, torque], got {show(steps)}")
        extra["steps"] = tuple(_pair(f"drive.steps[{k}]", row) for k, row in enumerate(steps))
    if profile == "table":
        extra["file"] = str(drive_t["file"])
        extra["table"] = table_reader("drive")
    return Drive(controller="torque", torque=profile, **numbers, **extra, **common)


def _number(field: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{field} must be a number, got {show(value)} ({type_name(value)})")
    return finite(field, float(value))


def _pair(field: str, row) -> tuple[float, float]:
    if not isinstance(row, list) or len(row) != 2:
        raise InputError(f"{field} must be [t (s), torque (N m)], got {show(row)}")
    return (_number(f"{field}[0]", row[0]), _number(f"{field}[1]", row[1]))


def _unused(table: dict, what: str, keys: tuple[str, ...]) -> None:
    for key in keys:
        if key in table:
            raise InputError(f"drive.{key} is not used by {what}")
