"""What ``inspect`` shows, computed: the equations a method derives at its counts, the operation counts of the
kernel emitted from them, and the trace of the scene in them (the features in force, the inputs the kernel keeps
and the numbers a specialised kernel folds in). Printing them in the paper's notation is the command line's
(generator/cli/notation.py).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..contract import resolve_form, scene_features
from ..symbolic.derive import DerivedSystem, derive
from ..symbolic.pointwise import PointwiseModel, pointwise_model
from .emit import build_kernel


@dataclass(frozen=True)
class SceneTrace:
    """What of a scene reaches a kernel: ``features`` as (feature, how it enters) for each one in force, the
    ``inputs`` the emitted code reads (the others were dropped with their terms), and for a specialised kernel
    the ``numbers`` folded in, by parameter name, with ``zeros`` of them taken as exact zeros; a general kernel
    has no numbers and binds its ``parameters`` from the scene at run time."""

    scene: str
    specialised: bool
    features: tuple[tuple[str, str], ...]
    inputs: tuple[str, ...]
    dropped_inputs: tuple[str, ...]
    numbers: tuple[tuple[str, float], ...]
    zeros: tuple[str, ...]
    parameters: int


@dataclass(frozen=True)
class Inspection:
    """The derived system (M qdd = f with its auxiliary definitions, Eqs. 27-28; in the quadrature form the
    inertial part only), the form it is emitted in, the operation counts of each emitted function, in the
    quadrature form the pointwise strain energy that the kernel integrates at its nodes, and the scene's trace."""

    system: DerivedSystem
    form: str
    ops: dict[str, int]
    pointwise: PointwiseModel | None
    trace: SceneTrace | None = None


def inspection(scene, method: str, counts, specialize: bool = True, form: str = "auto") -> Inspection:
    """The derivation of ``method`` at ``counts`` and its kernel in ``form`` (``auto``: as ``simulate`` picks),
    specialised to ``scene`` unless ``specialize`` is False."""
    form = resolve_form(method, counts, form)
    system = derive(method, counts, kinetic_only=form == "quadrature", features=scene_features(scene))
    kernel = build_kernel(system, scene if specialize else None, form)
    return Inspection(system, form, dict(kernel.meta["ops"]), pointwise_model(method) if system.kinetic_only else None,
                      scene_trace(scene, system, kernel.meta, specialize))


def scene_trace(scene, system: DerivedSystem, meta: dict, specialised: bool) -> SceneTrace:
    """The trace of ``scene`` in the kernel of ``system`` whose metadata is ``meta``."""
    numbers: tuple[tuple[str, float], ...] = ()
    zeros: tuple[str, ...] = ()
    if specialised:
        from .specialize import folded_values

        values, _ = folded_values(system, scene)  # the dropped ones are zeros, as are an inverse's structural zeros
        numbers = tuple((k, v) for k, v in values.items() if v != 0.0)
        zeros = tuple(k for k, v in values.items() if v == 0.0)
    kept = tuple(meta["inputs"])
    return SceneTrace(scene.name, specialised, scene_features_in_force(scene, system.features), kept,
                      tuple(s.name for s in system.inputs if s.name not in kept), numbers, zeros, len(meta["parameters"]))


def scene_features_in_force(scene, features=frozenset()) -> tuple[tuple[str, str], ...]:
    """(feature, how it enters the equations) for the beam, supports, modes and output point of every scene, and
    for each feature beyond the paper's that ``scene`` has: hub radius, tip body, base motion, section, and the
    derivation ``features``."""
    b, m = scene.beam, scene.motion
    out = [("beam", f"rho = {b.rho:g} kg/m, EA = {b.E * b.A:g} N, EI = {b.E * b.I:g} N m^2, L = {b.L:g} m: "
                    "the weights of the modal integrals (Eqs. 29-41)"),
           ("supports", f"{scene.supports}: modes phi1 {scene.axial_family}, phi2 {scene.bending_family}; strain "
                        f"bases psi1 {scene.strain_basis1}, psi2 {scene.strain_basis2}"),
           ("motion", m.profile + {"spin-up": f", Omega_s = {m.Omega_s:g} rad/s, T_s = {m.T_s:g} s (Eq. 42)",
                                   "spin-down": f", Omega_s = {m.Omega_s:g} rad/s, T_s = {m.T_s:g} s",
                                   "constant": f", Omega_s = {m.Omega_s:g} rad/s"}.get(m.profile, "")
            + ": omega3(t) at run time, from the motion program")]
    if scene.hub_radius:
        out.append(("hub radius", f"r = {scene.hub_radius:g} m: the root moves with the spin, v2 = omega3 r and "
                                  "v2_dot = omega3_dot r (Eq. 2): the inputs v2, v2_dot"))
    if scene.tip is not None:
        t = scene.tip
        where = (f"m_t = {t.mass:g} kg, J_t = {t.inertia:g} kg m^2 at x_t = {scene.tip_x:g} m: a point weight in "
                 "the modal integrals of rho (M0, S0, J0, R, S, m)")
        if scene.tip_ratios != (0.0, 0.0):
            mu, j = scene.tip_ratios
            where += f"; at the free end it sets the modes' boundary conditions (mu = {mu:.4g}, j = {j:.4g})"
        out.append(("tip body", where))
    if m.base is not None:
        base = m.base
        words = [f"field (gx, gy) = ({base.acceleration[0]:g}, {base.acceleration[1]:g}) m/s^2"]
        if base.translates:
            words.append(f"the root translates ({base.profile})")
        out.append(("base motion", ", ".join(words) + ": the inputs v1, v2 and their rates"))
    if scene.section is not None:
        s = scene.section
        set_ = [name for name in ("rho", "EA", "EI") if getattr(s, name) is not None] if not s.table else \
            ["rho", "EA", "EI"]
        out.append(("section", f"{', '.join(set_)} vary along x ({'table ' + s.file if s.table else 'polynomials'} "
                               "in x/L): in every modal integral they weight"))
    if features:
        out.append(("derivation features", f"{', '.join(sorted(features))}: terms beyond the paper's equations"))
    out.append(("output point", f"x_o = {scene.output_x:g} m: phi1o, phi2o (the outputs u1, u2)"))
    return tuple(out)
