"""Fault injection: damaged caches, an unwritable cache, no compiler, and concurrent builds.

The kernels used are small ones that generated/ does not hold (cl with one mode each, mixed 2,2,2,2), so that
every test starts from an empty cache and takes seconds.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from generator import api
from generator.errors import BeamgenWarning
from generator.runtime import build
from generator.runtime.params import PARAMS_DIR
from generator.runtime import cache as source_cache

ROOT = Path(__file__).resolve().parents[2]
SMALL = ("cl", (1, 1, 1, 1))  # generated in well under a second


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    path = tmp_path / "cache"
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(path))
    return path


def _rhs_at(k) -> np.ndarray:
    y = np.linspace(0.1, 0.4, k.states)
    u = np.array([1.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    par = np.linspace(1.0, 2.0, len(k.meta["parameters"]))
    return k.rhs(y, u, par, np.empty(k.states)).copy()


def _simulate(args, env_changes: dict, cwd: Path, timeout: float = 240) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), **env_changes)
    env = {k: v for k, v in env.items() if v is not None}
    return subprocess.run([sys.executable, "-m", "generator", "simulate", *args], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=timeout)


@pytest.mark.parametrize("damage", ["truncate", "overwrite"])
def test_corrupted_cached_library_is_detected_and_rebuilt(damage, cache):
    # Build without loading: a library mapped into this process must not be written to (that would crash it,
    # which is not the fault under test: another process or a disk error damaging the cache).
    meta, sources, _ = api.kernel_sources(*SMALL)
    lib = build.build_library(sources["c"], meta["kernel"])
    (entry,) = build.entries()
    data = lib.read_bytes()
    lib.write_bytes(data[: len(data) // 3] if damage == "truncate" else b"\0" * len(data))
    assert not build.entry_is_valid(entry)  # the recorded sha256 no longer matches
    rebuilt = api.kernel(*SMALL, backend="c")
    assert build.entries() == [entry] and build.entry_is_valid(entry)  # rebuilt in place, hash recorded again
    np.testing.assert_allclose(_rhs_at(rebuilt), _rhs_at(api.kernel(*SMALL, backend="numpy")), rtol=1e-12)


def test_truncated_source_in_cache_is_regenerated(cache):
    meta, sources, where = api.kernel_sources(*SMALL)
    assert where == "fresh"
    c_file = source_cache.source_cache_dir() / f"{meta['kernel']}.c"
    c_file.write_text(sources["c"][: len(sources["c"]) // 2])
    _, again, where = api.kernel_sources(*SMALL)
    assert where == "fresh"  # the hash check rejected the truncated copy
    assert again["c"] == sources["c"] and c_file.read_text() == sources["c"]
    assert api.kernel_sources(*SMALL)[2] == "cache"  # and the repaired copy is used from now on


def test_damaged_generated_copy_warns_and_regenerates_into_cache(cache, tmp_path, monkeypatch):
    meta, sources, _ = api.kernel_sources(*SMALL)
    name = meta["kernel"]
    fake_generated = tmp_path / "generated"
    fake_generated.mkdir()
    for ext in ("c", "py", "json"):
        shutil.copy(source_cache.source_cache_dir() / f"{name}.{ext}", fake_generated)
    shutil.rmtree(source_cache.source_cache_dir())
    monkeypatch.setattr(source_cache, "generated_dir", lambda: fake_generated)
    assert api.kernel_sources(*SMALL)[2] == "generated"  # an intact copy is used as is
    (fake_generated / f"{name}.py").write_text(sources["py"] + "\nrhs = None\n")  # edited: hash mismatch
    with pytest.warns(BeamgenWarning, match=f"{name} is damaged"):
        _, again, where = api.kernel_sources(*SMALL)
    assert where == "fresh"
    assert again["py"] == sources["py"]
    assert (source_cache.source_cache_dir() / f"{name}.py").read_text() == sources["py"]


def test_unwritable_cache_falls_back_to_numpy_with_a_warning(tmp_path):
    """A cache below a regular file cannot be created (root ignores chmod, but not this)."""
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    proc = _simulate(["cantilever", "--method", "cl", "--modes", "1,1,1,1", "--no-specialize", "--t-end", "0.2",
                      "--quiet"], {"BEAMGEN_CACHE_DIR": str(blocker / "cache")}, tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "cannot write the kernel source cache" in proc.stderr
    assert "falling back to numpy" in proc.stderr and "not writable" in proc.stderr
    rows = proc.stdout.strip().splitlines()
    assert rows[0].startswith("t,u1,u2") and len(rows) == 22  # t = 0, 0.01, ..., 0.2


@pytest.mark.parametrize("env", [{"PATH": "/nonexistent-bin", "CC": None}, {"CC": "/nonexistent/cc"}],
                         ids=["empty-PATH", "CC-missing"])
def test_no_compiler_falls_back_to_numpy(env, tmp_path):
    proc = _simulate(["cantilever", "--t-end", "0.2", "--quiet", "--no-specialize"],
                     {"BEAMGEN_CACHE_DIR": str(tmp_path / "cache"), **env}, tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if "falling back to numpy" in line]
    assert len(warnings) == 1 and "compiler" in warnings[0]
    assert len(proc.stdout.strip().splitlines()) == 22


@pytest.mark.slow
def test_concurrent_builds_of_one_kernel_share_one_entry(tmp_path):
    cache = tmp_path / "cache"
    env = dict(os.environ, PYTHONPATH=str(ROOT), BEAMGEN_CACHE_DIR=str(cache))
    cmd = [sys.executable, "-m", "generator", "simulate", "cantilever", "--modes", "2,2,2,2", "--no-specialize",
           "--t-end", "1", "--quiet"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
             for _ in range(2)]
    results = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [r[1] for r in results]
    assert results[0][0] == results[1][0] and len(results[0][0].splitlines()) == 102
    dirs = [p for p in cache.iterdir() if p.is_dir() and p.name not in ("source", build.LOOPS_DIR, PARAMS_DIR)]
    assert len(dirs) == 1 and build.entry_is_valid(dirs[0])
    assert len(list((cache / PARAMS_DIR).iterdir())) == 1  # one parameter array for the kernel and the scene
    loops = sorted((cache / build.LOOPS_DIR).iterdir())  # and one entry for each loop object, valid
    assert len(loops) == len(build.LOOPS) and all(map(build.entry_is_valid, loops))
    assert not [p for p in cache.rglob(".*") if p.is_file() and p.name != ".lock"]  # no temporaries left


RACE_SCRIPT = """
import sys
import threading
from generator import api
from generator.runtime import build
real_compile = build._compile
lines = threading.Lock()  # the compiles run in threads: one print's words and newline are separate writes
def reporting_compile(*args, **kwargs):
    with lines:
        print("compiled", args[4].replace(" ", "_"), flush=True)
    return real_compile(*args, **kwargs)
build._compile = reporting_compile
meta, sources, _ = api.kernel_sources(sys.argv[1], tuple(int(c) for c in sys.argv[2].split(",")))
print("library", build.build_library(sources["c"], meta["kernel"]))
"""


def test_two_kernels_of_one_state_count_built_at_once_compile_each_loop_object_once(cache):
    """Two processes build two kernels of four states at the same moment: both succeed, each library is built once
    and each loop object once (the other process waits on its lock, then links the finished object)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), BEAMGEN_CACHE_DIR=str(cache))
    for kernel in (SMALL, ("mixed", (1, 1, 1, 1))):  # the sources first, so that the builds start together
        api.kernel_sources(*kernel)
    procs = [subprocess.Popen([sys.executable, "-c", RACE_SCRIPT, method, ",".join(map(str, counts))], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for method, counts in (SMALL, ("mixed", (1, 1, 1, 1)), SMALL)]
    results = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], [r[1] for r in results]
    compiled = [line.split()[1] for out, _ in results for line in out.splitlines() if line.startswith("compiled")]
    loop_compiles = [c for c in compiled if c.startswith("loops_")]
    assert sorted(loop_compiles) == sorted(set(loop_compiles)) and len(loop_compiles) == len(build.LOOPS)
    assert sorted(set(compiled) - set(loop_compiles)) == ["cl_1_1", "mixed_1_1_1_1"]
    assert len(compiled) == len(build.LOOPS) + 2 * 2  # each library: its object and its link, once
    libraries = {line.split()[1] for out, _ in results for line in out.splitlines() if line.startswith("library")}
    assert len(libraries) == 2 and sorted(build.entries()) == sorted(Path(p).parent for p in libraries)
    assert all(map(build.entry_is_valid, build.entries() + build.loop_entries()))
    assert len(build.loop_entries()) == len(build.LOOPS)
    for path in libraries:
        lib = build.load_library(path)
        assert lib[f"bg_{Path(path).parent.name.rsplit('-', 1)[0]}_integrate"]
