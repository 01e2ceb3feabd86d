"""An FMU's own sources (sources/ of the archive) rebuilt as its library with the address and undefined-behaviour
sanitizers (issue 29): FMPy instantiates it twice in one process, drives one, resets, terminates and frees; and the C
harness tests/fmu/harness.c makes the same calls and the bad ones, with leak detection (Python itself leaks by
design, so the FMPy run checks accesses, not leaks). A leak, an out-of-bounds access or undefined behaviour fails."""
from __future__ import annotations

import os
import subprocess
import zipfile
from pathlib import Path

import pytest

from generator.runtime.build import find_compiler

FMPY_RUN = """
import ctypes, sys
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.fmi2 import fmi2CallbackFunctions
from fmpy.model_description import read_model_description
# the instances in memory the sanitizer watches: the process's calloc (the sanitizer's, preloaded), where FMPy's
# default is libc's own, looked up in libc
process = ctypes.CDLL(None)
cb = fmi2CallbackFunctions()
cb.logger = defaultCallbacks.logger
cb.allocateMemory = ctypes.cast(process.calloc, fmi2CallbackAllocateMemoryTYPE)
cb.freeMemory = ctypes.cast(process.free, fmi2CallbackFreeMemoryTYPE)
d = sys.argv[1]
md = read_model_description(d)
vr = {v.name: v.valueReference for v in md.modelVariables}
a, b = (FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=n)
        for n in "ab")
for f in (a, b):
    f.instantiate(callbacks=cb); f.setupExperiment(startTime=0.0); f.enterInitializationMode(); f.exitInitializationMode()
for k in range(50):
    b.setReal([vr["hub.omega_dot"]], [0.5]); a.doStep(k * 0.01, 0.01); b.doStep(k * 0.01, 0.01)
u2 = a.getReal([vr["u2"]])[0]
a.reset(); a.setupExperiment(startTime=0.0); a.enterInitializationMode(); a.exitInitializationMode()
for k in range(50):
    a.doStep(k * 0.01, 0.01)
assert a.getReal([vr["u2"]])[0] == u2, "reset: not the same run again"
a.terminate(); b.terminate()
a.fmi2FreeInstance(a.component); b.freeInstance()
print("ok")
"""


@pytest.mark.slow  # a sanitizer build of the whole translation unit: about 10 s, scheduled first
def test_the_fmus_sources_run_clean_under_the_sanitizers(cantilever_fmu2, tmp_path):
    import sys

    from fmpy.model_description import read_model_description

    cc = find_compiler()
    fmu = tmp_path / "fmu"
    zipfile.ZipFile(cantilever_fmu2).extractall(fmu)
    stem = cantilever_fmu2.stem
    library = fmu / "binaries" / "linux64" / f"{stem}.so"
    sanitize = ["-g", "-O0", "-std=c99", "-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
                "-fno-omit-frame-pointer"]
    # the baseline build alone (-DBEAMGEN_NO_AVX2): the sanitizers check the same C; one build compiles in half the time
    subprocess.run([cc, *sanitize, "-fPIC", "-shared", "-DBEAMGEN_NO_AVX2", "-I", str(fmu / "sources"),
                    str(fmu / "sources" / f"{stem}.c"), "-o", str(library), "-lm"],
                   check=True, capture_output=True, text=True, timeout=300)
    asan = subprocess.run([cc, "-print-file-name=libasan.so"], capture_output=True, text=True).stdout.strip()
    assert os.path.isabs(asan), f"{cc} names no libasan.so"

    run = subprocess.run([sys.executable, "-c", FMPY_RUN, str(fmu)], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, LD_PRELOAD=asan, ASAN_OPTIONS="detect_leaks=0"))
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-3000:]

    md = read_model_description(str(cantilever_fmu2))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    exe = tmp_path / "harness"
    subprocess.run([cc, *sanitize, "-I", str(fmu / "sources"), str(Path(__file__).with_name("harness.c")),
                    str(library), f"-Wl,-rpath,{library.parent}", "-o", str(exe), "-lm"],
                   check=True, capture_output=True, text=True, timeout=120)
    run = subprocess.run([str(exe), md.guid, str(vrs["u2"]), str(vrs["hub.omega_dot"]), str(vrs["der(q1_1_dot)"]),
                          str(len(md.derivatives))], capture_output=True, text=True, timeout=120,
                         env={"ASAN_OPTIONS": "detect_leaks=1"})
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-3000:]
    # a wrong GUID, a step before initialisation, a bad reference read and set, a wrong state count
    assert run.stderr.count("logged:") == 5
