"""The compiled time loops of a C kernel, called from Python (numpy + ctypes only).

Every C kernel includes the hand-written loops of generator/runtime/c (beamgen_integrators.h): Radau IIA of
order 5 (``<prefix>_integrate``, a port of scipy's Radau) and Rodas5P (``<prefix>_rodas_integrate``), with the
arguments and return codes of beamgen_loop.h, and ``<prefix>_motion``, the inputs u(t) of a motion program.
"""

from __future__ import annotations

import ctypes
import math
import signal
import threading
from contextlib import contextmanager
from typing import Callable, Iterator

import numpy as np

from ..errors import InputError
from ..contract import INPUT_NAMES, ArraySizes
from ..model.motion import FORMAT as MOTION_FORMAT, FORMAT_Z as MOTION_FORMAT_Z, MAX_POLY, MAX_TRIG
from .abi import ADDRESS, address, c_function

RETURN_CODES: dict[int, str] = {
    0: "ok",  # the words of a run's result.message
    1: "step size too small",
    2: "non-finite state",
    3: "too many steps",
    4: "singular matrix",
    5: "invalid arguments",
    6: "allocation failure",
    7: "interrupted",
}
"""Meaning of the integer a loop returns (beamgen_loop.h)."""

STATS_KEYS: tuple[str, ...] = ("n_accepted", "n_rejected", "nfev", "njev", "nlu", "t_reached")
"""Names of ``stats[0..5]`` as returned in the wrapper's stats dict."""

INTERRUPTED = 7
"""The code of a loop that its progress callback stopped (Ctrl-C); RETURN_CODES[INTERRUPTED] is its message."""
#: The loops' progress callback, ``int progress(double t, long steps)`` (beamgen_loop.h)
PROGRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double, ctypes.c_long)
#: How often the loops call it: every this many accepted steps (BEAMGEN_PROGRESS_EVERY of beamgen_loop.h)
PROGRESS_EVERY = 256


@contextmanager
def ctrl_c_as_flag(flag: list) -> Iterator[bool]:
    """In the main thread with Python's own SIGINT handler: Ctrl-C appends a KeyboardInterrupt to ``flag`` instead
    of raising, for code that stops at a point of its choosing; yields whether it does (elsewhere: False, and the
    handler stays as it is). A native run with a callback needs it: Python runs the handler when the next
    callback starts, before any ``try`` in it could catch a KeyboardInterrupt, and an exception that leaves a
    ctypes callback is printed and dropped."""
    swap = threading.current_thread() is threading.main_thread() and \
        signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if swap:
        signal.signal(signal.SIGINT, lambda signum, frame: flag.append(KeyboardInterrupt()))
    try:
        yield swap
    finally:
        if swap:
            signal.signal(signal.SIGINT, signal.default_int_handler)


def _callback(progress: Callable[[float], object], stop: list):
    """The C callback of ``progress(t)``: a true return, Ctrl-C or an exception stops the loop (code 7); the
    exception is kept in ``stop`` for the caller to raise."""

    def report(t: float, steps: int) -> int:
        try:
            if progress(t):
                stop.append(None)
        except BaseException as exc:  # noqa: BLE001 -- kept and raised (or, Ctrl-C, reported) by integrate
            stop.append(exc)
        return 1 if stop else 0

    return PROGRESS(report)


#: BEAMGEN_MOTION_HEADER of beamgen_motion.h: the doubles before a program's channels (one more, the Z channel's
#: offset, in format 4: BEAMGEN_MOTION_HEADER_Z)
MOTION_HEADER = 9
MOTION_HEADER_Z = 10
#: a parameter array for a kernel that has none: the loops read par through a valid pointer
_NO_PARAMETERS = np.zeros(1)
_NO_PARAMETERS.flags.writeable = False


def motion_program(program, owner: str) -> np.ndarray:
    """``program`` as a C-contiguous float64 array; InputError unless it is a 1-D array. The loops check the
    program's structure themselves (beamgen_motion.h, ``beamgen_motion_valid``), within the length it states
    (mp[1]), which the caller must check against its size."""
    mp = np.ascontiguousarray(program, dtype=np.float64)
    address(mp, "motion program", (None,), owner)
    return mp


def program_valid(mp: np.ndarray) -> bool:
    """Whether ``mp`` is a well-formed motion program of exactly its size: the checks of
    ``beamgen_motion_valid`` (beamgen_motion.h), one for one, for the entry points that make none."""
    v, n = mp.tolist(), int(mp.size)
    z = n > 0 and v[0] == MOTION_FORMAT_Z
    header = MOTION_HEADER_Z if z else MOTION_HEADER
    if n < header or v[0] not in (MOTION_FORMAT, MOTION_FORMAT_Z) or v[1] != n or not all(
            math.isfinite(v[i]) for i in (2, 3, 7, 8)):
        return False
    return all(_channel_valid(v, n, v[c], header) for c in ((4, 5, 6, 9) if z else (4, 5, 6)) if c == 4 or v[c] != 0.0)


def _channel_valid(v: list, n: int, o: float, header: int) -> bool:
    if not (header <= o < n) or o != int(o):
        return False
    o = int(o)
    S = v[o]
    if not (1.0 <= S <= 1e6) or S != int(S) or o + 1 + 2 * int(S) > n:
        return False
    S = int(S)
    for k in range(S):
        start, ro = v[o + 1 + k], v[o + 1 + S + k]
        if math.isnan(start) or (k > 0 and start < v[o + k]):
            return False
        if not (header <= ro < n) or ro != int(ro):
            return False
        r = int(ro)
        if r + 3 > n or not math.isfinite(v[r]):
            return False
        P, K = v[r + 1], v[r + 2]
        if not (1 <= P <= MAX_POLY) or P != int(P) or not (0 <= K <= MAX_TRIG) or K != int(K):
            return False
        p = int(P)
        end = r + 3 + p + max(p - 1, 0) + max(p - 2, 0) + max(p - 3, 0) + 3 * int(K)
        if end > n or not all(math.isfinite(x) for x in v[r + 3:end]):
            return False
    return True


class NativeRadau:
    """The Radau IIA loop ``<prefix>_integrate`` (and ``<prefix>_motion``) of a loaded shared library, for a
    kernel whose arrays have the lengths ``sizes`` (``contract.array_sizes``; a test system states its own)."""

    SYMBOL = "integrate"

    def __init__(self, lib: ctypes.CDLL, prefix: str, sizes: ArraySizes):
        self.lib = lib
        self.prefix = prefix
        self.sizes = sizes
        self._integrate = c_function(lib, f"{prefix}_{self.SYMBOL}", [
            ctypes.c_int, ADDRESS, ADDRESS, ctypes.c_int,  # n, y0, t_out, n_out
            ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_long,  # rtol .. max_steps
            ADDRESS, ADDRESS,  # motion program, par
            ADDRESS, ctypes.POINTER(ctypes.c_int), ADDRESS,  # y_out, n_done, stats
            ADDRESS,  # progress: a PROGRESS function's address, None for NULL
        ], ctypes.c_int)
        self._motion = c_function(lib, f"{prefix}_motion", [ctypes.c_double, ADDRESS, ADDRESS])

    def motion(self, t: float, program) -> np.ndarray:
        """Native inputs u(t) = [omega3, omega3_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot] of a motion program (InputError
        for a malformed one: ``<prefix>_motion`` checks nothing, so :func:`program_valid` does it here)."""
        owner = f"{self.prefix}_motion"
        mp = motion_program(program, owner)
        if not program_valid(mp):
            raise InputError(f"motion program: {owner} takes a well-formed motion program (beamgen_motion.h) "
                             f"of mp[1] = {mp.size} doubles; this one is not")
        u = np.zeros(len(INPUT_NAMES))
        self._motion(float(t), address(mp, "motion program", (None,), owner),
                     address(u, "u", (len(INPUT_NAMES),), owner, True))
        return u

    def integrate(self, y0, t_out, rtol, atol, program, par, first_step=0.0, max_step=0.0, max_steps=10**7,
                  progress: Callable[[float], object] | None = None):
        """Integrate from ``t_out[0]`` to ``t_out[-1]`` under the motion ``program``; ``(code, y_rows, stats)``.

        ``y_rows`` has shape ``(n_done, n)`` (rows for the ``t_out`` reached); ``stats`` maps
        :data:`STATS_KEYS` to numbers (counts as int) plus ``"n_done"`` and ``"message"``.

        ``progress(t)``, where given, is called with the time reached after every :data:`PROGRESS_EVERY`-th
        accepted step (from the loop's thread). A true return stops the run there as interrupted (code 7, the
        rows so far kept), as does Ctrl-C during it (in the main thread); an exception the callback raises stops
        it too, and is raised here. The results are the same bits with or without a callback.
        """
        owner, sizes = f"{self.prefix}_{self.SYMBOL}", self.sizes
        # Called once per run: inputs given as lists or other float types are converted (a copy the caller never
        # reads back), and then must have the kernel's lengths (InputError). No step of the loop checks again.
        y0, t_out = np.ascontiguousarray(y0, dtype=np.float64), np.ascontiguousarray(t_out, dtype=np.float64)
        par, mp = np.ascontiguousarray(par, dtype=np.float64), motion_program(program, owner)
        address(y0, "y0", (sizes.states,), owner)
        address(t_out, "t_out", (None,), owner)
        address(par, "par", (sizes.parameters,), owner)
        if par.size == 0:
            par = _NO_PARAMETERS
        n, n_out = int(y0.size), int(t_out.size)
        y_out = np.empty((max(n_out, 1), max(n, 1)))  # the loop fills the n_done rows it reports
        stats = np.zeros(6)
        n_done = ctypes.c_int(0)
        if mp.size < 2 or mp[1] != mp.size:  # the C side trusts the length the program states: check it here
            info = {k: 0 for k in STATS_KEYS[:5]}
            info.update(t_reached=float(t_out[0]) if n_out else 0.0, n_done=0, message=RETURN_CODES[5])
            return 5, np.empty((0, n)), info
        args = (n, y0.ctypes.data, t_out.ctypes.data, n_out, float(rtol), float(atol), float(first_step),
                float(max_step), int(max_steps), mp.ctypes.data, par.ctypes.data, y_out.ctypes.data,
                ctypes.byref(n_done), stats.ctypes.data)  # all checked above, or made here
        if progress is None:
            code = self._integrate(*args, None)
        else:
            stop: list = []
            callback = _callback(progress, stop)  # alive until the loop returns
            with ctrl_c_as_flag(stop):
                code = self._integrate(*args, ctypes.cast(callback, ctypes.c_void_p))
            errors = [e for e in stop if e is not None and not isinstance(e, KeyboardInterrupt)]
            if errors:
                raise errors[0]
            if stop and code == 0:  # Ctrl-C after the last callback: the run is whole, and it was interrupted
                code = INTERRUPTED
        info: dict = {k: int(v) for k, v in zip(STATS_KEYS[:5], stats[:5], strict=True)}
        info["t_reached"] = float(stats[5])
        info["n_done"] = int(n_done.value)
        info["message"] = RETURN_CODES.get(int(code), f"unknown code {code}")
        if n_out > 0 and n > 0 and n_done.value == n_out:  # every row: the buffer itself (copying it cost 5 % of a quick run)
            return int(code), y_out, info
        return int(code), y_out[: n_done.value, :n].copy(), info


class NativeRodas(NativeRadau):
    """The same wrapper around ``<prefix>_rodas_integrate``, the Rodas5P loop (stats[4] counts factorisations)."""

    SYMBOL = "rodas_integrate"


#: The compiled loops by integrator name (names.COMPILED_INTEGRATORS)
LOOPS = {"native": NativeRadau, "rodas": NativeRodas}
