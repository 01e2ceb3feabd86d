"""An FMU's own sources (sources/ of the archive) rebuilt with the address and undefined-behaviour sanitizers,
linked with tests/fmu/harness.c: instantiate twice, bad calls, reset, terminate and free, model exchange (issue 29).
A leak, an out-of-bounds access or undefined behaviour fails the run."""
from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from generator.runtime.build import find_compiler


@pytest.mark.slow  # a sanitizer build of the whole translation unit: about 10 s, scheduled first
def test_the_fmus_sources_run_clean_under_the_sanitizers(cantilever_fmu2, tmp_path):
    from fmpy.model_description import read_model_description

    cc = find_compiler()
    if shutil.which(cc) is None:
        pytest.skip("no C compiler")
    sources = tmp_path / "fmu"
    zipfile.ZipFile(cantilever_fmu2).extractall(sources)
    md = read_model_description(str(cantilever_fmu2))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    exe = tmp_path / "harness"
    # the baseline build alone (-DBEAMGEN_NO_AVX2): the sanitizers check the same C; one build compiles in half the time
    subprocess.run([cc, "-g", "-O0", "-std=c99", "-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
                    "-fno-omit-frame-pointer", "-DBEAMGEN_NO_AVX2", "-I", str(sources / "sources"),
                    str(Path(__file__).with_name("harness.c")), str(sources / "sources" / f"{cantilever_fmu2.stem}.c"),
                    "-o", str(exe), "-lm"], check=True, capture_output=True, text=True, timeout=300)
    run = subprocess.run([str(exe), md.guid, str(vrs["u2"]), str(vrs["hub.omega_dot"]),
                          str(vrs["der(q1_1_dot)"]), str(len(md.derivatives))],
                         capture_output=True, text=True, timeout=120, env={"ASAN_OPTIONS": "detect_leaks=1"})
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-3000:]
    # a wrong GUID, a step before initialisation, a bad reference read and set, a wrong state count
    assert run.stderr.count("logged:") == 5
