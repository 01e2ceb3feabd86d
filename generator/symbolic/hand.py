"""The hand-derived equations of motion: the paper's Eqs. 27-28 (corrected) and the other methods' forms.

Written directly from the printed equations, independently of ``derive`` (never generated from it), with
the misprints corrected as listed in docs/errata.md. This is the SymPy form, in the same coefficient symbols,
for ``check`` (exact comparison); generator/model/hand_numpy.py is the same equations in vectorised NumPy.

It gives ``M qdd = f``. Inputs are (omega3, omega3_dot, v1, v2, v1_dot, v2_dot).
"""
from __future__ import annotations



#: Misprints that ``hand_equations(..., printed=...)`` can put back, to show that the check detects each one
#: (docs/errata.md). Each name is the equation and what the print has.
MISPRINTS = (
    "eq27-omega",  # Eq. 27: -omega3 sum m12 q2 where the derivation gives -omega3_dot sum m12 q2
    "eq28-signs",  # Eq. 28: -omega3_dot S2 and -omega3_dot sum m21 q1, where the derivation gives +
    "eq28-limits",  # Eq. 28: sum_{j<=mu1} m22 q2j where the sum runs to mu2
    "eq28-A122",  # Eq. 28: A_jkm^122 in the strain projection, where the index order is A_kjm
    "eq19-limits",  # Eqs. 19-20, 27-28: k-sums to mu1 (and "mu3"), where they run to nu1 and nu2
)


def hand_equations(method: str, counts, printed: tuple[str, ...] = (), rotary: bool = False):
    """f (list, length mu1 + mu2) of M qdd = f, by the corrected Eqs. 27-28 (mixed) or the other methods.

    ``printed`` puts named misprints (:data:`MISPRINTS`) back, as the paper prints them. ``rotary`` adds a tip
    body's rotary inertia: T gains omega3 Jt2_i qd2_i (+ 1/2 Jt22_ij qd2_i qd2_j, in M), so f2_i gains
    -omega3_dot Jt2_i.
    """
    import sympy as sp

    from . import integrals as ig
    from .symbols import coordinates, omega as w, omega_dot as wd, v1, v2, v1_dot as v1d, v2_dot as v2d

    def add(terms):  # a sum of SymPy terms as one Add: Python's sum() rebuilds the Add at every term, O(n^2)
        return sp.Add(*terms)

    mu1, mu2, nu1, nu2 = counts
    c = coordinates(mu1, mu2)
    q1, q2, qd1, qd2 = c.q1, c.q2, c.qd1, c.qd2
    I1, I2 = range(1, mu1 + 1), range(1, mu2 + 1)
    K1, K2 = range(1, nu1 + 1), range(1, nu2 + 1)

    def coef(weight, xpow, *factors):
        return ig.coefficient(ig.canonical_key(weight, xpow, factors))

    R = lambda a, i: coef("rho", 0, (f"phi{a}", 0, i))  # Eq. 29
    S = lambda a, i: coef("rho", 1, (f"phi{a}", 0, i))  # Eq. 30
    m = lambda a, b, i, j: coef("rho", 0, (f"phi{a}", 0, i), (f"phi{b}", 0, j))  # Eq. 31
    A11 = lambda k, j: coef("EA", 0, ("psi1", 0, k), ("phi1", 1, j))  # Eq. 32
    A22 = lambda k, j: coef("EI", 0, ("psi2", 0, k), ("phi2", 2, j))  # Eq. 33
    A122 = lambda k, j, l: coef("EA", 0, ("psi1", 0, k), ("phi2", 1, j), ("phi2", 1, l))  # Eq. 34
    K11 = lambda i, j: coef("EA", 0, ("phi1", 1, i), ("phi1", 1, j))
    K22 = lambda i, j: coef("EI", 0, ("phi2", 2, i), ("phi2", 2, j))
    D122 = lambda i, j, k: coef("EA", 0, ("phi1", 1, i), ("phi2", 1, j), ("phi2", 1, k))
    D2222 = lambda i, j, k, l: coef("EA", 0, *(("phi2", 1, a) for a in (i, j, k, l)))
    H = lambda xpow, j, k: coef("rho", xpow, ("H2", 0, (min(j, k), max(j, k))))

    # Inertial part, common to all four methods (left side of Eq. 27 / 28 moved to the right).
    bad = set(printed) - set(MISPRINTS)
    if bad:
        raise ValueError(f"unknown misprints {sorted(bad)}")
    w27 = w if "eq27-omega" in printed else wd
    s28 = -1 if "eq28-signs" in printed else 1
    lim28 = range(1, min(mu1, mu2) + 1) if "eq28-limits" in printed else I2
    if "eq19-limits" in printed:
        K1, K2 = range(1, min(mu1, nu1) + 1), range(1, min(mu2, nu2) + 1)
    f1 = [
        -(v1d - w * v2) * R(1, i) + w**2 * S(1, i)
        + w27 * add(m(1, 2, i, j) * q2[j - 1] for j in I2)  # Eq. 27: omega3 -> omega3_dot (misprint)
        + 2 * w * add(m(1, 2, i, j) * qd2[j - 1] for j in I2)
        + w**2 * add(m(1, 1, i, j) * q1[j - 1] for j in I1)
        for i in I1
    ]
    f2 = [
        -(v2d + w * v1) * R(2, i) - s28 * wd * S(2, i)  # Eq. 28: sign of the omega3_dot terms (misprint)
        - s28 * wd * add(m(1, 2, j, i) * q1[j - 1] for j in I1)
        - 2 * w * add(m(1, 2, j, i) * qd1[j - 1] for j in I1)
        + w**2 * add(m(2, 2, i, j) * q2[j - 1] for j in lim28)  # upper limit mu2, not mu1 (misprint)
        for i in I2
    ]
    if rotary:
        f2 = [f2[i - 1] - wd * coef("J", 0, ("phi2", 1, i)) for i in I2]
    if method == "mixed":
        GS = lambda a, b: sp.Symbol(f"GS_{min(a, b)}_{max(a, b)}", real=True)
        GB = lambda a, b: sp.Symbol(f"GB_{min(a, b)}_{max(a, b)}", real=True)
        # e_k of Eq. 25 (index order A122_kjm: misprint A_jkm in Eq. 28), b_k of Eq. 26.
        e = [add(A11(k, j) * q1[j - 1] for j in I1) + sp.Rational(1, 2) * add(A122(k, j, l) * q2[j - 1] * q2[l - 1] for j in I2 for l in I2) for k in K1]
        b = [add(A22(k, j) * q2[j - 1] for j in I2) for k in K2]
        C11 = lambda k, i: add(GS(k, j) * A11(j, i) for j in K1)  # Eq. 36 solved: C11 = (K^S)^-1 A11
        C22 = lambda k, i: add(GB(k, j) * A22(j, i) for j in K2)  # Eq. 39 solved: C22 = (K^B)^-1 A22
        C12 = lambda k, i: add(GS(k, j) * add(A122(j, l, i) * q2[l - 1] for l in I2) for j in K1)  # Eq. 37
        # Eq. 35 corrected: C^ab_ki = dp_ak/dq_bi; k-sums run to nu1 / nu2 (misprints mu1 and "mu3").
        f1 = [f1[i - 1] - add(e[k - 1] * C11(k, i) for k in K1) for i in I1]
        e28 = e
        if "eq28-A122" in printed:  # A_jkm: the strain index and the first bending index exchanged
            e28 = [add(A11(k, j) * q1[j - 1] for j in I1) + sp.Rational(1, 2) * add(A122(j, k, l) * q2[j - 1] * q2[l - 1] for j in I2 for l in I2) for k in K1]
        f2 = [f2[i - 1] - add(b[k - 1] * C22(k, i) for k in K2) - add(e28[k - 1] * C12(k, i) for k in K1) for i in I2]
    elif method == "nnc":
        f1 = [f1[i - 1] - add(K11(i, j) * q1[j - 1] for j in I1) - sp.Rational(1, 2) * add(D122(i, j, k) * q2[j - 1] * q2[k - 1] for j in I2 for k in I2) for i in I1]
        f2 = [
            f2[i - 1] - add(K22(i, j) * q2[j - 1] for j in I2)
            - add(D122(j, i, k) * q1[j - 1] * q2[k - 1] for j in I1 for k in I2)
            - sp.Rational(1, 2) * add(D2222(i, j, k, l) * q2[j - 1] * q2[k - 1] * q2[l - 1] for j in I2 for k in I2 for l in I2)
            for i in I2
        ]
    elif method in ("cl", "hdv"):
        f1 = [f1[i - 1] - add(K11(i, j) * q1[j - 1] for j in I1) for i in I1]
        f2 = [f2[i - 1] - add(K22(i, j) * q2[j - 1] for j in I2) for i in I2]
        if method == "hdv":
            # Motion-induced stiffness of the foreshortening u1 = s - 1/2 int_0^x u2,xi^2 (Kane et al. 1987).
            f2 = [
                f2[i - 1]
                - (w**2 * add(H(1, i, j) * q2[j - 1] for j in I2))
                - w * v2 * add(H(0, i, j) * q2[j - 1] for j in I2)
                + v1d * add(H(0, i, j) * q2[j - 1] for j in I2)
                for i in I2
            ]
    else:
        raise ValueError(f"unknown method {method!r}")
    return list(f1) + list(f2)
