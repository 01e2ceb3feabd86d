"""Root loads of a run: the drive's torque and the root's force and moment (``simulate --loads``).

Two routes, both from the generated equations (docs/physics.md §12):

* **the reaction** (what ``--loads`` writes): the hub row of the Lagrangian (generator/symbolic/hub.py) is the torque
  about the spin axis that the beam takes, tau_beam = J omega_dot + h . qddot + r, and the rate of the beam's
  momentum p = dT/dv (v the root's velocity) is the hub's force on it, F = dp/dt - m g; qddot comes from the
  kernel's right-hand side at each output row. The stress resultants at the root are the opposite of what the hub
  exerts: N = -F . b1 (tension positive), V = -F . a2 (in the plane; -F . b3 along the flap direction in 3-D), and
  the moment about the spin axis M = -(tau_beam - r F2), the bending moment EI u2,xx at a root along a1;
* **the elastic stress resultants** at x = 0 of the displacement fields: N = EA u1,x, M = EI u2,xx,
  V = -(EI u2,xx),x (:func:`elastic_root_loads`), which converge to the reaction's with the mode count (the third
  derivative slowly): the check of one against the other (tests/runtime/test_loads.py, docs/control.md).

For a prescribed motion tau_beam is the torque the drive must supply; for a driven hub the drive's own torque is
written (its law or profile), equal to tau_beam + J_h omega_dot + c omega.
"""
from __future__ import annotations

import math

import numpy as np

from ..contract import DRIVE_SCALARS, field_counts, is_spatial
from ..errors import InputError
from .abi import ADDRESS, address, c_function

#: The columns ``--loads`` adds: planar, and the 3-D beam's
LOAD_COLUMNS = ("N_root", "V_root", "M_root", "torque")
LOAD_COLUMNS_3D = ("N_root", "V_root", "M_root", "V3_root", "M3_root", "torque")
_S = {name: k for k, name in enumerate(DRIVE_SCALARS)}


def load_columns(meta: dict) -> tuple[str, ...]:
    return LOAD_COLUMNS_3D if is_spatial(meta["counts"]) else LOAD_COLUMNS


HUB_FUNCTIONS = ("hub_terms", "hub_partials", "root_force", "linear_terms")


def hub_functions(hub_kernel) -> dict:
    """A driven kernel's hub functions (:data:`HUB_FUNCTIONS`), f(y, d, par) -> array, on its backend, with their
    arrays checked as the kernel functions' are."""
    if "hub_terms" not in hub_kernel.bound:
        hub_kernel.bound.update(zip(HUB_FUNCTIONS, _hub_functions(hub_kernel), strict=True))
    return {name: hub_kernel.bound[name] for name in HUB_FUNCTIONS}


def _hub_functions(hub_kernel):
    n = int(hub_kernel.meta["n"]) - 1
    n_out = int(hub_kernel.meta["linear_outputs"])
    owner = hub_kernel.name
    if hub_kernel.backend == "c":
        sizes = {"hub_terms": (8, n + 2), "hub_partials": (8, 5 * n + 2 + n * n), "root_force": (8 + n, 3),
                 "linear_terms": (9 + n, 4 * (3 * n + 8) + n_out * n + 3 * n + 3)}
        made = []
        for name, (nd, nout) in sizes.items():
            f = c_function(hub_kernel.library, f"{hub_kernel.prefix}_{name}", [ADDRESS] * 4)

            def call(y, d, par, f=f, nd=nd, nout=nout, name=name):
                out = np.empty(nout)
                f(address(y, "y", (2 * n,), f"{owner}.{name}"), address(d, "d", (nd,), f"{owner}.{name}"),
                  address(par, "par", (hub_kernel.sizes.parameters,), f"{owner}.{name}"),
                  address(out, "out", (nout,), f"{owner}.{name}", writable=True))
                return out
            made.append(call)
        return tuple(made)
    return tuple(getattr(hub_kernel.module, name) for name in HUB_FUNCTIONS)


def _hub_inputs(u: np.ndarray, r: float) -> np.ndarray:
    """The hub terms' inputs [omega, w1, w2, w3, a1, a2, a3, r] from a prescribed motion's u (beamgen_motion.h)."""
    w, wd = u[0], u[1]
    w1, w2 = u[2], u[3] - r * w
    return np.array([w, w1, w2, u[6], u[4] - w * w2, u[5] + w * w1 - r * wd, u[7], r])


def root_loads(run_kernel, hub_kernel, scene, t: np.ndarray, rows: np.ndarray, par_run: np.ndarray,
               par_hub: np.ndarray) -> dict[str, np.ndarray]:
    """The root loads (:data:`LOAD_COLUMNS`) at each row of a run of ``run_kernel`` (a prescribed-motion kernel, or
    a driven one, which is then also ``hub_kernel``). ``hub_kernel`` is the driven kernel over the prescribed one
    (its hub terms and root force), ``par_*`` their parameter arrays for ``scene``."""
    functions = hub_functions(hub_kernel)
    hub_terms, root_force = functions["hub_terms"], functions["root_force"]
    driven = "driven" in run_kernel.meta
    n = int(hub_kernel.meta["n"]) - 1
    S = par_hub[hub_kernel.meta["driven"]["offsets"]["drive"]:]
    r = float(S[_S["hub_radius"]])
    spatial = is_spatial(run_kernel.meta["counts"])
    beta = math.radians(scene.blade.precone) if spatial and scene.blade is not None else 0.0
    cb, sb = math.cos(beta), math.sin(beta)
    names = LOAD_COLUMNS_3D if spatial else LOAD_COLUMNS
    out = {name: np.empty(len(rows)) for name in names}
    inputs = scene.run_inputs()
    n_u = run_kernel.sizes.inputs
    ydot = np.empty(run_kernel.states)
    for k, (tk, y) in enumerate(zip(t, rows, strict=True)):
        if driven:
            ud = inputs(tk)
            run_kernel.rhs(y, ud, par_run, ydot)
            qdd, wd = ydot[n + 1:2 * n + 1], ydot[2 * n + 1]
            yb = np.concatenate([y[:n], y[n + 1:2 * n + 1]])
            theta, w = y[n], y[2 * n + 1]
            c, s = math.cos(theta), math.sin(theta)
            w1, w2 = c * ud[2] + s * ud[3], c * ud[3] - s * ud[2]
            a1, a2 = c * ud[4] + s * ud[5], c * ud[5] - s * ud[4]
            u = np.array([w, wd, w1, w2 + r * w, a1 + w * w2, a2 - w * w1 + r * wd, ud[6], ud[7]])
        else:
            u = np.asarray(inputs(tk), dtype=np.float64)
            run_kernel.rhs(y, u[:n_u], par_run, ydot)
            yb, qdd, wd = y, ydot[n:], u[1]
        H = hub_terms(yb, _hub_inputs(u, r), par_hub)
        tau_beam = H[0] * wd + float(np.dot(H[2:], qdd)) + H[1]
        F = root_force(yb, np.concatenate([u, qdd]), par_hub)
        # the drive's torque: the beam's and the hub's own (J_h omega_dot + c omega; for a driven hub its law)
        out["torque"][k] = tau_beam + S[_S["hub_inertia"]] * wd + S[_S["damping"]] * u[0]
        out["N_root"][k] = -(cb * F[0] + sb * F[2])
        moment = -(tau_beam - r * F[1])
        out["V_root"][k], out["M_root"][k] = -F[1], moment
        if spatial:
            out["V3_root"][k] = -(cb * F[2] - sb * F[0])
    if spatial:
        out["M3_root"] = flap_moment(run_kernel.meta, scene, rows, n)
    return out


def flap_moment(meta: dict, scene, rows: np.ndarray, n: int) -> np.ndarray:
    """The flap bending moment at the root, EI33 u3,xx + EI23 u2,xx at x = 0 (the conjugate of the flap curvature
    in the 3-D strain energy, generator/symbolic/blade.py): the elastic route, since the hub does not turn about an
    axis normal to the spin axis, which the reaction would need."""
    from ..model.modal import scene_family

    mu1, mu2, mu3, _ = field_counts(meta["counts"])
    at0, xi0 = np.array([0.0]), np.array([0.0])
    b = scene.beam
    EI = np.array([b.E * b.I])
    if scene.section is not None and scene.section.profile("EI", b.L) is not None:
        EI = np.asarray(scene.section.profile("EI", b.L)(xi0), dtype=float)
    blade = scene.blade
    if blade is None:
        EI33, EI23 = float(EI[0]), 0.0
    else:
        EI33, EI23 = float(blade.weight("EI33", xi0, EI)[0]), float(blade.weight("EI23", xi0, EI)[0])
    phi2, phi3 = scene_family(scene, "phi2"), scene_family(scene, "phi3")
    q2, q3 = rows[:, mu1:mu1 + mu2], rows[:, mu1 + mu2:mu1 + mu2 + mu3]
    u2xx = q2 @ np.array([phi2(i, at0, 2)[0] for i in range(1, mu2 + 1)])
    u3xx = q3 @ np.array([phi3(i, at0, 2)[0] for i in range(1, mu3 + 1)])
    return EI33 * u3xx + EI23 * u2xx


def elastic_root_loads(meta: dict, scene, rows: np.ndarray, nodes: int = 200) -> dict[str, np.ndarray]:
    """The elastic stress resultants at x = 0 of a planar cantilever's run: N = EA eps, M = EI kappa and
    V = -(EI u2,xx),x. The strain and curvature are each method's own: the mixed method's from its strain basis
    (p = K^-1 e, Eqs. 23-26, projected here by Gauss-Legendre quadrature on ``nodes`` points), HDV's stretch
    s,x, the others' u1,x (NNC's eps = u1,x + u2,x^2/2 is u1,x at a clamped root) and u2,xx; the shear from the
    displacement modes' third derivative."""
    from ..model.modal import _gauss, scene_family

    if is_spatial(meta["counts"]) or scene.supports != "cantilever":
        raise InputError("the elastic root loads are a planar cantilever's")
    mu1, mu2, _, _ = field_counts(meta["counts"])
    nu1, nu2 = int(meta["counts"][2]), int(meta["counts"][3])
    b, L = scene.beam, scene.beam.L
    t_nodes, t_weights = _gauss(nodes)
    x = 0.5 * L * (np.asarray(t_nodes, dtype=float) + 1.0)
    w = 0.5 * L * np.asarray(t_weights, dtype=float)

    def prop(weight: str, value: float) -> tuple[np.ndarray, float, float]:
        """(the property at the nodes, at 0, its slope at 0)."""
        profile = scene.section.profile(weight, L) if scene.section is not None else None
        if profile is None:
            return np.full_like(x, value), value, 0.0
        c = profile.coefficients[0]
        return profile(x / L), c[0], (c[1] / L if len(c) > 1 else 0.0)

    EA_x, EA0, _ = prop("EA", b.E * b.A)
    EI_x, EI0, dEI0 = prop("EI", b.E * b.I)
    phi1, phi2 = scene_family(scene, "phi1"), scene_family(scene, "phi2")
    q1, q2 = rows[:, :mu1], rows[:, mu1:mu1 + mu2]
    at0 = np.array([0.0])
    u1x0 = q1 @ np.array([phi1(i, at0, 1)[0] for i in range(1, mu1 + 1)])
    u2xx0 = q2 @ np.array([phi2(i, at0, 2)[0] for i in range(1, mu2 + 1)])
    u2xxx0 = q2 @ np.array([phi2(i, at0, 3)[0] for i in range(1, mu2 + 1)])
    if meta["method"] in ("mixed", "exact") and nu1 and nu2:
        D1 = np.stack([phi1(i, x, 1) for i in range(1, mu1 + 1)], axis=1)  # nodes x modes
        D2 = np.stack([phi2(i, x, 1) for i in range(1, mu2 + 1)], axis=1)
        C2 = np.stack([phi2(i, x, 2) for i in range(1, mu2 + 1)], axis=1)
        eps_geometric = q1 @ D1.T + 0.5 * (q2 @ D2.T) ** 2  # Eq. 17 at the nodes, rows x nodes
        kappa_geometric = q2 @ C2.T  # Eq. 18
        out = []
        for field, count, weight, geometric in (("psi1", nu1, EA_x, eps_geometric), ("psi2", nu2, EI_x, kappa_geometric)):
            psi = scene_family(scene, field)
            P = np.stack([psi(k, x, 0) for k in range(1, count + 1)], axis=1)
            K = P.T @ (P * (w * weight)[:, None])  # the Gram matrix (Eqs. 40-41)
            e = geometric @ (P * (w * weight)[:, None])  # e_k (Eq. 25)
            p = np.linalg.solve(K, e.T).T
            out.append(p @ np.array([psi(k, at0, 0)[0] for k in range(1, count + 1)]))
        eps0, kappa0 = out
    else:
        eps0, kappa0 = u1x0, u2xx0
    return {"N_root": EA0 * eps0, "V_root": -(dEI0 * u2xx0 + EI0 * u2xxx0), "M_root": EI0 * kappa0}
