"""The baselines of the work-precision study: what a researcher writes without this project.

* :class:`HandBaseline` - the vectorised NumPy hand form of the corrected Eqs. 27-28 (:class:`generator.model.hand_numpy.HandModel`),
  integrated by scipy's ``solve_ivp`` with its finite-difference Jacobian (no ``jac`` given);
* :class:`LambdifyBaseline` - plain ``sympy.lambdify`` of f (aux definitions substituted, **no CSE**),
  ydot = (qd, M^-1 f) with M^-1 computed numerically, integrated the same way.

Both return states in the kernel's order y = (q1, q2, qd1, qd2), so the kernel's ``out`` gives u2.
Heavy imports stay inside functions.
"""
from __future__ import annotations

import math
import time

from ...timing import DeadlineExceeded, with_deadline

SCIPY_IMPLICIT = {"radau": "Radau", "bdf": "BDF", "lsoda": "LSODA"}


class _Counted:
    """A right-hand side that counts its calls (the finite-difference Jacobian's calls included) and keeps the
    last time it was called at."""

    def __init__(self, fun):
        self.fun, self.calls, self.t = fun, 0, math.nan

    def __call__(self, t, y):
        self.calls += 1
        self.t = t
        return self.fun(t, y)


def solve(fun, t_out, integrator: str, rtol: float, atol: float, n_states: int, timeout_s: float | None = 25.0):
    """(ok, message, rows at t_out, stats) for ``solve_ivp`` with no Jacobian (scipy differences it).

    A run still going after ``timeout_s`` is abandoned (ok False, the message names the time reached).
    """
    import numpy as np
    from scipy.integrate import solve_ivp

    capped = with_deadline(fun, timeout_s if timeout_s is not None else math.inf)  # CPU seconds
    counted = _Counted(capped)
    try:
        sol = solve_ivp(counted, (float(t_out[0]), float(t_out[-1])), np.zeros(n_states),
                        method=SCIPY_IMPLICIT[integrator], t_eval=t_out, rtol=rtol, atol=atol)
    except DeadlineExceeded:
        return False, f"CPU-time cap {timeout_s:g} s exceeded at t = {counted.t:.4g} s", np.empty((0, n_states)), \
            {"nfev": counted.calls}
    rows = sol.y.T
    ok = sol.status == 0 and len(rows) == len(t_out) and bool(np.all(np.isfinite(rows)))
    stats = {"nfev": counted.calls, "njev": int(sol.njev), "nlu": int(sol.nlu)}
    return ok, "ok" if ok else str(sol.message), rows, stats


class HandBaseline:
    """The hand form (Eqs. 27-28 corrected) in vectorised NumPy, as a researcher writes it."""

    label = "hand-numpy"

    def __init__(self, scene, counts):
        from ...model.hand_numpy import HandModel

        start = time.perf_counter()
        self.model = HandModel(scene, "mixed", tuple(counts))
        self.inputs = scene.motion.inputs
        self.n_states = 2 * (counts[0] + counts[1])
        self.setup_s = time.perf_counter() - start

    def rhs(self, t, y):
        return self.model.rhs(y, self.inputs(t))

    def integrate(self, t_out, integrator: str, rtol: float, atol: float, timeout_s: float | None = 25.0):
        return solve(self.rhs, t_out, integrator, rtol, atol, self.n_states, timeout_s)


class LambdifyBaseline:
    """``sympy.lambdify`` of the symbolic f without CSE; coefficients are bound to the scene's numbers.

    The parameters' values come from the kernel's own parameter list (``meta["parameters"]``: [name, spec] in
    ``par`` order) bound by :func:`generator.runtime.params.parameter_values`; they are passed to the lambdified function as
    trailing arguments (binding them by ``xreplace`` first costs ~20 s at n = 5 and gives the same numbers).
    """

    label = "sympy-lambdify"

    def __init__(self, scene, counts, meta: dict):
        import numpy as np
        import sympy as sp

        from ...runtime.params import Binder, parameter_values
        from ...symbolic.derive import derive
        from ...symbolic.symbols import INPUTS

        start = time.perf_counter()
        system = derive("mixed", tuple(counts))
        f = system.substituted_f()
        values = dict(zip((name for name, _ in meta["parameters"]), parameter_values(meta, scene), strict=True))
        y = list(system.coords.y)
        known = set(y) | set(INPUTS)
        params = sorted({s for e in f for s in sp.sympify(e).free_symbols if s not in known}, key=lambda s: s.name)
        missing = [s.name for s in params if s.name not in values]
        if missing:
            raise ValueError(f"lambdify baseline: no value for {', '.join(missing[:5])}")
        self.pvals = [float(values[s.name]) for s in params]
        self.fun = sp.lambdify(y + list(INPUTS) + params, f, modules="numpy", cse=False)
        self.Minv = Binder(scene, meta["counts"]).mass_inverse(meta["mass"])
        self.n = system.n
        self.n_states = 2 * system.n
        self.inputs = scene.motion.inputs
        self.chars = sum(len(str(e)) for e in f)
        self.setup_s = time.perf_counter() - start
        self._np = np

    def rhs(self, t, y):
        np = self._np
        f = np.array(self.fun(*y, *self.inputs(t), *self.pvals), dtype=float)
        return np.concatenate([y[self.n:], self.Minv @ f])

    def integrate(self, t_out, integrator: str, rtol: float, atol: float, timeout_s: float | None = 25.0):
        return solve(self.rhs, t_out, integrator, rtol, atol, self.n_states, timeout_s)
