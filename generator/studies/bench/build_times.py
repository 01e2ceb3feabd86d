"""What a first ``simulate`` at new counts waits for: generating and compiling the kernel specialised to the scene.

Each row times code generation (derivation, CSE, emission) and the C compile of the cantilever's specialised
mixed kernel at counts n,n,n,n, in the form ``--form auto`` picks there and in the other form where it is cheap,
with a cache of its own so that every compile is real. A kernel library is its own functions linked with the loop
objects of its state count (generator/runtime/build.py), which the first kernel of that count compiles and every
other one reuses, so each row has both: ``compile_first_s``, the compile from a cache without the row's loop objects
(its first kernel of that state count), and ``compile_s``, the compile of the kernel alone with them cached (the
kernel's entry removed and built again). ``portable_s`` is the portable build a sweep on Dask then ships
(``build.portable_library``: the kernel's functions again, for both ISAs, and the loops' baseline build). The
``*_cpu_s`` columns are the compiler processes' user + system seconds; each compile is the median of three. The
build notices read these numbers from docs/build-times.json (``contract.build_times``, and
``contract.loop_build_times`` from its "loops": per state count, ``compile_first_s - compile_s`` and
``portable_s``, the mean over the forms measured there).
"""
from __future__ import annotations

import resource
import shutil
import statistics
import time

from ..common import fresh_cache, markdown_table

#: (form, sizes n): the unrolled form up to n = 10 (beyond, --form auto picks quadrature), quadrature throughout
SIZES = (("unrolled", (2, 3, 5, 8, 10)), ("quadrature", (2, 5, 10, 20, 30, 40)))


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(build) -> tuple[object, float, float]:
    """(result, wall s, compiler CPU s) of ``build()``."""
    cpu, start = _children_cpu(), time.perf_counter()
    result = build()
    return result, time.perf_counter() - start, _children_cpu() - cpu


def study(sizes=SIZES, repeats: int = 3, log=lambda message: None) -> dict:
    """{"rows": [{form, n, states, generate_s, compile_s, compile_first_s, portable_s, *_cpu_s, c_bytes}],
    "loops": [{states, native_s, portable_s}], "machine": ...}; each compile the median of ``repeats``."""
    from ...codegen.emit import generate
    from ...model.scene import builtin, counts_from, with_counts
    from ...runtime import build
    from .work_precision import machine

    rows = []
    with fresh_cache():
        for form, ns in sizes:
            for n in ns:
                scene = with_counts(builtin("cantilever"), counts_from((n, n, n, n)))
                start = time.perf_counter()
                files = generate("mixed", (n, n, n, n), scene=scene, form=form).files
                generate_s = time.perf_counter() - start
                name, source = next((k[:-2], v) for k, v in files.items() if k.endswith(".c"))
                runs = [_compiles(build, source, name) for _ in range(repeats)]
                row = {key: statistics.median(run[key] for run in runs) for key in runs[0]}
                rows.append({"form": form, "n": n, "states": 4 * n, "generate_s": generate_s, **row,
                             "c_bytes": len(source)})
                log(f"{form:10s} n = {n:2d}: generate {generate_s:6.1f} s, compile {row['compile_s']:5.1f} s "
                    f"(CPU {row['compile_cpu_s']:5.1f} s), first of {4 * n} states {row['compile_first_s']:5.1f}"
                    f" s (CPU {row['compile_first_cpu_s']:5.1f} s), portable {row['portable_s']:5.1f} s")
    return {"rows": rows, "loops": loops(rows), "machine": machine()}


def _compiles(build, source: str, name: str) -> dict:
    """One of each compile: the first kernel of its state count (no loop objects cached), the kernel again with
    them cached, and its portable build after those."""
    shutil.rmtree(build.cache_dir() / build.LOOPS_DIR, ignore_errors=True)
    path, first_s, first_cpu = _timed(lambda: build.build_library(source, name))
    shutil.rmtree(path.parent)
    path, compile_s, compile_cpu = _timed(lambda: build.build_library(source, name))
    portable, portable_s, portable_cpu = _timed(lambda: build.portable_library(path))
    shutil.rmtree(path.parent)
    shutil.rmtree(portable.parent)
    return {"compile_s": compile_s, "compile_first_s": first_s, "portable_s": portable_s, "compile_cpu_s": compile_cpu,
            "compile_first_cpu_s": first_cpu, "portable_cpu_s": portable_cpu}


def loops(rows) -> list[dict]:
    """Per state count, what the loop objects add to the first kernel's compile (the mean over the forms)."""
    states = sorted({r["states"] for r in rows})
    return [{"states": s,
             "native_s": statistics.mean(r["compile_first_s"] - r["compile_s"] for r in rows if r["states"] == s),
             "portable_s": statistics.mean(r["portable_s"] for r in rows if r["states"] == s)} for s in states]


def table(result: dict) -> str:
    header = ["form", "n", "generate (s)", "compile, loops cached (s)", "CPU (s)", "first of its state count (s)",
              "CPU (s)", "portable (s)", "C source (kB)"]
    return "\n".join(markdown_table(header, [
        (r["form"], r["n"], f"{r['generate_s']:.1f}", f"{r['compile_s']:.1f}", f"{r['compile_cpu_s']:.1f}",
         f"{r['compile_first_s']:.1f}", f"{r['compile_first_cpu_s']:.1f}", f"{r['portable_s']:.1f}",
         f"{r['c_bytes'] / 1000:.0f}") for r in result["rows"]]))
