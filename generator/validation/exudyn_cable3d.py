"""Geometrically exact reference solutions for the 3-D rotating beam (issue 27), computed with Exudyn's 3-D ANCF
cable (``ObjectANCFCable``).

What is modelled
----------------
The beam of exudyn_model.py in space: an initially straight Euler-Bernoulli beam (no shear, no rotary inertia of
the sections) of length ``L`` [m], mass per length ``rho`` [kg/m], axial stiffness ``EA`` [N] and bending
stiffness ``EI`` [N m^2], the same in every bending direction (isotropic: the cable has one EI). Exudyn's 3-D
cable has no torsional degree of freedom (its item documentation: "this element does not include torsion"), so
it models bending in both directions and stretching with exact kinematics, and nothing of twist: no pitch, no
pre-twist, no propeller moment (docs/physics.md and the conventions of issue 27 for the project's own model).

Each element (nodes ``NodePointSlope1``: 6 coordinates, the position r_i and the slope r'_i in the inertial
frame) interpolates the centreline with cubic Hermite polynomials; the strains are those of the planar cable:
axial strain |r'| - 1 and the material measure of curvature |r' x r''| / |r'|^2 (Exudyn's documentation of
ObjectANCFCable refers to ObjectANCFCable2D's); Gauss order 9 and 5 (``useReducedOrderIntegration = 0``),
consistent mass.

Frames (issue 27's conventions): frame A turns about the inertial z axis a3 by the prescribed angle Theta(t),
a1 = (cos Theta, sin Theta, 0), a2 = (-sin Theta, cos Theta, 0). The beam frame B is tilted by the precone beta:
b1 = cos(beta) a1 + sin(beta) a3 (along the undeformed beam), b2 = a2 (lag), b3 = -sin(beta) a1 + cos(beta) a3
(flap).

Root drive (``ObjectConnectorCoordinateVector`` on the first node's coordinates q = [X, Y, Z, X', Y', Z'], with
Python constraint and Jacobian user functions whose coefficients depend on t):

    r(0) - r_h a1(t) = 0             (3 rows; r_h the hub radius)
    r'(0) . a2(t) = 0,   r'(0) . b3(t) = 0

so the root's slope keeps the direction b1(t) (the root section is clamped at the precone and turns with the
hub); its length 1 + eps(0) is free, as in the planar model. The rows are scaled by EA/L (positions) and EA
(slopes) so that the residual is in newtons; the velocity level is the exact time derivative (d a2/dt =
-omega a1, d b3/dt = -omega sin(beta) a2).

Gravity: a uniform field g (m/s^2, inertial frame; a scene's ``[base] acceleration``) as Exudyn's
``LoadMassProportional`` on every element (``MarkerBodyMass``): the load rho g per unit length.

Initial state: straight along b1(0), unstressed, at rest in frame A at t = 0 (global velocity omega(0) a3 x p;
zero for a spin-up), released at t = 0 (gravity acts from the start).

Output: p(t) the position of the material point x_o, d = p - (r_h a1 + x_o b1), and (u1, u2, u3) = (d.b1, d.b2,
d.b3) [m], the components in frame B of the displacement from the undeformed position.

Integrator and Newton settings: those of the planar references (exudyn_model._settings: generalized-alpha,
index 3, spectral radius 0.9, constant step, modified Newton, Eigen SparseLU).

A second model, :func:`torsion_frequency`, checks Exudyn's 3-D geometrically exact beam
(``ObjectBeamGeometricallyExact``, rigid-body nodes) on the first torsional frequency of a uniform cantilever
(docs/validation.md, "The 3-D references").

Units are SI (m, kg, s, N, rad). Exudyn is imported inside the functions.
"""

from __future__ import annotations

import math
import numbers
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .exudyn_model import ExudynSolveError, _settings

__all__ = ["Cable3DBeam", "solve", "converge", "beam_from_scene_file", "torsion_frequency", "LEVELS"]


@dataclass(frozen=True)
class Cable3DBeam:
    """Rotating 3-D cantilever (SI units): rho [kg/m], EA [N], EI [N m^2] (isotropic), L [m], output_x [m],
    precone [rad], hub_radius r [m], gravity (gx, gy, gz) [m/s^2] in the inertial frame, and ``angle``, a
    callable t -> (Theta, omega, omega_dot) (keyword-only; reference.ProgramAngle of a motion program)."""

    rho: float
    EA: float
    EI: float
    L: float
    output_x: float
    precone: float = 0.0
    hub_radius: float = 0.0
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angle: Callable[[float], tuple[float, float, float]] = field(default=None, kw_only=True)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        for name in ("rho", "EA", "EI", "L"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        if not (math.isfinite(self.hub_radius) and self.hub_radius >= 0.0):
            raise ValueError(f"hub_radius must be a finite number >= 0, got {self.hub_radius!r}")
        if not (math.isfinite(self.precone) and abs(self.precone) < 0.5 * math.pi):
            raise ValueError(f"precone must lie in (-pi/2, pi/2) rad, got {self.precone!r}")
        if len(self.gravity) != 3 or not all(math.isfinite(g) for g in self.gravity):
            raise ValueError(f"gravity must be 3 finite numbers, got {self.gravity!r}")
        if not (0.0 <= self.output_x <= self.L):
            raise ValueError(f"output_x must lie in [0, L], got {self.output_x!r}")
        if self.angle is None or not callable(self.angle):
            raise ValueError("angle must be a callable t -> (theta, omega, omega_dot)")


def beam_from_scene_file(path: str | Path) -> tuple[Cable3DBeam, float, str]:
    """(beam, t_end, name) of a 3-D scene file (docs/validation/scenes/blade-*.toml), read with tomllib: [beam]
    rho, E, A, I, L, precone (degrees, default 0); [motion] spin-up Omega_s, T_s; [base] acceleration (3
    numbers); [hub] radius; [output] x; [run] t_end. Only what the cable models is accepted."""
    from ..model.motion import Motion
    from .reference import ProgramAngle

    data = tomllib.loads(Path(path).read_text())
    b, m = data["beam"], data["motion"]
    for key in ("section", "tip"):
        if key in data:
            raise ValueError(f"{path}: the 3-D cable reference is a uniform beam without a tip body ([{key}])")
    for key in ("pitch", "twist", "EI_flap", "EI_lag", "GJ"):
        if key in b:
            raise ValueError(f"{path}: the 3-D cable has one EI and no torsion (beam.{key})")
    motion = Motion(m.get("profile", "spin-up"), float(m["Omega_s"]), float(m["T_s"]))
    g = tuple(float(v) for v in data.get("base", {}).get("acceleration", (0.0, 0.0, 0.0)))
    if len(g) != 3:
        raise ValueError(f"{path}: base.acceleration must hold 3 numbers for the 3-D beam, got {g}")
    beam = Cable3DBeam(float(b["rho"]), float(b["E"]) * float(b["A"]), float(b["E"]) * float(b["I"]),
                       float(b["L"]), float(data.get("output", {}).get("x", b["L"])),
                       precone=math.radians(float(b.get("precone", 0.0))),
                       hub_radius=float(data.get("hub", {}).get("radius", 0.0)), gravity=g,
                       angle=ProgramAngle(motion.program()))
    return beam, float(data["run"]["t_end"]), str(data.get("name", Path(path).stem))


# ---------------------------------------------------------------------------------------------------------
# root drive
# ---------------------------------------------------------------------------------------------------------
@dataclass
class _ClampRoot3D:
    """c = [k (r(0) - r_h a1), kL r'(0).a2, kL r'(0).b3] on the root node's 6 coordinates."""

    angle: Callable
    r: float
    sb: float
    cb: float
    k: float
    kL: float
    calls: int = 0

    def _frame(self, t):
        th, w, _ = self.angle(t)
        c, s = math.cos(th), math.sin(th)
        return w, (c, s, 0.0), (-s, c, 0.0), (-self.sb * c, -self.sb * s, self.cb)

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self.calls += 1
        w, a1, a2, n = self._frame(t)
        k, kL, r = self.k, self.kL, self.r
        if not velocityLevel:
            return [k * (q[0] - r * a1[0]), k * (q[1] - r * a1[1]), k * q[2],
                    kL * (a2[0] * q[3] + a2[1] * q[4]),
                    kL * (n[0] * q[3] + n[1] * q[4] + n[2] * q[5])]
        # d a1/dt = w a2, d a2/dt = -w a1, d b3/dt = -sin(beta) w a2
        return [k * (q_t[0] - r * w * a2[0]), k * (q_t[1] - r * w * a2[1]), k * q_t[2],
                kL * (a2[0] * q_t[3] + a2[1] * q_t[4] - w * (a1[0] * q[3] + a1[1] * q[4])),
                kL * (n[0] * q_t[3] + n[1] * q_t[4] + n[2] * q_t[5] - self.sb * w * (a2[0] * q[3] + a2[1] * q[4]))]

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        _, _, a2, n = self._frame(t)
        J = np.zeros((5, 6))
        J[0, 0] = J[1, 1] = J[2, 2] = self.k
        J[3, 3:5] = self.kL * a2[0], self.kL * a2[1]
        J[4, 3:6] = self.kL * n[0], self.kL * n[1], self.kL * n[2]
        return J


def _frames(beam: Cable3DBeam, t: float):
    th, w, _ = beam.angle(t)
    c, s = math.cos(th), math.sin(th)
    sb, cb = math.sin(beam.precone), math.cos(beam.precone)
    a1, a2, a3 = np.array([c, s, 0.0]), np.array([-s, c, 0.0]), np.array([0.0, 0.0, 1.0])
    return w, a1, cb * a1 + sb * a3, a2, -sb * a1 + cb * a3


def _build(beam: Cable3DBeam, elements: int):
    import exudyn as exu
    import exudyn.itemInterface as ii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ne = int(elements)
    L, r = float(beam.L), float(beam.hub_radius)
    le = L / ne
    w0, a1, b1, _, _ = _frames(beam, 0.0)
    e3 = np.array([0.0, 0.0, 1.0])
    nodes = []
    for i in range(ne + 1):
        p = r * a1 + i * le * b1  # straight along b1(0), unstressed
        nodes.append(mbs.AddNode(ii.NodePointSlope1(
            referenceCoordinates=list(p) + list(b1), initialCoordinates=[0.0] * 6,
            initialVelocities=list(w0 * np.cross(e3, p)) + list(w0 * np.cross(e3, b1)))))
    elems = [mbs.AddObject(ii.ObjectANCFCable(
        nodeNumbers=[nodes[i], nodes[i + 1]], physicsLength=le, physicsMassPerLength=float(beam.rho),
        physicsBendingStiffness=float(beam.EI), physicsAxialStiffness=float(beam.EA), useReducedOrderIntegration=0))
        for i in range(ne)]
    if any(g != 0.0 for g in beam.gravity):
        for e in elems:
            mk = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=e))
            mbs.AddLoad(ii.LoadMassProportional(markerNumber=mk, loadVector=[float(g) for g in beam.gravity]))

    k = float(beam.EA) / L
    nG = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mG = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nG))
    m0 = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nodes[0]))
    drive = _ClampRoot3D(beam.angle, r, math.sin(beam.precone), math.cos(beam.precone), k, k * L)
    mbs.AddObject(ii.ObjectConnectorCoordinateVector(
        markerNumbers=[mG, m0], scalingMarker0=np.zeros((5, 6)),
        constraintUserFunction=drive.constraint, jacobianUserFunction=drive.jacobian))

    xo = float(beam.output_x)
    ie = min(int(xo / le), ne - 1)
    sens = mbs.AddSensor(ii.SensorBody(bodyNumber=elems[ie], localPosition=[xo - ie * le, 0.0, 0.0],
                                       storeInternal=True, writeToFile=False,
                                       outputVariableType=exu.OutputVariableType.Position))
    mbs.Assemble()
    return SC, mbs, sens, drive


def frame_b_components(beam: Cable3DBeam, t: np.ndarray, p: np.ndarray, x: float):
    """(u1, u2, u3): the displacement p - (r_h a1 + x b1) of the point x in frame B's components."""
    out = np.empty((len(t), 3))
    for i, tt in enumerate(t):
        _, a1, b1, b2, b3 = _frames(beam, float(tt))
        d = p[i] - (beam.hub_radius * a1 + x * b1)
        out[i] = d @ b1, d @ b2, d @ b3
    return out[:, 0], out[:, 1], out[:, 2]


def _residual_floor(beam: Cable3DBeam, ne: int) -> float:
    """exudyn_model._residual_floor with 6 coordinates per node."""
    le = beam.L / ne
    kmax = max(beam.EA / le, beam.EI / le ** 3)
    return kmax * 2.2e-16 * (beam.hub_radius + beam.L) * math.sqrt(6.0 * (ne + 1))


def solve(beam: Cable3DBeam, t_end: float = 30.0, dt_out: float = 0.01, elements: int = 32, step: float = 5e-4,
          *, spectral_radius: float = 0.9, newton_abs_tol: float | None = None, newton_rel_tol: float = 1e-10,
          modified_newton: bool = True, linear_solver: str = "auto") -> dict:
    """Integrate the 3-D cable model of ``beam`` from 0 to ``t_end`` with the constant ``step`` and ``elements``
    equal elements (settings as exudyn_model.solve; the Newton tolerance is 10x the round-off floor, retried
    with 10x and 100x that if Newton fails). Returns a dict: t, u1, u2, u3 (m, frame B, on the grid
    0, dt_out, ..., t_end), cpu_s, wall_s, elements, step, settings, attempts, steps, newton_iterations."""
    import exudyn as exu

    exu.SuppressWarnings(True)
    ne = int(elements)
    n_steps = int(round(t_end / step))
    n_out = int(round(t_end / dt_out))
    if abs(n_steps * step - t_end) > 1e-9 * t_end or abs(n_out * dt_out - t_end) > 1e-9 * t_end:
        raise ValueError("t_end must be a whole number of steps and of output steps")
    tols = ([10.0 * _residual_floor(beam, ne) * f for f in (1.0, 10.0, 100.0)] if newton_abs_tol is None
            else [float(newton_abs_tol)])
    attempts = []
    for tol in tols:
        SC, mbs, sens, drive = _build(beam, ne)
        ss, solver_used = _settings(n_steps, t_end, dt_out, spectral_radius, tol, newton_rel_tol,
                                    modified_newton, linear_solver)
        c0, w0 = time.process_time(), time.perf_counter()
        err = None
        try:
            ok = mbs.SolveDynamic(ss, storeSolver=True)
        except Exception as exc:  # Exudyn raises when Newton fails
            ok, err = False, exc
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        solver = mbs.sys.get('dynamicSolver', None)
        attempts.append(dict(newton_abs_tol=tol, ok=bool(ok), cpu_s=cpu))
        if ok:
            break
    if not ok:
        raise ExudynSolveError(f"Exudyn SolveDynamic failed for elements={ne}, step={step}: {err}")
    data = mbs.GetSensorStoredData(sens)
    t_grid = dt_out * np.arange(n_out + 1)
    if len(data) != n_out + 1 or np.max(np.abs(data[:, 0] - t_grid)) > 1e-6 * step:
        raise ExudynSolveError(f"unexpected sensor sampling: {len(data)} samples, expected {n_out + 1}")
    u1, u2, u3 = frame_b_components(beam, t_grid, data[:, 1:4], float(beam.output_x))
    out = dict(t=t_grid, u1=u1, u2=u2, u3=u3, cpu_s=cpu, wall_s=wall, elements=ne, step=float(step),
               t_end=float(t_end), dt_out=float(dt_out), attempts=attempts, user_function_calls=drive.calls,
               settings=dict(integrator="generalized-alpha, index 3", spectral_radius=float(spectral_radius),
                             newton_abs_tol=float(tol), newton_rel_tol=float(newton_rel_tol),
                             modified_newton=bool(modified_newton), linear_solver=solver_used,
                             exudyn_version=exu.__version__))
    if solver is not None:
        out.update(steps=int(solver.it.currentStepIndex), newton_iterations=int(solver.it.newtonStepsCount),
                   jacobian_updates=int(solver.it.newtonJacobiCount))
    return out


# ---------------------------------------------------------------------------------------------------------
# convergence ladder
# ---------------------------------------------------------------------------------------------------------
LEVELS: tuple[tuple[int, float], ...] = ((8, 2e-3), (16, 1e-3), (32, 5e-4), (64, 2.5e-4), (128, 1.25e-4))
"""exudyn_model.DEFAULT_LEVELS: elements and step refined together by 2."""

COMPONENTS = ("u1", "u2", "u3")


def converge(beam: Cable3DBeam, t_end: float = 30.0, dt_out: float = 0.01,
             levels: Sequence[tuple[int, float]] = LEVELS, tol: float = 1e-5,
             log: Callable[[str], None] | None = None, on_level: Callable[[dict], None] | None = None,
             **solve_kwargs) -> dict:
    """``solve`` on the ladder ``levels`` until two successive levels differ by less than ``tol`` times the peak
    lateral displacement P = max(peak|u2|, peak|u3|) in every component (max over the output grid), or the
    ladder ends. Returns solution (the finest run), records (per level: elements, step, cpu_s, wall_s, the
    peaks of |u1|, |u2|, |u3| and their times, the max differences du1, du2, du3 to the previous level, their
    times and the ratio of successive differences), converged, est_error (max difference of each component
    between the last two levels, m) and est_error_rel (the largest of them / P). ``on_level`` is called with each
    level's solution (e.g. to keep the curves of a long ladder)."""
    records: list[dict] = []
    prev = None
    sol = None
    converged = False
    for ne, h in levels:
        sol = solve(beam, t_end, dt_out, int(ne), float(h), **solve_kwargs)
        rec = dict(elements=int(ne), step=float(h), cpu_s=round(sol['cpu_s'], 2), wall_s=round(sol['wall_s'], 2),
                   newton_iterations=sol.get('newton_iterations'))
        for c in COMPONENTS:
            i = int(np.argmax(np.abs(sol[c])))
            rec[f"peak_abs_{c}"], rec[f"t_peak_{c}"] = float(abs(sol[c][i])), float(sol['t'][i])
            rec[f"max_d{c}"] = None if prev is None else float(np.max(np.abs(sol[c] - prev[c])))
            if prev is not None:
                rec[f"t_of_max_d{c}"] = float(sol['t'][int(np.argmax(np.abs(sol[c] - prev[c])))])
            if prev is not None and len(records) >= 2 and records[-1][f"max_d{c}"]:
                rec[f"ratio_d{c}"] = records[-1][f"max_d{c}"] / rec[f"max_d{c}"] if rec[f"max_d{c}"] else math.inf
        records.append(rec)
        if on_level is not None:
            on_level(sol)
        peak = max(rec["peak_abs_u2"], rec["peak_abs_u3"])
        if log is not None:
            log(f"  level ne={ne} h={h:g}: cpu={sol['cpu_s']:.1f}s peaks |u2|={rec['peak_abs_u2']:.6f} "
                f"|u3|={rec['peak_abs_u3']:.6f}; max|du| = "
                + ", ".join(f"{rec[f'max_d{c}']}" for c in COMPONENTS))
        prev = sol
        if rec["max_du2"] is not None and max(rec[f"max_d{c}"] for c in COMPONENTS) < tol * peak:
            converged = True
            break
    last = records[-1]
    peak = max(last["peak_abs_u2"], last["peak_abs_u3"])
    est = {c: last[f"max_d{c}"] for c in COMPONENTS}
    return dict(solution=sol, records=records, converged=converged, tol=float(tol), est_error=est,
                est_error_rel=None if est["u2"] is None else max(est.values()) / peak)


# ---------------------------------------------------------------------------------------------------------
# torsion: ObjectBeamGeometricallyExact
# ---------------------------------------------------------------------------------------------------------
def torsion_frequency(L: float = 1.0, elements: int = 16, rho: float = 7800.0, E: float = 2.1e11,
                      nu: float = 0.3, radius: float = 0.01) -> dict:
    """First torsional frequency [Hz] of a clamped-free circular shaft (steel by default) made of Exudyn's 3-D
    geometrically exact beam (``ObjectBeamGeometricallyExact``, nodes ``NodeRigidBodyRotVecLG``; section
    stiffness diag(EA, GA, GA, GJ, EI, EI), inertia per length diag(rho J, rho I, rho I)), from the eigenvalues
    of the system linearised at the straight state (``ComputeODE2Eigenvalues``; root's 6 coordinates held by
    CoordinateConstraints): the lowest mode whose vector lies (> 90 %) in the rotations about the axis.
    Closed form (uniform shaft, fixed-free): f1 = sqrt(G J / (rho J)) / (4 L) = sqrt(G / rho) / (4 L)."""
    import exudyn as exu
    import exudyn.itemInterface as ii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    G = E / (2.0 * (1.0 + nu))
    A = math.pi * radius ** 2
    Ib = 0.25 * math.pi * radius ** 4  # second moment about each bending axis
    J = 2.0 * Ib  # polar
    sec = exu.BeamSection()
    sec.stiffnessMatrix = np.diag([E * A, G * A, G * A, G * J, E * Ib, E * Ib])
    sec.dampingMatrix = np.zeros((6, 6))
    sec.massPerLength = rho * A
    sec.inertia = np.diag([rho * J, rho * Ib, rho * Ib])
    le = L / elements
    nodes = [mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=[i * le, 0, 0, 0, 0, 0]))
             for i in range(elements + 1)]
    for i in range(elements):
        mbs.AddObject(ii.ObjectBeamGeometricallyExact(nodeNumbers=[nodes[i], nodes[i + 1]], length=le,
                                                      sectionData=sec))
    nG = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0, 0, 0]))
    mG = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=nG, coordinate=0))
    for j in range(6):
        m0 = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=j))
        mbs.AddObject(ii.CoordinateConstraint(markerNumbers=[mG, m0]))
    mbs.Assemble()
    c0 = time.process_time()
    values, vectors = mbs.ComputeODE2Eigenvalues(useAbsoluteValues=True)
    cpu = time.process_time() - c0
    freqs = np.sqrt(np.abs(np.asarray(values))) / (2.0 * math.pi)
    V = np.asarray(vectors)  # rows: the 6 (elements + 1) coordinates [x, y, z, rx, ry, rz] per node
    shares = np.sum(V[3::6, :] ** 2, axis=0) / np.sum(V ** 2, axis=0)
    order = np.argsort(freqs)
    k_t = next(int(k) for k in order if shares[k] > 0.9)
    closed = math.sqrt(G / rho) / (4.0 * L)
    return dict(frequency_hz=float(freqs[k_t]), closed_form_hz=closed, rel_error=float(freqs[k_t] / closed - 1.0),
                mode_index=int(np.where(order == k_t)[0][0]), share=float(shares[k_t]), elements=int(elements),
                cpu_s=cpu, lowest_hz=[float(f) for f in freqs[order][:8]])


# ---------------------------------------------------------------------------------------------------------
# a committed reference of a 3-D scene file
# ---------------------------------------------------------------------------------------------------------
def compute_reference(path: str | Path, *, levels: Sequence[tuple[int, float]] = LEVELS, tol: float = 1e-5,
                      log: Callable[[str], None] | None = None, on_level: Callable[[dict], None] | None = None):
    """The converged reference (``reference.Reference`` with u3) of the 3-D scene file ``path``: the ladder
    ``levels`` run by :func:`converge` until two levels agree to ``tol`` of the peak lateral displacement. Its
    record holds the scene's numbers, the model, every level (elements, step, CPU and wall time, peaks and the
    changes to the previous level) and the error estimate, and the scene's ``physics_key``, by which
    ``validate`` finds it."""
    from .reference import DT_OUT

    beam, t_end, name = beam_from_scene_file(path)
    w0 = time.perf_counter()
    result = converge(beam, t_end=t_end, dt_out=DT_OUT, levels=levels, tol=tol, log=log, on_level=on_level)
    return ladder_reference(path, result, time.perf_counter() - w0)


def ladder_reference(path: str | Path, result: dict, wall: float | None):
    """The ``reference.Reference`` (with u3) of the scene file ``path`` from a ladder's ``result`` (as
    :func:`converge` returns it; ``solution`` holds t, u1, u2, u3 and the solver settings) and its wall time [s]."""
    import exudyn

    from ..model.scene import load_scene
    from .reference import DT_OUT, Reference, physics_key

    beam, t_end, name = beam_from_scene_file(path)
    sol, last = result["solution"], result["records"][-1]
    peak = max(last["peak_abs_u2"], last["peak_abs_u3"])
    record = {
        "scene": name,
        "scene_file": f"docs/validation/scenes/{Path(path).name}",
        "physics_key": physics_key(load_scene(path)),
        "model": f"Exudyn {exudyn.__version__} ObjectANCFCable (3-D, NodePointSlope1, isotropic EI, no torsion), "
                 "root clamped at the precone by ObjectConnectorCoordinateVector (r(0) = r_h a1, r'(0).a2 = 0, "
                 "r'(0).b3 = 0), gravity as LoadMassProportional; generalized-alpha (index 3, spectral radius "
                 "0.9), constant step, modified Newton, EigenSparse; generator/validation/exudyn_cable3d.py",
        "beam": {"rho": beam.rho, "EA": beam.EA, "EI": beam.EI, "L": beam.L, "output_x": beam.output_x,
                 "precone_deg": math.degrees(beam.precone), "hub_radius": beam.hub_radius,
                 "gravity": list(beam.gravity)},
        "components": "u1, u2, u3: the tip's displacement in frame B (b1 along the undeformed beam, b2 = a2 lag, "
                      "b3 flap), m",
        "t_end": t_end,
        "dt_out": DT_OUT,
        "solver_settings": sol["settings"],
        "converged": bool(result["converged"]),
        "tol": float(result["tol"]),
        "records": result["records"],
        "est_error": result["est_error"],
        "est_error_rel": result["est_error_rel"],
        "est_error_rel_u2": result["est_error"]["u2"] / last["peak_abs_u2"],
        "est_error_rel_u3": result["est_error"]["u3"] / last["peak_abs_u3"],
        "peak_lateral": peak,
        "ladder_wall_s": None if wall is None else round(wall, 1),
    }
    return Reference(name, np.asarray(sol["t"]), np.asarray(sol["u1"]), np.asarray(sol["u2"]), record,
                     np.asarray(sol["u3"]))
