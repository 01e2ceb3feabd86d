"""The FMU's two cost targets, measured side by side (docs/fmu.md, "Cost"); run as
``python -m generator.fmu.measure [--repeats N]``. Not a test: timings go in the docs.

* One co-simulation step of 10 ms against the same stretch of ``simulate``: the cantilever's 30 s run, once as
  ``simulate`` (its compiled loop's wall time, over its 3000 stretches of 10 ms) and once as 3000 calls of
  fmi2DoStep on the FMU's library through ctypes (a call costs about half a microsecond of the step), in turns.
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


def cosim_cost(repeats: int = 5, step: float = 0.01, t_end: float = 30.0) -> dict:
    """Median seconds per 10 ms stretch: simulate's loop, and one fmi2DoStep (with its ctypes call)."""
    from ..pipeline import simulate
    from .export import export_fmu

    n = int(round(t_end / step))
    with tempfile.TemporaryDirectory() as tmp:
        fmu = export_fmu("cantilever", Path(tmp) / "beam.fmu")
        lib, guid, cb = _library(fmu, Path(tmp) / "x")
        simulate("cantilever", t_end=t_end)  # warm: the kernel loaded
        sim, cos = [], []
        for _ in range(repeats):
            result = simulate("cantilever", t_end=t_end, dt_out=step)
            sim.append(result.wall_s / n)
            c = lib.fmi2Instantiate(b"m", 1, guid.encode(), b"", ctypes.addressof(cb), 0, 0)
            lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
            lib.fmi2EnterInitializationMode(c)
            lib.fmi2ExitInitializationMode(c)
            do_step = lib.fmi2DoStep
            start = time.perf_counter()
            for k in range(n):
                do_step(c, k * step, step, 1)
            cos.append((time.perf_counter() - start) / n)
            lib.fmi2Terminate(c)
            lib.fmi2FreeInstance(c)
    return {"simulate_s": statistics.median(sim), "cosim_s": statistics.median(cos),
            "ratio": statistics.median(cos) / statistics.median(sim), "runs": repeats}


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
    args = parser.parse_args(argv)
    cost = cosim_cost(args.repeats)
    print(f"10 ms of the cantilever: simulate {cost['simulate_s'] * 1e6:.2f} us, one co-simulation step "
          f"{cost['cosim_s'] * 1e6:.2f} us: {cost['ratio']:.2f}x (medians of {cost['runs']})")
    builds = build_times()
    print(f"build from an empty cache: kernel {builds['kernel_s']:.1f} s, FMU {builds['fmu_s']:.1f} s: "
          f"{builds['ratio']:.2f}x; portable FMU {builds['portable_s']:.1f} s: {builds['portable_ratio']:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
