"""The symbols of the equations of motion: coordinates, prescribed inputs, mode counts."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

#: Prescribed inputs, in kernel order: omega3, its rate, the base velocity components of Eq. 2 and their rates,
#: then the component along the spin axis a3 and its rate (the 3-D beam's; a planar kernel never reads them).
omega, omega_dot, v1, v2, v1_dot, v2_dot = sp.symbols("omega3 omega3_dot v1 v2 v1_dot v2_dot", real=True)
v3, v3_dot = sp.symbols("v3 v3_dot", real=True)
INPUTS = (omega, omega_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot)
#: The inputs of a planar kernel: the first six (its generated code never names the rest)
PLANAR_INPUTS = INPUTS[:6]
#: Time derivative of each input that may appear in d/dt (dT/dqdot).
INPUT_RATES = {omega: omega_dot, v1: v1_dot, v2: v2_dot, v3: v3_dot}
#: cos and sin of the precone angle beta (generator/symbolic/blade.py): folded into the weights of the modal
#: integrals, never kernel inputs
cos_beta, sin_beta = sp.symbols("cb sb", real=True)


@dataclass(frozen=True)
class Coordinates:
    """Generalised coordinates q = (q1, q2) and their rates; for HDV, q1 are the stretch coordinates. The 3-D beam
    adds q3 (flap, u3) and q4 (twist, phi) after them."""

    q1: tuple[sp.Symbol, ...]
    q2: tuple[sp.Symbol, ...]
    qd1: tuple[sp.Symbol, ...]
    qd2: tuple[sp.Symbol, ...]
    q3: tuple[sp.Symbol, ...] = ()
    q4: tuple[sp.Symbol, ...] = ()
    qd3: tuple[sp.Symbol, ...] = ()
    qd4: tuple[sp.Symbol, ...] = ()

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        return self.q1 + self.q2 + self.q3 + self.q4

    @property
    def qd(self) -> tuple[sp.Symbol, ...]:
        return self.qd1 + self.qd2 + self.qd3 + self.qd4

    @property
    def y(self) -> tuple[sp.Symbol, ...]:
        """First-order state y = (q, qdot)."""
        return self.q + self.qd


@lru_cache(maxsize=None)
def coordinates(mu1: int, mu2: int, mu3: int = 0, mu4: int = 0) -> Coordinates:
    def seq(name: str, n: int) -> tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(f"{name}_{i}", real=True) for i in range(1, n + 1))

    return Coordinates(seq("q1", mu1), seq("q2", mu2), seq("qd1", mu1), seq("qd2", mu2),
                       seq("q3", mu3), seq("q4", mu4), seq("qd3", mu3), seq("qd4", mu4))


@lru_cache(maxsize=None)
def strain_coordinates(nu1: int, nu2: int) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """The strain and curvature coordinates p1, p2 of Eqs. 13-14."""
    p1 = tuple(sp.Symbol(f"p1_{k}", real=True) for k in range(1, nu1 + 1))
    p2 = tuple(sp.Symbol(f"p2_{k}", real=True) for k in range(1, nu2 + 1))
    return p1, p2


@lru_cache(maxsize=None)
def flap_curvature_coordinates(nu3: int) -> tuple[sp.Symbol, ...]:
    """The 3-D beam's flap curvature coordinates p3 (Eq. 14 in the flap plane)."""
    return tuple(sp.Symbol(f"p3_{k}", real=True) for k in range(1, nu3 + 1))
