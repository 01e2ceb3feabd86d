"""Compiled time loops: template rendering and ctypes wrappers (numpy + ctypes only).

``templates/c/radau5.c.j2`` is a C99 port of ``scipy.integrate._ivp.radau.Radau`` and
``templates/c/rodas5p.c.j2`` the Rodas5P Rosenbrock method beside it. Rendered with a kernel ``prefix`` and
appended to a translation unit that defines ``<prefix>_rhs`` and ``<prefix>_jac`` (the kernel contract in
docs/architecture.md), they add ``<prefix>_motion``, ``<prefix>_integrate`` (Radau) and
``<prefix>_rodas_integrate`` (Rodas5P), with one calling convention.
"""

from __future__ import annotations

import ctypes

import numpy as np

TEMPLATE_NAMES = ("radau5.c.j2", "rodas5p.c.j2")

RETURN_CODES: dict[int, str] = {
    0: "success",
    1: "step size too small",
    2: "non-finite state",
    3: "too many steps",
    4: "singular matrix",
    5: "invalid arguments",
    6: "allocation failure",
}
"""Meaning of the integer returned by ``<prefix>_integrate``."""

STATS_KEYS: tuple[str, ...] = ("n_accepted", "n_rejected", "nfev", "njev", "nlu", "t_reached")
"""Names of ``stats[0..5]`` as returned in the wrapper's stats dict."""


def render_integrators(prefix: str) -> str:
    """C source of the Radau and Rodas5P integrators, for any state count, for the kernel functions
    ``<prefix>_rhs`` / ``<prefix>_jac`` (the generated kernels include the templates themselves, with their
    state count fixed)."""
    if not isinstance(prefix, str) or not prefix.isidentifier() or not prefix.isascii():
        raise ValueError(f"prefix must be a C identifier, got {prefix!r:.60}")
    from .templating import environment

    env = environment()
    return "".join(env.get_template(f"c/{name}").render(prefix=prefix, fixed_states=None, standalone=k == 0)
                   for k, name in enumerate(TEMPLATE_NAMES))


_dptr = ctypes.POINTER(ctypes.c_double)
_iptr = ctypes.POINTER(ctypes.c_int)


def _as_f64(a, name: str, ndim: int = 1) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    if arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    return arr


class NativeRadau:
    """ctypes wrapper around ``<prefix>_integrate`` / ``<prefix>_motion`` in a loaded shared library."""

    SYMBOL = "integrate"

    def __init__(self, lib: ctypes.CDLL, prefix: str):
        self.lib = lib
        self.prefix = prefix
        fn = getattr(lib, f"{prefix}_{self.SYMBOL}")
        fn.restype = ctypes.c_int
        fn.argtypes = [
            ctypes.c_int, _dptr, _dptr, ctypes.c_int,  # n, y0, t_out, n_out
            ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_long,
            ctypes.c_int, _dptr, _dptr,  # motion_kind, motion_par, par
            _dptr, _iptr, _dptr,  # y_out, n_done, stats
        ]
        self._integrate = fn
        mo = getattr(lib, f"{prefix}_motion")
        mo.restype = None
        mo.argtypes = [ctypes.c_double, ctypes.c_int, _dptr, _dptr]
        self._motion = mo

    def motion(self, t: float, kind: int, motion_par) -> np.ndarray:
        """Native inputs u(t) = [omega3, omega3_dot, v1, v2, v1_dot, v2_dot]."""
        mp = _as_f64(motion_par, "motion_par")
        if mp.size < 2:
            mp = np.concatenate([mp, np.zeros(2 - mp.size)])
        u = np.zeros(6)
        self._motion(float(t), int(kind), mp.ctypes.data_as(_dptr), u.ctypes.data_as(_dptr))
        return u

    def integrate(self, y0, t_out, rtol, atol, motion_kind, motion_par, par,
                  first_step=0.0, max_step=0.0, max_steps=10**7):
        """Integrate from ``t_out[0]`` to ``t_out[-1]``; returns ``(code, y_rows, stats)``.

        ``y_rows`` has shape ``(n_done, n)`` (rows for the ``t_out`` reached); ``stats`` maps
        :data:`STATS_KEYS` to numbers (counts as int) plus ``"n_done"`` and ``"message"``.
        """
        y0 = _as_f64(y0, "y0")
        t_out = _as_f64(t_out, "t_out")
        mp = _as_f64(motion_par, "motion_par")
        if mp.size < 2:  # native code reads mp[0] (and mp[1] for spin-up)
            mp = np.concatenate([mp, np.zeros(2 - mp.size)])
        par = _as_f64(par, "par")
        if par.size == 0:
            par = np.zeros(1)
        n, n_out = int(y0.size), int(t_out.size)
        y_out = np.empty((max(n_out, 1), max(n, 1)))  # the loop fills the n_done rows it reports
        stats = np.zeros(6)
        n_done = ctypes.c_int(0)
        code = self._integrate(
            n, y0.ctypes.data_as(_dptr), t_out.ctypes.data_as(_dptr), n_out,
            float(rtol), float(atol), float(first_step), float(max_step), int(max_steps),
            int(motion_kind), mp.ctypes.data_as(_dptr), par.ctypes.data_as(_dptr),
            y_out.ctypes.data_as(_dptr), ctypes.byref(n_done), stats.ctypes.data_as(_dptr),
        )
        info: dict = {k: int(v) for k, v in zip(STATS_KEYS[:5], stats[:5])}
        info["t_reached"] = float(stats[5])
        info["n_done"] = int(n_done.value)
        info["message"] = RETURN_CODES.get(int(code), f"unknown code {code}")
        if n_out > 0 and n > 0 and n_done.value == n_out:  # every row: the buffer itself (copying it cost 5 % of a quick run)
            return int(code), y_out, info
        return int(code), y_out[: n_done.value, :n].copy(), info


class NativeRodas(NativeRadau):
    """The same wrapper around ``<prefix>_rodas_integrate``, the Rodas5P loop (stats[4] counts factorisations)."""

    SYMBOL = "rodas_integrate"
