"""Geometrically exact reference solutions for a planar rotating beam, computed with Exudyn (ANCF cables).

What is modelled
----------------
A planar, initially straight Euler-Bernoulli beam (no shear deformation, no rotary inertia of the cross
sections) of length ``L`` [m], mass per length ``rho`` [kg/m], axial stiffness ``EA`` [N] and bending
stiffness ``EI`` [N m^2].  Its root is attached to a hub that turns about the fixed z axis with a prescribed
angle ``theta(t)`` [rad]; the rotating reference frame A has the unit vectors
``a1 = (cos theta, sin theta)`` and ``a2 = (-sin theta, cos theta)``.  The root of the beam sits at the hub
radius ``r`` [m] on a1 (material coordinate x = 0 is the point r*a1 of frame A, x = L is (r + L)*a1 in the
undeformed state).  Gravity is off; there is no material or numerical damping except the algorithmic
dissipation of the generalized-alpha integrator (see ``solve``).

Discretisation (Exudyn ``ObjectANCFCable2D``, nodes ``NodePoint2DSlope1``): each element interpolates the
centreline r(x) (global, inertial coordinates) with cubic Hermite polynomials of the nodal positions r_i and
nodal slope vectors r'_i (4 coordinates per node: x, y, x', y').  The kinematics is exact (absolute nodal
coordinates, no small-rotation or small-strain assumption in the geometry) and the elastic virtual work is

    delta W_e = int_0^L ( N delta(eps) + M delta(K) ) dx,      N = EA * eps,   M = EI * K,

with Exudyn's strain measures (item documentation of ObjectANCFCable2D):

    axial strain      eps = |r'| - 1                                  (Biot / engineering strain of the axis)
    bending strain    K   = e3 . (r' x r'') / |r'|^2                  ("material measure of curvature")

where x is the reference (material) arc length, ' = d/dx and e3 the plane normal.  K = dphi/dx exactly, with
phi = atan2(r'_y, r'_x) the angle of the tangent: the rotation of the cross-section per unit *reference*
length (it equals the geometric curvature dphi/ds of the deformed axis times the stretch |r'| = 1 + eps).

(reference strain and curvature are zero, no damping terms, ``useReducedOrderIntegration = 0``: Gauss order 9
(5 points) for the axial term and order 5 (3 points) for the bending term; consistent mass matrix, exact).
This is a geometrically exact (large displacement, large rotation, finite axial strain) Euler-Bernoulli
beam with a linear constitutive law in (eps, K): strain energy int_0^L (EA eps^2 + EI K^2)/2 dx evaluated with
the quadrature rules above; kinetic energy int_0^L rho |dr/dt|^2 / 2 dx (no rotary inertia of the sections).
Centrifugal stiffening, Coriolis and Euler (d omega/dt) effects are not modelled separately: they follow
from the exact kinematics in the inertial frame.

Root drive
----------
The prescribed rotation enters only through algebraic constraints on the first (and, for "simply-supported",
the last) node, implemented with ``ObjectConnectorCoordinateVector`` and Python constraint/Jacobian user
functions with time-dependent coefficients (the ANCF coordinates q = [X, Y, X', Y'] include the reference
values, as provided by ``MarkerNodeCoordinates``):

* "cantilever" (clamped root, free tip):
      X0 - r cos(theta) = 0,   Y0 - r sin(theta) = 0,   r'_0 . a2 = -sin(theta) X'0 + cos(theta) Y'0 = 0.
  Only the *direction* of the root slope is prescribed (the root cross-section turns with the hub); its
  length 1 + eps(0) is free, so the root is free to stretch axially.
* "simply-supported" (pinned-pinned, both ends axially restrained):
      r_0 = r a1(t),   r_N = (r + L) a1(t);   slopes (rotations) free at both ends.

Each equation is multiplied by a constant (EA/L for the position rows, EA for the slope row) so that the
constraint residual is measured in newtons like the rest of the Newton residual; this only rescales the
Lagrange multipliers.  The user function also returns the exact time derivative of these equations (velocity
level, including the d/dt of the time-dependent coefficients), which Exudyn asks for at the start.

Optional tip body (cantilever or not): a point mass ``tip_mass`` [kg] at x = L (added as a constant 4x4 mass
matrix diag(m, m, 0, 0) on the last node, ``ObjectGenericODE2``) and, if ``tip_inertia`` [kg m^2] > 0, a rigid
body (``ObjectRigidBody2D`` with mass and inertia) welded to the last node by a ``GenericJoint`` that locks the
two translations and the rotation about z (the node's rotation is the angle of its slope vector).

Initial state: the beam is straight, unstressed and at rest in frame A at t = 0 (global velocity
omega(0) e3 x p; zero for a spin-up).  Exudyn computes consistent initial accelerations, but it ignores the
explicit time dependence of the constraints there; this is exact for a spin-up (omega(0) = omega_dot(0) = 0)
and for hub radius 0, and slightly inconsistent (a start-up transient of the order of the time step) for a
constant rate with r > 0.

Output
------
For the output material point x_o (``output_x``), with p(t) its current (global) position,
d = p - (r + x_o) a1(t) and u1 = d . a1, u2 = d . a2 [m] -- the displacement from the undeformed position,
in components of the rotating frame A.

Verification (scene cantilever unless noted; one-off checks made when the model was written, not re-run by the
tests)
-----------------------------------------------------------------------------------------------------------------
* Rigid-like check: EI x 1e4 gives max|u2(L)| = 6.29e-5 m (vs 0.574 m for the flexible beam), equal within
  1.2e-8 m to the quasi-static tip deflection 11 q0 L^4 / (120 EI) under the Euler load q = -rho omega_dot x,
  and u1(L) -> rho Omega^2 L^3 / (3 EA) = 5.143e-4 m; root position error 0, root slope-angle error < 1e-12 rad.
* Independent drive: a rigid hub with a prescribed rotation coordinate and the beam's ends attached to it by
  GenericJoints (Exudyn's own idiom for a rotating cable) agreed with the constraint drive within 1.5e-9 m
  (cantilever), 7e-10 m (cantilever-hub-tip) and 1.2e-8 m (simply-supported).
* Energy: the Jacobi integral T - omega H_z + V (H_z angular momentum about the axis, V strain energy) obeys
  d/dt(T - omega H_z + V) = -omega_dot H_z; its residual stays below 1.1e-2 J (1.5e-6 of the kinetic energy
  7200 J) over 0..30 s, and after the spin-up (omega constant) it is constant within 2e-5 J.
* The root stretch is free: |r'(0)| - 1 = 7.7e-5 = N(0)/EA = rho Omega^2 L^2 / (2 EA) at full speed.
(The rigid-like, drive and energy checks used 16 elements and step 1e-3.)

Units are SI throughout (m, kg, s, N, rad).  Exudyn is imported lazily inside the functions; this module
itself only needs numpy.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

__all__ = ["ReferenceBeam", "ExudynSolveError", "solve", "converge", "DEFAULT_LEVELS"]

_VERBOSE = 0
SUPPORTS = ("cantilever", "simply-supported")


# ---------------------------------------------------------------------------------------------------------
# the beam
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReferenceBeam:
    """Rotating planar beam (SI units): rho [kg/m], EA [N], EI [N m^2], L [m], supports "cantilever" |
    "simply-supported", output_x [m] (material coordinate of the output point, 0 <= output_x <= L),
    hub_radius r [m], tip_mass [kg] and tip_inertia [kg m^2] (body at x = L), and ``angle``, a callable
    t -> (theta, omega, omega_dot) of the hub (keyword-only; reference.ProgramAngle of a scene's motion).
    """

    rho: float
    EA: float
    EI: float
    L: float
    supports: str
    output_x: float
    hub_radius: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: float = 0.0
    angle: Callable[[float], tuple[float, float, float]] = field(default=None, kw_only=True)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.supports not in SUPPORTS:
            raise ValueError(f"supports must be one of {SUPPORTS}, got {self.supports!r}")
        for name in ("rho", "EA", "EI", "L"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        for name in ("hub_radius", "tip_mass", "tip_inertia"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if not (0.0 <= self.output_x <= self.L):
            raise ValueError(f"output_x must lie in [0, L], got {self.output_x!r}")
        if self.angle is None or not callable(self.angle):
            raise ValueError("angle must be a callable t -> (theta, omega, omega_dot)")


class ExudynSolveError(RuntimeError):
    """Exudyn's dynamic solver failed (Newton did not converge, singular Jacobian, ...)."""


# ---------------------------------------------------------------------------------------------------------
# root-drive constraint user functions (picklable callables)
# ---------------------------------------------------------------------------------------------------------
@dataclass
class _ClampRoot:
    """c = [k (X - r cos th), k (Y - r sin th), k L (-sin th X' + cos th Y')] on the root node coordinates."""

    angle: Callable
    r: float
    k: float
    kL: float
    calls: int = 0

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self.calls += 1
        th, w, _ = self.angle(t)
        c, s = math.cos(th), math.sin(th)
        k, kL, r = self.k, self.kL, self.r
        if not velocityLevel:
            return [k * (q[0] - r * c), k * (q[1] - r * s), kL * (-s * q[2] + c * q[3])]
        return [k * (q_t[0] + r * w * s), k * (q_t[1] - r * w * c),
                kL * (-s * q_t[2] + c * q_t[3] - w * (c * q[2] + s * q[3]))]

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        th, _, _ = self.angle(t)
        c, s = math.cos(th), math.sin(th)
        k, kL = self.k, self.kL
        return np.array([[k, 0.0, 0.0, 0.0], [0.0, k, 0.0, 0.0], [0.0, 0.0, -kL * s, kL * c]])


@dataclass
class _PinBothEnds:
    """c = k [X0 - r cos, Y0 - r sin, XN - (r+L) cos, YN - (r+L) sin] on root and end node coordinates."""

    angle: Callable
    r: float
    rL: float
    k: float
    calls: int = 0

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self.calls += 1
        th, w, _ = self.angle(t)
        c, s = math.cos(th), math.sin(th)
        k, r, rL = self.k, self.r, self.rL
        if not velocityLevel:
            return [k * (q[0] - r * c), k * (q[1] - r * s), k * (q[4] - rL * c), k * (q[5] - rL * s)]
        return [k * (q_t[0] + r * w * s), k * (q_t[1] - r * w * c),
                k * (q_t[4] + rL * w * s), k * (q_t[5] - rL * w * c)]

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        J = np.zeros((4, 8))
        J[0, 0] = J[1, 1] = J[2, 4] = J[3, 5] = self.k
        return J


# ---------------------------------------------------------------------------------------------------------
# solve
# ---------------------------------------------------------------------------------------------------------
def _build(beam: ReferenceBeam, elements: int):
    import exudyn as exu
    import exudyn.itemInterface as ii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ne = int(elements)
    L, r = float(beam.L), float(beam.hub_radius)
    le = L / ne
    th0, w0, _ = beam.angle(0.0)
    c0, s0 = math.cos(th0), math.sin(th0)

    nodes = []
    for i in range(ne + 1):
        X = r + i * le
        p = (X * c0, X * s0)  # initial position (straight along a1(0))
        nodes.append(mbs.AddNode(ii.NodePoint2DSlope1(
            referenceCoordinates=[X, 0.0, 1.0, 0.0],
            initialCoordinates=[p[0] - X, p[1], c0 - 1.0, s0],
            initialVelocities=[-w0 * p[1], w0 * p[0], -w0 * s0, w0 * c0])))
    elems = []
    for i in range(ne):
        elems.append(mbs.AddObject(ii.ObjectANCFCable2D(
            nodeNumbers=[nodes[i], nodes[i + 1]], length=le, massPerLength=float(beam.rho),
            bendingStiffness=float(beam.EI), axialStiffness=float(beam.EA), useReducedOrderIntegration=0)))

    k = float(beam.EA) / L
    if beam.supports == "cantilever":
        nG = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        mG = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nG))
        m0 = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nodes[0]))
        drive = _ClampRoot(beam.angle, r, k, k * L)
        markers, nq, nae = [mG, m0], 4, 3
    else:
        m0 = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nodes[0]))
        m1 = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=nodes[-1]))
        drive = _PinBothEnds(beam.angle, r, r + L, k)
        markers, nq, nae = [m0, m1], 8, 4
    mbs.AddObject(ii.ObjectConnectorCoordinateVector(
        markerNumbers=markers, scalingMarker0=np.zeros((nae, nq)),
        constraintUserFunction=drive.constraint, jacobianUserFunction=drive.jacobian))

    if beam.tip_mass > 0.0 or beam.tip_inertia > 0.0:
        if beam.tip_inertia > 0.0:
            X = r + L
            nB = mbs.AddNode(ii.NodeRigidBody2D(
                referenceCoordinates=[X, 0.0, 0.0],
                initialCoordinates=[X * c0 - X, X * s0, th0],
                initialVelocities=[-w0 * X * s0, w0 * X * c0, w0]))
            oB = mbs.AddObject(ii.ObjectRigidBody2D(nodeNumber=nB, mass=float(beam.tip_mass),
                                                    inertia=float(beam.tip_inertia)))
            mTipN = mbs.AddMarker(ii.MarkerNodeRigid(nodeNumber=nodes[-1]))
            mTipB = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=oB, localPosition=[0.0, 0.0, 0.0]))
            mbs.AddObject(ii.ObjectJointGeneric(markerNumbers=[mTipN, mTipB], constrainedAxes=[1, 1, 0, 0, 0, 1]))
        else:
            mt = float(beam.tip_mass)
            mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[nodes[-1]], massMatrix=np.diag([mt, mt, 0.0, 0.0])))

    # output point: element containing x_o and local coordinate
    xo = float(beam.output_x)
    ie = min(int(xo / le), ne - 1)
    xl = xo - ie * le
    sens = {'p': mbs.AddSensor(ii.SensorBody(bodyNumber=elems[ie], localPosition=[xl, 0.0, 0.0],
                                             storeInternal=True, writeToFile=False,
                                             outputVariableType=exu.OutputVariableType.Position))}
    mbs.Assemble()
    return SC, mbs, sens, drive  # SC owns mbs: kept alive by the caller


def _frame_components(beam: ReferenceBeam, t: np.ndarray, p: np.ndarray, x: float):
    th = np.array([beam.angle(tt)[0] for tt in t])
    c, s = np.cos(th), np.sin(th)
    R = float(beam.hub_radius) + x
    dx, dy = p[:, 0] - R * c, p[:, 1] - R * s
    return dx * c + dy * s, -dx * s + dy * c


def _settings(n_steps, t_end, dt_out, spectral_radius, newton_abs_tol, newton_rel_tol, modified_newton,
              linear_solver):
    import exudyn as exu

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = float(t_end)
    ti.numberOfSteps = n_steps
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.verboseMode = _VERBOSE
    ti.stepInformation = 0
    ti.newton.useModifiedNewton = bool(modified_newton)
    ti.newton.relativeTolerance = float(newton_rel_tol)
    ti.newton.absoluteTolerance = float(newton_abs_tol)
    ti.newton.maxIterations = 25
    ga = ti.generalizedAlpha
    if not (0.0 <= spectral_radius < 1.0):
        raise ValueError("index-3 generalized-alpha needs 0 <= spectral_radius < 1")
    ga.useIndex2Constraints = False
    ga.useNewmark = False
    ga.spectralRadius = float(spectral_radius)
    ga.computeInitialAccelerations = True
    ss.solutionSettings.writeSolutionToFile = False
    ss.solutionSettings.sensorsWritePeriod = float(dt_out)
    ss.solutionSettings.writeInitialValues = True
    ss.displayStatistics = False
    ss.displayComputationTime = False
    ss.parallel.numberOfThreads = 1
    if linear_solver == "auto":
        linear_solver = "sparse"
    ss.linearSolverType = (exu.LinearSolverType.EXUdense if linear_solver == "dense"
                           else exu.LinearSolverType.EigenSparse)

    return ss, linear_solver


def _residual_floor(beam: ReferenceBeam, ne: int) -> float:
    """Estimated round-off floor [N] of the 2-norm of Exudyn's Newton residual: (largest element stiffness
    EA/le or EI/le^3) * machine epsilon * coordinate size (r + L) * sqrt(number of coordinates)."""
    le = beam.L / ne
    kmax = max(beam.EA / le, beam.EI / le ** 3)
    return kmax * 2.2e-16 * (beam.hub_radius + beam.L) * math.sqrt(4.0 * (ne + 1))


def solve(beam: ReferenceBeam, t_end: float = 30.0, dt_out: float = 0.01, elements: int = 32,
          step: float = 5e-4, *, spectral_radius: float = 0.9, newton_abs_tol: float | None = None,
          newton_rel_tol: float = 1e-10, modified_newton: bool = True, linear_solver: str = "auto") -> dict:
    """Integrate the ANCF model of ``beam`` from t = 0 to ``t_end`` [s] with the constant step ``step`` [s]
    and ``elements`` equal cable elements; sample the output every ``dt_out`` [s] (``dt_out/step`` and
    ``t_end/dt_out`` must be integers).

    Integrator (Exudyn ``SolveDynamic``, solverType GeneralizedAlpha, constant step, step adaptation off):
    generalized-alpha with index-3 (position-level) constraints and spectral radius at infinity
    ``spectral_radius`` (Exudyn requires < 1 for index 3; the default 0.9 damps only the unresolved
    high-frequency (axial) modes, the method stays second-order accurate; 0.98 and 0.6 change the cantilever's
    error at step 1e-3 by -1 % and +28 %; the undamped trapezoidal rule with index-2 constraints let the root
    slope direction drift by 3.6e-4 rad in the cantilever at step 1e-3, a tip error of 3.6e-3 m).
    Newton (``modified_newton``: Jacobian reused between steps, updated when the contraction is poor; the
    iteration still runs to the tolerance): converged when the 2-norm of the residual [N] (ODE2 forces and
    the scaled constraints) falls below ``newton_abs_tol`` (or by the factor ``newton_rel_tol``, which in
    practice never triggers).  The default absolute tolerance is 10x an estimate of the round-off floor
    (max(EA/le, EI/le^3) * 2.2e-16 * (r + L) * sqrt(#coordinates), e.g. 8e-6 N for the cantilever with 16
    elements); if Exudyn's Newton fails it is retried with 10x and 100x that tolerance (``attempts``).
    Changing the tolerance by 10x..100x moves the cantilever's output by < 4e-8 m.
    ``linear_solver``: "auto" = "sparse" (Eigen SparseLU; faster than "dense" from 16 elements up).

    Returns a dict: t, u1, u2 (numpy arrays, m, on the grid 0, dt_out, ..., t_end), cpu_s
    (time.process_time spent in SolveDynamic of the successful attempt), cpu_total_s (all attempts), wall_s,
    build_cpu_s, elements, step, t_end, dt_out, settings, attempts, and Exudyn's solver statistics: steps,
    newton_iterations, jacobian_updates, rejected_modified_newton_steps, exudyn_timer_total_s,
    user_function_calls.
    Raises ``ExudynSolveError`` if Exudyn's solver fails with every tolerance tried.
    """
    import exudyn as exu

    # The one warning Exudyn gives here, "large amount of memory allocations ... user functions", is about the
    # Python constraint functions of the root drive; it says nothing about the solution, and a validation run
    # would print it at every level.
    exu.SuppressWarnings(True)
    ne = int(elements)
    if ne < 1:
        raise ValueError("elements must be >= 1")
    n_per_out = dt_out / step
    if abs(n_per_out - round(n_per_out)) > 1e-9 * n_per_out:
        raise ValueError(f"dt_out/step must be an integer, got {n_per_out}")
    n_out = t_end / dt_out
    if abs(n_out - round(n_out)) > 1e-9 * max(n_out, 1.0):
        raise ValueError(f"t_end/dt_out must be an integer, got {n_out}")
    n_steps = int(round(t_end / step))
    n_out = int(round(n_out))
    if newton_abs_tol is None:
        tols = [10.0 * _residual_floor(beam, ne) * f for f in (1.0, 10.0, 100.0)]  # retried if Newton fails
    else:
        tols = [float(newton_abs_tol)]

    attempts = []
    for newton_abs_tol in tols:
        c_build = time.process_time()
        SC, mbs, sens, drive_uf = _build(beam, ne)
        build_cpu = time.process_time() - c_build
        ss, linear_solver_used = _settings(n_steps, t_end, dt_out, spectral_radius, newton_abs_tol,
                                           newton_rel_tol, modified_newton, linear_solver)
        c0, w0 = time.process_time(), time.perf_counter()
        err = None
        try:
            ok = mbs.SolveDynamic(ss, storeSolver=True)
        except Exception as exc:  # Exudyn raises SolverError when the Newton iteration fails
            ok, err = False, exc
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        solver = mbs.sys.get('dynamicSolver', None)
        t_fail = None
        if not ok:
            try:
                t_fail = float(solver.it.currentTime)
            except Exception:
                pass
        attempts.append(dict(newton_abs_tol=newton_abs_tol, ok=bool(ok), cpu_s=cpu, failed_at_t=t_fail))
        if ok:
            break
    if not ok:
        raise ExudynSolveError(
            f"Exudyn SolveDynamic failed for elements={ne}, step={step} (Newton absolute tolerances tried: "
            f"{[f'{a_:.1e}' for a_ in tols]}; last failure at t = {t_fail}): {err}")
    linear_solver = linear_solver_used

    data = mbs.GetSensorStoredData(sens['p'])
    t = data[:, 0]
    t_grid = dt_out * np.arange(n_out + 1)
    if len(t) != n_out + 1 or np.max(np.abs(t - t_grid)) > 1e-6 * step:
        raise ExudynSolveError(f"unexpected sensor sampling: {len(t)} samples, expected {n_out + 1}")
    u1, u2 = _frame_components(beam, t_grid, data[:, 1:3], float(beam.output_x))

    out = dict(t=t_grid, u1=u1, u2=u2, cpu_s=cpu, wall_s=wall, build_cpu_s=build_cpu, elements=ne,
               cpu_total_s=sum(a_['cpu_s'] for a_ in attempts), attempts=attempts,
               step=float(step), t_end=float(t_end), dt_out=float(dt_out),
               settings=dict(integrator="generalized-alpha, index 3", spectral_radius=float(spectral_radius),
                             newton_abs_tol=float(newton_abs_tol), newton_rel_tol=float(newton_rel_tol),
                             modified_newton=bool(modified_newton), linear_solver=linear_solver,
                             exudyn_version=exu.__version__))
    if solver is not None:
        it = solver.it
        out.update(steps=int(it.currentStepIndex), newton_iterations=int(it.newtonStepsCount),
                   jacobian_updates=int(it.newtonJacobiCount),
                   rejected_modified_newton_steps=int(it.rejectedModifiedNewtonSteps),
                   exudyn_timer_total_s=float(solver.timer.total))
    out['user_function_calls'] = int(drive_uf.calls)
    return out


# ---------------------------------------------------------------------------------------------------------
# convergence ladder
# ---------------------------------------------------------------------------------------------------------
DEFAULT_LEVELS: tuple[tuple[int, float], ...] = ((8, 2e-3), (16, 1e-3), (32, 5e-4), (64, 2.5e-4), (128, 1.25e-4))
"""Space and time refined together (factor 2 each); generalized-alpha is second order in the step."""


def converge(beam: ReferenceBeam, t_end: float = 30.0, dt_out: float = 0.01,
             levels: Sequence[tuple[int, float]] = DEFAULT_LEVELS, tol: float = 1e-5,
             log: Callable[[str], None] | None = None, keep_all: bool = False, **solve_kwargs) -> dict:
    """Run ``solve`` on the ladder ``levels`` = [(elements, step), ...] (coarse to fine) until two successive
    levels differ by less than ``tol * peak|u2|`` in both u1 and u2 (max over the output grid), or the ladder
    ends.

    Returns a dict with ``solution`` (the finest run, as returned by ``solve``), ``records`` (per level:
    elements, step, cpu_s, wall_s, peak_abs_u2, max_du2 and max_du1 to the previous level, and the observed
    ratio of successive differences), ``converged`` (bool), ``est_error_u2`` / ``est_error_u1`` (max
    difference between the last two levels, m -- a conservative error estimate of the finest level),
    ``est_error_rel`` (the larger of the two divided by peak|u2|) and, when three or more levels ran,
    ``richardson_error_u2`` = last difference / (ratio - 1) with the observed ratio of the last two differences
    (an asymptotic estimate of the finest level's error; only meaningful if the ratio is stable and > 1).

    The estimate only sees what changes between the last two levels: refine elements and step together (or
    bound the part that is held fixed by a separate comparison).  For these beams the time-step error
    dominates (generalized-alpha is second order; the phase error of the free vibration after the spin-up
    grows linearly in t); the cubic-Hermite spatial error is much smaller from 32..64 elements on.
    Extra keyword arguments are passed to ``solve``; ``keep_all=True`` also returns every level's solution
    (``solutions``); ``log`` is called with a one-line summary per level.
    """
    records: list[dict] = []
    solutions: list[dict] = []
    prev = None
    best = None
    converged = False
    for ne, h in levels:
        sol = solve(beam, t_end, dt_out, int(ne), float(h), **solve_kwargs)
        peak = float(np.max(np.abs(sol['u2'])))
        rec = dict(elements=int(ne), step=float(h), cpu_s=sol['cpu_s'], wall_s=sol['wall_s'],
                   newton_iterations=sol.get('newton_iterations'), peak_abs_u2=peak,
                   max_du2=None, max_du1=None, ratio_du2=None)
        if prev is not None:
            rec['max_du2'] = float(np.max(np.abs(sol['u2'] - prev['u2'])))
            rec['max_du1'] = float(np.max(np.abs(sol['u1'] - prev['u1'])))
            if records[-1]['max_du2']:
                rec['ratio_du2'] = records[-1]['max_du2'] / rec['max_du2'] if rec['max_du2'] > 0 else math.inf
        records.append(rec)
        if keep_all:
            solutions.append(sol)
        if log is not None:
            log(f"  level ne={ne} h={h:g}: cpu={sol['cpu_s']:.1f}s peak|u2|={peak:.6f} "
                f"max|du2|={rec['max_du2']} max|du1|={rec['max_du1']}")
        best, prev = sol, sol
        if rec['max_du2'] is not None and max(rec['max_du2'], rec['max_du1']) < tol * peak:
            converged = True
            break
    last = records[-1]
    peak = last['peak_abs_u2']
    out = dict(solution=best, records=records, converged=converged, tol=float(tol),
               est_error_u2=last['max_du2'], est_error_u1=last['max_du1'],
               est_error_rel=(None if last['max_du2'] is None else max(last['max_du2'], last['max_du1']) / peak),
               richardson_error_u2=None)
    if keep_all:
        out['solutions'] = solutions
    if len(records) >= 3 and last['ratio_du2'] and last['ratio_du2'] > 1.0 and math.isfinite(last['ratio_du2']):
        out['richardson_error_u2'] = last['max_du2'] / (last['ratio_du2'] - 1.0)
    return out

