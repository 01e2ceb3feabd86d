"""The FMU's two cost targets, measured side by side (docs/fmu.md, "Cost"); run as
``python -m generator.fmu.measure [--repeats N]``. Not a test: timings go in the docs.

* One co-simulation step of 10 ms against the same stretch of ``simulate``: the cantilever's 30 s run, once as
  ``simulate`` (its compiled loop's wall time, over its 3000 stretches of 10 ms), once as 3000 calls of fmi2DoStep
  by a master in C (a small program that loads the FMU's library and times its loop of calls: the FMU's own cost),
  and once by a master in Python, through ctypes (the same calls, each with ctypes' cost of a call, itself
  measured: a call of fmi2SetDebugLogging), in turns.
* The FMU's build against the kernel's, each from an empty kernel cache: the kernel as ``simulate`` builds it on
  first use, the FMU as export-fmu does, both for this CPU; and the FMU's portable build (--portable).
"""
from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import tempfile
import time
import zipfile
from pathlib import Path


class _Callbacks(ctypes.Structure):
    _fields_ = [("logger", ctypes.c_void_p), ("allocate", ctypes.c_void_p), ("free", ctypes.c_void_p),
                ("step_finished", ctypes.c_void_p), ("environment", ctypes.c_void_p)]


def _library(fmu: Path, where: Path):
    zipfile.ZipFile(fmu).extractall(where)
    text = (where / "modelDescription.xml").read_text()
    guid = text.split('guid="', 1)[1].split('"', 1)[0]
    lib = ctypes.CDLL(str(where / "binaries" / "linux64" / f"{fmu.stem}.so"))
    libc = ctypes.CDLL(None)
    cb = _Callbacks(None, ctypes.cast(libc.calloc, ctypes.c_void_p).value,
                    ctypes.cast(libc.free, ctypes.c_void_p).value, None, None)
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_int, ctypes.c_double]
    for name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"):
        getattr(lib, name).argtypes = [ctypes.c_void_p]
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    return lib, guid, cb


#: The master in C: loads the library, and per run instantiates, initialises, times n calls of fmi2DoStep of
#: `step` seconds (CLOCK_MONOTONIC), terminates and frees; prints each run's seconds
C_MASTER = r"""
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fmi2Functions.h"
static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...)
{ (void)e, (void)n, (void)s, (void)c, (void)m; }
int main(int argc, char **argv)
{
    if (argc != 6) return 2;
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) return 3;
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)dlsym(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)dlsym(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)dlsym(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = (fmi2ExitInitializationModeTYPE *)dlsym(lib, "fmi2ExitInitializationMode");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)dlsym(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *release = (fmi2FreeInstanceTYPE *)dlsym(lib, "fmi2FreeInstance");
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    const int n = atoi(argv[3]), runs = atoi(argv[5]);
    const double step = atof(argv[4]);
    for (int r = 0; r < runs; ++r) {
        fmi2Component c = instantiate("m", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
        if (!c || setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || enter(c) || leave(c)) return 4;
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int k = 0; k < n; ++k)
            if (do_step(c, k * step, step, fmi2True) != fmi2OK) return 5;
        clock_gettime(CLOCK_MONOTONIC, &b);
        printf("%.9f\n", (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec));
        terminate(c);
        release(c);
    }
    return 0;
}
"""


def _c_master(where: Path) -> Path:
    import subprocess

    from ..runtime.build import find_compiler

    source = where / "master.c"
    source.write_text(C_MASTER)
    program = where / "master"
    subprocess.run([find_compiler(), "-O2", "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-I",
                    str(Path(__file__).with_name("headers")), str(source), "-o", str(program), "-ldl"],
                   check=True, capture_output=True)
    return program


def cosim_cost(repeats: int = 5, step: float = 0.01, t_end: float = 30.0) -> dict:
    """Median seconds per 10 ms stretch, in turns: simulate's loop, one fmi2DoStep called from C, one called from
    Python through ctypes, and a ctypes call alone."""
    import subprocess

    from ..pipeline import simulate
    from .export import export_fmu

    n = int(round(t_end / step))
    with tempfile.TemporaryDirectory() as tmp:
        fmu = export_fmu("cantilever", Path(tmp) / "beam.fmu")
        lib, guid, cb = _library(fmu, Path(tmp) / "x")
        master = _c_master(Path(tmp))
        so = str(Path(tmp) / "x" / "binaries" / "linux64" / f"{fmu.stem}.so")
        simulate("cantilever", t_end=t_end)  # warm: the kernel loaded
        sim, from_c, from_python, call = [], [], [], []
        lib.fmi2SetDebugLogging.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_size_t, ctypes.c_void_p]
        for _ in range(repeats):
            result = simulate("cantilever", t_end=t_end, dt_out=step)
            sim.append(result.wall_s / n)
            out = subprocess.run([str(master), so, guid, str(n), repr(step), "2"], check=True, capture_output=True,
                                 text=True).stdout.split()
            from_c.append(float(out[-1]) / n)  # the second run: the library's pages and the caches warm
            c = lib.fmi2Instantiate(b"m", 1, guid.encode(), b"", ctypes.addressof(cb), 0, 0)
            lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
            lib.fmi2EnterInitializationMode(c)
            lib.fmi2ExitInitializationMode(c)
            do_step = lib.fmi2DoStep
            start = time.perf_counter()
            for k in range(n):
                do_step(c, k * step, step, 1)
            from_python.append((time.perf_counter() - start) / n)
            set_logging = lib.fmi2SetDebugLogging
            start = time.perf_counter()
            for _ in range(n):
                set_logging(c, 0, 0, None)
            call.append((time.perf_counter() - start) / n)
            lib.fmi2Terminate(c)
            lib.fmi2FreeInstance(c)
    med = statistics.median
    return {"simulate_s": med(sim), "c_s": med(from_c), "python_s": med(from_python), "ctypes_call_s": med(call),
            "ratio": med(from_c) / med(sim), "python_ratio": med(from_python) / med(sim), "runs": repeats}


def build_times() -> dict:
    """Seconds to build, from an empty kernel cache each: the cantilever's kernel (as simulate does on first use)
    and its FMU (export-fmu)."""
    import subprocess
    import sys

    code = {"kernel": "import generator.pipeline as p; p.kernel(scene=p._scene('cantilever'), specialize=True)",
            "fmu": "import generator as bg, sys; bg.export_fmu('cantilever', sys.argv[1])",
            "portable": "import generator as bg, sys; bg.export_fmu('cantilever', sys.argv[1], portable=True)"}
    out = {}
    for what in ("kernel", "fmu", "portable"):
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, BEAMGEN_CACHE_DIR=cache)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-c", code[what], str(Path(cache) / "beam.fmu")], env=env, check=True,
                           capture_output=True)
            out[f"{what}_s"] = time.perf_counter() - start
    out["ratio"] = out["fmu_s"] / out["kernel_s"]
    out["portable_ratio"] = out["portable_s"] / out["kernel_s"]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m generator.fmu.measure", description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs of each, in turns (default 5)")
    parser.add_argument("--cosim-only", action="store_true", help="skip the build times")
    args = parser.parse_args(argv)
    cost = cosim_cost(args.repeats)
    print(f"10 ms of the cantilever: simulate {cost['simulate_s'] * 1e6:.2f} us; one co-simulation step called "
          f"from C {cost['c_s'] * 1e6:.2f} us: {cost['ratio']:.2f}x; from Python (ctypes) "
          f"{cost['python_s'] * 1e6:.2f} us: {cost['python_ratio']:.2f}x, of which a ctypes call "
          f"{cost['ctypes_call_s'] * 1e6:.2f} us (medians of {cost['runs']})")
    if args.cosim_only:
        return 0
    builds = build_times()
    print(f"build from an empty cache: kernel {builds['kernel_s']:.1f} s, FMU {builds['fmu_s']:.1f} s: "
          f"{builds['ratio']:.2f}x; portable FMU {builds['portable_s']:.1f} s: {builds['portable_ratio']:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
