"""Linear models for control: A, B, C, D about the rest state or a steady spin (``linearize``, docs/control.md).

The state is the driven hub's, x = (q, theta, qdot, omega), for a prescribed motion and a driven hub alike, so the
two models compare. Every matrix comes from generated code: A from the kernels' analytic Jacobians (the driven
kernel's, or the prescribed kernel's with the hub terms' d f / d omega and d f / d theta), B, C and D from the hub
terms' partials (generator/symbolic/hub.py, ``linear_terms``) and M^-1.

Inputs (:data:`INPUTS`): ``torque`` (a torque added at the hub: a driven hub's), ``omega_dot`` (a prescribed
motion's hub acceleration, the rate of the state omega), and ``a1``, ``a2``, ``a3``: the root's acceleration
relative to the field in frame A (a base's acceleration, or a change of gravity). Outputs (:func:`output_names`):
the tip displacements (u1, u2; u3, phi in 3-D), the hub angle and rate, ``tip``: the tip's transverse position
(r + L) theta + u2, whose response to the hub torque is the classic non-collocated one, and the root loads of
``simulate --loads`` (runtime/loads.py).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..contract import DRIVE_SCALARS, field_counts, is_spatial, output_names as kernel_output_names
from ..errors import InputError

#: The inputs a linear model can have: a driven hub's torque, a prescribed hub's acceleration, the base's
INPUTS: tuple[str, ...] = ("torque", "omega_dot", "a1", "a2", "a3")
LOAD_OUTPUTS: tuple[str, ...] = ("N_root", "V_root", "M_root", "torque")
LOAD_OUTPUTS_3D: tuple[str, ...] = ("N_root", "V_root", "M_root", "V3_root", "M3_root", "torque")
ABOUT: tuple[str, ...] = ("rest", "steady")
_S = {name: k for k, name in enumerate(DRIVE_SCALARS)}


@dataclass
class LinearModel:
    """x' = A x + B u, y = C x + D u about an equilibrium x0 (deviations from it), with the names of the states,
    inputs and outputs; ``about`` and ``omega`` say which equilibrium."""

    A: object
    B: object
    C: object
    D: object
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    about: str
    omega: float
    x0: object = None
    meta: dict = field(default_factory=dict)

    def state_space(self):
        """The model as a ``scipy.signal.StateSpace``."""
        from scipy.signal import StateSpace

        return StateSpace(self.A, self.B, self.C, self.D)

    def control(self):
        """The model as a ``control.StateSpace`` with named states, inputs and outputs (python-control, the
        ``[control]`` extra)."""
        try:
            import control
        except ImportError:
            raise InputError("control: python-control is not installed (pip install 'beamgen[control]')") from None
        return control.ss(self.A, self.B, self.C, self.D, states=self.states, inputs=self.inputs,
                          outputs=self.outputs)

    def poles(self):
        import numpy as np

        return np.linalg.eigvals(self.A)

    def zeros(self, input: str, output: str):
        """The transmission zeros from one input to one output: the finite generalised eigenvalues of the pencil
        [[A, b], [c, d]] - s [[I, 0], [0, 0]]."""
        import numpy as np
        from scipy.linalg import eigvals

        i, o = self._index(self.inputs, input, "input"), self._index(self.outputs, output, "output")
        n = self.A.shape[0]
        P = np.block([[self.A, self.B[:, i:i + 1]], [self.C[o:o + 1, :], self.D[o:o + 1, i:i + 1]]])
        E = np.zeros_like(P)
        E[:n, :n] = np.eye(n)
        z = eigvals(P, E)
        return z[np.isfinite(z)]

    @staticmethod
    def _index(names: list[str], name: str, what: str) -> int:
        if name not in names:
            raise InputError(f"{what}: {name!r} is not one of the model's {what}s ({', '.join(names)})")
        return names.index(name)

    def write(self, path: str | Path) -> None:
        """To ``.npz`` (numpy), ``.json`` or ``.mat`` (MATLAB, through scipy.io): arrays A, B, C, D and the name
        lists states, inputs, outputs (and about, omega), written atomically."""
        import io

        import numpy as np

        from ..files import write_atomic

        path = Path(path)
        arrays = {"A": self.A, "B": self.B, "C": self.C, "D": self.D}
        names = {"states": self.states, "inputs": self.inputs, "outputs": self.outputs}
        suffix = path.suffix.lower()
        if suffix == ".json":
            data = {k: np.asarray(v).tolist() for k, v in arrays.items()} | names | {"about": self.about,
                                                                                      "omega": self.omega}
            write_atomic(path, json.dumps(data, indent=1) + "\n")
            return
        buffer = io.BytesIO()
        if suffix == ".npz":
            np.savez(buffer, **arrays, **{k: np.array(v) for k, v in names.items()}, about=np.array(self.about),
                     omega=np.array(self.omega))
        elif suffix == ".mat":
            from scipy.io import savemat

            savemat(buffer, {**arrays, **{k: np.array(v, dtype=object) for k, v in names.items()},
                             "about": self.about, "omega": self.omega})
        else:
            raise InputError(f"--out: {path.name} must end in .npz, .json or .mat")
        write_atomic(path, buffer.getvalue())


def state_names(meta: dict) -> list[str]:
    """q1_1.., q2_1.. (and q3_, q4_ in 3-D), theta, then their rates qd.., omega."""
    mu = field_counts(meta["counts"])
    q = [f"q{f + 1}_{i}" for f, m in enumerate(mu) for i in range(1, m + 1)]
    return q + ["theta"] + ["qd" + name[1:] for name in q] + ["omega"]


def output_names(meta: dict) -> list[str]:
    """The outputs a model of this kernel can have (:mod:`generator.analysis.linearize`)."""
    beam = [name for name in kernel_output_names({"counts": meta["counts"]})
            if not (name == "phi" and int(meta["counts"][5]) == 0)]
    return beam + ["theta", "omega", "tip"] + list(LOAD_OUTPUTS_3D if is_spatial(meta["counts"]) else LOAD_OUTPUTS)


def _choose(field: str, given, known: list[str], default: list[str]) -> list[str]:
    if given is None:
        return default
    names = [s.strip() for s in (given.split(",") if isinstance(given, str) else given)]
    for name in names:
        if name not in known:
            raise InputError(f"{field}: {name!r} is not one of {', '.join(known)}")
    if len(set(names)) != len(names) or not names:
        raise InputError(f"{field}: give each name once, at least one, got {', '.join(names) or 'none'}")
    return names


def linear_model(hub_kernel, scene, par_hub, *, base=None, par_base=None, about: str = "rest",
                 omega: float | None = None, steady_q=None, inputs=None, outputs=None) -> LinearModel:
    """The linear model of ``scene`` about ``about``: a driven scene's from its driven kernel ``hub_kernel``;
    a prescribed one's from its kernel ``base`` and the driven kernel over it (``hub_kernel``, for the hub
    terms), with their parameter arrays. ``steady_q``: the beam's steady coordinates at the spin rate ``omega``
    (analysis/frequencies.py), None at rest."""
    import numpy as np

    from ..runtime.loads import flap_moment, hub_functions

    if about not in ABOUT:
        raise InputError(f"--about: {about!r} is not one of {', '.join(ABOUT)}")
    driven = base is None
    meta = hub_kernel.meta
    n = int(meta["n"]) - 1
    W = 2 * n + 2
    Omega = 0.0 if about == "rest" else float(omega)
    spatial = is_spatial(meta["counts"])
    f = hub_functions(hub_kernel)
    off = meta["driven"]["offsets"]
    S = par_hub[off["drive"]:]
    Minv = np.asarray(par_hub[off["minv"]:off["drive"]]).reshape(n, n)
    r, Jh, c = float(S[_S["hub_radius"]]), float(S[_S["hub_inertia"]]), float(S[_S["damping"]])
    q0 = np.zeros(n) if steady_q is None else np.asarray(steady_q, dtype=float)
    yb = np.concatenate([q0, np.zeros(n)])
    field_z = scene.motion.base.acceleration_z if scene.motion.base is not None else 0.0
    g = scene.motion.base.acceleration[:2] if scene.motion.base is not None else (0.0, 0.0)
    a_eq = np.array([-g[0], -g[1], -field_z])  # the root's acceleration relative to the field, frame A at theta = 0
    u = np.array([Omega, 0.0, 0.0, r * Omega, a_eq[0], a_eq[1], 0.0, a_eq[2]])
    d = np.array([Omega, 0.0, 0.0, 0.0, a_eq[0], a_eq[1], a_eq[2], r])
    H = f["hub_terms"](yb, d, par_hub)
    h = H[2:]
    b = -(Minv @ h)
    D_schur = Jh + H[0] + h @ b
    x0 = np.concatenate([q0, [0.0], np.zeros(n), [Omega]])
    names_in = _choose("--inputs", inputs, list(INPUTS), ["torque" if driven else "omega_dot", "a1", "a2"]
                       + (["a3"] if spatial else []))
    if driven and "omega_dot" in names_in:
        raise InputError("--inputs: omega_dot is a prescribed motion's input; a driven hub takes torque")
    if not driven and "torque" in names_in:
        raise InputError("--inputs: torque drives a hub ([hub], [drive]); a prescribed motion takes omega_dot")
    lin = f["linear_terms"](yb, np.concatenate([u, np.zeros(n), [r]]), par_hub)
    cols = 3 * n + 8
    loads = lin[:4 * cols].reshape(4, cols)
    n_out = int(meta["linear_outputs"])
    dout = lin[4 * cols:4 * cols + n_out * n].reshape(n_out, n)
    rest = lin[4 * cols + n_out * n:]
    df_da = rest[:3 * n].reshape(3, n)  # d f / d v_k dot: rows a1, a2, a3
    dr_da = rest[3 * n:3 * n + 3]
    da_da = (Minv @ df_da.T)  # n x 3: the beam's qddot per unit base acceleration, at a fixed hub
    if driven:
        # the drive channel's value and rate there: a torque profile's c Omega holds the spin; a PD controller tracks
        # the reference theta = 0 (the deviations' origin), omega = Omega
        drive = Omega * c if S[_S["controller"]] == 0.0 else Omega
        ud = np.array([0.0, drive, 0.0, 0.0, a_eq[0], a_eq[1], 0.0, a_eq[2]])
        A = hub_kernel.jac(x0, ud, par_hub).reshape(W, W)
        Bcols = {"torque": np.concatenate([np.zeros(n + 1), b / D_schur, [1.0 / D_schur]])}
        for k, name in enumerate(("a1", "a2", "a3")):
            dN = -dr_da[k] - h @ da_da[:, k]
            Bcols[name] = np.concatenate([np.zeros(n + 1), da_da[:, k] + b * dN / D_schur, [dN / D_schur]])
    else:
        jb = base.jac(yb, u[:base.sizes.inputs], par_base).reshape(2 * n, 2 * n)
        hj = f["hub_partials"](yb, d, par_hub)
        A = np.zeros((W, W))
        A[np.arange(n + 1), n + 1 + np.arange(n + 1)] = 1.0
        A[n + 1:2 * n + 1, :n] = jb[n:, :n]
        A[n + 1:2 * n + 1, n + 1:2 * n + 1] = jb[n:, n:]
        A[n + 1:2 * n + 1, n] = Minv @ hj[n:2 * n]  # theta: the base's field turns with the hub
        A[n + 1:2 * n + 1, W - 1] = Minv @ hj[:n]
        Bcols = {"omega_dot": np.concatenate([np.zeros(n + 1), b, [1.0]])}
        for k, name in enumerate(("a1", "a2", "a3")):
            Bcols[name] = np.concatenate([np.zeros(n + 1), da_da[:, k], [0.0]])
    B = np.stack([Bcols[name] for name in names_in], axis=1)
    known_out = output_names(meta)
    names_out = _choose("--outputs", outputs, known_out, known_out)
    # the prescribed inputs u's deviations in the model's x and input: du = Ux x + Uu v
    Ux, Uu = np.zeros((8, W)), np.zeros((8, len(names_in)))
    Ux[0, W - 1] = 1.0  # omega
    Ux[1], Uu[1] = A[W - 1], B[W - 1]  # omega_dot
    Ux[3, W - 1] = r  # v2 = w2 + r omega
    Ux[4, n], Ux[5, n] = a_eq[1], -a_eq[0]  # the field turns with theta in frame A
    Ux[5] += r * A[W - 1]
    Uu[5] += r * B[W - 1]
    for k, name in enumerate(("a1", "a2", "a3")):
        if name in names_in:
            Uu[(4, 5, 7)[k], names_in.index(name)] += 1.0
    # the loads' partials over [q, qdot, qddot, u], then in x and v
    base_cols = np.r_[0:n, n + 1:2 * n + 1]
    Lx = loads[:, :2 * n] @ np.eye(W)[base_cols] + loads[:, 2 * n:3 * n] @ A[n + 1:2 * n + 1] + loads[:, 3 * n:] @ Ux
    Lu = loads[:, 2 * n:3 * n] @ B[n + 1:2 * n + 1] + loads[:, 3 * n:] @ Uu
    beta = math.radians(scene.blade.precone) if spatial and scene.blade is not None else 0.0
    cb, sb = math.cos(beta), math.sin(beta)
    rows_x, rows_u = {}, {}
    for k, name in enumerate(kernel_output_names({"counts": meta["counts"]})):
        rows_x[name], rows_u[name] = np.concatenate([dout[k], np.zeros(n + 2)]), np.zeros(len(names_in))
    e = np.eye(W)
    rows_x["theta"], rows_x["omega"] = e[n], e[W - 1]
    rows_x["tip"] = (r + scene.beam.L) * e[n] + rows_x["u2"]
    for name in ("theta", "omega", "tip"):
        rows_u[name] = np.zeros(len(names_in))
    rows_x["N_root"], rows_u["N_root"] = -(cb * Lx[0] + sb * Lx[2]), -(cb * Lu[0] + sb * Lu[2])
    rows_x["V_root"], rows_u["V_root"] = -Lx[1], -Lu[1]
    rows_x["M_root"], rows_u["M_root"] = -(Lx[3] - r * Lx[1]), -(Lu[3] - r * Lu[1])
    rows_x["torque"] = Lx[3] + Jh * Ux[1] + c * Ux[0]
    rows_u["torque"] = Lu[3] + Jh * Uu[1] + c * Uu[0]
    if spatial:
        rows_x["V3_root"], rows_u["V3_root"] = -(cb * Lx[2] - sb * Lx[0]), -(cb * Lu[2] - sb * Lu[0])
        flap = np.stack([flap_moment(meta, scene, np.eye(n)[[j]], n) for j in range(n)])[:, 0]
        rows_x["M3_root"], rows_u["M3_root"] = np.concatenate([flap, np.zeros(n + 2)]), np.zeros(len(names_in))
    C = np.stack([rows_x[name] for name in names_out])
    Dm = np.stack([rows_u[name] for name in names_out])
    return LinearModel(A, B, C, Dm, state_names(meta), names_in, names_out, about, Omega, x0,
                       {"kernel": meta["kernel"], "scene": scene.name})
