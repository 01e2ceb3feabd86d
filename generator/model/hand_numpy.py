"""The hand-derived equations of motion in vectorised NumPy: what a researcher writes by hand.

The paper's Eqs. 27-28 (corrected as docs/errata.md lists) and the other methods' forms, written from the
printed equations, independently of the symbolic derivation, for cross-checks and as the benchmarks' baseline.
generator/symbolic/hand.py is the same equations in SymPy. It gives ``M qdd = f``; the inputs are
(omega3, omega3_dot, v1, v2, v1_dot, v2_dot).
"""
from __future__ import annotations

import numpy as np

from .modal import ModalEvaluator, factor_sort_key, gram_key, stable_inverse


class HandModel:
    """Vectorised NumPy right-hand side of the hand form for one scene (the baseline a researcher writes)."""

    def __init__(self, scene, method: str, counts):
        self.method = method
        self.mu1, self.mu2, self.nu1, self.nu2 = counts
        ev = ModalEvaluator(scene)
        mu1, mu2, nu1, nu2 = counts

        def tensor(weight, xpow, fields, shape):
            out = np.zeros(shape)
            for idx in np.ndindex(*shape):
                factors = tuple((f, d, i + 1) for (f, d), i in zip(fields, idx, strict=True))
                out[idx] = ev.integral((weight, xpow, tuple(sorted(factors, key=factor_sort_key))))
            return out

        self.R1 = tensor("rho", 0, [("phi1", 0)], (mu1,))
        self.R2 = tensor("rho", 0, [("phi2", 0)], (mu2,))
        self.S1 = tensor("rho", 1, [("phi1", 0)], (mu1,))
        self.S2 = tensor("rho", 1, [("phi2", 0)], (mu2,))
        self.m11 = tensor("rho", 0, [("phi1", 0), ("phi1", 0)], (mu1, mu1))
        self.m12 = tensor("rho", 0, [("phi1", 0), ("phi2", 0)], (mu1, mu2))
        self.m22 = tensor("rho", 0, [("phi2", 0), ("phi2", 0)], (mu2, mu2))
        self.K22 = tensor("EI", 0, [("phi2", 2), ("phi2", 2)], (mu2, mu2))
        self.K11 = tensor("EA", 0, [("phi1", 1), ("phi1", 1)], (mu1, mu1))
        if method == "mixed":
            self.A11 = tensor("EA", 0, [("psi1", 0), ("phi1", 1)], (nu1, mu1))
            self.A22 = tensor("EI", 0, [("psi2", 0), ("phi2", 2)], (nu2, mu2))
            self.A122 = tensor("EA", 0, [("psi1", 0), ("phi2", 1), ("phi2", 1)], (nu1, mu2, mu2))
            KS = np.array([[ev.integral(gram_key("psi1", i, j)) for j in range(1, nu1 + 1)] for i in range(1, nu1 + 1)])
            KB = np.array([[ev.integral(gram_key("psi2", i, j)) for j in range(1, nu2 + 1)] for i in range(1, nu2 + 1)])
            self.GS = stable_inverse(KS, "K^S (Eq. 40)")[0]
            GB = stable_inverse(KB, "K^B (Eq. 41)")[0]
            self.C11 = self.GS @ self.A11  # Eq. 36
            self.bending = self.A22.T @ GB @ self.A22  # sum_k b_k C22_ki with C22 = (K^B)^-1 A22 (Eq. 39)
        if method == "nnc":
            self.D122 = tensor("EA", 0, [("phi1", 1), ("phi2", 1), ("phi2", 1)], (mu1, mu2, mu2))
            self.D2222 = tensor("EA", 0, [("phi2", 1)] * 4, (mu2,) * 4)
        if method == "hdv":
            self.KG = np.array([[ev.integral(("rho", 1, (("H2", 0, (min(i, j), max(i, j))),))) for j in range(1, mu2 + 1)] for i in range(1, mu2 + 1)])
            self.KH = np.array([[ev.integral(("rho", 0, (("H2", 0, (min(i, j), max(i, j))),))) for j in range(1, mu2 + 1)] for i in range(1, mu2 + 1)])
        # A tip body's rotary inertia (generator/symbolic/derive.py, kinetic_energy): T gains
        # omega3 Jt2 . qd2 + 1/2 qd2 . Jt22 qd2.
        self.rotary = scene.rotary_inertia
        self.Jt2 = tensor("J", 0, [("phi2", 1)], (mu2,)) if self.rotary else None
        n = mu1 + mu2
        M = np.zeros((n, n))
        M[:mu1, :mu1], M[mu1:, mu1:] = self.m11, self.m22
        if self.rotary:
            M[mu1:, mu1:] += tensor("J", 0, [("phi2", 1), ("phi2", 1)], (mu2, mu2))
        self.Minv = np.linalg.inv(M)

    def forcing(self, y: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f of M qdd = f (Eqs. 27-28 corrected, or the other methods)."""
        mu1, mu2 = self.mu1, self.mu2
        n = mu1 + mu2
        q1, q2, qd1, qd2 = y[:mu1], y[mu1:n], y[n : n + mu1], y[n + mu1 :]
        w, wd, v1, v2, v1d, v2d = u
        f1 = -(v1d - w * v2) * self.R1 + w * w * self.S1 + wd * (self.m12 @ q2) + 2 * w * (self.m12 @ qd2) + w * w * (self.m11 @ q1)
        f2 = -(v2d + w * v1) * self.R2 - wd * self.S2 - wd * (self.m12.T @ q1) - 2 * w * (self.m12.T @ qd1) + w * w * (self.m22 @ q2)
        if self.rotary:
            f2 = f2 - wd * self.Jt2
        if self.method == "mixed":
            e = self.A11 @ q1 + 0.5 * np.einsum("kjl,j,l->k", self.A122, q2, q2)
            C12 = self.GS @ np.einsum("jli,l->ji", self.A122, q2)
            f1 = f1 - e @ self.C11
            f2 = f2 - self.bending @ q2 - e @ C12
        elif self.method == "nnc":
            f1 = f1 - self.K11 @ q1 - 0.5 * np.einsum("ijk,j,k->i", self.D122, q2, q2)
            f2 = f2 - self.K22 @ q2 - np.einsum("jik,j,k->i", self.D122, q1, q2) - 0.5 * np.einsum("ijkl,j,k,l->i", self.D2222, q2, q2, q2)
        else:
            f1 = f1 - self.K11 @ q1
            f2 = f2 - self.K22 @ q2
            if self.method == "hdv":
                f2 = f2 - w * w * (self.KG @ q2) - w * v2 * (self.KH @ q2) + v1d * (self.KH @ q2)
        return np.concatenate([f1, f2])

    def rhs(self, y: np.ndarray, u: np.ndarray) -> np.ndarray:
        n = self.mu1 + self.mu2
        return np.concatenate([y[n:], self.Minv @ self.forcing(y, u)])
