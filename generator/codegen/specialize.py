"""Specialise a derived system to a scene before code is emitted: skip what the scene doesn't need.

* Inputs the scene does not have vanish with their terms (``Motion.nonzero_inputs``): no base translation
  removes v1, v2 and their rates (a hub radius keeps v2 = omega3 r, a field keeps the rates); a constant spin
  rate removes omega3_dot.
* Numbers the scene fixes (every modal integral, point value and inverse) are folded in as constants.
* Coefficients that vanish exactly are dropped. The rule: a quadrature value is taken as an exact zero only
  when it lies within the rounding bound of its own quadrature sum (64 eps sum |w f|) under both the standard
  and the refined rule. Such a value is indistinguishable from zero at the precision it can be computed to,
  and orthogonality or symmetry zeros (m_ij for i != j, the i +- j +- k +- l != 0 quartic integrals of the
  sine modes, ...) fall inside that bound by many orders of magnitude, while the smallest non-zero
  coefficient of the paper's scenes is far outside it. Point values use the same bound relative to the
  largest value of their family. Inverse Gram matrices and M^-1 are inverted block by block on the cleaned
  matrices, so their structural zeros are exact.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import sympy as sp

from ..symbolic import integrals as ig
from ..symbolic.derive import DerivedSystem
from ..model.modal import INVERSES, ModalEvaluator, stable_inverse
from ..symbolic.spoly import register
from ..symbolic.symbols import omega_dot, v1, v1_dot, v2, v2_dot, v3, v3_dot

EPS_FACTOR = 64


def _block_inverse(K: np.ndarray, label: str) -> np.ndarray:
    """Inverse of a symmetric matrix with exact zeros between its connected blocks."""
    n = len(K)
    seen = [-1] * n
    blocks = []
    for start in range(n):
        if seen[start] >= 0:
            continue
        stack, members = [start], []
        seen[start] = len(blocks)
        while stack:
            i = stack.pop()
            members.append(i)
            for j in np.nonzero(K[i])[0]:
                if seen[j] < 0:
                    seen[j] = len(blocks)
                    stack.append(j)
        blocks.append(sorted(members))
    inv = np.zeros_like(K)
    for b in blocks:
        idx = np.ix_(b, b)
        inv[idx] = 1.0 / K[b[0], b[0]] if len(b) == 1 else stable_inverse(K[idx], label)[0]
    return inv


class _Values:
    """Cleaned numerical values of a system's parameters for one scene."""

    def __init__(self, system: DerivedSystem, scene):
        self.scene = scene
        self.fine = ModalEvaluator(scene, refine=2)
        self.coarse = ModalEvaluator(scene, refine=1)
        self.dropped: list[str] = []
        self.values: dict[str, float] = {}
        params = system.parameters()
        for sym in params:
            if ig.is_coefficient(sym):
                self.values[sym.name] = self._integral(sym)
        points = [s for s in params if ig.point_spec(s) is not None]
        self._points(points)
        self._inverses(system)

    def _integral(self, sym) -> float:
        key = ig.key_of(sym)
        v1_, b1 = self.coarse.integral_with_bound(key)
        v2_, b2 = self.fine.integral_with_bound(key)
        if abs(v1_) <= b1 and abs(v2_) <= b2:
            self.dropped.append(sym.name)
            return 0.0
        return v2_

    def _points(self, points) -> None:
        raw = {}
        for s in points:
            field, deriv, index = ig.point_spec(s)
            raw[s] = (field, deriv, self.coarse.point(field, deriv, index, self.scene.output_x))
        for s, (field, deriv, v) in raw.items():
            scale = max(abs(w) for f, d, w in raw.values() if (f, d) == (field, deriv))
            if abs(v) <= EPS_FACTOR * np.finfo(float).eps * scale:
                self.dropped.append(s.name)
                v = 0.0
            self.values[s.name] = v

    def _inverses(self, system: DerivedSystem) -> None:
        for name, (field, weight, label) in INVERSES.items():
            entries = {s: idx for s, idx in system.derived.items() if idx[0] == name}
            if not entries:
                continue
            size = max(i for _, i, _ in entries.values())
            K = np.zeros((size, size))
            for i in range(size):
                for j in range(size):
                    key = ig.canonical_key(weight, 0, [(field, 0, i + 1), (field, 0, j + 1)])
                    K[i, j] = self._integral(ig.coefficient(key))
            inv = _block_inverse(K, label)
            for s, (_, i, j) in entries.items():
                self.values[s.name] = float(inv[i - 1, j - 1])

    def mass_inverse(self, M: sp.Matrix) -> np.ndarray:
        Mn = np.array([[0.0 if e == 0 else sum(self.values[a.name] for a in sp.Add.make_args(e)) for e in row]
                       for row in M.tolist()])
        return Mn, _block_inverse(Mn, "M")


def specialize(system: DerivedSystem, scene) -> tuple[DerivedSystem, list[str]]:
    """The system with the scene's numbers folded in and the inputs it lacks removed; also what was dropped."""
    vals = _Values(system, scene)
    values = dict(vals.values)
    nonzero = scene.kernel_inputs
    absent = [s for s in (omega_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot) if s.name not in nonzero]
    values.update({register(s): 0.0 for s in absent})
    keep_inputs = [register(s) for s in system.inputs if s not in absent]
    f_poly = [f.bind(values) for f in system.f_poly]
    aux_poly = [(s, a.bind(values)) for s, a in system.aux_poly]
    sym_values = {sp.Symbol(k, real=True): sp.Float(repr(float(v)), 17) if v else sp.S.Zero for k, v in values.items()}
    Mn, Minv = vals.mass_inverse(system.M)
    n = system.n
    M = sp.Matrix(n, n, lambda i, j: sp.Float(repr(float(Mn[i, j])), 17) if Mn[i, j] else sp.S.Zero)
    special = replace(
        system,
        M=M,
        f=[f.to_expr(group_by=keep_inputs) for f in f_poly],
        aux=[(s, a.to_expr(group_by=keep_inputs)) for s, a in aux_poly],
        T=system.T.xreplace(sym_values),
        V=system.V.xreplace(sym_values),
        field_V=system.field_V.xreplace(sym_values),
        T2=system.T2.xreplace(sym_values),
        T0=system.T0.xreplace(sym_values),
        outputs={k: e.xreplace(sym_values) for k, e in system.outputs.items()},
        derived={},
        f_poly=f_poly,
        aux_poly=aux_poly,
        minv_values={(i, j): float(Minv[i, j]) for i in range(n) for j in range(n) if Minv[i, j] != 0},
    )
    return special, sorted(vals.dropped)


def folded_values(system: DerivedSystem, scene) -> tuple[dict[str, float], list[str]]:
    """The numbers that a kernel of ``system`` specialised to ``scene`` folds in, by parameter name (the modal
    integrals, point values and inverse Gram entries that :func:`specialize` binds), and the names it takes as
    exact zeros: what ``inspect`` shows of a scene (codegen/inspection.py)."""
    vals = _Values(system, scene)
    return vals.values, sorted(vals.dropped)
