"""The FMU's variables: which exist for a kernel and a scene, their value references and their dependencies.

The layout is the one generator/fmu/c/beamfmu_model.h reads (value references in this order):

* the continuous states x = (q, qdot, theta, omega[, Vx, Vy]): the kernel's modal coordinates and rates
  (docs/architecture.md, "Kernel contract"), the angle and rate of frame A (the hub), and, where the FMU has base
  inputs, the root's velocity in the inertial frame;
* their derivatives der(x), in the same order;
* the inputs: ``hub.omega_dot`` and, with base inputs, ``base.ax``, ``base.ay``;
* the outputs: ``u1``, ``u2`` (the scene's output point, frame A), ``hub.angle``, ``hub.rate``;
* the parameters (:func:`parameters`).

Nothing here imports SymPy or jinja2: it reads a kernel's metadata and a scene.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import InputError
from ..names import DEFAULT_ATOL, DEFAULT_RTOL

#: The nominal value of the modal states (modelDescription and fmi2GetNominalsOfContinuousStates): a solver that
#: sets atol = rtol * nominal, as FMPy's CVode does, then has simulate's ratio of the two tolerances
NOMINAL = DEFAULT_ATOL / DEFAULT_RTOL

#: The kernel inputs (u) and what each depends on among z = (theta, omega, Vx, Vy, omega_dot_in, ax, ay):
#: beamfmu_model.h's bfm_inputs
U_NAMES = ("omega3", "omega3_dot", "v1", "v2", "v1_dot", "v2_dot")
U_DEPENDS = {"omega3": ("omega",), "omega3_dot": ("omega_dot",), "v1": ("theta", "Vx", "Vy"),
             "v2": ("theta", "Vx", "Vy", "omega"), "v1_dot": ("theta", "omega", "Vx", "Vy", "ax", "ay"),
             "v2_dot": ("theta", "omega", "Vx", "Vy", "ax", "ay", "omega_dot")}
#: The base inputs need every input of the root's motion in the kernel (a specialised kernel drops those its scene
#: leaves at zero: codegen/specialize.py)
BASE_INPUTS = ("v1", "v2", "v1_dot", "v2_dot")
#: The spin profiles whose numbers the FMU takes as parameters (beamfmu_model.h's BFM_PROFILE), with theirs
PROFILE_IDS = {"spin-up": 1, "spin-down": 2, "constant": 3}
PROFILE_PARAMETERS = {"spin-up": ("Omega_s", "T_s"), "spin-down": ("Omega_s", "T_s"), "constant": ("Omega_s",)}
#: beamfmu_model.h's BFM_P_* numbering
PARAM_IDS = {"Omega_s": 0, "T_s": 1, "gx": 2, "gy": 3, "r": 4, "atol": 5}


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    causality: str      # local, input, output, parameter
    variability: str    # continuous, fixed, tunable
    description: str
    unit: str = ""
    start: float | None = None
    initial: str | None = None   # exact, calculated (None: not given)
    derivative_of: int | None = None  # the value reference of the state this is the derivative of
    key: str = ""        # what the variable is, for dependencies: q1_1, theta, omega, ax, ...
    nominal: float | None = None


@dataclass(frozen=True)
class Layout:
    """All variables of one FMU, and what they depend on."""

    variables: tuple[Variable, ...]
    n_states: int          # the kernel's 2n
    base: bool
    profile: int           # BFM_PROFILE
    parameter_ids: tuple[int, ...]
    parameter_tunable: tuple[bool, ...]
    outputs: dict          # output vr -> the vrs it depends on
    derivatives: dict      # derivative vr -> the vrs it depends on


def coordinate_names(meta: dict) -> list[str]:
    """q1_1 .. q1_mu1, q2_1 .. q2_mu2: the kernel's generalised coordinates (for HDV, q1 are stretch coordinates)."""
    mu1, mu2 = int(meta["counts"][0]), int(meta["counts"][1])
    return [f"q1_{k}" for k in range(1, mu1 + 1)] + [f"q2_{k}" for k in range(1, mu2 + 1)]


def out_dependencies(c_source: str, prefix: str) -> tuple[set[int], set[str]]:
    """The state indices and inputs that the kernel's out function reads (its body in the C source)."""
    match = re.search(rf"void {re.escape(prefix)}_out\(.*?\)\s*\{{(.*?)\n\}}", c_source, re.S)
    if match is None:
        raise ValueError(f"no function {prefix}_out in the kernel source")
    body = match.group(1)
    return ({int(k) for k in re.findall(r"\by\[(\d+)\]", body)},
            {U_NAMES[int(k)] for k in re.findall(r"\bu\[(\d+)\]", body)})


def jac_rows(meta: dict) -> dict[int, set[int]]:
    """{row: the state columns its Jacobian entry can be nonzero in}: the kernel's sparsity."""
    import json

    structure = meta.get("jac_structure")
    n = int(meta["states"])
    if structure is None:
        return {i: set(range(n)) for i in range(n)}
    pairs = json.loads(structure) if isinstance(structure, str) else structure
    rows: dict[int, set[int]] = {i: set() for i in range(n)}
    for i, j in pairs:
        rows[int(i)].add(int(j))
    return rows


def has_base_inputs(meta: dict) -> bool:
    return all(name in meta["inputs"] for name in BASE_INPUTS)


def check_planar(scene) -> None:
    """InputError, one line, for a 3-D scene: the FMU carries the planar beam."""
    if getattr(scene, "spatial", False):
        raise InputError(f"scene: {scene.name} is a 3-D beam; the FMU carries the planar beam (frame A, u1, u2), "
                         "the 3-D beam's FMU is not written yet")
    if getattr(scene, "driven", False):
        raise InputError(f"scene: {scene.name} drives its hub ([hub], [drive]); the FMU carries a prescribed motion "
                         "(omega_dot as its input), the driven hub's FMU (a torque input) is not written yet")


def check_representable(meta: dict, scene, field: str = "kernel") -> None:
    """InputError, one line, where the FMU cannot carry the scene on this kernel."""
    check_planar(scene)
    if len(meta.get("counts", ())) == 7:
        raise InputError(f"{field}: {meta['kernel']} is a 3-D kernel; the FMU carries the planar beam")
    if "omega3_dot" not in meta["inputs"]:
        raise InputError(f"{field}: {meta['kernel']} is specialised to a constant spin (motion.profile = "
                         f"{scene.motion.profile}) and has no omega3_dot, which the FMU's input hub.omega_dot drives: "
                         "use --kernel general (kernel='general')")


def parameters(meta: dict, scene) -> list[tuple[str, str, float, bool, str, str]]:
    """(name, id key, start, tunable, unit, description) of each parameter.

    Which numbers stay parameters: the prescribed motion's, since the kernel never folds them in (they reach it
    through u). The spin profile's Omega_s and T_s (spin-up, spin-down, constant) are fixed: a change in a run
    would rewrite the history of the hub angle behind it; drive the hub during a run through the input
    hub.omega_dot. The field (base.gx, base.gy) is tunable: it enters only the root's acceleration at the present
    time, so a change between steps is a step in that acceleration, as an input's is. The hub radius is fixed: a
    change would jump the root's velocity omega r. The co-simulation's absolute tolerance is fixed. The modal
    integrals of a general kernel are not parameters: they hold together only as one set computed from the beam,
    so the FMU embeds them as data (export another FMU for another beam)."""
    motion = scene.motion
    out = []
    if motion.profile in PROFILE_PARAMETERS:
        for key in PROFILE_PARAMETERS[motion.profile]:
            if key == "Omega_s":
                out.append(("motion.Omega_s", key, float(motion.Omega_s), False, "rad/s",
                            "the prescribed spin rate reached (Eq. 42), or held"))
            else:
                out.append(("motion.T_s", key, float(motion.T_s), False, "s", "the duration of the spin-up or spin-down"))
    inputs = set(meta["inputs"])
    if {"v1_dot", "v2_dot"} <= inputs:
        g = motion.base.acceleration if motion.base is not None else (0.0, 0.0)
        out.append(("base.gx", "gx", float(g[0]), True, "m/s2", "uniform acceleration field (gravity), x, inertial"))
        out.append(("base.gy", "gy", float(g[1]), True, "m/s2", "uniform acceleration field (gravity), y, inertial"))
    if {"v2", "v2_dot"} <= inputs:
        out.append(("hub.radius", "r", float(motion.hub_radius), False, "m", "the root's distance from the spin axis"))
    out.append(("solver.atol", "atol", float(DEFAULT_ATOL), False, "",
                "co-simulation: the Radau IIA loop's absolute tolerance on each state (the relative one is the "
                "experiment's tolerance)"))
    return out


def layout(meta: dict, scene, c_source: str, field: str = "kernel") -> Layout:
    """The variables of the FMU of a kernel (its metadata and C source) for ``scene``."""
    check_representable(meta, scene, field)
    base = has_base_inputs(meta)
    ny = int(meta["states"])
    n = ny // 2
    coords = coordinate_names(meta)
    prefix = "bg_" + meta["kernel"]
    keys = coords + [f"{c}_dot" for c in coords] + ["theta", "omega"] + (["Vx", "Vy"] if base else [])
    nx = len(keys)
    described = {"theta": ("hub.theta", "rad", "the angle of frame A (the hub) about a3"),
                 "omega": ("hub.omega", "rad/s", "the rate of frame A, omega3"),
                 "Vx": ("base.vx", "m/s", "the root's velocity, x, inertial frame"),
                 "Vy": ("base.vy", "m/s", "the root's velocity, y, inertial frame")}
    variables: list[Variable] = []
    for k, key in enumerate(keys):
        if k < ny:
            unit = "m" if k < n else "m/s"
            what = f"modal coordinate {key}" if k < n else f"rate of modal coordinate {coords[k - n]}"
            variables.append(Variable(key, k, "local", "continuous", what, unit, 0.0, "exact", key=key,
                                      nominal=NOMINAL))
        else:
            name, unit, what = described[key]
            variables.append(Variable(name, k, "local", "continuous", what + " (from the scene's motion at the "
                                      "start time)", unit, None, "calculated", key=key))
    for k, state in enumerate(list(variables)):
        unit = {"m": "m/s", "m/s": "m/s2", "rad": "rad/s", "rad/s": "rad/s2"}[state.unit]
        variables.append(Variable(f"der({state.name})", nx + k, "local", "continuous", f"d/dt {state.name}", unit,
                                  None, "calculated", derivative_of=k, key=f"der_{state.key}"))
    inputs = [("hub.omega_dot", "omega_dot", "rad/s2", "the hub's angular acceleration, added to the scene's "
               "prescribed spin profile")]
    if base:
        inputs += [("base.ax", "ax", "m/s2", "the root's acceleration, x, inertial frame, added to the scene's base "
                    "motion"),
                   ("base.ay", "ay", "m/s2", "the root's acceleration, y, inertial frame, added to the scene's base "
                    "motion")]
    for name, key, unit, what in inputs:
        variables.append(Variable(name, len(variables), "input", "continuous", what, unit, 0.0, None, key=key))
    where = "the tip" if scene.supports == "cantilever" else f"x = {scene.output_x:g} m"
    outputs = [("u1", "m", f"axial displacement of the output point ({where}) along a1, frame A"),
               ("u2", "m", f"transverse displacement of the output point ({where}) along a2, frame A"),
               ("hub.angle", "rad", "the hub angle theta"), ("hub.rate", "rad/s", "the hub rate omega3")]
    for name, unit, what in outputs:
        variables.append(Variable(name, len(variables), "output", "continuous", what, unit, None, "calculated",
                                  key=name))
    params = parameters(meta, scene)
    for name, key, start, tunable, unit, what in params:
        variables.append(Variable(name, len(variables), "parameter", "tunable" if tunable else "fixed", what, unit,
                                  start, "exact", key=key))

    vr_of = {v.key: v.vr for v in variables}
    # the dependencies: the kernel's Jacobian sparsity, and the inputs u through z (bfm_inputs)
    z_of_u = set()
    for name in meta["inputs"]:
        z_of_u |= {d for d in U_DEPENDS[name] if d in vr_of}
    rows = jac_rows(meta)
    derivatives = {}
    for k in range(nx):
        dvr = nx + k
        if k < n:
            derivatives[dvr] = sorted(rows[k])
        elif k < ny:
            derivatives[dvr] = sorted(rows[k] | {vr_of[z] for z in z_of_u})
        else:
            derivatives[dvr] = [vr_of[{"theta": "omega", "omega": "omega_dot", "Vx": "ax", "Vy": "ay"}[keys[k]]]]
    states_read, u_read = out_dependencies(c_source, prefix)
    z_out = set()
    for name in u_read:
        z_out |= {d for d in U_DEPENDS[name] if d in vr_of}
    outs = {vr_of["u1"]: sorted(states_read | {vr_of[z] for z in z_out}),
            vr_of["hub.angle"]: [vr_of["theta"]], vr_of["hub.rate"]: [vr_of["omega"]]}
    outs[vr_of["u2"]] = outs[vr_of["u1"]]
    return Layout(tuple(variables), ny, base, PROFILE_IDS.get(scene.motion.profile, 0),
                  tuple(PARAM_IDS[p[1]] for p in params), tuple(p[3] for p in params),
                  dict(sorted(outs.items())), derivatives)
