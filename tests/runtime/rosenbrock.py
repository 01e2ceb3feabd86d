"""The Rodas5P coefficients, read from their one source, generator/runtime/c/beamgen_rodas5p_tableau.h, for the
tests: test_rodas.py checks them against the method's properties (order 5, L-stability, the dense output) on
problems with known solutions. The header documents the form of the method; the package itself never reads it.
"""
from __future__ import annotations

import re
from functools import lru_cache

from generator.paths import runtime_headers

TABLEAU = "beamgen_rodas5p_tableau.h"
STAGES = 8


def _number(text: str) -> float:
    return float(text.strip())


@lru_cache(maxsize=1)
def tableau() -> dict:
    """{"gamma", "order", "embedded_order", "a", "C", "c", "d", "H"} as in the header (rows of STAGES numbers)."""
    text = (runtime_headers() / TABLEAU).read_text()
    out: dict = {}
    for name in ("GAMMA", "ORDER", "EMBEDDED_ORDER"):
        m = re.search(rf"#define RODAS5P_{name} (\S+)", text)
        out[name.lower()] = (int if name != "GAMMA" else float)(m.group(1))
    for name in ("a", "C", "c", "d", "H"):
        m = re.search(rf"static const double rodas5p_{name}(\[\d+\])+ = \{{(.*?)\}};", text, re.S)
        body = m.group(2)
        rows = re.findall(r"\{([^{}]*)\}", body)
        values = [[_number(v) for v in row.split(",") if v.strip()] for row in rows] if rows else \
            [_number(v) for v in body.split(",") if v.strip()]
        out[name] = values
    return out


def _rows(name: str) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(r) for r in tableau()[name])


GAMMA: float = tableau()["gamma"]
ORDER: int = tableau()["order"]
EMBEDDED_ORDER: int = tableau()["embedded_order"]
#: a[i][j] for the stages 1..5 (row i padded with zeros), C[i][j], the nodes c[i], the weights d[i], H[r][j]
A = tuple(tuple(v for v in row[:i]) for i, row in enumerate(_rows("a")))
C = tuple(tuple(v for v in row[:i]) for i, row in enumerate(_rows("C")))
NODES: tuple[float, ...] = tuple(tableau()["c"])
TIME_WEIGHTS: tuple[float, ...] = tuple(tableau()["d"])
DENSE = _rows("H")
