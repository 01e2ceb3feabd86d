"""``python -m generator stress``: numerical stability under stress (many modes, harsh motion, long runs,
ill-conditioned strain bases, tolerance sweeps). Writes ``stress.md`` and ``stress.csv`` into ``--out``.

Every case is one row: case, setting, outcome, the figure measured, wall time. A run either completes or
fails with a message; none may hang (native runs are capped in steps, scipy runs in wall time,
many-modes kernel builds run in a child process with a wall limit) and none may
return non-finite rows as a success (that outcome is reported as ``SILENT-NAN``).

Only the standard library is imported at module top (cli imports this module on every command).
"""
from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path

from ..errors import InputError
from ..files import write_atomic
from ..paths import PACKAGE
from ..timing import DeadlineExceeded, run_killed_after, with_deadline
from .common import fresh_cache, markdown_table

#: Step cap of the native integrator (about 20-60 s of wall on this problem) and wall cap of scipy runs.
NATIVE_MAX_STEPS = 1_000_000
SCIPY_WALL_S = 60.0
#: Wall limit of the child process that generates and compiles a many-modes kernel (seconds in tables form).
BIG_KERNEL_WALL_S = 120.0
#: Slope |u2,x| (rad) beyond which the von Karman strain of Eq. 9 stops being a fair model.
VON_KARMAN_SLOPE = 0.3


@dataclass
class Row:
    case: str
    setting: str
    outcome: str
    figure: str
    wall_s: float = 0.0


@dataclass
class Run:
    ok: bool
    message: str
    t: object  # np.ndarray of output times reached
    y: object  # states (rows, 2n)
    table: object  # t, u1, u2 [, T, V, h]
    wall_s: float


# ------------------------------------------------------------------------------------------------ helpers
def _scene(base: str = "cantilever", **changes):
    from ..model.scene import builtin

    return dataclasses.replace(builtin(base), **changes)


def _kernel(scene, counts, form: str = "auto"):
    """The general (not specialised) C kernel: one kernel serves every motion and strain basis."""
    from ..pipeline import kernel_for_run

    return kernel_for_run(scene, "mixed", tuple(counts), backend="c", specialize=False, form=form)


def run_case(kernel, scene, t_end: float, dt_out: float, integrator: str = "native", rtol: float = 1e-6,
             atol: float = 1e-9, energy: bool = False, wall_s: float = SCIPY_WALL_S,
             max_steps: int = NATIVE_MAX_STEPS, y0=None) -> Run:
    """Integrate from rest (or ``y0``) with a step cap (the compiled loops) or a wall cap (scipy): the run and
    its outputs as ``simulate`` writes them, and a success with rows beyond the beam length reported as
    diverged (runtime.simulate.run, which this calls)."""
    import numpy as np

    from ..names import COMPILED_INTEGRATORS
    from ..runtime.simulate import run

    k = kernel
    if integrator not in COMPILED_INTEGRATORS:  # a compiled loop never calls the Python rhs
        k = dataclasses.replace(kernel, rhs=with_deadline(kernel.rhs, wall_s, time.perf_counter, "wall cap"))
    start = time.perf_counter()
    try:
        res = run(k, scene, integrator=integrator, rtol=rtol, atol=atol, dt_out=dt_out, t_end=t_end, energy=energy,
                  max_steps=max_steps, y0=y0)
    except DeadlineExceeded:  # solve_ivp returns nothing when interrupted: no rows, time reached unknown
        empty = np.empty((0, 6 if energy else 3))
        return Run(False, f"wall cap {wall_s:g} s reached (no rows kept)", np.empty(0),
                   np.empty((0, kernel.states)), empty, time.perf_counter() - start)
    message = res.message
    if not res.ok and message.startswith("diverged"):
        message = (f"DIVERGED: |u2| > L from t = {res.t_failed:.3g} s" if res.t_failed is not None else message)
    return Run(res.ok, message, res.t, res.states, res.table, res.wall_s)


def _outcome(run: Run) -> str:
    if run.ok:
        return "ok"
    if not len(run.t):
        return f"failed: {run.message}"
    reached = float(run.t[-1]) if len(run.t) else 0.0
    return f"failed at t = {reached:.4g} s: {run.message}"


def _slope_max(scene, counts, y) -> float:
    """max over rows and nodes of |u2,x| = |sum_i phi2i,x(x) q2i| (Eq. 12 differentiated)."""
    import numpy as np

    from ..model.modes import family, table

    mu1, mu2 = counts[0], counts[1]
    x = np.linspace(0.0, scene.beam.L, 201)
    phi_x = table(family(scene.bending_family, scene.beam.L), mu2, x, 1)
    return float(np.abs(np.asarray(y)[:, mu1:mu1 + mu2] @ phi_x).max()) if len(y) else math.nan


def mode_quality(scene, counts) -> dict:
    """Orthogonality max|G - I| of phi1, phi2 (G = normalised int phi_i phi_j dx) and the largest boundary residual
    (clamped-free: phi(0), phi'(0), phi''(L), phi'''(L), each divided by beta^k), by composite Gauss rules."""
    import numpy as np

    from ..model.modal import composite_rule
    from ..model.modes import family, table

    L = scene.beam.L
    out = {}
    for label, name, count in (("phi1", scene.axial_family, counts[0]), ("phi2", scene.bending_family, counts[1])):
        fam = family(name, L)
        panels = max(4, math.ceil(2 * fam.wavenumber(count) * L / 2.0))
        x, w = composite_rule(0.0, L, panels)
        P = table(fam, count, x)
        G = (P * w) @ P.T
        d = 1.0 / np.sqrt(np.diag(G))  # rods are normalised to int phi^2 = L/2, bending modes to L
        out[f"ortho_{label}"] = float(np.abs(G * d[:, None] * d[None, :] - np.eye(count)).max())
    fam = family(scene.bending_family, L)
    residual = 0.0
    if scene.bending_family == "clamped-free":
        for i in range(1, counts[1] + 1):
            b = fam.wavenumber(i)
            for x0, k in ((0.0, 0), (0.0, 1), (L, 2), (L, 3)):
                residual = max(residual, abs(float(fam(i, np.array([x0]), k)[0])) / b**k)
    out["boundary"] = residual
    return out


def conditions(scene, counts, meta=None) -> tuple[dict, str]:
    """cond of K^S (Eq. 40), K^B (Eq. 41) and, given a kernel's meta, M; plus any warning or error raised."""
    from ..runtime.params import Binder

    binder = Binder(scene, tuple(counts))
    notes = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for name in ("GS", "GB"):
            try:
                binder.inverse(name)
            except (InputError, ValueError) as exc:  # stable_inverse: not positive definite in floating point
                binder.conditions[name] = math.inf
                notes.append(f"error: {exc}")
        if meta is not None:
            binder.mass_inverse(meta["mass"])
    notes = [f"warning: {w.message}" for w in caught] + notes
    return dict(binder.conditions), " ".join(" ".join(notes).split())


def _fmt_cond(c: dict) -> str:
    return ", ".join(f"cond({'K^S' if k == 'GS' else 'K^B' if k == 'GB' else k})={v:.3g}" for k, v in c.items())


# -------------------------------------------------------------------------------------------------- cases
# The many-modes ladder: each rung is compared with the rung named beside it. mu2 = nu2 grows to 30 at
# mu1 = 10; the mu1 steps beyond 10 show the (slower) axial convergence that mu1 = 10 leaves.
MODES_LADDER = (((5, 5, 5, 5), None), ((5, 10, 5, 10), (5, 5, 5, 5)), ((10, 10, 10, 10), (5, 10, 5, 10)),
                ((15, 10, 15, 10), (10, 10, 10, 10)), ((20, 10, 20, 10), (15, 10, 15, 10)),
                ((10, 20, 10, 20), (10, 10, 10, 10)), ((10, 25, 10, 25), (10, 20, 10, 20)),
                ((10, 30, 10, 30), (10, 25, 10, 25)))
MODES_LADDER_QUICK = (((5, 5, 5, 5), None), ((5, 10, 5, 10), (5, 5, 5, 5)), ((5, 15, 5, 15), (5, 10, 5, 10)))
#: Tolerances of the ladder: tight, so that the count differences stand well above the integration error
#: (about 4e-11 m at rtol 1e-8, see the tolerance sweep).
MODES_RTOL, MODES_ATOL = 1e-8, 1e-11


# Run in a child process: generate and compile one general kernel into the cache, print the seconds it took.
_BUILD_SNIPPET = ("import sys, time\nfrom generator.pipeline import kernel\nstart = time.perf_counter()\n"
                  "kernel('mixed', tuple(int(c) for c in sys.argv[1].split(',')), form=sys.argv[2])\n"
                  "print(time.perf_counter() - start)\n")


def build_kernel_guarded(counts, form: str = "tables", wall_s: float = BIG_KERNEL_WALL_S) -> tuple[float | None, str]:
    """Generate and compile the general mixed kernel in a child process killed after ``wall_s`` (the hang guard:
    SymPy generation has no time limit of its own). Returns (generate + compile seconds, measured in the child,
    or None on failure; a message). The kernel lands in $BEAMGEN_CACHE_DIR, where the caller then loads it."""
    env = dict(os.environ)
    root = str(PACKAGE.parent)  # the child imports this package wherever it is run from
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [sys.executable, "-c", _BUILD_SNIPPET, ",".join(map(str, counts)), form]
    proc = run_killed_after(cmd, wall_s, env=env)  # on a timeout the compiler (a grandchild) dies too
    if proc is None:
        return None, f"too slow: generate + compile not done in {wall_s:g} s"
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return None, f"build failed (exit {proc.returncode}): {last[:200]}"
    return float(proc.stdout.split()[-1]), ""


@dataclass
class Rung:
    """One count setting of the many-modes ladder, compared with ``reference`` (an earlier rung)."""
    counts: tuple
    reference: tuple | None
    build_s: float | None  # generate + compile in the child process; None if that failed
    failure: str  # why there is no run ("" if there is one)
    quality: dict  # mode_quality
    cond: dict  # conditions: GS, GB and (with a kernel) M
    warning: str
    run: Run | None = None
    diff: float = math.nan  # max over the run of |u2 - u2(reference counts)|


def spin_up_ladder(scene, ladder, rtol: float = MODES_RTOL, atol: float = MODES_ATOL,
                   wall_s: float = BIG_KERNEL_WALL_S) -> list[Rung]:
    """The 30 s spin-up for each (counts, reference) of ``ladder`` with tables-form kernels, each built in a
    fresh cache (guarded by ``wall_s``), plus the conditioning and mode quality at those counts."""
    import numpy as np

    rungs: list[Rung] = []
    u2_of = {}
    with fresh_cache():
        for counts, reference in ladder:
            build_s, failure = build_kernel_guarded(counts, "tables", wall_s)
            quality = mode_quality(scene, counts)
            if failure:
                rungs.append(Rung(counts, reference, None, failure, quality, *conditions(scene, counts)))
                continue
            kernel = _kernel(scene, counts, form="tables")  # a cache hit: built just now
            rung = Rung(counts, reference, build_s, "", quality, *conditions(scene, counts, kernel.meta))
            rung.run = run_case(kernel, scene, 30.0, 0.01, rtol=rtol, atol=atol)
            if rung.run.ok:
                u2_of[counts] = rung.run.table[:, 2]
                if reference in u2_of:
                    rung.diff = float(np.abs(u2_of[counts] - u2_of[reference]).max())
            rungs.append(rung)
    return rungs


def many_modes(quick: bool) -> list[Row]:
    """Cantilever, mixed, 30 s spin-up for a ladder of counts up to mu2 = nu2 = 30 (tables-form kernels, each
    built fresh): build and run time, peak u2, max|u2 - u2(reference counts)| over the run, finiteness, cond(M),
    cond(K^S) (Eq. 40), cond(K^B) (Eq. 41), and the orthogonality and boundary residuals of the modes."""
    import numpy as np

    scene = _scene()
    rows = []
    rungs = spin_up_ladder(scene, MODES_LADDER_QUICK if quick else MODES_LADDER)
    for r in rungs:
        q = r.quality
        quality = (f"max|G-I| phi1={q['ortho_phi1']:.1e} phi2={q['ortho_phi2']:.1e}; "
                   f"boundary residual={q['boundary']:.1e}")
        setting = f"30 s spin-up {r.counts}" + (f" vs {r.reference}" if r.reference else "") + f", rtol={MODES_RTOL:g}"
        if r.failure:
            rows.append(Row("many modes", setting, r.failure, f"{quality}; {_fmt_cond(r.cond)}"))
            continue
        run, u2 = r.run, r.run.table[:, 2]
        fig = (f"build {r.build_s:.1f} s, run {run.wall_s:.2f} s; "
               f"peak u2={u2.min():.7f} m at t={run.t[np.argmin(u2)]:.2f} s")
        if math.isfinite(r.diff):
            fig += f"; max|u2 - u2{r.reference}|={r.diff:.2e} m"
        fig += f"; finite={bool(np.isfinite(run.y).all())}; {_fmt_cond(r.cond)}; {quality}"
        rows.append(Row("many modes", setting, "warn" if r.warning and run.ok else _outcome(run), fig,
                        r.build_s + run.wall_s))
    # the two kernel forms are the same equations: the unrolled kernel of generated/ against the tables one
    first = rungs[0]
    if first.run is not None and first.run.ok:
        run = run_case(_kernel(scene, first.counts, form="unrolled"), scene, 30.0, 0.01, rtol=MODES_RTOL,
                       atol=MODES_ATOL)
        diff = np.abs(run.table[:, 2] - first.run.table[:, 2]).max() if run.ok else math.nan
        rows.append(Row("many modes", f"30 s spin-up {first.counts}: unrolled vs tables form, rtol={MODES_RTOL:g}",
                        _outcome(run), f"max|u2(unrolled) - u2(tables)|={diff:.2e} m", run.wall_s))
    return rows


def harsh_motion(quick: bool) -> list[Row]:
    """Spin-up to Omega_s up to 20 rad/s (Ts = 15 s) and fast spin-ups at Omega_s = 6 rad/s."""
    from ..model.motion import Motion

    counts = (5, 5, 5, 5)
    scene = _scene()
    kernel = _kernel(scene, counts)
    settings = [(20.0, 15.0), (6.0, 1.0)] if quick else [(w, 15.0) for w in (0.0, 2.0, 4.0, 6.0, 10.0, 15.0, 20.0)]
    if not quick:
        settings += [(6.0, 5.0), (6.0, 2.0), (6.0, 1.0)]
    rows = []
    for omega, ts in settings:
        s = dataclasses.replace(scene, motion=Motion("spin-up", omega, ts))
        run = run_case(kernel, s, 30.0, 0.01)
        import numpy as np

        u2 = np.abs(run.table[:, 2]).max() if len(run.t) else math.nan
        slope = _slope_max(s, counts, run.y)
        note = "within von Karman range" if slope <= VON_KARMAN_SLOPE else "BEYOND moderate rotation: Eq. 9 not fair"
        rows.append(Row("harsh motion", f"Omega_s={omega:g} rad/s, T_s={ts:g} s", _outcome(run),
                        f"max|u2|/L={u2 / s.beam.L:.4g}; max|u2,x|={slope:.4g} rad ({note})", run.wall_s))
    return rows


#: Long runs about the steady state: the stretched straight state at this spin rate, plus this much of the
#: first bending coordinate (m). Started there, the axial modes are barely excited and every integrator can
#: cover 1000 s; started from rest, the sudden centrifugal load rings every axial mode (the rows "from rest").
STEADY_OMEGA, STEADY_BUMP = 6.0, 0.05


def steady_start(scene, counts, Omega: float = STEADY_OMEGA, bump: float = STEADY_BUMP):
    """y0 = y* + Re(v): y* the stretched straight state at constant Omega (``analysis.frequencies.straight_state``),
    v the eigenvector of the lowest bending frequency of the linearisation there, scaled so that its q2_1 is
    ``bump``. Nearly a single-mode free vibration: the stiff axial modes and the higher bending modes stay
    quiet, so every integrator can take long steps."""
    import numpy as np

    from ..analysis.frequencies import kernel_dynamics, newton, straight_state

    dyn = kernel_dynamics(_kernel(scene, counts), scene)
    q = straight_state(dyn, Omega)
    ev, V = np.linalg.eig(dyn.A(q, Omega))
    mu1 = counts[0]
    bending = [k for k in range(len(ev)) if ev[k].imag > 0
               and np.sum(np.abs(V[mu1:dyn.n, k]) ** 2) > np.sum(np.abs(V[:mu1, k]) ** 2)]
    k = min(bending, key=lambda j: ev[j].imag)
    v = (V[:, k] / V[mu1, k] * bump).real  # phase and size: q2_1 is exactly ``bump``, at zero velocity
    # The axial coordinates in equilibrium with that bending shape (the second-order foreshortening load)
    q1, ok = newton(dyn, Omega, q + v[:dyn.n], free=np.arange(mu1))
    if not ok:
        raise RuntimeError(f"no axial equilibrium for the bending shape at Omega = {Omega:g} rad/s")
    return dyn.full_state(q1, v[dyn.n:])


def _drift_row(run: Run, label: str) -> Row:
    import numpy as np

    if len(run.t):
        h = run.table[:, 5]
        drift = np.abs(h - h[0]).max() / abs(h[0])
        fig = f"max|h - h(0)|/|h(0)|={drift:.2e} (h(0)={h[0]:.6g} J); max|u2|={np.abs(run.table[:, 2]).max():.3e} m"
    else:
        fig = "no rows"
    return Row("long run", label, _outcome(run), fig, run.wall_s)


def long_runs(quick: bool) -> list[Row]:
    """Constant omega: the relative drift of the Jacobi integral h = T2 - T0 + V, from rest and about the
    steady state, for each integrator."""
    from ..model.motion import Motion

    scene = _scene()
    scene = dataclasses.replace(scene, motion=Motion("constant", STEADY_OMEGA, scene.motion.T_s))
    rows = []
    # From rest. mu1 = 1: the sudden start excites every axial mode, which the solver must then resolve; with
    # mu1 = 5 the fifth (6.8e3 rad/s) costs ~0.3 s of wall per simulated second even at rtol 1e-3.
    counts = (5, 5, 5, 5) if quick else (1, 5, 1, 5)
    kernel = _kernel(scene, counts)
    plan = [("native", 5.0, 1e-4), ("native", 5.0, 1e-7)] if quick else [
        ("native", 1000.0, 1e-4), ("native", 1000.0, 1e-5), ("radau", 5.0, 1e-6), ("bdf", 5.0, 1e-6),
        ("lsoda", 5.0, 1e-6), ("native", 20.0, 1e-6)]
    for integrator, t_end, rtol in plan:
        run = run_case(kernel, scene, t_end, 0.1, integrator, rtol, rtol * 1e-3, energy=True, max_steps=8_000_000)
        rows.append(_drift_row(run, f"{integrator}, {t_end:g} s from rest, omega={STEADY_OMEGA:g} const, "
                                    f"modes {counts}, rtol={rtol:g}"))
    # About the steady state, at the default counts: 1000 s for every integrator (BDF and LSODA crawl on this
    # undamped oscillation and hit the wall cap, so they also run shorter: LSODA 100 s, BDF 10 s). Tolerances 1e-4 and 1e-5: at rtol 1e-6
    # Radau's step control meets the quiet stiff axial modes and the step count jumps ~45x (174k steps per
    # 100 s, measured), which the scipy paths cannot afford.
    counts = (5, 5, 5, 5)
    kernel = _kernel(scene, counts)
    y0 = steady_start(scene, counts)
    plan = [("native", 100.0, 1e-4), ("native", 100.0, 1e-5)] if quick else [
        ("native", 1000.0, 1e-4), ("native", 1000.0, 1e-5), ("radau", 1000.0, 1e-4), ("radau", 1000.0, 1e-5),
        ("bdf", 1000.0, 1e-4), ("lsoda", 1000.0, 1e-4), ("lsoda", 100.0, 1e-4), ("bdf", 10.0, 1e-4)]
    for integrator, t_end, rtol in plan:
        run = run_case(kernel, scene, t_end, 0.1, integrator, rtol, rtol * 1e-3, energy=True, y0=y0,
                       max_steps=8_000_000)
        rows.append(_drift_row(run, f"{integrator}, {t_end:g} s about the steady state (q2_1 + {STEADY_BUMP:g} m), "
                                    f"omega={STEADY_OMEGA:g} const, modes {counts}, rtol={rtol:g}"))
    return rows


def ill_conditioned(quick: bool) -> list[Row]:
    """psi1 = monomials (x/L)^k vs shifted Legendre polynomials: the same span, very different conditioning."""
    import numpy as np

    rows = []
    base = _scene()
    for nu1 in (8, 10, 12, 14):
        counts = (5, 5, nu1, 5)
        cs = {}
        for basis in ("monomial", "legendre"):
            c, warn = conditions(dataclasses.replace(base, strain_basis1=basis), counts)
            cs[basis] = (c["GS"], warn)
        msg = cs["monomial"][1]
        verdict = ("not positive definite (InputError)" if "error:" in msg else "warned") if msg else "no warning"
        rows.append(Row("ill-conditioned", f"nu1={nu1}: psi1 monomial vs legendre", verdict,
                        f"cond(K^S) monomial={cs['monomial'][0]:.3g}, legendre={cs['legendre'][0]:.3g}"))
    # Same span, so the mixed results must agree; the rounding noise of the large (K^S)^-1 entries shows
    # as extra steps at tight tolerances (the error estimate cannot go below the noise of f).
    t_end = 2.0 if quick else 5.0
    for nu1 in ((6,) if quick else (6, 8, 12)):
        counts = (5, 5, nu1, 5)
        kernel = _kernel(base, counts)
        for rtol in ((1e-6,) if quick else (1e-6, 1e-8)):
            runs, warn = {}, ""
            for basis in ("monomial", "legendre"):
                s = dataclasses.replace(base, strain_basis1=basis)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    runs[basis] = run_case(kernel, s, t_end, 0.01, "native", rtol, rtol * 1e-3)
                warn = warn or " ".join(str(w.message) for w in caught)
            m, g = runs["monomial"], runs["legendre"]
            n = min(len(m.t), len(g.t))
            diff = np.abs(m.table[:n, 2] - g.table[:n, 2]).max() if n else math.nan
            rows.append(Row("ill-conditioned", f"nu1={nu1}: {t_end:g} s spin-up, rtol={rtol:g}",
                            "ok" if m.ok and g.ok else f"monomial: {_outcome(m)}; legendre: {_outcome(g)}",
                            f"max|u2(monomial) - u2(legendre)|={diff:.2e} m over {m.t[n - 1] if n else 0:g} s; "
                            f"wall monomial/legendre={m.wall_s:.3g}/{g.wall_s:.3g} s"
                            + ("; warned" if warn else ""), m.wall_s + g.wall_s))
    return rows


def tolerance_sweep(quick: bool) -> list[Row]:
    """max|u2 - u2_ref| against rtol (atol = 1e-3 rtol) per integrator; ref = native at rtol 1e-12."""
    import numpy as np

    scene = _scene()
    counts = (5, 5, 5, 5)
    kernel = _kernel(scene, counts)
    plans = {"native": (5.0 if quick else 30.0, (1e-4, 1e-5, 1e-6, 1e-7) if quick else (1e-3, 1e-4, 1e-5, 1e-6,
                                                                                         1e-7, 1e-8, 1e-9, 1e-10))}
    if not quick:
        plans.update({name: (1.0, (1e-3, 1e-5, 1e-7, 1e-9)) for name in ("radau", "bdf", "lsoda")})
    refs = {}
    rows = []
    for name, (t_end, tols) in plans.items():
        if t_end not in refs:
            refs[t_end] = run_case(kernel, scene, t_end, 0.01, "native", 1e-12, 1e-15).table[:, 2]
        ref = refs[t_end]
        scale = np.abs(ref).max()
        errs = []
        for rtol in tols:
            run = run_case(kernel, scene, t_end, 0.01, name, rtol, rtol * 1e-3)
            err = np.abs(run.table[:, 2] - ref).max() if run.ok else math.nan
            errs.append(err)
            # "silent inaccuracy": success reported with an error far above what the tolerance asks for
            flag = "ok" if not run.ok or err <= 1e3 * rtol * scale else "INACCURATE"
            rows.append(Row("tolerance sweep", f"{name}, {t_end:g} s, rtol={rtol:g}",
                            _outcome(run) if not run.ok else flag,
                            f"max|u2 - ref|={err:.2e} m (err/(rtol*max|u2|)={err / (rtol * scale):.2g})", run.wall_s))
        finite = [e for e in errs if math.isfinite(e)]
        floor = 1e-9 * scale
        mono = all(b <= a * 1.5 or b < floor for a, b in pairwise(finite))
        rows.append(Row("tolerance sweep", f"{name}: monotone over rtol {tols[0]:g}..{tols[-1]:g}",
                        "monotone" if mono else "NOT monotone", " > ".join(f"{e:.1e}" for e in errs)))
    if not quick:
        cross = run_case(kernel, scene, 1.0, 0.01, "radau", 1e-11, 1e-14)
        err = np.abs(cross.table[:, 2] - refs[1.0]).max() if cross.ok else math.nan
        rows.append(Row("tolerance sweep", "reference check: scipy radau rtol 1e-11 vs native 1e-12, 1 s",
                        _outcome(cross), f"max|du2|={err:.2e} m", cross.wall_s))
    return rows


CASES = {"modes": many_modes, "motion": harsh_motion, "long": long_runs, "conditioning": ill_conditioned,
         "tolerance": tolerance_sweep}


# ------------------------------------------------------------------------------------------------ report
def to_markdown(rows: list[Row], command: str, total_s: float) -> str:
    def cell(text: str) -> str:
        return text.replace("|", "\\|")  # figures say max|u2|: escape the pipes of the table

    lines = [f"Command: `{command}` (total wall {total_s:.0f} s)", "",
             *markdown_table(["case", "setting", "outcome", "figure", "wall s"],
                             [(cell(r.case), cell(r.setting), cell(r.outcome), cell(r.figure), f"{r.wall_s:.2f}")
                              for r in rows])]
    return "\n".join(lines) + "\n"


def write_report(rows: list[Row], out: Path, command: str, total_s: float) -> None:
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "stress.md", to_markdown(rows, command, total_s))
    table = io.StringIO()
    w = csv.writer(table)
    w.writerow(["case", "setting", "outcome", "figure", "wall_s"])
    w.writerows([[r.case, r.setting, r.outcome, r.figure, f"{r.wall_s:.3f}"] for r in rows])
    write_atomic(out / "stress.csv", table.getvalue())
