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
        # the local values (name, first coordinate, count) in the pointwise functions' order: planar a, b, c;
        # a 3-D kernel's spec lists its seven
        planar = [["a", 0, self.mu1], ["b", self.mu1, self.mu2], ["c", self.mu1, self.mu2]]
        self.values = [(v, int(lo), int(size)) for v, lo, size in spec.get("values", planar)]
        self.weights = spec.get("weights", ["EA", "EI"])
        self.pairs = [a + b for i, (a, _, _) in enumerate(self.values) for b, _, _ in self.values[i:]] \
            if "values" in spec else list(PAIRS)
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

    def _fields(self, y, d) -> dict:
        """Each local value at the nodes (zero where the kernel does not use it): tables are field-major,
        (members, nodes)."""
        y = np.asarray(y)
        zero = np.zeros(self.ng)
        return {v: y[lo:lo + size] @ d[f"D_{v}"] if v in self.uses else zero for v, lo, size in self.values}

    def _point(self, key: str, X: dict, d) -> dict:
        W = [d.get(f"W_{w}", np.zeros(self.ng)) for w in self.weights]
        values = self.point[key](*(X[v] for v, _, _ in self.values), *W)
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

    def _forces(self, sigma: dict, d) -> np.ndarray:
        w = d["w"]
        Q = np.zeros(self.n)
        for v, lo, size in self.values:
            if v in self.uses:
                Q[lo:lo + size] += d[f"D_{v}"] @ (w * sigma[v])
        return Q

    def rhs(self, y, u, par, out=None):
        d = self._data(par)
        f = self.fkin(y, u, self._par(par))
        X = self._fields(y, d)
        pt = self._point("rhs", X, d)
        zero = np.zeros(self.ng)
        sigma = {v: pt.get(f"d{v}", zero).copy() for v, _, _ in self.values}
        linear = []
        for p in self.projected:
            j = p["j"]
            _, pj, N = self._project(p, pt, d, y)
            for v, S in sigma.items():
                if f"g{v}{j}" in pt:
                    S += N * pt[f"g{v}{j}"]
            if "lo" in p:
                linear.append((p, pj))
        f = f - self._forces(sigma, d)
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
        X = self._fields(y, d)
        pt = self._point("jac", X, d)
        zero = np.zeros(self.ng)
        Cm = {pair: pt.get(f"d{pair}", zero).copy() for pair in self.pairs}
        rows = {v: (slice(lo, lo + size), d.get(f"D_{v}")) for v, lo, size in self.values}
        w = d["w"]
        for p in self.projected:
            j = p["j"]
            _, _, N = self._project(p, pt, d, y)
            for pair in self.pairs:
                if f"h{pair}{j}" in pt:
                    Cm[pair] += N * pt[f"h{pair}{j}"]
            # B_j = d e_j / dq, and K += B_j^T G_j B_j
            Bj = np.zeros((p["nu"], n))
            if p.get("nodal", True):
                sw = d[f"Psi{j}"] * (w * d[f"W_{p['weight']}"])  # (nu, ng)
                for v, _, _ in self.values:
                    if f"g{v}{j}" in pt and v in self.uses:
                        cols, D = rows[v]
                        Bj[:, cols] += sw @ (D * pt[f"g{v}{j}"]).T
            if "lo" in p:
                Bj[:, p["lo"]:p["hi"]] += d[f"E{j}"]
            F[:, :n] -= Bj.T @ (d[f"G{j}"] @ Bj)
        for pair in self.pairs:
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
        X = self._fields(y, d)
        pt = self._point("energy", X, d)
        V = float(np.sum(d["w"] * pt["dv"])) if "dv" in pt else 0.0
        if len(t) > 2:  # a 3-D kernel's field potential
            V += float(t[2])
        for p in self.projected:
            e, pj, _ = self._project(p, pt, d, y)
            V += 0.5 * float(e @ pj)
        out = np.empty(3) if out is None else out
        out[:] = (t[0], V, t[1] + V)
        return out
