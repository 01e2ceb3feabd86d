"""The driver: integrate a kernel for a scene and sample the outputs at a fixed output step.

Integrators:
* ``native``: the compiled Radau IIA time loop inside the C kernel (analytic Jacobian, dense output);
* ``rodas``: the compiled Rodas5P Rosenbrock loop inside the C kernel (the same, with no Newton iteration);
* ``radau``, ``bdf``, ``lsoda``: scipy's ``solve_ivp`` with the analytic Jacobian of the kernel;
* ``rk45``, ``dop853``: scipy's explicit methods (slow on this stiff system; there for comparison).
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np

from . import build
from .errors import InputError
from .kernel import RuntimeKernel, load_kernel
from .params import parameter_values

INTEGRATORS = ("native", "rodas", "radau", "bdf", "lsoda", "rk45", "dop853")
BACKENDS = ("c", "numpy")
NATIVE = {"native": "NativeRadau", "rodas": "NativeRodas"}  # compiled loops: their wrapper in native_radau
SCIPY_METHODS = {"radau": "Radau", "bdf": "BDF", "lsoda": "LSODA", "rk45": "RK45", "dop853": "DOP853"}


@dataclass
class SimResult:
    t: np.ndarray
    y: np.ndarray  # (rows, states)
    columns: list[str]
    table: np.ndarray  # (rows, len(columns))
    ok: bool
    message: str
    t_failed: float | None
    wall_s: float
    stats: dict = field(default_factory=dict)
    backend: str = "c"
    integrator: str = "native"


class _NonFinite(Exception):
    def __init__(self, t: float):
        self.t = t


def select_kernel(scene, method: str, counts, backend: str, specialize: bool = True, warn=print,
                  form: str = "auto") -> RuntimeKernel:
    """The kernel for a run; the C backend falls back to numpy with a warning where no compiler works.

    ``form``: ``auto``, ``unrolled`` or ``tables`` (``kernel.resolve_form``).
    """
    if backend not in BACKENDS:
        raise InputError(f"--backend: unknown backend {backend!r} (known: {', '.join(BACKENDS)})")
    if backend == "c":
        try:
            return load_kernel(method, counts, "c", scene, specialize, form)
        except build.BuildError as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            warn(f"warning: C backend unavailable ({first}); falling back to numpy", file=sys.stderr)
    return load_kernel(method, counts, "numpy", scene, specialize, form)


def output_times(t_end: float, dt_out: float) -> np.ndarray:
    n = int(np.floor(t_end / dt_out + 1e-9))
    t = np.arange(n + 1) * dt_out
    return t if t[-1] >= t_end - 1e-12 else np.append(t, t_end)


def _motion_par(motion) -> np.ndarray:
    return np.array([motion.Omega_s, motion.T_s])


class _Progress:
    """Prints progress on stderr once a run has taken more than a couple of seconds."""

    def __init__(self, t_end: float, enabled: bool):
        self.t_end, self.enabled = t_end, enabled
        self.start = self.last = time.perf_counter()

    def __call__(self, t: float) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.start > 2.0 and now - self.last > 1.0:
            self.last = now
            print(f"  t = {t:8.3f} / {self.t_end:g} s  ({now - self.start:5.1f} s elapsed)", file=sys.stderr)


def integrate(kernel: RuntimeKernel, scene, par: np.ndarray, t_out: np.ndarray, integrator: str,
              rtol: float, atol: float, progress: bool = False, max_steps: int = 10_000_000,
              y0: np.ndarray | None = None):
    """(ok, message, t_failed, y rows at t_out reached, stats); the state starts at rest unless ``y0``."""
    n = kernel.states
    y0 = np.zeros(n) if y0 is None else np.array(y0, dtype=float)
    motion = scene.motion
    if integrator in NATIVE:
        if kernel.backend != "c" or kernel.library is None:
            raise InputError(f"--integrator {integrator} needs the C backend (no working C compiler, or --backend numpy)")
        from . import native_radau

        solver = getattr(native_radau, NATIVE[integrator])(kernel.library, kernel.prefix)
        code, rows, info = solver.integrate(y0, t_out, rtol, atol, motion.code, _motion_par(motion), par, max_steps=max_steps)
        if code == 0 and np.all(np.isfinite(rows)):
            return True, "ok", None, rows, info
        return False, info["message"], info["t_reached"], rows, info
    if integrator not in SCIPY_METHODS:
        raise InputError(f"--integrator: unknown integrator {integrator!r} (known: {', '.join(INTEGRATORS)})")
    from scipy.integrate import solve_ivp

    rhs, jac = kernel.rhs, kernel.jac
    inputs = motion.inputs
    ydot = np.empty(n)
    J = np.empty(n * n)
    report = _Progress(float(t_out[-1]), progress)
    counts = {"nfev": 0, "njev": 0}

    def fun(t, y):
        counts["nfev"] += 1
        out = rhs(y, inputs(t), par, ydot).copy()
        if not np.all(np.isfinite(out)):
            raise _NonFinite(t)
        report(t)
        return out

    def jacobian(t, y):
        counts["njev"] += 1
        return jac(y, inputs(t), par, J).reshape(n, n).copy()

    method = SCIPY_METHODS[integrator]
    kw = {"jac": jacobian} if method in ("Radau", "BDF", "LSODA") else {}
    try:
        sol = solve_ivp(fun, (t_out[0], t_out[-1]), y0, method=method, t_eval=t_out, rtol=rtol, atol=atol, **kw)
    except _NonFinite as exc:
        return False, "non-finite state", exc.t, np.empty((0, n)), counts
    rows = np.ascontiguousarray(sol.y.T)  # C kernels read y through a raw pointer: rows must be contiguous
    stats = dict(counts, nfev_solver=int(sol.nfev), njev_solver=int(sol.njev), nlu=int(sol.nlu))
    if sol.status != 0 or not np.all(np.isfinite(rows)):
        finite = np.all(np.isfinite(rows), axis=1)
        keep = int(np.argmin(finite)) if not finite.all() else len(rows)
        t_fail = float(sol.t[keep - 1]) if keep else float(t_out[0])
        return False, sol.message if sol.status != 0 else "non-finite state", t_fail, rows[:keep], stats
    return True, "ok", None, rows, stats


def run(scene, method: str = "mixed", counts=None, backend: str = "c", integrator: str | None = None,
        rtol: float = 1e-6, atol: float = 1e-9, dt_out: float = 0.01, t_end: float | None = None,
        energy: bool = False, specialize: bool = True, progress: bool = False, kernel: RuntimeKernel | None = None,
        warn=print, max_deflection: float | None = None, form: str = "auto") -> SimResult:
    """Simulate ``scene`` and return the sampled outputs (t, u1, u2 [, T, V, h]).

    A run whose deflection at the output point exceeds ``max_deflection`` (default: the beam length L) has
    diverged: the model no longer describes a beam there. It ends as a failure at the first such time, with
    the rows before it kept, instead of returning finite but meaningless numbers.
    """
    counts = tuple(scene.counts.as_tuple() if counts is None else counts)
    t_end = scene.t_end if t_end is None else t_end
    kernel = kernel or select_kernel(scene, method, counts, backend, specialize, warn, form)
    if integrator is None:
        integrator = "native" if kernel.backend == "c" else "radau"
    par = parameter_values(kernel.meta, scene)
    t_out = output_times(t_end, dt_out)
    start = time.perf_counter()
    ok, message, t_failed, rows, stats = integrate(kernel, scene, par, t_out, integrator, rtol, atol, progress)
    wall = time.perf_counter() - start
    t = t_out[: len(rows)]
    columns = ["t", "u1", "u2"] + (["T", "V", "h"] if energy else [])
    table = np.empty((len(rows), len(columns)))
    out2, e3 = np.empty(2), np.empty(3)
    for k, (tk, yk) in enumerate(zip(t, rows)):
        u = scene.motion.inputs(tk)
        table[k, 0] = tk
        table[k, 1:3] = kernel.out(yk, u, par, out2)
        if energy:
            table[k, 3:6] = kernel.energy(yk, u, par, e3)
    bound = scene.beam.L if max_deflection is None else max_deflection
    beyond = np.nonzero(np.max(np.abs(table[:, 1:3]), axis=1) > bound)[0] if len(table) else []
    if len(beyond):
        k = int(beyond[0])
        t_failed = float(t[k])
        ok, message = False, f"diverged: deflection at the output point exceeds {bound:g} m"
        t, rows, table = t[:k], rows[:k], table[:k]
    return SimResult(t, rows, columns, table, ok, message, t_failed, wall, stats, kernel.backend, integrator)


def write_csv(result: SimResult, stream) -> None:
    stream.write(",".join(result.columns) + "\n")
    for row in result.table:
        stream.write(",".join(f"{v:.12g}" for v in row) + "\n")
