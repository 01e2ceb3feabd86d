"""A uniform Euler-Bernoulli beam clamped to a free hub: closed-form frequency and zero equations, independent of
the project's modal method.

The hub (inertia J_h, about a fixed axis through the root: no hub radius) turns by theta; the beam's transverse
position is y(x, t) = x theta + u2(x, t). With xi = x/L, b = beta L, beta^4 = rho A omega^2 / EI and j = J_h / (rho A
L^3), the modes Y = A1 cosh + A2 sinh + A3 cos + A4 sin (of beta x) satisfy

    Y(0) = 0,   Y'(0) = Theta,   Y''(L) = Y'''(L) = 0,   -J_h omega^2 Theta = EI Y''(0)   (the hub's equation),

so A3 = -A1 and A1 = -(j b^3 / 2)(A2 + A4): a 3 x 3 determinant in (A1, A2, A4). As j -> infinity the root is
clamped (cos b cosh b = -1); as j -> 0 it is pinned (tan b = tanh b): a hub of no inertia on a fixed axis lets
the root turn but not move.

The zeros of the transfer from the hub torque to the tip's transverse position y(L) are the eigenvalues of the zero
dynamics, y(L, t) = 0 held by the torque: Y(0) = 0, Y(L) = Y''(L) = Y'''(L) = 0 (the hub's equation is then the
torque's). They come as s = +-sigma real pairs (a right-half-plane zero: non-minimum phase): with Y'''' = -k^4 Y,
k^4 = rho A sigma^2 / EI, Y = e^(a xi)(C1 cos a xi + C2 sin a xi) + e^(-a xi)(C3 cos + C4 sin), a = k L / sqrt 2.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


def _hub_det(b: float, j: float) -> float:
    ch, sh, c, s = math.cosh(b), math.sinh(b), math.cos(b), math.sin(b)
    M = np.array([[1.0, 0.5 * j * b ** 3, 0.5 * j * b ** 3],
                  [ch + c, sh, -s],
                  [sh - s, ch, -c]])
    return float(np.linalg.det(M)) / ch ** 2


def _roots(f, count: int, step: float = 0.01, start: float = 0.05) -> list[float]:
    roots, b = [], start
    fb = f(b)
    while len(roots) < count:
        b2 = b + step
        f2 = f(b2)
        if fb == 0.0 or fb * f2 < 0.0:
            roots.append(brentq(f, b, b2, xtol=1e-15, rtol=1e-15))
        b, fb = b2, f2
    return roots


def hub_beam_frequencies(EI: float, rhoA: float, L: float, J_h: float, count: int = 4) -> list[float]:
    """The lowest ``count`` natural frequencies (rad/s) of the beam on a free hub of inertia J_h."""
    j = J_h / (rhoA * L ** 3)
    return [(b / L) ** 2 * math.sqrt(EI / rhoA) for b in _roots(lambda b: _hub_det(b, j), count)]


def clamped_free_roots(count: int) -> list[float]:
    """b of cos b cosh b = -1 (divided by cosh b)."""
    return _roots(lambda b: math.cos(b) + 1.0 / math.cosh(b), count)


def pinned_free_roots(count: int) -> list[float]:
    """b of tan b = tanh b."""
    return _roots(lambda b: math.sin(b) * math.cosh(b) - math.cos(b) * math.sinh(b), count, start=0.5)


def _zero_det(a: float) -> float:
    """The determinant of Y(0) = Y(1) = Y''(1) = Y'''(1) = 0 in xi, for Y = e^(a xi)(C1 cos + C2 sin)(a xi) +
    e^(-a xi)(C3 cos + C4 sin)(a xi): each basis function's value and derivatives at xi = 1 from the exponent
    mu = +-a(1 +- i), its real and imaginary parts."""
    rows = [[1.0, 0.0, 1.0, 0.0]]
    for k in (0, 2, 3):
        row = []
        for sign in (1.0, -1.0):
            mu = sign * a + 1j * a  # e^(mu xi) = e^(sign a xi)(cos a xi + i sin a xi)
            v = mu ** k * np.exp(mu)
            row += [v.real, v.imag]
        rows.append(row)
    return float(np.linalg.det(np.array(rows))) / math.exp(2 * a)


def tip_zeros(EI: float, rhoA: float, L: float, count: int = 2) -> list[float]:
    """The real zeros sigma > 0 (1/s) of the hub torque to tip position transfer (each with its mirror -sigma)."""
    sigmas = []
    for a in _roots(_zero_det, count, start=0.1):
        k = a * math.sqrt(2.0) / L
        sigmas.append(k ** 2 * math.sqrt(EI / rhoA))
    return sigmas
