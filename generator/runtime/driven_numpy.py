"""A driven hub's kernel in numpy: beamgen_driven.h's assembly over the base kernel's numpy functions.

A numpy driven kernel (templates/numpy/driven.py.j2) holds the hub row's terms and calls :func:`assemble`, which
loads its base kernel's numpy source (found as every kernel's is: generated/ or the source cache) and returns the
four kernel functions over the driven state (q, theta, qdot, omega). The operations are those of the C header, so
the two backends agree to rounding (tests/runtime/test_driven.py).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..contract import DRIVE_SCALARS, output_names
from ..errors import InputError

_S = {name: k for k, name in enumerate(DRIVE_SCALARS)}


def _base_kernel(meta: dict):
    from . import cache
    from .kernel import load

    base = meta["driven"]["base"]
    found = cache.find_sources(base["kernel"])
    if found is None or found[0].get("sha256") != base.get("sha256"):
        raise InputError(f"kernel {meta['kernel']}: its base kernel {base['kernel']} is not in generated/ or the "
                         "source cache; run it once on the C backend, or build it with the pipeline")
    return load(found[0], found[1], "numpy")


def assemble(meta: dict, hub_rhs: Callable, hub_jac: Callable):
    """(rhs, jac, out, energy) of the driven kernel ``meta`` with the hub terms' numpy functions."""
    base = _base_kernel(meta)
    n = int(meta["n"]) - 1
    off = meta["driven"]["offsets"]
    nb = len(output_names(meta["driven"]["base"]))
    base_par = off["hub"]
    n_base_u = base.sizes.inputs

    def point(y, ud, par):
        yb = np.concatenate([y[:n], y[n + 1:2 * n + 1]])
        theta, omega, r = y[n], y[2 * n + 1], par[off["drive"] + _S["hub_radius"]]
        w1 = w2 = a1 = a2 = 0.0
        if ud[2] != 0.0 or ud[3] != 0.0 or ud[4] != 0.0 or ud[5] != 0.0:
            c, s = np.cos(theta), np.sin(theta)
            w1, w2 = c * ud[2] + s * ud[3], c * ud[3] - s * ud[2]
            a1, a2 = c * ud[4] + s * ud[5], c * ud[5] - s * ud[4]
        u = np.array([omega, 0.0, w1, w2 + r * omega, a1 + omega * w2, a2 - omega * w1, ud[6], ud[7]])
        d = np.array([omega, w1, w2, ud[6], a1, a2, ud[7], r])
        return yb, u, d

    def torque(y, ud, S):
        if S[_S["controller"]] == 0.0:
            return ud[1], 0.0, 0.0
        kp, kd, limit = S[_S["kp"]], S[_S["kd"]], S[_S["max_torque"]]
        tau = kp * (ud[0] - y[n]) + kd * (ud[1] - y[2 * n + 1])
        if limit > 0.0 and abs(tau) > limit:
            return float(np.copysign(limit, tau)), 0.0, 0.0
        return tau, -kp, -kd

    def evaluate(y, ud, par):
        S = par[off["drive"]:]
        yb, u, d = point(y, ud, par)
        bpar = np.ascontiguousarray(par[:base_par])
        f = base.rhs(yb, u[:n_base_u], bpar)
        H = hub_rhs(yb, d, par[off["hub"]:off["minv"]])
        Minv = par[off["minv"]:off["drive"]].reshape(n, n)
        h, a = H[2:], f[n:]
        b = -(Minv @ h)
        D = S[_S["hub_inertia"]] + H[0] + h @ b
        tau, dtheta, domega = torque(y, ud, S)
        wd = (tau - S[_S["damping"]] * y[2 * n + 1] - H[1] - h @ a) / D
        return yb, u, d, bpar, f, H, Minv, b, D, wd, dtheta, domega

    def rhs(y, ud, par, out=None):
        _, _, _, _, f, _, _, b, _, wd, _, _ = evaluate(y, ud, par)
        res = np.concatenate([y[n + 1:], f[n:] + b * wd, [wd]])
        if out is not None:
            out[:] = res
            return out
        return res

    def jac(y, ud, par, out=None):
        yb, u, d, bpar, f, H, Minv, b, D, wd, dtau_dtheta, dtau_domega = evaluate(y, ud, par)
        W = 2 * n + 2
        S = par[off["drive"]:]
        jb = base.jac(yb, u[:n_base_u], bpar).reshape(2 * n, 2 * n)
        hj = hub_jac(yb, d, par[off["hub"]:off["minv"]])
        g_omega, g_theta, dJ = hj[:n], hj[n:2 * n], hj[2 * n:3 * n]
        dr_q, dr_qd, dr_omega, dr_theta = hj[3 * n:4 * n], hj[4 * n:5 * n], hj[5 * n], hj[5 * n + 1]
        dh = hj[5 * n + 2:].reshape(n, n)
        h, a = H[2:], f[n:]
        da = np.zeros((n, W))
        da[:, :n], da[:, n + 1:2 * n + 1] = jb[n:, :n], jb[n:, n:]
        da[:, n], da[:, W - 1] = Minv @ g_theta, Minv @ g_omega
        db = -(Minv @ dh)
        dN = -(h @ da)
        dN[:n] -= dr_q + a @ dh
        dN[n + 1:2 * n + 1] -= dr_qd
        dN[n] += dtau_dtheta - dr_theta
        dN[W - 1] += dtau_domega - S[_S["damping"]] - dr_omega
        dD = np.zeros(W)
        dD[:n] = dJ + 2.0 * (b @ dh)
        dwd = (dN - wd * dD) / D
        J = np.zeros((W, W))
        J[np.arange(n + 1), n + 1 + np.arange(n + 1)] = 1.0
        J[n + 1:2 * n + 1] = da + np.outer(b, dwd)
        J[n + 1:2 * n + 1, :n] += wd * db
        J[W - 1] = dwd
        if out is not None:
            out[:] = J.ravel()
            return out
        return J.ravel()

    def out(y, ud, par, out=None):
        yb, u, _ = point(y, ud, par)
        res = np.concatenate([base.out(yb, u[:n_base_u], np.ascontiguousarray(par[:base_par])), [y[n], y[2 * n + 1]]])
        if out is not None:
            out[:] = res[:nb + 2]
            return out
        return res

    def energy(y, ud, par, out=None):
        yb, u, _ = point(y, ud, par)
        e = np.array(base.energy(yb, u[:n_base_u], np.ascontiguousarray(par[:base_par])), dtype=float)
        e[0] += 0.5 * par[off["drive"] + _S["hub_inertia"]] * y[2 * n + 1] ** 2
        e[2] = e[0] + e[1]
        if out is not None:
            out[:] = e
            return out
        return e

    return rhs, jac, out, energy


def extras(meta: dict, hub_rhs: Callable, hub_jac: Callable, hub_force: Callable, hub_lin: Callable):
    """(hub_terms, hub_partials, root_force, linear_terms) as the C kernel's functions of those names:
    f(y, d, par) -> array."""
    off = meta["driven"]["offsets"]

    def hub_terms(y, d, par):
        return hub_rhs(y, d, par[off["hub"]:off["minv"]])

    def root_force(y, d, par):
        return hub_force(y, d, par[off["hub"]:off["minv"]])

    def linear_terms(y, d, par):
        return hub_lin(y, d, par[off["hub"]:off["minv"]])

    def hub_partials(y, d, par):
        return hub_jac(y, d, par[off["hub"]:off["minv"]])

    return hub_terms, hub_partials, root_force, linear_terms
