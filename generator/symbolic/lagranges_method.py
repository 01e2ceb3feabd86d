"""The independent route of ``check`` and ``check_pointwise``: ``sympy.physics.mechanics.LagrangesMethod`` on a
Lagrangian written in the derivation's plain symbols, its mass matrix and forcing brought back to them."""
from __future__ import annotations

import sympy as sp

from .symbols import omega, omega_dot, v1, v1_dot, v2, v2_dot, v3, v3_dot


def lagranges_method(coords, lagrangian) -> tuple[sp.Matrix, sp.Matrix]:
    """(mass matrix, forcing) of Lagrange's equations of ``lagrangian`` (T - V in the coordinates ``coords.q``, their
    rates ``coords.qd`` and the prescribed inputs omega3, v1, v2 of Eq. 2), as LagrangesMethod forms them with the
    coordinates and the inputs as functions of time, written back in the plain symbols (the inputs' rates as
    omega3_dot, v1_dot, v2_dot)."""
    from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols

    t = dynamicsymbols._t
    qs = [dynamicsymbols(s.name) for s in coords.q]
    w, a1, a2, a3 = (sp.Function(n)(t) for n in ("w", "a1", "a2", "a3"))
    to_dyn = {s: q for s, q in zip(coords.q, qs, strict=True)}
    to_dyn.update({s: q.diff(t) for s, q in zip(coords.qd, qs, strict=True)})
    to_dyn.update({omega: w, v1: a1, v2: a2, v3: a3})
    lm = LagrangesMethod(lagrangian.xreplace(to_dyn), qs)
    lm.form_lagranges_equations()
    back = {w.diff(t): omega_dot, a1.diff(t): v1_dot, a2.diff(t): v2_dot, a3.diff(t): v3_dot}
    back.update({q.diff(t): s for s, q in zip(coords.qd, qs, strict=True)})
    back.update({q: s for s, q in zip(coords.q, qs, strict=True)})
    back.update({w: omega, a1: v1, a2: v2, a3: v3})

    def plain(e):
        return e.subs(back)  # derivatives first (they contain the functions), then the functions

    return lm.mass_matrix.applyfunc(plain), lm.forcing.applyfunc(plain)
