"""What a first ``simulate`` at new counts waits for: generating and compiling the kernel specialised to the scene.

Each row times code generation (derivation, CSE, emission) and the C compile of the cantilever's specialised
mixed kernel at counts n,n,n,n, in the form ``--form auto`` picks there and in the other form where it is cheap,
with a cache of its own so that every compile is real. The build notices read these numbers from
docs/build-times.json (``contract.build_times``).
"""
from __future__ import annotations

import time

from ..common import fresh_cache, markdown_table

#: (form, sizes n): the unrolled form up to n = 10 (beyond, --form auto picks quadrature), quadrature throughout
SIZES = (("unrolled", (2, 3, 5, 8, 10)), ("quadrature", (2, 5, 10, 20, 30, 40)))


def study(sizes=SIZES, log=lambda message: None) -> dict:
    """{"rows": [{form, n, generate_s, compile_s, c_bytes}], "machine": ...}."""
    from ...codegen.emit import generate
    from ...model.scene import builtin, counts_from, with_counts
    from ...runtime.build import build_library
    from .work_precision import machine

    rows = []
    with fresh_cache():
        for form, ns in sizes:
            for n in ns:
                scene = with_counts(builtin("cantilever"), counts_from((n, n, n, n)))
                start = time.perf_counter()
                files = generate("mixed", (n, n, n, n), scene=scene, form=form).files
                generated = time.perf_counter()
                name, source = next((k[:-2], v) for k, v in files.items() if k.endswith(".c"))
                build_library(source, name)
                compiled = time.perf_counter()
                rows.append({"form": form, "n": n, "generate_s": generated - start,
                             "compile_s": compiled - generated, "c_bytes": len(source)})
                log(f"{form:10s} n = {n:2d}: generate {generated - start:6.1f} s, compile "
                    f"{compiled - generated:6.1f} s")
    return {"rows": rows, "machine": machine()}


def table(result: dict) -> str:
    return "\n".join(markdown_table(["form", "n", "generate (s)", "compile (s)", "C source (kB)"],
                                    [(r["form"], r["n"], f"{r['generate_s']:.1f}", f"{r['compile_s']:.1f}",
                                      f"{r['c_bytes'] / 1000:.0f}") for r in result["rows"]]))
