"""The driver: integrate a loaded kernel for a scene and sample its outputs on a fixed output grid.

Integrators (``generator.names.INTEGRATORS``):

* ``native``: the compiled Radau IIA time loop inside the C kernel (analytic Jacobian, dense output);
* ``rodas``: the compiled Rodas5P Rosenbrock loop inside the C kernel (the same, with no Newton iteration);
* ``radau``, ``bdf``, ``lsoda``: scipy's ``solve_ivp`` with the analytic Jacobian of the kernel;
* ``rk45``, ``dop853``: scipy's explicit methods (slow on this stiff system; there for comparison).

:func:`check_run` is the one validation of the run options, shared by the Python API and the command line.
"""
from __future__ import annotations

import ctypes
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, TextIO

import numpy as np

from ..checks import MAX_ATOL, MAX_ROWS, MAX_T_END, option_at_most, option_number
from ..errors import InputError
from ..names import COMPILED_INTEGRATORS, DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_RTOL, SCIPY_INTEGRATORS, check_choice
from ..contract import field_counts, is_spatial, output_names
from .abi import ADDRESS, address, c_function
from .integrators import LOOPS
from .kernel import RuntimeKernel
from .params import kernel_parameters

SCIPY_METHODS = {"radau": "Radau", "bdf": "BDF", "lsoda": "LSODA", "rk45": "RK45", "dop853": "DOP853"}

#: Field names of the run options, as the API spells them; the command line passes its flag names instead.
API_FIELDS = {"t_end": "t_end", "dt_out": "dt_out", "rtol": "rtol", "atol": "atol", "integrator": "integrator",
              "max_deflection": "max_deflection"}


def check_run(scene, t_end: float | None = None, dt_out: float = DEFAULT_DT_OUT, rtol: float = DEFAULT_RTOL,
              atol: float = DEFAULT_ATOL, integrator: str | None = None, max_deflection: float | None = None,
              fields: dict[str, str] = API_FIELDS) -> float:
    """Validate the options of a run of ``scene``; returns the end time. Every problem is an InputError naming
    the field as ``fields`` spells it (the API's names by default, the command line's flags from there)."""
    t_end = scene.t_end if t_end is None else option_at_most(fields["t_end"], option_number(fields["t_end"], t_end),
                                                             MAX_T_END, " s")
    dt_out = option_number(fields["dt_out"], dt_out)
    if dt_out > t_end:
        raise InputError(f"{fields['dt_out']}: {dt_out:g} s exceeds the end time {t_end:g} s")
    if t_end / dt_out > MAX_ROWS:
        raise InputError(f"{fields['t_end']}: {t_end:g} s at an output step of {dt_out:g} s gives more than "
                         f"{MAX_ROWS:.0e} output rows")
    if option_number(fields["rtol"], rtol) >= 1:
        raise InputError(f"{fields['rtol']}: must be below 1, got {rtol:g}")
    option_at_most(fields["atol"], option_number(fields["atol"], atol), MAX_ATOL)
    if integrator is not None:
        check_choice("integrator", integrator, fields["integrator"])
    if max_deflection is not None:
        option_number(fields["max_deflection"], max_deflection)
    return t_end


@dataclass
class Integration:
    """What :func:`integrate` returns: the state rows at the output times reached, and how it ended."""

    ok: bool
    message: str
    t_failed: float | None
    rows: np.ndarray  # (rows, states)
    stats: dict


@dataclass(repr=False)
class SimResult:
    """A sampled run: ``t``, the output ``columns`` by name (``result["u2"]``, or ``result.u2``), the states,
    the integrator's stats, and ``ok``/``message`` (with ``t_failed``, the time it stopped, on a failure; ``"ok"``
    otherwise, and ``stats["message"]`` is the same words; ``stats["kernel"]`` names the kernel that ran and
    ``stats["kernel_kind"]`` says "specialised" or "general"). It records what ran: ``method``, ``counts`` (the
    kernel's mu1, mu2, nu1, nu2), ``scene`` (its name), ``backend`` and ``integrator``; :meth:`summary` says how
    it went in a few lines."""

    t: np.ndarray
    states: np.ndarray  # (rows, states): y = (q, qdot)
    columns: list[str]
    table: np.ndarray  # (rows, len(columns)), column 0 is t
    ok: bool
    message: str
    t_failed: float | None
    wall_s: float
    stats: dict = field(default_factory=dict)
    backend: str = "c"
    integrator: str = "native"
    method: str = ""
    counts: tuple[int, ...] = ()
    scene: str = ""

    def __repr__(self) -> str:
        """One line, no arrays: what ran and how it ended."""
        end = "ok" if self.ok else f"failed at t = {self.t_failed:g} s: {self.message}"
        span = f"t = {self.t[0]:g}..{self.t[-1]:g} s" if len(self.t) else "no rows"
        return (f"<SimResult {self._what()}: {end}; {len(self.t)} rows, {span}, columns "
                f"{','.join(self.columns)}>")

    def _what(self) -> str:
        return (f"{self.method} {','.join(map(str, self.counts))} on {self.scene} "
                f"({self.integrator}, {self.backend})")

    def summary(self) -> str:
        """A few lines: what ran and how it ended, the peaks of u1 and u2 (signed, the value of largest
        magnitude) with their times, and the cost: steps, right-hand side and Jacobian calls, LU factorisations
        and the integration's wall time (what the integrator reports: scipy's report no step counts)."""
        lines = [f"{self._what()}: " + ("ok" if self.ok else f"failed at t = {self.t_failed:g} s: {self.message}")]
        for name in ("u1", "u2"):
            if len(self.t):
                k = int(np.argmax(np.abs(self[name])))
                lines.append(f"peak {name} {self[name][k]:.6g} m at t = {self.t[k]:g} s")
        # simulate(estimate_error=True) or --accuracy: analysis.error_estimate's line (stats["error_estimate"])
        estimate = self.stats.get("error_estimate")
        lines.append(estimate["line"] if estimate else "error estimate: none computed")
        s = self.stats
        cost = [f"{s['n_accepted']} steps ({s['n_rejected']} rejected)"] if "n_accepted" in s else []
        cost += [f"{s[k]} {label}" for k, label in (("nfev", "rhs calls"), ("njev", "jac calls"), ("nlu", "LU"))
                 if k in s]
        lines.append("cost: " + ", ".join(cost + [f"{self.wall_s:.3g} s wall"]))
        return "\n".join(lines)

    def add_columns(self, columns: dict[str, np.ndarray]) -> None:
        """Append columns (one value per row) to the table, in order."""
        for name, values in columns.items():
            if name in self.columns:
                raise ValueError(f"column {name} exists")
            values = np.asarray(values, dtype=np.float64).reshape(len(self.t), 1)
            self.table = np.hstack([self.table, values])
            self.columns = [*self.columns, name]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.table[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r} (columns: {', '.join(self.columns)})") from None

    @property
    def u1(self) -> np.ndarray:
        """Axial displacement (m) of the output point, a1 component in the rotating frame A."""
        return self["u1"]

    @property
    def u2(self) -> np.ndarray:
        """Lateral displacement (m) of the output point, a2 component in the rotating frame A."""
        return self["u2"]

    @property
    def y(self) -> np.ndarray:
        return self.states


class _NonFinite(Exception):
    def __init__(self, t: float):
        self.t = t


def output_times(t_end: float, dt_out: float) -> np.ndarray:
    n = int(np.floor(t_end / dt_out + 1e-9))
    t = np.arange(n + 1) * dt_out
    return t if t[-1] >= t_end - 1e-12 else np.append(t, t_end)


def _bound(kernel: RuntimeKernel, name: str, bind: Callable):
    """A C entry point of a kernel's library, bound once per kernel (a sweep runs thousands of short runs, and
    binding the ctypes functions each time was a tenth of a point's overhead)."""
    if name not in kernel.bound:
        kernel.bound[name] = bind()
    return kernel.bound[name]


def integrate(kernel: RuntimeKernel, scene, par: np.ndarray, t_out: np.ndarray, integrator: str,
              rtol: float, atol: float, progress: Callable[[float], bool | None] | None = None,
              max_steps: int = 10_000_000, y0: np.ndarray | None = None) -> Integration:
    """The state at the times ``t_out``, from rest unless ``y0``; ``progress(t)`` is called as the run goes: by
    the compiled loops every ``integrators.PROGRESS_EVERY`` accepted steps (a true return, or Ctrl-C, ends the run
    as interrupted with the rows so far), by scipy at every right-hand side."""
    n = kernel.states
    y0 = np.zeros(n) if y0 is None else np.array(y0, dtype=float)
    address(y0, "y0", (n,), f"{kernel.name} integrate")  # for scipy's path too, whose first call would name y
    if integrator in COMPILED_INTEGRATORS:
        if kernel.backend != "c" or kernel.library is None:
            raise InputError(f"integrator: {integrator} is compiled into C kernels; this kernel is "
                             f"{kernel.backend} (no working C compiler, or the numpy backend was chosen)")
        solver = _bound(kernel, integrator, lambda: LOOPS[integrator](kernel.library, kernel.prefix, kernel.sizes))
        code, rows, info = solver.integrate(y0, t_out, rtol, atol, scene.program(), par, max_steps=max_steps,
                                            progress=progress)
        if code == 0 and np.all(np.isfinite(rows)):
            return Integration(True, "ok", None, rows, info)
        return Integration(False, info["message"], info["t_reached"], rows, info)
    if integrator not in SCIPY_INTEGRATORS:
        check_choice("integrator", integrator)
    from scipy.integrate import solve_ivp

    rhs, jac = kernel.rhs, kernel.jac
    inputs = scene.run_inputs()
    ydot = np.empty(n)
    J = np.empty(n * n)
    counts = {"nfev": 0, "njev": 0}

    def fun(t, y):
        counts["nfev"] += 1
        out = rhs(y, inputs(t), par, ydot).copy()
        if not np.all(np.isfinite(out)):
            raise _NonFinite(t)
        if progress is not None:
            progress(t)
        return out

    def jacobian(t, y):
        counts["njev"] += 1
        return jac(y, inputs(t), par, J).reshape(n, n).copy()

    method = SCIPY_METHODS[integrator]
    kw = {"jac": jacobian} if method in ("Radau", "BDF", "LSODA") else {}
    try:
        sol = solve_ivp(fun, (t_out[0], t_out[-1]), y0, method=method, t_eval=t_out, rtol=rtol, atol=atol, **kw)
    except _NonFinite as exc:
        return Integration(False, "non-finite state", exc.t, np.empty((0, n)), counts)
    rows = np.ascontiguousarray(sol.y.T)  # C kernels read y through a raw pointer: rows must be contiguous
    stats = dict(counts, nfev_solver=int(sol.nfev), njev_solver=int(sol.njev), nlu=int(sol.nlu))
    if sol.status != 0 or not np.all(np.isfinite(rows)):
        finite = np.all(np.isfinite(rows), axis=1)
        keep = int(np.argmin(finite)) if not finite.all() else len(rows)
        t_fail = float(sol.t[keep - 1]) if keep else float(t_out[0])
        return Integration(False, sol.message if sol.status != 0 else "non-finite state", t_fail, rows[:keep], stats)
    return Integration(True, "ok", None, rows, stats)


def sample(kernel: RuntimeKernel, scene, par: np.ndarray, t: np.ndarray, rows: np.ndarray,
           energy: bool = False) -> tuple[list[str], np.ndarray]:
    """The output columns (t, u1, u2 [, T, V, h]) of the state rows (rows x states) at the times ``t``.
    InputError where the rows, times or parameters do not fit the kernel (checked once, for the whole run)."""
    names = output_names(kernel.meta)
    k_out = len(names)
    keep = [k for k, name in enumerate(names) if not (name == "phi" and int(kernel.meta["counts"][5]) == 0)]
    names = tuple(names[k] for k in keep)  # no twist modes: phi is zero, and not a column
    columns = ["t", *names] + (["T", "V", "h"] if energy else [])
    nc = len(names)
    owner = f"{kernel.name} sample"
    y = np.ascontiguousarray(rows, dtype=np.float64)  # the integrators' rows are already; once per run
    t = np.ascontiguousarray(t, dtype=np.float64)
    address(y, "rows", (None, kernel.states), owner)
    address(t, "t", (len(y),), owner)
    address(par, "par", (kernel.sizes.parameters,), owner)
    table = np.empty((len(rows), len(columns)))
    if kernel.backend == "c" and kernel.library is not None and len(rows):
        # one call for the whole run (beamgen_integrators.h): the inputs from the motion program, then out/energy
        sample_rows = _bound(kernel, "sample", lambda: c_function(kernel.library, f"{kernel.prefix}_sample",
                                                                  [ctypes.c_int, ctypes.c_int] + [ADDRESS] * 6))
        mp = scene.program()  # compiled by model.motion (compile_program), well-formed
        out = np.empty((len(rows), k_out))
        en = np.empty((len(rows), 3)) if energy else None
        sample_rows(y.shape[1], len(rows), t.ctypes.data, y.ctypes.data, mp.ctypes.data, par.ctypes.data,
                    out.ctypes.data, en.ctypes.data if energy else None)
        table[:, 0], table[:, 1:1 + nc] = t, out[:, keep]
        if energy:
            table[:, 1 + nc:4 + nc] = en
        return columns, table
    out2, e3 = np.empty(k_out), np.empty(3)
    inputs, n_u = scene.run_inputs(), kernel.sizes.inputs
    for k, (tk, yk) in enumerate(zip(t, y, strict=True)):  # rows of a C-contiguous array: each one contiguous
        u = np.asarray(inputs(tk), dtype=np.float64)[:n_u]
        table[k, 0] = tk
        table[k, 1:1 + nc] = kernel.out(yk, u, par, out2)[keep]
        if energy:
            table[k, 1 + nc:4 + nc] = kernel.energy(yk, u, par, e3)
    return columns, table


def slope_table(meta: dict, scene, field: str = "phi2") -> np.ndarray | None:
    """phi2,x (or a 3-D kernel's flap family phi3,x) at the quadrature nodes (nodes x modes) for a kernel whose
    model has a slope limit, else None."""
    quad = meta.get("quadrature") or {}
    if not quad.get("slope_limit"):
        return None
    from ..model.modal import scene_family
    from ..model.nodes import node_positions

    x, _ = node_positions(scene, quad["rule"])
    fam = scene_family(scene, field)
    modes = field_counts(meta["counts"])[1 if field == "phi2" else 2]
    return np.stack([fam(i, x, 1) for i in range(1, modes + 1)], axis=1)


def _node_slopes(rows: np.ndarray, first: int, D: np.ndarray) -> np.ndarray:
    # a sum over the modes in order, term by term: the operations of BG(batch) (beamgen_batch.h), so a sweep's
    # rows agree bit for bit (and not @: a BLAS product would wake OpenBLAS's threads, whose spinning doubled a
    # run's CPU time)
    b = rows[:, first:first + D.shape[1]]
    slope = b[:, :1] * D[:, 0]
    for i in range(1, D.shape[1]):
        slope = slope + b[:, i:i + 1] * D[:, i]
    return slope


def first_steep(meta: dict, scene, rows: np.ndarray) -> tuple[int | None, float]:
    """(the first row whose slope at a node passes the model's limit, or None; the largest slope): |u2,x|, or
    in 3-D the tangent's lateral part sqrt(u2,x^2 + u3,x^2), which the exact curvatures need below 1."""
    D = slope_table(meta, scene)
    if D is None or not len(rows):
        return None, 0.0
    mu1, mu2, mu3, _ = field_counts(meta["counts"])
    u2x = _node_slopes(rows, mu1, D)
    if mu3:
        u3x = _node_slopes(rows, mu1 + mu2, slope_table(meta, scene, "phi3"))
        slopes = np.max(np.sqrt(u2x * u2x + u3x * u3x), axis=1)
    else:
        slopes = np.max(np.abs(u2x), axis=1)
    limit = float(meta["quadrature"]["slope_limit"])
    beyond = np.nonzero(~(slopes <= limit))[0]
    return (int(beyond[0]) if len(beyond) else None), float(np.nanmax(slopes)) if np.any(np.isfinite(slopes)) else 0.0


def diverged_message(bound: float) -> str:
    return f"diverged: deflection at the output point exceeds {bound:g} m"


def slope_message(meta: dict, slope: float, steep: bool) -> str:
    """Why a run stopped at the slope limit: ``steep`` if a row passed it, else a failed run that came near."""
    limit = meta["quadrature"]["slope_limit"]
    slope_of, fields, where = (("sqrt(u2,x^2 + u3,x^2)", "u2(x), u3(x)", "§10, §11") if is_spatial(meta["counts"])
                               else ("|u2,x|", "u2(x)", "§10"))
    return (f"the slope {slope_of} reached {max(slope, limit) if steep else slope:.3g}: a model that describes the "
            f"beam by {fields} holds for {slope_of} < 1 only, and the {meta['method']} method stops at {limit:g} "
            f"(docs/physics.md {where})")


def first_diverged(table: np.ndarray, bound: float) -> int | None:
    """The first row whose deflection (|u1| or |u2|) exceeds ``bound``, or None."""
    beyond = np.nonzero(np.max(np.abs(table[:, 1:3]), axis=1) > bound)[0] if len(table) else []
    return int(beyond[0]) if len(beyond) else None


def run(kernel: RuntimeKernel, scene, *, integrator: str | None = None, rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL, dt_out: float = DEFAULT_DT_OUT, t_end: float | None = None,
        energy: bool = False, progress: Callable[[float], bool | None] | None = None,
        max_deflection: float | None = None, max_steps: int = 10_000_000,
        y0: np.ndarray | None = None, par: np.ndarray | None = None) -> SimResult:
    """Simulate ``scene`` with a loaded ``kernel`` and return the sampled outputs (t, u1, u2 [, T, V, h]).

    A run whose deflection at the output point exceeds ``max_deflection`` (default: the beam length L) has
    diverged: the model no longer describes a beam there. It ends as a failure at the first such time, with
    the rows before it kept, instead of returning finite but meaningless numbers. ``progress`` is as in
    ``integrate``: a compiled run it stops (a true return, or Ctrl-C) ends ``ok=False`` with message
    ``interrupted``, ``t_failed`` the time reached, and the rows so far.
    """
    t_end = check_run(scene, t_end, dt_out, rtol, atol, integrator, max_deflection)
    if integrator is None:
        integrator = "native" if kernel.backend == "c" else "radau"
    par = kernel_parameters(kernel.meta, scene) if par is None else par
    t_out = output_times(t_end, dt_out)
    start = time.perf_counter()
    res = integrate(kernel, scene, par, t_out, integrator, rtol, atol, progress, max_steps, y0)
    wall = time.perf_counter() - start
    t = t_out[: len(res.rows)]
    columns, table = sample(kernel, scene, par, t, res.rows, energy)
    ok, message, t_failed, rows = res.ok, res.message, res.t_failed, res.rows
    if ok and not np.all(np.isfinite(table)):
        ok, message = False, "non-finite output"
        t_failed = float(t[np.argmin(np.all(np.isfinite(table), axis=1))])
    bound = scene.beam.L if max_deflection is None else max_deflection
    k = first_diverged(table, bound)
    if k is not None:
        t_failed = float(t[k])
        ok, message = False, diverged_message(bound)
        t, rows, table = t[:k], rows[:k], table[:k]
    steep, slope = first_steep(kernel.meta, scene, rows)
    if steep is not None or (not ok and slope > 0.9):
        k = steep if steep is not None else len(rows)
        t_failed = float(t[k]) if k < len(t) else t_failed
        ok = False
        message = slope_message(kernel.meta, slope, steep is not None)
        t, rows, table = t[:k], rows[:k], table[:k]
    stats = dict(res.stats, message=message,  # the run's words, as result.message: "ok", or why it stopped
                 kernel=kernel.name,  # which kernel ran: the one specialised to the scene, or the general one
                 kernel_kind="general" if kernel.meta.get("scene") is None else "specialised")
    return SimResult(t, rows, columns, table, ok, message, t_failed, wall, stats, kernel.backend, integrator,
                     kernel.meta["method"], tuple(kernel.meta["counts"]), scene.name)


def write_csv(result: SimResult, target: str | Path | TextIO) -> None:
    """The result as CSV (one header row, then one row per output time) to a path, written atomically (the
    whole text, then files.write_atomic), or to an open text stream, row by row."""
    if isinstance(target, (str, Path)):
        import io

        from ..files import write_atomic

        text = io.StringIO()
        write_csv(result, text)
        write_atomic(target, text.getvalue())
        return
    target.write(",".join(result.columns) + "\n")
    for row in result.table:
        target.write(",".join(f"{v:.12g}" for v in row) + "\n")
