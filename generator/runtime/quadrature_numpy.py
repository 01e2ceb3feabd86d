"""Walk a quadrature-form kernel (generator/codegen/quadrature.py) with numpy, vectorised over the nodes.

This is the numpy backend of the quadrature form: the same contractions as templates/c/kernel/quadrature.c.j2,
with the kernel's own kinetic and pointwise functions (sympy.lambdify output in the kernel's module). numpy only.
"""
from __future__ import annotations

import numpy as np

PAIRS = ("aa", "ab", "ac", "bb", "bc", "cc")


class QuadratureKernel:
    """rhs, jac, out, energy of one quadrature-form kernel, with the contract of docs/architecture.md."""

    def __init__(self, spec: dict, fkin, dfkin, u12, tparts, point: dict):
        self.n, self.mu1, self.mu2, self.ng = (int(spec[k]) for k in ("n", "mu1", "mu2", "nodes"))
        self.uses = set(spec["uses"])
        self.blocks = spec["blocks"]
        self.fixed = {b["name"]: np.asarray(b["values"], dtype=float).reshape(b["shape"])
                      for b in self.blocks if b["values"] is not None}
        self.projected = spec["projected"]
        self.outputs = spec["outputs"]
        self.fkin, self.dfkin, self.u12, self.tparts = fkin, dfkin, u12, tparts
        self.point = point
        first = min((b["offset"] for b in self.blocks if b["offset"] is not None), default=None)
        self.n_scalars = first

    def _data(self, par) -> dict:
        if self.fixed:
            return self.fixed
        par = np.asarray(par, dtype=float)
        need = max(b["offset"] + int(np.prod(b["shape"])) for b in self.blocks)
        if len(par) < need:
            raise ValueError(f"parameter array too short: {len(par)} values, the kernel reads {need}")
        return {b["name"]: par[b["offset"]:b["offset"] + int(np.prod(b["shape"]))].reshape(b["shape"])
                for b in self.blocks}

    def _fields(self, y, d):
        q1, q2 = np.asarray(y[:self.mu1]), np.asarray(y[self.mu1:self.n])
        zero = np.zeros(self.ng)
        A = q1 @ d["D_a"] if "a" in self.uses else zero  # tables are field-major: (members, nodes)
        B = q2 @ d["D_b"] if "b" in self.uses else zero
        C = q2 @ d["D_c"] if "c" in self.uses else zero
        return A, B, C

    def _point(self, key: str, A, B, C, d) -> dict:
        W = {w: d.get(f"W_{w}", np.zeros(self.ng)) for w in ("EA", "EI")}
        values = self.point[key](A, B, C, W["EA"], W["EI"])
        return {name: np.broadcast_to(np.asarray(v, dtype=float), (self.ng,))
                for name, v in zip(self.outputs[key], values, strict=True)}

    def _project(self, p: dict, pt: dict, d, y):
        """e_j, p_j and the stress N_j at the nodes (None for an all-linear strain) of projected strain p: its
        nodal part from the pointwise values pt, its linear part (lo, hi) as E_j q."""
        j = p["j"]
        G = d[f"G{j}"]
        if p.get("nodal", True):
            w, W, Psi = d["w"], d[f"W_{p['weight']}"], d[f"Psi{j}"]
            e = Psi @ (w * W * pt[f"s{j}"])
        else:
            e = np.zeros(G.shape[0])
        if "lo" in p:
            e = e + d[f"E{j}"] @ np.asarray(y[p["lo"]:p["hi"]])
        pj = G @ e
        return e, pj, (W * (pj @ Psi) if p.get("nodal", True) else None)

    def _par(self, par):
        return np.asarray(par, dtype=float)[:self.n_scalars] if self.n_scalars is not None else par

    def _forces(self, SA, SB, SC, d) -> np.ndarray:
        w = d["w"]
        Q = np.zeros(self.n)
        if "a" in self.uses:
            Q[:self.mu1] += d["D_a"] @ (w * SA)
        if "b" in self.uses:
            Q[self.mu1:] += d["D_b"] @ (w * SB)
        if "c" in self.uses:
            Q[self.mu1:] += d["D_c"] @ (w * SC)
        return Q

    def rhs(self, y, u, par, out=None):
        d = self._data(par)
        f = self.fkin(y, u, self._par(par))
        A, B, C = self._fields(y, d)
        pt = self._point("rhs", A, B, C, d)
        zero = np.zeros(self.ng)
        SA, SB, SC = (pt.get(f"d{v}", zero).copy() for v in "abc")
        linear = []
        for p in self.projected:
            j = p["j"]
            _, pj, N = self._project(p, pt, d, y)
            for v, S in zip("abc", (SA, SB, SC), strict=True):
                if f"g{v}{j}" in pt:
                    S += N * pt[f"g{v}{j}"]
            if "lo" in p:
                linear.append((p, pj))
        f = f - self._forces(SA, SB, SC, d)
        for p, pj in linear:  # the linear parts' forces E_j^T p_j
            f[p["lo"]:p["hi"]] -= d[f"E{p['j']}"].T @ pj
        n = self.n
        out = np.empty(2 * n) if out is None else out
        out[:n] = np.asarray(y)[n:]
        out[n:] = d["Minv"] @ f
        return out

    def jac(self, y, u, par, out=None):
        n = self.n
        d = self._data(par)
        F = self.dfkin(y, u, self._par(par)).reshape(n, 2 * n).copy()
        A, B, C = self._fields(y, d)
        pt = self._point("jac", A, B, C, d)
        zero = np.zeros(self.ng)
        Cm = {pair: pt.get(f"d{pair}", zero).copy() for pair in PAIRS}
        rows = {"a": (slice(0, self.mu1), d.get("D_a")), "b": (slice(self.mu1, n), d.get("D_b")),
                "c": (slice(self.mu1, n), d.get("D_c"))}
        w = d["w"]
        for p in self.projected:
            j = p["j"]
            _, _, N = self._project(p, pt, d, y)
            for pair in PAIRS:
                if f"h{pair}{j}" in pt:
                    Cm[pair] += N * pt[f"h{pair}{j}"]
            # B_j = d e_j / dq, and K += B_j^T G_j B_j
            Bj = np.zeros((p["nu"], n))
            if p.get("nodal", True):
                sw = d[f"Psi{j}"] * (w * d[f"W_{p['weight']}"])  # (nu, ng)
                for v in "abc":
                    if f"g{v}{j}" in pt:
                        cols, D = rows[v]
                        Bj[:, cols] += sw @ (D * pt[f"g{v}{j}"]).T
            if "lo" in p:
                Bj[:, p["lo"]:p["hi"]] += d[f"E{j}"]
            F[:, :n] -= Bj.T @ (d[f"G{j}"] @ Bj)
        for pair in PAIRS:
            v1, v2 = pair
            if v1 not in self.uses or v2 not in self.uses or not np.any(Cm[pair]):
                continue
            (r1, D1), (r2, D2) = rows[v1], rows[v2]
            block = (D1 * (w * Cm[pair])) @ D2.T
            F[r1, r2] -= block
            if v1 != v2:
                F[r2, r1] -= block.T
        out = np.zeros((2 * n, 2 * n)) if out is None else out.reshape(2 * n, 2 * n)
        out[:] = 0.0
        out[np.arange(n), n + np.arange(n)] = 1.0
        out[n:] = d["Minv"] @ F
        return out.reshape(-1)

    def out(self, y, u, par, out=None):
        return self.u12(y, u, self._par(par), out)

    def energy(self, y, u, par, out=None):
        d = self._data(par)
        t = self.tparts(y, u, self._par(par))
        A, B, C = self._fields(y, d)
        pt = self._point("energy", A, B, C, d)
        V = float(np.sum(d["w"] * pt["dv"])) if "dv" in pt else 0.0
        for p in self.projected:
            e, pj, _ = self._project(p, pt, d, y)
            V += 0.5 * float(e @ pj)
        out = np.empty(3) if out is None else out
        out[:] = (t[0], V, t[1] + V)
        return out
