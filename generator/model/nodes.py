"""The data of a quadrature-form kernel at its nodes: the rule, the section weights and the mode values there.

A quadrature kernel (generator/codegen/quadrature.py) evaluates the fields at the n_g nodes of a Gauss-Legendre
rule on [0, L]. Its data blocks are named by specs (JSON lists, in the kernel's metadata) and computed here for a
scene, numpy only: a kernel specialised to a scene folds them in, a general kernel binds them at run time
(generator/runtime/params.py).

* ``["nodes", "weights"]``                 the rule's weights on [0, L], w_g = L/2 w_g(-1, 1);
* ``["node_weight", W]``                   the section data W(x_g) (EA or EI);
* ``["node_values", field, deriv, count]`` members 1..count of a field's family, differentiated deriv times, at
                                           the nodes, field-major (row i holds member i at every node);
* ``["gram_inverse", basis, count]``       (K^S)^-1 or (K^B)^-1 (Eqs. 40-41) of a strain basis;
* ``["linear_projection", basis, count, W, terms, mu1, mu2]``
                                           E = d e / d q of a strain's linear part s = sum of coefficient x value
                                           over ``terms`` ([value, coefficient] pairs, values a, b, c) projected
                                           on ``count`` members of ``basis`` with weight W, e_k = int W psi_k s dx
                                           (Eqs. 23-24) by the rule: count rows, one column per coordinate of
                                           :func:`coordinate_range`.
"""
from __future__ import annotations

import numpy as np

from ..contract import field_counts
from .modal import gram_key, ModalEvaluator, scene_family, stable_inverse, weight_profile, weight_value

#: What each local value is in modes: (modal field, x-derivative) -- a = phi1 q1 differentiated once, b = phi2 q2
#: once, c = phi2 q2 twice (the pointwise functions of generator/symbolic/pointwise.py take these values)
FIELD_MODES: dict[str, tuple[str, int]] = {"a": ("phi1", 1), "b": ("phi2", 1), "c": ("phi2", 2),
                                           # the 3-D beam's: d = u3,x, e = u3,xx, f = phi, r = phi,x
                                           "d": ("phi3", 1), "e": ("phi3", 2), "f": ("phi4", 0), "r": ("phi4", 1)}
#: The coordinate blocks q1, q2, q3, q4 in q's order, by field
BLOCK_FIELDS: tuple[str, ...] = ("phi1", "phi2", "phi3", "phi4")


def node_positions(scene, rule) -> tuple[np.ndarray, np.ndarray]:
    """(x_g, w_g) of the rule ``(nodes, weights)`` on [-1, 1], scaled to [0, L]."""
    t, w = (np.asarray(v, dtype=float) for v in rule)
    L = scene.beam.L
    return 0.5 * L * (t + 1.0), 0.5 * L * w


def block_values(spec, scene, rule) -> np.ndarray:
    """The values of one data block (flat, row-major) for ``scene``."""
    kind = spec[0]
    x, w = node_positions(scene, rule)
    if kind == "nodes":
        return w
    if kind == "node_weight":
        profile = weight_profile(scene, spec[1])
        return np.full(len(x), weight_value(scene, spec[1])) if profile is None else profile(x / scene.beam.L)
    if kind == "node_values":
        _, field, deriv, count = spec
        fam = scene_family(scene, field)
        return np.stack([fam(i, x, int(deriv)) for i in range(1, int(count) + 1)]).ravel() if count else np.zeros(0)
    if kind == "gram_inverse":
        _, basis, count = spec
        ev = ModalEvaluator(scene)
        K = np.array([[ev.integral(gram_key(basis, i, j)) for j in range(1, count + 1)] for i in range(1, count + 1)])
        label = "K^S (Eq. 40)" if basis == "psi1" else "K^B (Eq. 41)"
        return stable_inverse(K, label)[0].ravel()
    if kind == "linear_projection":
        return _linear_projection(spec, scene, rule).ravel()
    raise ValueError(f"unknown block {spec!r}")


def coordinate_range(values, mu1: int, mu2: int) -> tuple[int, int]:
    """[lo, hi) of the coordinates that a set of local values depends on: a on q1, b and c on q2."""
    lo = 0 if "a" in values else mu1
    hi = mu1 + mu2 if set(values) & {"b", "c"} else mu1
    return lo, hi


def coordinate_blocks(counts) -> list[tuple[str, int, int]]:
    """(field, lo, count) of each coordinate block of q = (q1, q2, q3, q4) for counts (mu1, mu2, nu1, nu2[, mu3,
    mu4, nu3])."""
    out, lo = [], 0
    for fld, size in zip(BLOCK_FIELDS, field_counts(counts), strict=True):
        out.append((fld, lo, size))
        lo += size
    return out


def value_range(values, counts) -> tuple[int, int]:
    """[lo, hi) of the coordinates a set of local values depends on, for any counts (:func:`coordinate_range`
    for the planar ones): from the first block a value is on to the end of the last."""
    if len(counts) != 7:
        return coordinate_range(values, int(counts[0]), int(counts[1]))
    used = [(lo, lo + size) for fld, lo, size in coordinate_blocks(counts)
            if any(FIELD_MODES[v][0] == fld for v in values)]
    return (used[0][0], used[-1][1]) if used else (int(counts[0]), int(counts[0]))


def _linear_projection(spec, scene, rule) -> np.ndarray:
    """E = d e / d q of a strain's linear part (the ``linear_projection`` block above)."""
    _, basis, count, weight, terms, mu1, mu2 = spec
    _, w = node_positions(scene, rule)
    wW = w * block_values(["node_weight", weight], scene, rule)
    psi = block_values(["node_values", basis, 0, count], scene, rule).reshape(count, -1)
    lo, hi = coordinate_range({v for v, _ in terms}, mu1, mu2)
    E = np.zeros((count, hi - lo))
    for value, coefficient in terms:
        fld, deriv = FIELD_MODES[value]
        on_q2 = fld == "phi2"
        members = mu2 if on_q2 else mu1
        D = block_values(["node_values", fld, deriv, members], scene, rule).reshape(members, -1)
        start = (mu1 if on_q2 else 0) - lo
        E[:, start:start + members] += float(coefficient) * ((psi * wW) @ D.T)
    return E
