"""Natural frequencies about the steady state against the spin rate (Campbell diagram, critical speed).

At a constant spin rate Omega (inputs u = [Omega, 0, 0, 0, 0, 0]) the steady state q* solves f(q, 0) = 0, the
right-hand side of Eqs. 27-28 with qdot = 0. It is found by Newton's method with the kernel's analytic Jacobian
block d(qdd)/dq, starting from the stretched straight state (q2 = 0, the axial equations alone). Where the
straight state is unstable (a real positive eigenvalue), the deflected, membrane-stabilised state is sought
by Newton from a start along the unstable eigenvector; the methods without membrane stiffening (cl; hdv on an
axially restrained beam) may have none, and the straight state is then reported as unstable.

The linearisation about q* is A = d(ydot)/dy (the kernel's Jacobian, gyroscopic terms kept); the natural
frequencies are |Im| of its oscillatory eigenvalue pairs, each pair once, ascending. Dimensionless:
gamma = Omega sqrt(rho L^4 / EI) and lambda = omega_n sqrt(rho L^4 / EI).

numpy and scipy are imported inside functions: the command line imports this module for its help.
The studies report and plot these results (generator/studies/campbell.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from ..contract import field_counts
#: Relative size (to the largest |eigenvalue|) below which a real or imaginary part counts as zero.
EIG_TOL = 1e-9
#: Start amplitudes (times L) of Newton along the unstable eigenvector for the deflected state.
DEFLECTION_STARTS = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1)


# ------------------------------------------------------------------------------------------- dynamics
@dataclass
class Dynamics:
    """qdd = M^-1 f(q, qdot, u) of one method and mode counts, and its Jacobian, at constant spin."""

    mu1: int
    mu2: int
    rhs: Callable  # (y, u) -> ydot
    jac: Callable  # (y, u) -> (2n, 2n)
    out: Callable | None = None  # (y, u) -> [u1, u2] at the scene's output point
    source: str = "kernel"
    kernel: object = None  # the RuntimeKernel, when built from one
    par: object = None  # its parameter array
    hub_radius: float = 0.0  # r (m): the root moves with v2 = Omega r
    #: the 3-D beam's flap and twist coordinates after q1, q2 (mu3 + mu4), and its field along the spin axis
    out_of_plane: int = 0
    field_z: float = 0.0
    twist: int = 0  # mu4, the last of the out-of-plane coordinates

    def inputs(self, Omega: float):
        """The kernel inputs at the constant spin rate Omega (:func:`spin_inputs`; a 3-D kernel's eight)."""
        u = spin_inputs(Omega, self.hub_radius)
        if self.out_of_plane:
            import numpy as np

            u = np.concatenate([u, [0.0, -self.field_z if self.field_z else 0.0]])
        return u

    @property
    def n(self) -> int:
        return self.mu1 + self.mu2 + self.out_of_plane

    def full_state(self, q, qd=None):
        import numpy as np

        return np.concatenate([np.asarray(q, float), np.zeros(self.n) if qd is None else qd])

    def acc(self, q, Omega: float):
        """M^-1 f(q, 0): the accelerations at rest in frame A (zero at a steady state)."""
        return self.rhs(self.full_state(q), self.inputs(Omega))[self.n:]

    def A(self, q, Omega: float):
        """The 2n x 2n linearisation d(ydot)/dy at (q, qdot = 0)."""
        return self.jac(self.full_state(q), self.inputs(Omega))


def spin_inputs(Omega: float, hub_radius: float = 0.0):
    """u = [Omega, 0, 0, Omega r, 0, 0]: a constant spin, the root at the hub radius r moving with v2 = Omega r."""
    import numpy as np

    return np.array([float(Omega), 0.0, 0.0, float(Omega) * float(hub_radius), 0.0, 0.0])


def kernel_dynamics(kernel, scene) -> Dynamics:
    """Dynamics from a loaded kernel (``generator.runtime.kernel.RuntimeKernel``), bound to the scene by its
    parameter array; a general kernel serves every spin rate."""
    import numpy as np

    from ..runtime.params import parameter_values

    par = parameter_values(kernel.meta, scene)
    n2 = kernel.states
    counts = kernel.meta["counts"]

    def rhs(y, u):
        return kernel.rhs(np.ascontiguousarray(y, dtype=float), u, par, np.empty(n2)).copy()

    def jac(y, u):
        return kernel.jac(np.ascontiguousarray(y, dtype=float), u, par, np.empty(n2 * n2)).reshape(n2, n2).copy()

    def out(y, u):
        return kernel.out(np.ascontiguousarray(y, dtype=float), u, par, np.empty(kernel.sizes.outputs)).copy()

    _, _, flap, twist = field_counts(counts)
    base = scene.motion.base
    return Dynamics(counts[0], counts[1], rhs, jac, out, f"kernel ({kernel.backend})", kernel, par,
                    hub_radius=scene.hub_radius, out_of_plane=flap + twist,
                    field_z=base.acceleration_z if base is not None else 0.0, twist=twist)


def hand_dynamics(scene, method: str, counts) -> Dynamics:
    """Dynamics from :class:`generator.model.hand_numpy.HandModel` with a complex-step Jacobian (exact to rounding).

    Independent of the symbolic derivation and fast to set up for any mode count (no code generation), so
    the tests use it for the convergence studies; it agrees with the kernel to rounding (tested).
    """
    import numpy as np

    from ..model.hand_numpy import HandModel

    model = HandModel(scene, method, tuple(counts))
    h = 1e-30

    def jac(y, u):
        m = len(y)
        cols = [model.rhs(y + 1j * h * np.eye(m)[j], u).imag / h for j in range(m)]
        return np.array(cols).T

    return Dynamics(counts[0], counts[1], lambda y, u: model.rhs(np.asarray(y, float), u), jac, None, "hand",
                    hub_radius=scene.hub_radius)


def scale_factor(scene) -> float:
    """sqrt(rho L^4 / EI): gamma = Omega * this, lambda = omega_n * this."""
    b = scene.beam
    return math.sqrt(b.rho * b.L**4 / (b.E * b.I))


# ------------------------------------------------------------------------------------------- steady state
@dataclass
class SteadyState:
    Omega: float
    q: object  # ndarray (n,)
    kind: str  # "straight", "deflected", or "straight-unstable" (no deflected state found)
    residual: float = 0.0
    mirror: object = None  # the symmetric deflected state from the opposite start (ndarray) or None


def newton(dyn: Dynamics, Omega: float, q0, free=None, max_iter: int = 60, tol: float = 1e-12):
    """Solve acc(q) = 0 by Newton with the analytic block d(acc)/dq, damped by the natural monotonicity test.

    ``free`` selects the unknowns (the rest stay at q0); returns (q, converged).
    """
    import numpy as np

    n = dyn.n
    free = np.arange(n) if free is None else np.asarray(free)
    q = np.array(q0, dtype=float)

    def step(qk):
        J = dyn.A(qk, Omega)[n:, :n][np.ix_(free, free)]
        return np.linalg.solve(J, -dyn.acc(qk, Omega)[free])

    for _ in range(max_iter):
        try:
            dq = step(q)
        except np.linalg.LinAlgError:
            return q, False
        size = np.linalg.norm(dq)
        if not np.isfinite(size):
            return q, False
        t = 1.0
        while True:  # accept the step when the next Newton step is smaller (Deuflhard's test)
            trial = q.copy()
            trial[free] += t * dq
            try:
                ok = np.linalg.norm(step(trial)) < (1 - t / 4) * size or t < 1e-3
            except np.linalg.LinAlgError:
                ok = False
            if ok or t < 1e-3:
                break
            t /= 2
        q = trial
        if size <= tol * max(np.linalg.norm(q), 1e-12):
            return q, True
    return q, False


def straight_state(dyn: Dynamics, Omega: float):
    """The stretched straight state: q2 = 0 and the axial equations alone solved for q1 (Newton from 0).

    A 3-D beam's adds its static twist (the propeller moment twists a pitched section whose two inertias differ;
    the twist moves no bending at a straight axis), and under a field along the spin axis its sag: then every
    coordinate is solved for, from the stretched straight state."""
    import numpy as np

    q, ok = newton(dyn, Omega, np.zeros(dyn.n), free=np.arange(dyn.mu1))
    if ok and dyn.field_z:
        q, ok = newton(dyn, Omega, q)
    elif ok and dyn.twist:
        q, ok = newton(dyn, Omega, q, free=np.r_[np.arange(dyn.mu1), np.arange(dyn.n - dyn.twist, dyn.n)])
    if not ok:
        raise RuntimeError(f"the axial equations did not converge at Omega = {Omega:g} rad/s")
    return q


def unstable_directions(dyn: Dynamics, q, Omega: float) -> list:
    """Real positive eigenvalues of A at q and the q-part of their eigenvectors (largest bending entry = 1)."""
    import numpy as np

    ev, V = np.linalg.eig(dyn.A(q, Omega))
    scale = max(np.abs(ev).max(), 1.0)
    found = []
    for k in np.argsort(-ev.real):
        lam = ev[k]
        if lam.real <= EIG_TOL * scale or abs(lam.imag) > EIG_TOL * scale:
            continue
        v = V[: dyn.n, k]
        v = (v / v[np.argmax(np.abs(v))]).real
        found.append((float(lam.real), v / np.abs(v[dyn.mu1:]).max()))
    return found


def _deflected(dyn: Dynamics, Omega: float, q, min_size: float):
    """Newton from q; the result if it converged to a stable state with bending deflection, else None."""
    import numpy as np

    q, ok = newton(dyn, Omega, q)
    if ok and np.abs(q[dyn.mu1:]).max() > min_size and not unstable_directions(dyn, q, Omega):
        return q
    return None


def _ladder(dyn: Dynamics, Omega: float, q0, v, L: float):
    """Newton from q0 + a L v for growing start amplitudes a: the first stable deflected state, or None."""
    for a in DEFLECTION_STARTS:
        q = _deflected(dyn, Omega, q0 + a * L * v, 1e-3 * a * L)
        if q is not None:
            return q
    return None


#: Largest step in Omega (rad/s) when following the deflected branch from the critical speed.
BRANCH_STEP = 0.1


class SteadyStates:
    """Steady states of one model at constant spin rates, following the deflected branch by continuation.

    Above the critical speed the straight state is unstable. The deflected state is sought just above the
    critical speed (Newton from a start along the unstable eigenvector, where that eigenvector is unique)
    and followed in steps of at most BRANCH_STEP rad/s to the requested speed, each Newton starting from the
    previous state: far above the critical speed several bending modes are unstable and a cold start can
    land on another equilibrium. The mirror state (q2 -> -q2) is solved too, as a check of the symmetry.
    """

    def __init__(self, dyn: Dynamics, L: float = 1.0):
        self.dyn, self.L = dyn, float(L)
        self._crit: float | None = None
        self._searched = -1.0  # the critical speed was searched for in [0, _searched]
        self._last = None  # (Omega, q) of the last deflected state

    def critical(self, high: float) -> float | None:
        """The critical speed (cached), searched up to max(20 rad/s, high)."""
        if self._searched < high:
            self._searched = max(high, 20.0)
            self._crit = critical_speed(self.dyn, 0.0, self._searched)
        return self._crit

    def at(self, Omega: float) -> SteadyState:
        import numpy as np

        dyn = self.dyn
        q0 = straight_state(dyn, Omega)
        unstable = unstable_directions(dyn, q0, Omega)
        residual = lambda q: float(np.abs(dyn.acc(q, Omega)).max())
        if not unstable:
            return SteadyState(Omega, q0, "straight", residual(q0))
        q = self._follow(Omega)
        if q is None:  # no membrane stiffening (cl; hdv when restrained) or the branch was lost
            self._last = None
            q = _ladder(dyn, Omega, q0, unstable[0][1], self.L)
        if q is None:
            return SteadyState(Omega, q0, "straight-unstable", residual(q0))
        self._last = (Omega, q)
        mirror = q.copy()
        mirror[dyn.mu1:] *= -1
        mirror = _deflected(dyn, Omega, mirror, 0.0)
        return SteadyState(Omega, q, "deflected", residual(q), mirror)

    def _follow(self, Omega: float):
        import numpy as np

        dyn = self.dyn
        if self._last is not None and self._last[0] <= Omega:
            w, q = self._last
        else:
            crit = self.critical(Omega)
            if crit is None or crit >= Omega:
                return None
            w = min(crit + 0.5 * BRANCH_STEP, 0.5 * (crit + Omega)) if Omega - crit > 1e-6 else Omega
            qs = straight_state(dyn, w)
            unstable = unstable_directions(dyn, qs, w)
            q = _ladder(dyn, w, qs, unstable[0][1], self.L) if unstable else None
            if q is None:
                return None
        steps = max(1, int(np.ceil((Omega - w) / BRANCH_STEP)))
        for wk in np.linspace(w, Omega, steps + 1)[1:]:
            q = _deflected(dyn, wk, q, 0.0)
            if q is None:
                return None
        return q


def steady_state(dyn: Dynamics, Omega: float, L: float = 1.0) -> SteadyState:
    """The straight state if stable, else the deflected membrane-stabilised state (see SteadyStates)."""
    return SteadyStates(dyn, L).at(float(Omega))


# ------------------------------------------------------------------------------------------- spectrum
@dataclass
class Spectrum:
    """Natural frequencies (rad/s, ascending) about one steady state, with the kind of each mode."""

    Omega: float
    state: SteadyState
    frequencies: list[float]
    kinds: list[str]  # "axial" or "bending": the larger share of |q|^2 in the eigenvector
    unstable: list[float] = field(default_factory=list)  # real parts > 0 (growth rates, 1/s)


def spectrum(dyn: Dynamics, state: SteadyState) -> Spectrum:
    """Eigenvalues of the linearisation A about the steady state: oscillatory pairs once, and instabilities."""
    import numpy as np

    ev, V = np.linalg.eig(dyn.A(state.q, state.Omega))
    scale = max(np.abs(ev).max(), 1.0)
    freqs, kinds, unstable = [], [], []
    for k, lam in enumerate(ev):
        if lam.real > EIG_TOL * scale:
            unstable.append(float(lam.real))
        elif lam.imag > EIG_TOL * scale:
            v = np.abs(V[: dyn.n, k]) ** 2
            freqs.append(float(lam.imag))
            kinds.append("bending" if v[dyn.mu1:].sum() >= v[: dyn.mu1].sum() else "axial")
    order = np.argsort(freqs)
    return Spectrum(state.Omega, state, [freqs[i] for i in order], [kinds[i] for i in order], sorted(unstable, reverse=True))


def spectra(dyn: Dynamics, omegas, L: float = 1.0) -> list[Spectrum]:
    """Spectra at each spin rate, in the given order (the deflected branch is followed in ascending order)."""
    states = SteadyStates(dyn, L)
    found = {w: spectrum(dyn, states.at(w)) for w in sorted({float(w) for w in omegas})}
    return [found[float(w)] for w in omegas]


def bending(sp: Spectrum) -> list[float]:
    return [w for w, k in zip(sp.frequencies, sp.kinds, strict=True) if k == "bending"]


# ------------------------------------------------------------------------------------------- no axial coupling
def decoupled_bending(scene, method: str, counts, Omega: float):
    """(lambda_flap, lambda_inplane), ascending: the bending block alone, "axial coupling switched off".

    Built from the :class:`generator.model.hand_numpy.HandModel` arrays, independently of the kernel. The bending block
    keeps the centrifugal stiffening K^c of the steady straight state and drops the Coriolis coupling to q1:
    K^c = sum_k p_k A122_k (mixed: the membrane force in the strain basis, p = (K^S)^-1 A11 q1*),
    sum_j q1*_j D122_j (nnc), Omega^2 K^G (hdv), 0 (cl). The straight state solves the axial equations
    (A11^T (K^S)^-1 A11 or K11 - Omega^2 m11) q1* = Omega^2 (S1 + r R1), r the hub radius. In-plane: (K^b + K^c - Omega^2 m22) v = w^2 m22 v;
    flapwise (out of the plane of rotation) drops the -Omega^2 m22 softening, so lambda_in^2 = lambda_flap^2 - gamma^2.
    """
    import numpy as np
    from scipy.linalg import eigh

    from ..model.hand_numpy import HandModel

    h = HandModel(scene, method, tuple(counts))
    W2, r = float(Omega) ** 2, scene.hub_radius
    K11 = h.A11.T @ h.GS @ h.A11 if method == "mixed" else h.K11
    q1 = np.linalg.solve(K11 - W2 * h.m11, W2 * (h.S1 + r * h.R1))  # the hub radius: Omega^2 int rho (r + x) phi1
    if method == "mixed":
        Kb, Kc = h.bending, np.einsum("k,kli->li", h.GS @ (h.A11 @ q1), h.A122)
    elif method == "nnc":
        Kb, Kc = h.K22, np.einsum("j,jik->ik", q1, h.D122)
    elif method == "hdv":
        Kb, Kc = h.K22, W2 * (h.KG + r * h.KH)  # the pull int rho (r + x) H of HDV's foreshortening
    else:
        Kb, Kc = h.K22, np.zeros_like(h.K22)
    s = scale_factor(scene)
    flap = eigh(Kb + Kc, h.m22, eigvals_only=True)
    inplane = eigh(Kb + Kc - W2 * h.m22, h.m22, eigvals_only=True)
    return np.sqrt(flap) * s, np.sign(inplane) * np.sqrt(np.abs(inplane)) * s


def bending_block_frequencies(dyn: Dynamics, q, Omega: float):
    """|Im| of the eigenvalues of A restricted to (q2, q2dot), at q: the kernel's bending block without the
    Coriolis coupling to q1 (one per pair, ascending)."""
    import numpy as np

    n, m1 = dyn.n, dyn.mu1
    idx = np.r_[m1:n, n + m1:2 * n]
    ev = np.linalg.eigvals(dyn.A(q, Omega)[np.ix_(idx, idx)])
    return np.sort(ev.imag[ev.imag > 0])


# ------------------------------------------------------------------------------------------- stability
def straight_unstable(dyn: Dynamics, Omega: float) -> bool:
    """The straight state has a negative stiffness: d(acc)/dq has a real positive eigenvalue (divergence)."""
    import numpy as np

    q = straight_state(dyn, Omega)
    n = dyn.n
    ev = np.linalg.eigvals(dyn.A(q, Omega)[n:, :n])
    return bool(np.max(ev.real) > 0)


def critical_speed(dyn: Dynamics, low: float = 0.0, high: float = 20.0, tol: float = 1e-10) -> float | None:
    """The lowest spin rate at which the straight state loses stability, by bisection; None if stable at high.

    The stiffness d(acc)/dq has real eigenvalues -omega^2 without the gyroscopic terms, so its sign change is
    sharper than the appearance of a real eigenvalue of A (whose size grows only like sqrt(Omega - Omega_crit)).
    A coarse scan brackets the first crossing.
    """
    import numpy as np

    grid = np.linspace(low, high, 41)
    prev = grid[0]
    if straight_unstable(dyn, prev):
        return float(prev)
    for w in grid[1:]:
        if straight_unstable(dyn, w):
            a, b = prev, w
            while b - a > tol * max(b, 1.0):
                mid = 0.5 * (a + b)
                a, b = (a, mid) if straight_unstable(dyn, mid) else (mid, b)
            return float(0.5 * (a + b))
        prev = w
    return None


@dataclass
class ConstantSpinRun:
    """A constant-spin integration from the straight state plus a tiny bending perturbation."""

    Omega: float
    t: object
    u2: object
    u2_initial: float
    u2_max: float
    growth_rate: float | None  # fitted slope of log|u2| while it grows through [10, 1000] x the start


def constant_spin_run(dyn: Dynamics, Omega: float, t_end: float = 40.0, perturbation: float = 1e-6,
                      rtol: float = 1e-9, atol: float = 1e-14) -> ConstantSpinRun:
    """Integrate at constant Omega from y0 = (q_straight + perturbation in q2_1, 0), output every 0.02 s.

    A run from y0 = 0 keeps q2 = 0, which is invariant: nothing can grow; this needs a non-zero y0. Starting
    from the straight state also keeps the stiff axial modes quiet. The integrator is the kernel's compiled
    Radau IIA (a constant-rate motion program) with the C backend, else scipy's Radau.
    """
    import numpy as np

    if dyn.out is None:
        raise ValueError("constant_spin_run needs kernel dynamics (an output function)")
    n = dyn.n
    y0 = np.zeros(2 * n)
    y0[:n] = straight_state(dyn, Omega)
    y0[dyn.mu1] = perturbation
    u = dyn.inputs(Omega)
    t_out = np.linspace(0.0, t_end, int(round(t_end / 0.02)) + 1)
    k = dyn.kernel
    if k is not None and k.backend == "c" and k.library is not None:
        from ..model.motion import Motion
        from ..runtime.integrators import NativeRadau

        program = Motion("constant", Omega, 1.0, hub_radius=dyn.hub_radius).program()
        loop = NativeRadau(k.library, k.prefix, k.sizes)
        code, rows, info = loop.integrate(y0, t_out, rtol, atol, program, dyn.par)
        if code != 0:
            raise RuntimeError(f"constant-spin run failed at t = {info['t_reached']:g} s: {info['message']}")
    else:
        from scipy.integrate import solve_ivp

        sol = solve_ivp(lambda t, y: dyn.rhs(y, u), (0.0, t_end), y0, method="Radau", t_eval=t_out,
                        jac=lambda t, y: dyn.jac(y, u), rtol=rtol, atol=atol)
        rows = sol.y.T
    t = t_out[: len(rows)]
    u2 = np.array([dyn.out(y, u)[1] for y in rows])
    env = np.abs(u2)
    a0 = env[0]
    growth = None
    # Fit log|u2| while it grows through [10, 1000] x the start: the linear regime, well below saturation.
    hi = np.nonzero(env > 1e3 * a0)[0]
    if len(hi):
        lo = np.nonzero(env[: hi[0]] < 1e1 * a0)[0]
        if len(lo) and hi[0] - lo[-1] > 3:
            seg = slice(lo[-1], hi[0] + 1)
            growth = float(np.polyfit(t[seg], np.log(env[seg]), 1)[0])
    return ConstantSpinRun(Omega, t, u2, float(a0), float(env.max()), growth)


# ------------------------------------------------------------------------------------------- results
def results_dict(scene, method: str, counts, spectra_list: list[Spectrum], count: int | None, dyn: Dynamics) -> dict:
    """The JSON of the interface (omega, gamma, frequencies, lambda) plus kinds, states and instabilities."""
    s = scale_factor(scene)
    k = count if count else None
    rows = {"omega": [], "gamma": [], "frequencies": [], "lambda": [], "kinds": [], "state": [], "unstable": [],
            "output_deflection": []}
    for sp in spectra_list:
        w = sp.frequencies[:k]
        rows["omega"].append(sp.Omega)
        rows["gamma"].append(sp.Omega * s)
        rows["frequencies"].append(w)
        rows["lambda"].append([x * s for x in w])
        rows["kinds"].append(sp.kinds[:k])
        rows["state"].append(sp.state.kind)
        rows["unstable"].append(sp.unstable)
        if dyn.out is not None:
            rows["output_deflection"].append([float(v) for v in dyn.out(dyn.full_state(sp.state.q), dyn.inputs(sp.Omega))])
    if dyn.out is None:
        del rows["output_deflection"]
    head = {"scene": scene.name, "method": method, "counts": list(counts), "scale_sqrt_rhoL4_EI": s,
            "source": dyn.source}
    return {**head, **rows}
