"""Derivation time against mode count (mixed method): ``python -m generator bench --derive N,N,...``.

Reports wall and CPU time of ``derive`` for mu1 = mu2 = nu1 = nu2 = n, median of repeats, and the size of
what it produced. CPU time is quoted because the machine is shared: it is what the derivation itself costs.
"""
from __future__ import annotations

import statistics
import time

from ...symbolic.derive import derive
from ..common import markdown_table


def measure(n: int, repeats: int = 3) -> dict:
    walls, cpus = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        system = derive("mixed", (n, n, n, n))
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    terms = sum(len(p.terms) for p in system.f_poly) + sum(len(p.terms) for _, p in system.aux_poly)
    return {"n": n, "wall_s": statistics.median(walls), "cpu_s": statistics.median(cpus),
            "parameters": len(system.parameters()), "terms": terms}


def report(sizes=(5, 10, 20)) -> str:
    """The Markdown table of derivation times and sizes for counts n,n,n,n."""
    rows = []
    for n in sizes:
        r = measure(n, repeats=3 if n < 20 else 1)
        rows.append((n, f"{r['wall_s']:.2f}", f"{r['cpu_s']:.2f}", r["parameters"], r["terms"]))
    lines = markdown_table(("n", "derive wall s", "derive CPU s", "coefficients", "polynomial terms (f + aux)"), rows)
    return "\n".join(lines)
