"""How far a run is from a reference: max |Δu2| and max |Δu1| over the rows both have, as shares of the peak |u2|.

The bar of docs/validation.md: max |u2 - u2_ref| over 0..t_end divided by the reference's peak |u2|; u1 is
reported on the same scale (its own peak is small and dominated by the foreshortening). A run that stopped
early (an integrator failure, or the exact method's slope limit) is compared over the rows it has, and says so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .reference import Reference

#: Two time grids agree when they differ by less than this (s): runs and references both use dt = 0.01 s.
GRID_TOL = 1e-9


@dataclass(frozen=True)
class Deviation:
    """A run against a reference. ``rel_*`` are shares of the reference's peak |u2|; ``spin_up_rel_u2`` is the
    same bar over the spin-up (t <= T_s) alone; ``t_last`` is the last time the run reached."""

    method: str
    counts: tuple
    completed: bool
    t_last: float
    max_du2: float
    max_du1: float
    rel_u2: float
    rel_u1: float
    t_of_max_du2: float
    spin_up_rel_u2: float | None
    peak_u2: float
    message: str = ""
    #: a 3-D run against a 3-D reference: max |Δu3| and that as a share of the reference's peak |u3|
    max_du3: float | None = None
    rel_u3: float | None = None


def deviation(method: str, counts, t, u1, u2, reference: Reference, completed: bool = True,
              spin_up_end: float | None = None, message: str = "", u3=None) -> Deviation:
    """The deviation of the curve (t, u1, u2) from ``reference``, on their common leading rows; with ``u3`` (a 3-D
    run) and a 3-D reference, also max |Δu3| as a share of the reference's peak |u3|."""
    t, u1, u2 = (np.asarray(a, dtype=np.float64) for a in (t, u1, u2))
    k = min(len(t), len(reference.t))
    if k == 0:
        raise ValueError(f"{method}: the run has no rows to compare")
    if np.max(np.abs(t[:k] - reference.t[:k])) > GRID_TOL:
        raise ValueError(f"{method}: the run's output times are not the reference's (dt = 0.01 s from 0)")
    du2 = np.abs(u2[:k] - reference.u2[:k])
    du1 = np.abs(u1[:k] - reference.u1[:k])
    du2 = np.where(np.isfinite(du2), du2, np.inf)
    du1 = np.where(np.isfinite(du1), du1, np.inf)
    peak = reference.peak_u2
    spin = None
    if spin_up_end is not None:
        inside = t[:k] <= spin_up_end + GRID_TOL
        spin = float(np.max(du2[inside]) / peak) if np.any(inside) else None
    at = int(np.argmax(du2))
    finite = u2[:k][np.isfinite(u2[:k])]
    du3 = None
    if u3 is not None and reference.u3 is not None:
        d3 = np.abs(np.asarray(u3, dtype=np.float64)[:k] - reference.u3[:k])
        du3 = float(np.max(np.where(np.isfinite(d3), d3, np.inf)))
    return Deviation(method, tuple(int(c) for c in counts), bool(completed and k == len(reference.t)),
                     float(t[k - 1]), float(du2.max()), float(du1.max()), float(du2.max() / peak),
                     float(du1.max() / peak), float(t[at]), spin,
                     float(np.max(np.abs(finite))) if len(finite) else math.nan, message, du3,
                     None if du3 is None else du3 / reference.peak_u3)
