"""Walk a tables-form kernel (``tables``) with numpy: one vectorised pass per dependency level.

This is the numpy backend of the tables form. It needs numpy only, so a ready kernel loads fast.
"""
from __future__ import annotations

import numpy as np


class _Table:
    def __init__(self, spec: dict, general: bool):
        self.degree = int(spec["degree"])
        self.slots = np.asarray(spec["slots"], dtype=np.intp)
        self.start = np.asarray(spec["start"], dtype=np.intp)
        self.coef = np.asarray(spec["coef"], dtype=float)
        terms = len(self.coef)
        self.var = np.asarray(spec["var"], dtype=np.intp).reshape(terms, self.degree)
        self.row = np.repeat(np.arange(len(self.slots)), np.diff(self.start))
        param = np.asarray(spec["param"], dtype=np.intp) if general else np.zeros(0, dtype=np.intp)
        self.unit = param < 0
        self.param = np.where(self.unit, 0, param)
        self.params_needed = int(self.param.max()) + 1 if len(self.param) else 0  # checked once per call, not per term
        self.general = general

    def coefficients(self, par: np.ndarray, lo: int = 0, hi: int | None = None) -> np.ndarray:
        coef = self.coef[lo:hi]
        if not self.general:
            return coef
        if len(par) < self.params_needed:
            raise ValueError(f"parameter array too short: {len(par)} values, the kernel reads {self.params_needed}")
        return coef * np.where(self.unit[lo:hi], 1.0, par[self.param[lo:hi]])

    def evaluate(self, x: np.ndarray, par: np.ndarray, r0: int = 0, r1: int | None = None) -> None:
        r1 = len(self.slots) if r1 is None else r1
        t0, t1 = self.start[r0], self.start[r1]
        vals = self.coefficients(par, t0, t1) * np.prod(x[self.var[t0:t1]], axis=1)
        x[self.slots[r0:r1]] = np.bincount(self.row[t0:t1] - r0, weights=vals, minlength=r1 - r0)


class TablesKernel:
    """rhs, jac, out, energy of one tables-form kernel, with the contract of docs/architecture.md."""

    def __init__(self, spec: dict):
        self.general = bool(spec["general"])
        self.n = int(spec["n"])
        self.nx = int(spec["nx"])
        self.one = int(spec["one"])
        self.aux_rows = int(spec["aux_rows"])
        self.levels = list(spec["levels"])
        self.dyn = _Table(spec["dyn"], self.general)
        self.out_table = _Table(spec["out"], self.general)
        self.energy_table = _Table(spec["energy"], self.general)
        self.out_needs_aux = bool(spec["out_needs_aux"])
        self.energy_needs_aux = bool(spec["energy_needs_aux"])
        self.f_slot = np.asarray(spec["f_slot"], dtype=np.intp)
        start = np.asarray(spec["minv_start"], dtype=np.intp)
        self.minv_row = np.repeat(np.arange(self.n), np.diff(start))
        self.minv_col = np.asarray(spec["minv_col"], dtype=np.intp)
        self.minv_param = np.asarray(spec["minv_param"], dtype=np.intp)
        self.minv_value = np.asarray(spec["minv_value"], dtype=float)
        self.target = np.asarray(spec["target"], dtype=np.intp)
        self.partials_size = int(spec["partials_size"])
        rows = len(self.dyn.slots)
        pair_row = np.asarray(spec["pair_row"], dtype=np.intp)
        pair_aux = np.asarray(spec["pair_aux"], dtype=np.intp)
        pair_slot = np.asarray(spec["pair_slot"], dtype=np.intp)
        # Chain-rule pairs grouped by the level of their row: a level's rows use only lower levels.
        level_of_row = np.searchsorted(np.asarray(self.levels), np.arange(rows), side="right") - 1
        self.pairs = []
        for lv in range(len(self.levels) - 1):
            sel = level_of_row[pair_row] == lv if len(pair_row) else np.zeros(0, dtype=bool)
            if np.any(sel):
                self.pairs.append((pair_row[sel], pair_aux[sel], pair_slot[sel]))

    # ------------------------------------------------------------------------------------------------
    def _workspace(self, y, u) -> np.ndarray:
        ny = 2 * self.n
        x = np.empty(self.nx)
        x[:ny] = y
        x[ny:self.one] = u  # the kernel's inputs sit between y and the constant 1
        x[self.one] = 1.0
        return x

    def _minv(self, par) -> np.ndarray:
        m = np.zeros((self.n, self.n))
        values = np.asarray(par)[self.minv_param] if self.general else self.minv_value
        m[self.minv_row, self.minv_col] = values
        return m

    def _aux(self, x, par) -> None:
        for lo, hi in zip(self.levels[:-1], self.levels[1:], strict=True):
            if lo >= self.aux_rows:
                break
            self.dyn.evaluate(x, par, lo, hi)

    def rhs(self, y, u, par, out=None):
        par = np.asarray(par, dtype=float)
        x = self._workspace(y, u)
        for lo, hi in zip(self.levels[:-1], self.levels[1:], strict=True):
            self.dyn.evaluate(x, par, lo, hi)
        n = self.n
        out = np.empty(2 * n) if out is None else out
        out[:n] = np.asarray(y)[n:]
        out[n:] = self._minv(par) @ x[self.f_slot]
        return out

    def jac(self, y, u, par, out=None):
        par = np.asarray(par, dtype=float)
        n, ny = self.n, 2 * self.n
        x = self._workspace(y, u)
        self._aux(x, par)
        d = self.dyn
        X = x[d.var]
        c = d.coefficients(par)
        partials = np.empty_like(X)
        for a in range(d.degree):
            others = np.delete(X, a, axis=1)
            partials[:, a] = c * np.prod(others, axis=1)
        g = np.bincount(self.target, weights=partials.ravel(), minlength=self.partials_size)
        rows = len(d.slots)
        grad = g[:rows * ny].reshape(rows, ny).copy()
        for pair_row, pair_aux, pair_slot in self.pairs:
            np.add.at(grad, pair_row, g[pair_slot][:, None] * grad[pair_aux])
        out = np.zeros((ny, ny)) if out is None else out.reshape(ny, ny)
        out[:] = 0.0
        out[np.arange(n), n + np.arange(n)] = 1.0
        out[n:] = self._minv(par) @ grad[self.aux_rows:]
        return out.reshape(-1)

    def _small(self, table: _Table, needs_aux: bool, y, u, par, out):
        par = np.asarray(par, dtype=float)
        x = self._workspace(y, u)
        if needs_aux:
            self._aux(x, par)
        table.evaluate(x, par)
        out = np.empty(len(table.slots)) if out is None else out
        out[:] = x[table.slots]
        return out

    def out(self, y, u, par, out=None):
        return self._small(self.out_table, self.out_needs_aux, y, u, par, out)

    def energy(self, y, u, par, out=None):
        return self._small(self.energy_table, self.energy_needs_aux, y, u, par, out)
