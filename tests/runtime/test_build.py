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
    assert manifest["sha256"] == build._sha256_file(lib_path) and manifest["artifact"] == "lib.so"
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
    assert build._sha256_file(rebuilt) == json.loads((rebuilt.parent / "manifest.json").read_text())["sha256"]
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


# ---------------------------------------------------------------------------------------------------------------
# A kernel library: its own functions linked with the loop objects of its state count (beamgen_loops.h)
# ---------------------------------------------------------------------------------------------------------------

SMALL = ("cl", (1, 1, 1, 1))  # four states, generated in well under a second
SAME_STATES = ("mixed", (1, 1, 1, 1))  # another kernel with four states


@pytest.fixture(scope="module")
def seed(tmp_path_factory):
    """A cache holding the loop objects of four states (native and portable), built once for this module's tests
    that do not measure their first build (they copy it: :func:`seeded`)."""
    directory = tmp_path_factory.mktemp("loops-seed")
    old = os.environ.get("BEAMGEN_CACHE_DIR")
    os.environ["BEAMGEN_CACHE_DIR"] = str(directory)
    try:
        meta, source = _source(*SMALL)
        build.portable_library(build.build_library(source, meta["kernel"]))
    finally:
        if old is None:
            os.environ.pop("BEAMGEN_CACHE_DIR")
        else:
            os.environ["BEAMGEN_CACHE_DIR"] = old
    return directory


@pytest.fixture
def seeded(cache, seed):
    """A fresh cache with the seed's loop objects and kernel sources, and no library."""
    import shutil

    for folder in (build.LOOPS_DIR, "source"):
        shutil.copytree(seed / folder, cache / folder)
    return cache


def _source(method, counts):
    from generator import api

    meta, sources, _ = api.kernel_sources(method, counts)
    return meta, sources["c"]


def _integrate(meta, path, integrator="native"):
    """(rows, stats) of a 1 s spin-up of a compiled loop of the library at ``path``."""
    from generator.contract import array_sizes
    from generator.model.scene import builtin
    from generator.runtime import simulate
    from generator.runtime.integrators import LOOPS
    from generator.runtime.params import parameter_values

    scene = builtin("cantilever")
    loop = LOOPS[integrator](build.load_library(path), "bg_" + meta["kernel"], array_sizes(meta))
    code, rows, stats = loop.integrate(np.zeros(meta["states"]), simulate.output_times(1.0, 0.01), 1e-6, 1e-9,
                                       scene.motion.program(), parameter_values(meta, scene))
    assert code == 0 and np.all(np.isfinite(rows)) and np.any(rows != 0.0)
    return rows, stats


def _all_in_one_headers(tmp_path) -> pathlib.Path:
    """The runtime headers without beamgen_loops.h: a kernel source then builds all in one, as written."""
    include = tmp_path / "all-in-one"
    include.mkdir(exist_ok=True)
    for header in runtime_headers().glob("*.h"):
        if header.name != build.LOOPS_HEADER:
            (include / header.name).write_bytes(header.read_bytes())
    return include


def _labels(lib_path) -> set:
    return {loop["label"] for loop in json.loads((lib_path.parent / "manifest.json").read_text())["loops"]}


def test_kernels_of_one_state_count_share_their_loop_objects_and_each_library_stands_alone(cache, compile_calls):
    """The first kernel of a state count compiles its functions and the loop objects (each loop in this CPU's
    build); a second kernel of that count compiles its functions and links: two compiler runs, no loop compiled.
    Each library carries its loops (they run with the loop objects gone) and hides them."""
    (meta_a, source_a), (meta_b, source_b) = _source(*SMALL), _source(*SAME_STATES)
    assert meta_a["states"] == meta_b["states"] == 4 and meta_a["kernel"] != meta_b["kernel"]
    a = build.build_library(source_a, meta_a["kernel"])
    isa = build.native_isa()
    assert _labels(a) == {f"n4-{loop}-{isa}" for loop in build.LOOPS}
    assert len(build.loop_entries()) == len(build.LOOPS) and all(map(build.entry_is_valid, build.loop_entries()))
    assert len(compile_calls) == 2 + len(build.LOOPS)  # the kernel's object, its link, one object per loop
    b = build.build_library(source_b, meta_b["kernel"])
    assert len(compile_calls) == 2 + len(build.LOOPS) + 2  # the second kernel: its object and its link alone
    assert _labels(b) == _labels(a) and len(build.loop_entries()) == len(build.LOOPS)
    for entry in build.loop_entries():
        for path in entry.iterdir():
            path.unlink()
        entry.rmdir()
    for meta, path in ((meta_a, a), (meta_b, b)):
        for integrator in ("native", "rodas"):
            _integrate(meta, path, integrator)
        lib = build.load_library(path)
        for name in ("rhs", "jac", "out", "energy", "motion", "sample", "integrate", "rodas_integrate", "batch"):
            getattr(lib, f"bg_{meta['kernel']}_{name}")  # the kernel contract's names are exported
        for hidden in (f"beamgen_loops_n_4_radau5_run_{isa}", "beamgen_loops_n_4_rhs", "beamgen_loops_n_4_stages"):
            with pytest.raises(AttributeError):
                getattr(lib, hidden)  # the loops' names stay inside each library


@pytest.mark.parametrize("kernel", [SMALL, ("exact", (1, 1, 1, 1))], ids=["vector-stages", "no-stage-function"])
def test_the_linked_library_gives_the_bits_of_the_all_in_one_build(seeded, tmp_path, kernel):
    """The loops in their own translation unit are the same operations (no fast-math): the same rows and step
    statistics as the kernel compiled all in one, for both loops, in the native and the portable build, with the
    vector stage function the loop object reaches at run time (an unrolled kernel) and without one (quadrature)."""
    meta, source = _source(*kernel)
    assert meta["states"] == 4 and (f"{meta['kernel']}_rhs_stages(" in source) == (kernel == SMALL)
    linked = build.build_library(source, meta["kernel"])
    portable = build.portable_library(linked)
    whole = build.build_library(source, meta["kernel"], include_dirs=[_all_in_one_headers(tmp_path)])
    assert len({linked, portable, whole}) == 3
    assert json.loads((whole.parent / "manifest.json").read_text())["isa"] == "as written"
    for integrator in ("native", "rodas"):
        (rows, stats), *others = (_integrate(meta, path, integrator) for path in (whole, linked, portable))
        for rows_b, stats_b in others:
            assert np.array_equal(rows, rows_b) and stats == stats_b


def test_portable_library_builds_both_isa_builds_once_and_is_its_own_portable_build(seeded, monkeypatch):
    meta, source = _source(*SMALL)
    native = build.build_library(source, meta["kernel"])
    portable = build.portable_library(native)
    manifest = json.loads((portable.parent / "manifest.json").read_text())
    assert manifest["isa"] == "portable" and "-DBEAMGEN_AVX2_ONLY" not in manifest["flags"]
    assert manifest["user_flags"] == list(build.effective_cflags())
    if build.native_isa() == "avx2":  # both builds, the AVX2 one shared with the native library
        assert _labels(portable) == {f"n4-{loop}-{isa}" for loop in build.LOOPS for isa in ("base", "avx2")}
        assert _labels(native) < _labels(portable)

    def compiler_must_not_run(*args, **kwargs):
        raise AssertionError("the compiler ran for a library that is cached")

    monkeypatch.setattr(build, "_compile", compiler_must_not_run)
    assert build.portable_library(portable) == portable
    assert build.portable_library(native) == portable
    assert build.build_library(source, meta["kernel"], portable=True) == portable


def test_a_cpu_without_avx2_gets_the_baseline_build_alone(cache, monkeypatch):
    monkeypatch.setattr(build, "_cpu_avx2", [False])
    assert build.native_isa() == "base"
    meta, source = _source(*SMALL)
    path = build.build_library(source, meta["kernel"])
    manifest = json.loads((path.parent / "manifest.json").read_text())
    assert manifest["isa"] == "base" and "-DBEAMGEN_NO_AVX2" in manifest["flags"]
    assert _labels(path) == {f"n4-{loop}-base" for loop in build.LOOPS}
    _integrate(meta, path)


def test_loop_objects_are_keyed_on_compiler_flags_headers_states_and_isa(cache, tmp_path):
    """Whatever reaches a loop object's binary is in its key: the compiler, a flag, an edited header, the state
    count, the ISA build; and nothing of the kernel but its state count (a changed template or feature changes the
    kernel's source, so its library's key, and shares the loops)."""
    cc = build.find_compiler()
    identity, flags, dirs = build.compiler_identity(cc), build.effective_cflags(), [runtime_headers()]
    _, source = _source(*SMALL)
    copy = tmp_path / "headers"
    copy.mkdir()
    for header in runtime_headers().glob("*.h"):
        (copy / header.name).write_bytes(header.read_bytes())
    (copy / "beamgen_rodas5p.h").write_bytes((copy / "beamgen_rodas5p.h").read_bytes() + b"/* edited */\n")

    def keys(source=source, identity=identity, flags=flags, dirs=dirs, isa="portable"):
        loops = build._loops_of(source, dirs)
        objects = build.loop_objects(loops, isa, cc, identity, (*flags, "-DBEAMGEN_LOOPS_EXTERN",
                                                                 *build.ISA_FLAGS[isa]), dirs,
                                     build.headers_digest(dirs))
        return {o.label.split("-", 1)[1]: o.key for o in objects}

    base = keys()
    assert len(set(base.values())) == len(base) == len(build.LOOPS) * (2 if build.native_isa() == "avx2" else 1)
    changed = [keys(identity=identity + " (another)"), keys(flags=(*flags, "-DRADAU5_SCIPY_CONTROLLER")),
               keys(dirs=[copy]), keys(source=source.replace("#define BEAMGEN_FIXED_STATES 4",
                                                             "#define BEAMGEN_FIXED_STATES 6"))]
    for other in changed:
        assert not set(other.values()) & set(base.values())
    assert keys(isa="base")["radau5-base"] != base["radau5-base"]  # built with BEAMGEN_NO_AVX2
    other_kernel = _source(*SAME_STATES)[1]
    assert keys(source=other_kernel) == base and other_kernel != source


def test_a_source_defining_other_loop_macros_is_built_all_in_one():
    """A macro the loops read, defined in the source, would not reach a shared loop object: such a source is
    compiled as written, all in one (a macro from the flags reaches both). So is a source without the loops, or
    compiled without beamgen_loops.h on its include path."""
    _, source = _source(*SMALL)
    dirs = [runtime_headers()]
    assert build._loops_of(source, dirs) == build._Loops(states=4, no_avx2=False)
    assert build._loops_of("#define RADAU5_SCIPY_CONTROLLER 1\n" + source, dirs) is None
    assert build._loops_of(DEMO_SOURCE, dirs) is None
    assert build._loops_of(source, [REPO_ROOT / "tests"]) is None


def _loop_entry(label_part: str) -> pathlib.Path:
    (entry,) = [e for e in build.loop_entries() if label_part in e.name]
    return entry


def _truncate_object(entry):
    data = (entry / "loops.o").read_bytes()
    (entry / "loops.o").write_bytes(data[: len(data) // 2])


def _flip_object_byte(entry):
    data = bytearray((entry / "loops.o").read_bytes())
    data[len(data) // 2] ^= 0xFF
    (entry / "loops.o").write_bytes(bytes(data))


def _half_written_object(entry):
    """As a build killed before its manifest: the object and a temporary, no manifest."""
    (entry / "manifest.json").unlink()
    (entry / ".loops.o.x1y2z3.o").write_bytes(b"\x7fELF partial")


@pytest.mark.parametrize("corrupt", [_truncate_object, _flip_object_byte, _garbage_manifest, _half_written_object,
                                     lambda entry: (entry / "loops.o").unlink()],
                         ids=["truncated", "flipped-byte", "garbage-manifest", "half-written", "missing"])
def test_a_damaged_loop_object_is_rebuilt_and_the_library_keeps_its_bits(seeded, compile_calls, tmp_path, corrupt):
    meta, source = _source(*SMALL)
    first = build.build_library(source, meta["kernel"])
    before = tmp_path / "before.so"  # loaded from a copy: the rebuilt library, at the same path, is loaded afresh
    before.write_bytes(first.read_bytes())
    entry = _loop_entry(f"rodas5p-{build.native_isa()}")
    corrupt(entry)
    assert not build.entry_is_valid(entry)
    for path in first.parent.iterdir():  # the library gone too, so that it is built again from its objects
        path.unlink()
    calls = len(compile_calls)
    rebuilt = build.build_library(source, meta["kernel"])
    assert rebuilt == first and build.entry_is_valid(entry) and build.entry_is_valid(rebuilt.parent)
    assert [c[4] for c in compile_calls[calls:]] == [meta["kernel"], f"loops {entry.name.rsplit('-', 1)[0]}",
                                                     meta["kernel"]]  # its object, the damaged one, the link
    assert sorted(p.name for p in entry.iterdir()) == [".lock", "loops.o", "manifest.json", "source.c"]
    for integrator in ("native", "rodas"):
        rows, stats = _integrate(meta, rebuilt, integrator)
        rows_before, stats_before = _integrate(meta, before, integrator)
        assert np.array_equal(rows, rows_before) and stats == stats_before


def test_the_notice_adds_the_loops_first_build_where_they_are_missing(cache, monkeypatch):
    """The caller's estimate is the kernel's compile with its loops cached (contract.build_seconds); the first
    kernel of a state count adds the loops' first build (contract.loop_build_seconds) and says so."""
    from generator.contract import loop_build_seconds

    said = []
    monkeypatch.setattr(build, "build_notice", lambda what, seconds: said.append((what, seconds)))
    (meta_a, source_a), (meta_b, source_b) = _source(*SMALL), _source(*SAME_STATES)
    build.build_library(source_a, meta_a["kernel"], expected_s=1.5)
    build.build_library(source_b, meta_b["kernel"], expected_s=1.25)
    build.build_library(source_b, meta_b["kernel"], expected_s=1.25)  # cached: nothing to say
    assert said == [(f"compiling kernel {meta_a['kernel']} and the time loops for 4 states (first use",
                     1.5 + loop_build_seconds(4)),
                    (f"compiling kernel {meta_b['kernel']} (first use", 1.25)]
    if build.native_isa() == "avx2":  # without an estimate (portable_library): the loops' baseline build alone
        build.portable_library(build.build_library(source_a, meta_a["kernel"]))
        assert said[2:] == [("compiling the time loops for kernels of 4 states (first use",
                             loop_build_seconds(4, portable=True))]


def test_loop_build_seconds_follows_the_committed_measurement():
    """contract.loop_build_seconds is docs/build-times.json's "loops" at its state counts, linear between them and
    the nearest end outside them; loops for any state count (a tables kernel) take the smallest's."""
    from generator.contract import loop_build_seconds
    from generator.paths import measurement

    table = json.loads(measurement("build-times.json").read_text())["loops"]
    for row in table:
        assert loop_build_seconds(row["states"]) == pytest.approx(row["native_s"], rel=1e-12)
        assert loop_build_seconds(row["states"], portable=True) == pytest.approx(row["portable_s"], rel=1e-12)
    (s0, t0), (s1, t1) = ((r["states"], r["native_s"]) for r in table[:2])
    assert loop_build_seconds((s0 + s1) / 2) == pytest.approx((t0 + t1) / 2, rel=1e-12)
    assert loop_build_seconds(1) == loop_build_seconds(None) == pytest.approx(t0, rel=1e-12)
    assert loop_build_seconds(10 * table[-1]["states"]) == pytest.approx(table[-1]["native_s"], rel=1e-12)
