"""The 3-D beam's energies: flap u3, lag u2, stretch u1 and twist phi, with precone, pitch and pre-twist.

docs/physics.md ("The 3-D beam") gives the model. In brief, with frame B = (b1 along the undeformed beam, b2 = a2
in the plane of rotation, b3 = b1 x b2) tilted by the precone beta about a2:

* the axis point x is at x + u1 along b1, u2 along b2, u3 along b3 from the root; frame A turns at omega3 about
  a3 = sin(beta) b1 + cos(beta) b3, and the root moves at (v1, v2, v3) in A (Eq. 6 in three dimensions);
* the section turns by psi = theta (pitch) + theta_tw(x) (pre-twist) + phi about b1; its mass moments j_c (about
  the chord) and j_n (about the normal) give 1/2 (j_c + j_n)(phidot + omega3 sin beta)^2 and the propeller
  moment's 1/2 omega3^2 cos^2 beta (j_c sin^2 psi + j_n cos^2 psi), expanded to second order in phi;
* bending stores 1/2 kappa^T K(psi) kappa with kappa = (u2,xx, u3,xx) and K = EI_lag c c^T + EI_flap n n^T; the
  weights EI22, EI23, EI33 are K's entries at psi0 = theta + theta_tw(x), and dK/dpsi couples the twist in to
  first order (Hodges-Dowell);
* torsion stores 1/2 GJ (phi,x + u2,xx u3,x)^2 to third order: the twist rate with the moderate-rotation
  kinematic coupling of Hodges and Dowell;
* the stretch of each method as in the plane, with both slopes: eps = u1,x + 1/2 (u2,x^2 + u3,x^2).

The linear methods (cl, hdv) keep the quadratic terms only. cos(beta), sin(beta) and the section's functions of x
are constants of the modal integrals: a weight such as ``rhocb1sb1`` is rho cos(beta) sin(beta)
(generator/model/modal.py evaluates it), so no trigonometry reaches a kernel.
"""
from __future__ import annotations

from fractions import Fraction

import sympy as sp

from . import integrals as ig
from .spoly import SPoly, register
from .symbols import (Coordinates, cos_beta, flap_curvature_coordinates, omega, sin_beta, strain_coordinates,
                      v1, v2, v3)

HALF = Fraction(1, 2)
CB, SB = register(cos_beta), register(sin_beta)


def field(name: str, coords, deriv: int = 0) -> SPoly:
    """sum_i phi_{name,i}^{(deriv)} c_i: a modal expansion."""
    return SPoly.total(SPoly.of(ig.shape(name, i, deriv)) * SPoly.of(c) for i, c in enumerate(coords, start=1))


def trig_weight(weight: str, cos_power: int, sin_power: int) -> str:
    """The weight of an integral times cos(beta)^a sin(beta)^b (generator/model/modal.py parses it back)."""
    return weight + (f"cb{cos_power}" if cos_power else "") + (f"sb{sin_power}" if sin_power else "")


def integrate(integrand: SPoly, weight: str) -> SPoly:
    """ig.integrate_poly, with the precone's cos(beta), sin(beta) folded into the weights."""
    parts = []
    for key, group in integrand.split_by((CB, SB)).items():
        parts.append(ig.integrate_poly(group, trig_weight(weight, key.count(CB), key.count(SB))))
    return SPoly.total(parts)


def foreshortening(slope_field: str, h_field: str, q, rates=None) -> SPoly:
    """1/2 int_0^x (u,xi)^2 dxi = 1/2 sum_jk H_jk(x) q_j q_k (or its rate), for HDV's u1 (lag H2, flap H3)."""
    terms = []
    for j, qj in enumerate(q, start=1):
        for k, qk in enumerate(q, start=1):
            h = SPoly.of(ig.shape(h_field, (min(j, k), max(j, k))))
            if rates is None:
                terms.append(h * SPoly.of(qj) * SPoly.of(qk))
            else:
                terms.append(h * (SPoly.of(rates[j - 1]) * SPoly.of(qk) + SPoly.of(qj) * SPoly.of(rates[k - 1])))
    return SPoly.total(terms) * HALF


def axial(method: str, c: Coordinates) -> tuple[SPoly, SPoly]:
    """u1 and its rate: the Cartesian coordinates, or HDV's stretch less the foreshortening of both planes."""
    u1, u1_dot = field("phi1", c.q1), field("phi1", c.qd1)
    if method == "hdv":
        u1 = u1 - foreshortening("phi2", "H2", c.q2) - foreshortening("phi3", "H3", c.q3)
        u1_dot = (u1_dot - foreshortening("phi2", "H2", c.q2, rates=c.qd2)
                  - foreshortening("phi3", "H3", c.q3, rates=c.qd3))
    return u1, u1_dot


def kinetic_energy(method: str, c: Coordinates) -> SPoly:
    """T of the 3-D beam: the axis' translation (Eq. 6 in frame B) and the sections' rotation."""
    cb, sb, w = SPoly.of(cos_beta), SPoly.of(sin_beta), SPoly.of(omega)
    u1, u1_dot = axial(method, c)
    u2, u3 = field("phi2", c.q2), field("phi3", c.q3)
    X = SPoly.of(ig.x) + u1
    w1, w3 = w * sb, w * cb  # omega3 a3 in frame B
    vb1 = cb * SPoly.of(v1) + sb * SPoly.of(v3)  # the root's velocity in frame B
    vb3 = cb * SPoly.of(v3) - sb * SPoly.of(v1)
    V1 = vb1 + u1_dot - w3 * u2
    V2 = SPoly.of(v2) + field("phi2", c.qd2) + w3 * X - w1 * u3
    V3 = vb3 + field("phi3", c.qd3) + w1 * u2
    if method == "hdv":
        # linear equations need T to second degree in the coordinates only (as in the plane)
        y = frozenset(register(s) for s in c.y)
        integrand = V1.mul(V1, y, 2) + V2.mul(V2, y, 2) + V3.mul(V3, y, 2)
    else:
        integrand = V1 * V1 + V2 * V2 + V3 * V3
    T = integrate(integrand * HALF, "rho")
    if c.q4:
        phi, phi_dot = field("phi4", c.q4), field("phi4", c.qd4)
        spin = phi_dot + w1
        T = T + integrate(spin * spin * HALF, "Ip")
        # the propeller moment: j_c sin^2 psi + j_n cos^2 psi = Jq + phi Jds2 + phi^2 Jdc2 + O(phi^3)
        normal = w3 * w3 * HALF
        T = T + integrate(normal, "Jq") + integrate(normal * phi, "Jds2") + integrate(normal * phi * phi, "Jdc2")
    return T


def direct_strain_energy(method: str, c: Coordinates, diagonal_bending: bool = True) -> SPoly:
    """The terms of V written straight in the modal fields: bending (its diagonal part unless the mixed method
    projects it), the pitch's cross stiffness, torsion, and (nonlinear methods) the twist-bending couplings."""
    u2xx, u3xx, u3x = field("phi2", c.q2, 2), field("phi3", c.q3, 2), field("phi3", c.q3, 1)
    V = integrate(u2xx * u3xx, "EI23")
    if diagonal_bending:
        V = V + integrate(u2xx * u2xx * HALF, "EI22") + integrate(u3xx * u3xx * HALF, "EI33")
    if c.q4:
        phi, phi_x = field("phi4", c.q4), field("phi4", c.q4, 1)
        V = V + integrate(phi_x * phi_x * HALF, "GJ")
        if method in ("nnc", "mixed", "exact"):
            # dK/dpsi (EI22' = -2 EI23, EI33' = 2 EI23, EI23' = EI22 - EI33) and the twist rate's u2,xx u3,x
            V = (V - integrate(phi * u2xx * u2xx, "EI23") + integrate(phi * u3xx * u3xx, "EI23")
                 + integrate(phi * u2xx * u3xx, "EI22") - integrate(phi * u2xx * u3xx, "EI33")
                 + integrate(phi_x * u2xx * u3x, "GJ"))
    return V


def strain(method: str, c: Coordinates) -> SPoly:
    """The axial strain of the method: u1,x (cl; hdv's stretch s,x) or u1,x + 1/2 (u2,x^2 + u3,x^2) (nnc, mixed)."""
    u1x = field("phi1", c.q1, 1)
    if method in ("cl", "hdv"):
        return u1x
    u2x, u3x = field("phi2", c.q2, 1), field("phi3", c.q3, 1)
    return u1x + (u2x * u2x + u3x * u3x) * HALF


def strain_fields(method: str, c: Coordinates, nu1: int, nu2: int, nu3: int) -> list[tuple]:
    """The mixed method's strain fields (derive.StrainField's arguments: coordinates, basis, weight, geometric
    relation, projection and inverse names): the stretch, and the lag and flap curvatures, each projected with its
    own bending stiffness; the rest of V is :func:`direct_strain_energy` without the diagonal bending."""
    p1, p2 = strain_coordinates(nu1, nu2)
    p3 = flap_curvature_coordinates(nu3)
    fields = [(p1, "psi1", "EA", strain(method, c), "e1", "GS"),
              (p2, "psi2", "EI22", field("phi2", c.q2, 2), "e2", "GL"),
              (p3, "psi3", "EI33", field("phi3", c.q3, 2), "e3", "GF")]
    return [f for f in fields if f[0]]


def elastic_energy(method: str, c: Coordinates) -> SPoly:
    """V of the methods other than the mixed one, in the modal fields."""
    eps = strain(method, c)
    return integrate(eps * eps * HALF, "EA") + direct_strain_energy(method, c)


def field_potential(method: str, c: Coordinates) -> SPoly:
    """v3_dot int rho (p . a3) dx with p . a3 = (x + u1) sin(beta) + u3 cos(beta): the potential of a uniform
    acceleration field along the spin axis. It enters the energy output's V alone (the equations get the field
    from v3_dot in T), so that h = T2 - T0 + V is the Jacobi integral of a steady spin under gravity."""
    from .symbols import v3_dot

    u1 = axial(method, c)[0]
    height = (SPoly.of(ig.x) + u1) * SPoly.of(sin_beta) + field("phi3", c.q3) * SPoly.of(cos_beta)
    return integrate(height * SPoly.of(v3_dot), "rho")


def outputs(method: str, c: Coordinates) -> dict[str, sp.Expr]:
    """u1 (Cartesian, along b1), u2, u3 and phi at the output point x_o."""

    def at(name: str, q) -> sp.Expr:
        return sp.Add(*[ig.point_value(name, i) * qi for i, qi in enumerate(q, start=1)])

    u1 = at("phi1", c.q1)
    if method == "hdv":
        for h, q in (("H2", c.q2), ("H3", c.q3)):
            u1 = u1 - sp.Rational(1, 2) * sp.Add(*[ig.point_value(h, (min(j, k), max(j, k))) * qj * qk
                                                   for j, qj in enumerate(q, start=1)
                                                   for k, qk in enumerate(q, start=1)])
    return {"u1": u1, "u2": at("phi2", c.q2), "u3": at("phi3", c.q3), "phi": at("phi4", c.q4)}
