"""The C build cache: kernels compile, load, compute; the cache is keyed, atomic, self-healing and safe to share."""

from __future__ import annotations

import ctypes
import json
import os
import pathlib
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from generator.errors import InputError
from generator.runtime import build
from generator.paths import runtime_headers
from generator.runtime.abi import ADDRESS, address, c_function

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]

DEMO_SOURCE = textwrap.dedent(
    """\
    #include <math.h>
    /* ydot[i] = par[0]*y[i]^2 + u[0]*sin(y[i]) + par[1] */
    void demo_rhs(const double *y, const double *u, const double *par, double *ydot) {
        for (int i = 0; i < 4; ++i) {
            ydot[i] = par[0]*y[i]*y[i] + u[0]*sin(y[i]) + par[1];
        }
    }
    """
)


def demo_expected(y, u, par):
    return par[0] * y * y + u[0] * np.sin(y) + par[1]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh, empty cache directory; $CC and $BEAMGEN_CFLAGS unset so defaults apply."""
    directory = tmp_path / "cache"
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(directory))
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.delenv("BEAMGEN_CFLAGS", raising=False)
    return directory


@pytest.fixture
def compile_calls(monkeypatch):
    """Counts compiler runs (build._compile is the only place the compiler is run for a kernel)."""
    calls = []
    real_compile = build._compile

    def counting_compile(*args, **kwargs):
        calls.append(args)
        return real_compile(*args, **kwargs)

    monkeypatch.setattr(build, "_compile", counting_compile)
    return calls


def run_demo(lib_path):
    lib = build.load_library(lib_path)
    rhs = c_function(lib, "demo_rhs", [ADDRESS] * 4)
    y = np.array([0.1, -0.7, 1.3, 2.9])
    u = np.array([0.25, 0.0, 0.0, 0.0, 0.0, 0.0])
    par = np.array([1.5, -0.125])
    ydot = np.full(4, np.nan)
    rhs(*(address(a, name, a.shape, "demo_rhs", writable=name == "ydot")
          for name, a in (("y", y), ("u", u), ("par", par), ("ydot", ydot))))
    return ydot, demo_expected(y, u, par)


def test_tiny_kernel_builds_loads_and_writes_the_right_numbers_into_a_numpy_array(cache, compile_calls):
    lib_path = build.build_library(DEMO_SOURCE, "demo")
    assert lib_path.parent.parent == cache
    assert lib_path.parent.name.startswith("demo-")
    assert len(compile_calls) == 1
    ydot, expected = run_demo(lib_path)
    np.testing.assert_allclose(ydot, expected, rtol=1e-15, atol=0)


def test_manifest_records_key_library_hash_flags_and_compiler(cache):
    lib_path = build.build_library(DEMO_SOURCE, "demo")
    manifest = json.loads((lib_path.parent / "manifest.json").read_text())
    cc = build.find_compiler()
    identity = build.compiler_identity(cc)
    flags = build.effective_cflags()
    headers = build.headers_digest([runtime_headers()])
    assert manifest["key"] == build.cache_key(DEMO_SOURCE, identity, flags, headers)
    assert lib_path.parent.name == "demo-" + manifest["key"][:16]
    assert manifest["lib_sha256"] == build._sha256_file(lib_path)
    assert manifest["flags"] == list(flags)
    assert manifest["compiler_identity"] == identity
    assert manifest["created"].endswith("Z")
    assert (lib_path.parent / "source.c").read_text() == DEMO_SOURCE
    assert build.entry_is_valid(lib_path.parent)


def test_second_build_is_a_cache_hit_same_path_and_no_compiler_run(cache, monkeypatch):
    first = build.build_library(DEMO_SOURCE, "demo")
    manifest_mtime = (first.parent / "manifest.json").stat().st_mtime_ns
    lib_mtime = first.stat().st_mtime_ns

    def compiler_must_not_run(*args, **kwargs):
        raise AssertionError("the compiler ran on a cache hit")

    monkeypatch.setattr(build, "_compile", compiler_must_not_run)
    second = build.build_library(DEMO_SOURCE, "demo")
    assert second == first
    assert (first.parent / "manifest.json").stat().st_mtime_ns == manifest_mtime
    assert first.stat().st_mtime_ns == lib_mtime
    assert len(build.entries()) == 1


def test_key_changes_with_source_flags_and_compiler_identity(cache, compile_calls):
    a = build.build_library(DEMO_SOURCE, "demo")
    b = build.build_library(DEMO_SOURCE + "/* changed */\n", "demo")
    c = build.build_library(DEMO_SOURCE, "demo", cflags=["-O1", "-fPIC", "-shared"])
    assert len({a, b, c}) == 3
    assert len(compile_calls) == 3
    assert len(build.entries()) == 3
    flags = build.effective_cflags()
    assert build.cache_key("x", "gcc 12", flags) != build.cache_key("x", "gcc 13", flags)


def test_beamgen_cflags_replaces_the_defaults_and_keeps_the_shared_library_flags(cache, monkeypatch):
    monkeypatch.setenv("BEAMGEN_CFLAGS", "-O1 -g")
    assert build.effective_cflags() == ("-O1", "-g", "-fPIC", "-shared")
    assert build.effective_cflags(["-O3"]) == ("-O3", "-fPIC", "-shared")  # explicit argument wins
    lib_path = build.build_library(DEMO_SOURCE, "demo")
    assert json.loads((lib_path.parent / "manifest.json").read_text())["flags"] == ["-O1", "-g", "-fPIC", "-shared"]
    ydot, expected = run_demo(lib_path)
    np.testing.assert_allclose(ydot, expected, rtol=1e-15, atol=0)


def test_default_flags_optimise_without_fast_math():
    assert "-O2" in build.DEFAULT_CFLAGS
    assert not any("fast-math" in flag or flag == "-Ofast" for flag in build.DEFAULT_CFLAGS)
    assert not any(flag.startswith("-march") for flag in build.DEFAULT_CFLAGS)


def _truncate_lib(entry: pathlib.Path):
    data = (entry / "lib.so").read_bytes()
    (entry / "lib.so").write_bytes(data[: len(data) // 2])


def _garbage_manifest(entry: pathlib.Path):
    (entry / "manifest.json").write_text("{ this is not json")


def _manifest_of_other_key(entry: pathlib.Path):
    manifest = json.loads((entry / "manifest.json").read_text())
    manifest["key"] = "0" * 64
    (entry / "manifest.json").write_text(json.dumps(manifest))


def _missing_lib(entry: pathlib.Path):
    (entry / "lib.so").unlink()


def _missing_manifest(entry: pathlib.Path):
    (entry / "manifest.json").unlink()


def _same_size_corruption(entry: pathlib.Path):
    data = bytearray((entry / "lib.so").read_bytes())
    data[len(data) // 2] ^= 0xFF
    (entry / "lib.so").write_bytes(bytes(data))


@pytest.mark.parametrize(
    "corrupt",
    [_truncate_lib, _garbage_manifest, _manifest_of_other_key, _missing_lib, _missing_manifest, _same_size_corruption],
    ids=["truncated-lib", "garbage-manifest", "manifest-of-other-key", "missing-lib", "missing-manifest",
         "flipped-byte-in-lib"],
)
def test_corrupt_or_partial_entry_is_detected_and_rebuilt_not_loaded(cache, compile_calls, corrupt):
    # The library is not loaded before corruption: corrupting a mapped file in place would crash this process.
    lib_path = build.build_library(DEMO_SOURCE, "demo")
    good_sha = build._sha256_file(lib_path)
    corrupt(lib_path.parent)
    assert not build.entry_is_valid(lib_path.parent)

    rebuilt = build.build_library(DEMO_SOURCE, "demo")
    assert rebuilt == lib_path
    assert len(compile_calls) == 2
    assert build.entry_is_valid(rebuilt.parent)
    assert build._sha256_file(rebuilt) == json.loads((rebuilt.parent / "manifest.json").read_text())["lib_sha256"]
    assert os.path.getsize(rebuilt) > 0 and good_sha  # a real library again
    ydot, expected = run_demo(rebuilt)
    np.testing.assert_allclose(ydot, expected, rtol=1e-15, atol=0)


def test_syntax_error_raises_build_error_quoting_the_compiler_and_leaves_no_valid_entry(cache):
    bad = "void broken(double *x) { x[0] = ; }\n"
    with pytest.raises(build.BuildError) as info:
        build.build_library(bad, "broken")
    message = str(info.value)
    assert "error" in message  # the compiler's own diagnostic
    assert "expected" in message  # gcc and clang both say "expected expression"
    assert "broken" in message
    (entry,) = build.entries()
    assert not build.entry_is_valid(entry)
    assert sorted(p.name for p in entry.iterdir()) == [".lock"]  # no temporaries left behind


def test_long_compiler_output_is_trimmed(cache):
    bad = "".join(f"int v{i} = ;\n" for i in range(400))
    with pytest.raises(build.BuildError) as info:
        build.build_library(bad, "many_errors")
    message = str(info.value)
    assert "more characters of compiler output" in message
    assert len(message) < build.MAX_STDERR_CHARS + 1000


CHILD_SCRIPT = textwrap.dedent(
    """\
    import os, sys, time
    go = sys.argv[1]
    while not os.path.exists(go):
        time.sleep(0.001)
    from generator.runtime import build
    real_compile = build._compile
    def reporting_compile(*args, **kwargs):
        print("compiled")
        return real_compile(*args, **kwargs)
    build._compile = reporting_compile
    print(build.build_library(sys.argv[2], "race"))
    """
)


def test_concurrent_builds_in_separate_processes_all_succeed_compile_once_and_leave_one_entry(cache, tmp_path):
    go = tmp_path / "go"
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT), BEAMGEN_CACHE_DIR=str(cache))
    # A source big enough that compiling takes a while, so the builds overlap.
    source = DEMO_SOURCE + "".join(
        f"double extra{i}(double x) {{ return sin(x*{i}.5) * cos(x + {i}.0) / (1.0 + x*x); }}\n" for i in range(150)
    )
    children = [
        subprocess.Popen(
            [sys.executable, "-c", CHILD_SCRIPT, str(go), source],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        for _ in range(3)
    ]
    time.sleep(0.3)  # let all children import and wait at the start line
    go.touch()
    results = [child.communicate(timeout=120) for child in children]
    for child, (_out, err) in zip(children, results, strict=True):
        assert child.returncode == 0, err
    paths = {out.split()[-1] for out, _err in results}
    assert len(paths) == 1
    assert sum(out.split().count("compiled") for out, _err in results) == 1  # the others waited, then hit
    (entry,) = build.entries()
    assert str(entry / "lib.so") in paths
    assert build.entry_is_valid(entry)
    assert sorted(p.name for p in entry.iterdir()) == [".lock", "lib.so", "manifest.json", "source.c"]
    ydot, expected = run_demo(entry / "lib.so")
    np.testing.assert_allclose(ydot, expected, rtol=1e-15, atol=0)


def test_cc_naming_a_missing_program_raises_no_compiler_error_naming_it(cache, monkeypatch, tmp_path):
    monkeypatch.setenv("CC", "/nonexistent/bin/cc")
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing to fall back on either
    with pytest.raises(build.NoCompilerError) as info:
        build.build_library(DEMO_SOURCE, "demo")
    message = str(info.value)
    assert "/nonexistent/bin/cc" in message
    assert "\n" not in message


def test_no_compiler_on_path_raises_no_compiler_error_listing_what_was_tried(cache, monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path / "empty-bin"))
    with pytest.raises(build.NoCompilerError) as info:
        build.find_compiler()
    message = str(info.value)
    assert "no working C compiler" in message
    assert "cc" in message and "gcc" in message and "clang" in message
    assert "\n" not in message
    assert isinstance(info.value, build.BuildError)  # callers catching BuildError see it too


def test_cc_that_is_not_a_compiler_is_rejected_by_the_trial_compile(cache, monkeypatch, tmp_path):
    fake = tmp_path / "fakecc"
    fake.write_text("#!/bin/sh\necho 'fakecc: I compile nothing' >&2\nexit 3\n")
    fake.chmod(0o755)
    monkeypatch.setenv("CC", str(fake))
    with pytest.raises(build.NoCompilerError) as info:
        build.find_compiler()
    assert "fakecc" in str(info.value) and "trivial" in str(info.value)


def test_cache_under_a_regular_file_raises_build_error_naming_the_directory(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    directory = blocker / "cache"
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(directory))
    monkeypatch.delenv("CC", raising=False)
    with pytest.raises(build.BuildError) as info:
        build.build_library(DEMO_SOURCE, "demo")
    message = str(info.value)
    assert str(directory) in message
    assert "not writable" in message
    assert "\n" not in message
    assert not isinstance(info.value, build.NoCompilerError)


def test_read_only_cache_directory_raises_build_error_naming_it(tmp_path, monkeypatch):
    directory = tmp_path / "ro-cache"
    directory.mkdir()
    directory.chmod(0o500)
    try:
        probe = directory / "probe"
        try:
            probe.write_text("x")
        except PermissionError:
            pass
        else:
            probe.unlink()
            pytest.skip("permissions do not stop writes here (running as root); see the regular-file test")
        monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(directory))
        monkeypatch.delenv("CC", raising=False)
        with pytest.raises(build.BuildError) as info:
            build.build_library(DEMO_SOURCE, "demo")
        assert str(directory) in str(info.value) and "not writable" in str(info.value)
    finally:
        directory.chmod(0o700)


def test_cache_hit_takes_no_lock_and_writes_nothing_so_a_read_only_cache_still_serves(cache, monkeypatch):
    first = build.build_library(DEMO_SOURCE, "demo")

    def forbidden(*args, **kwargs):
        raise AssertionError("a cache hit must not lock or write")

    monkeypatch.setattr(build.fcntl, "flock", forbidden)
    monkeypatch.setattr(build, "_build_entry", forbidden)
    monkeypatch.setattr(build, "write_atomic", forbidden)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in first.parent.iterdir())
    assert build.build_library(DEMO_SOURCE, "demo") == first
    assert sorted((p.name, p.stat().st_mtime_ns) for p in first.parent.iterdir()) == before


def test_cache_dir_prefers_beamgen_cache_dir_then_xdg_then_home(monkeypatch, tmp_path):
    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "explicit"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert build.cache_dir() == tmp_path / "explicit"
    monkeypatch.delenv("BEAMGEN_CACHE_DIR")
    assert build.cache_dir() == tmp_path / "xdg" / "beamgen"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert build.cache_dir() == tmp_path / "home" / ".cache" / "beamgen"


def test_kernel_name_must_be_a_plain_file_name(cache):
    with pytest.raises(ValueError):
        build.build_library(DEMO_SOURCE, "../escape")


def test_addresses_are_checked_and_missing_functions_named(cache):
    """The one calling convention (runtime.abi): float64 C-contiguous arrays pass as addresses; anything else is
    refused before C reads it, and a function the library lacks is named."""
    lib = build.load_library(build.build_library(DEMO_SOURCE, "demo"))
    rhs = c_function(lib, "demo_rhs", [ADDRESS] * 4)
    y = np.array([0.5, 1.0, 1.5, 2.0])
    u = np.array([2.0, 0, 0, 0, 0, 0])
    par = np.array([0.5, 1.0])
    ydot = np.zeros(4)
    rhs(*(address(a, name, a.shape, "demo_rhs", writable=name == "ydot")
          for name, a in (("y", y), ("u", u), ("par", par), ("ydot", ydot))))
    np.testing.assert_allclose(ydot, demo_expected(y, u, par), rtol=1e-15, atol=0)
    with pytest.raises(InputError, match="^y: demo_rhs takes a C-contiguous float64 array of 4 entries, got dtype"):
        address(np.arange(4), "y", (4,), "demo_rhs")  # int64
    with pytest.raises(InputError, match="^y: .* got a non-contiguous view"):
        address(np.zeros(8)[::2], "y", (4,), "demo_rhs")
    with pytest.raises(AttributeError, match="no_such_function"):
        c_function(lib, "no_such_function", [])


def test_importing_build_loads_neither_sympy_nor_jinja2():
    code = "import sys, generator.runtime.build; print(sorted(m for m in ('sympy', 'jinja2') if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=str(REPO_ROOT)),
        capture_output=True, text=True, check=True,
    ).stdout
    assert out.strip() == "[]"


def test_a_changed_header_is_a_new_entry(cache, tmp_path):
    """The key holds the bytes of the included headers: the same source including an edited header builds a new
    library (and the old entry stays valid for the old header), so an edited integrator is never run stale."""
    include = tmp_path / "include"
    include.mkdir()
    header = include / "demo_scale.h"
    source = '#include "demo_scale.h"\ndouble demo_scale(void) { return DEMO_SCALE; }\n'
    results = []
    for value in ("2.0", "3.0"):
        header.write_text(f"#define DEMO_SCALE {value}\n")
        path = build.build_library(source, "scale", include_dirs=[include])
        fn = c_function(build.load_library(path), "demo_scale", [], ctypes.c_double)
        results.append((path, fn()))
    (p2, v2), (p3, v3) = results
    assert (v2, v3) == (2.0, 3.0) and p2 != p3
    assert build.entry_is_valid(p2.parent) and build.entry_is_valid(p3.parent)


def test_the_time_loops_headers_are_in_the_key_and_in_the_generator_fingerprint(cache, tmp_path, monkeypatch):
    """By default the key holds the bytes of the headers in generator/runtime/c (paths.runtime_headers), and the
    source cache's fingerprint of the generator covers them: one edited byte of a loop is a new library and a new
    generator. Checked on a copy of the package's headers, edited."""
    from generator.runtime import cache as source_cache

    headers = sorted(runtime_headers().glob("*.h"))
    assert {"beamgen_integrators.h", "beamgen_support.h"} <= {p.name for p in headers}
    package = tmp_path / "generator"
    copy = package / "runtime" / "c"
    copy.mkdir(parents=True)
    for path in headers:
        (copy / path.name).write_bytes(path.read_bytes())
    monkeypatch.setattr(build, "runtime_headers", lambda: copy)
    monkeypatch.setattr(source_cache, "PACKAGE", package)
    monkeypatch.setattr(source_cache, "template_root", lambda: package / "templates")
    fingerprint = source_cache.generator_fingerprint.__wrapped__  # uncached
    before = build.build_library(DEMO_SOURCE, "demo"), fingerprint()
    edited = copy / "beamgen_support.h"
    edited.write_bytes(edited.read_bytes() + b"/* edited */\n")
    after = build.build_library(DEMO_SOURCE, "demo"), fingerprint()
    assert before[0] != after[0] and before[1] != after[1]
