"""Compile C source to a shared library in a content-addressed cache and load it with ctypes.

This module is on the ready (fast) path: it imports only the standard library and numpy, never SymPy or jinja2.

Cache layout (``cache_dir()``)::

    <cache>/<name>-<key[:16]>/
        lib.so          the shared library
        source.c        the source it was built from (for debuggers and curious readers)
        manifest.json   {"key", "artifact", "sha256", "flags", "compiler", "compiler_identity", "created", ...}
        .lock           flock(2) target serialising concurrent builds of this entry
    <cache>/loops/<n20-radau5-avx2>-<key[:16]>/
        loops.o         one build of one time loop for one state count (beamgen_loops.h), linked into kernels
        source.c, manifest.json, .lock   as above

``key`` is the sha256 of (cache format version, compiler identity, full flag list, source text, included
headers): everything that determines the binary. An entry is valid only if ``manifest.json`` parses, records the
same key, and the sha256 of its artefact (lib.so, loops.o) matches the one it records. Everything is written to a
temporary file in the entry directory and moved into place with ``os.replace``; the manifest is written last, so a
crash at any point leaves either a valid entry or one that is detected as invalid and rebuilt, never one that is
used half-written.

How a kernel library is assembled. A kernel's C source (generator/templates/c/kernel) ends by including
beamgen_integrators.h, whose time loops take about 90 % of a compile that holds them, yet depend on the kernel only
through its state count. So the source is compiled with BEAMGEN_LOOPS_EXTERN (its functions alone, and the entry
points that call the loops), and linked with the loop objects: each time loop (Radau IIA, Rodas5P) in each ISA build,
compiled once for each state count, compiler, flag list and headers, and kept in loops/. They compile in parallel,
one per core, the kernel's own functions beside them. The library stays one self-contained file with the same
exported names, and the same bits: the loops are the same code, in another translation unit, without fast-math.
By default a library is built for this machine's CPU (:func:`native_isa`): on one with AVX2, the hot kernel functions
and the loops in their AVX2 build alone (BEAMGEN_AVX2_ONLY), elsewhere in the baseline build. ``portable=True``
builds both and picks one when called (today's all-in-one default): :func:`portable_library` gives that build of a
cached library, for a library that travels to other machines (a sweep's Dask workers). A source that defines other
loop macros than a kernel does (:data:`LINKABLE_MACROS`) is compiled all in one, as written.

The kernels include the hand-written C of the compiled time loops (generator/runtime/c): its folder is on the
compiler's include path, and the bytes of its headers are part of the key. Loaded functions are called with the
one calling convention of ``generator.runtime.abi`` (arrays as plain addresses).
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import json
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator, Sequence

from ..files import write_atomic
from ..paths import runtime_headers
from ..progress import build_notice
from ..timing import run_killed_after

__all__ = [
    "BuildError",
    "NoCompilerError",
    "DEFAULT_CFLAGS",
    "REQUIRED_CFLAGS",
    "LDLIBS",
    "cache_dir",
    "find_compiler",
    "compiler_identity",
    "effective_cflags",
    "cache_key",
    "build_library",
    "portable_library",
    "native_isa",
    "loop_objects",
    "LoopObject",
    "load_library",
    "entries",
    "loop_entries",
    "entry_is_valid",
]

#: Bump when the cache layout or the meaning of the key changes; old entries are then simply not found.
CACHE_FORMAT = 2

#: Optimising, portable defaults. No -ffast-math (backends are compared to 1e-12), no -march=native (entries may
#: be shared between machines). -std=c99 also turns off FMA contraction in GCC; -ffp-contract=off says so for
#: every compiler, so that C and numpy round the same way. -fno-math-errno changes no result, it only lets
#: sqrt() be inlined. Override with $BEAMGEN_CFLAGS (split like a shell would) or the ``cflags`` argument.
DEFAULT_CFLAGS: tuple[str, ...] = ("-O2", "-fPIC", "-shared", "-std=c99", "-ffp-contract=off", "-fno-math-errno")

#: Flags a shared library cannot do without; appended to user flags that lack them.
REQUIRED_CFLAGS: tuple[str, ...] = ("-fPIC", "-shared")

#: Libraries linked after the source file.
LDLIBS: tuple[str, ...] = ("-lm",)

#: Compilers tried, in order, when $CC is not set.
COMPILER_CANDIDATES: tuple[str, ...] = ("cc", "gcc", "clang")

LIB_NAME = "lib.so"
OBJECT_NAME = "loops.o"
ARTIFACTS = (LIB_NAME, OBJECT_NAME)
MANIFEST_NAME = "manifest.json"
SOURCE_NAME = "source.c"
LOCK_NAME = ".lock"
#: The loop objects' folder in the cache, and the header their translation units include
LOOPS_DIR = "loops"
LOOPS_HEADER = "beamgen_loops.h"
#: The time loops a kernel library links (beamgen_loops.h's BEAMGEN_LOOP_<NAME>), with their names
LOOPS: dict[str, str] = {"radau5": "Radau IIA", "rodas5p": "Rodas5P"}
#: The macros a library of each ISA build is compiled with: "avx2" (the hot functions and loops for AVX2 alone),
#: "base" (the baseline alone), "portable" (both, the AVX2 one picked on a CPU with AVX2)
ISA_FLAGS: dict[str, tuple[str, ...]] = {"avx2": ("-DBEAMGEN_AVX2_ONLY",), "base": ("-DBEAMGEN_NO_AVX2",),
                                         "portable": ()}
#: The loop macros a kernel source may define and still be linked with the shared loop objects: its name prefix, its
#: state count, its vector stage function (which the loops reach at run time) and the tables' baseline build. A
#: source defining another (RADAU5_SCIPY_CONTROLLER, ...) before the include is compiled all in one, as written;
#: flags (-D...) reach the loop objects too.
LINKABLE_MACROS = frozenset({"BEAMGEN_PREFIX", "BEAMGEN_FIXED_STATES", "BEAMGEN_NO_AVX2", "BEAMGEN_HAVE_RHS_STAGES",
                             "BEAMGEN_RHS_STAGES_WORK", "BEAMGEN_OUTPUTS", "BEAMGEN_DRIVEN"})
_INTEGRATORS_RE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"beamgen_integrators\.h"', re.MULTILINE)
_LOOP_MACRO_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+((?:BEAMGEN|RADAU5|RODAS5P)_\w+)", re.MULTILINE)
_STATES_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+BEAMGEN_FIXED_STATES[ \t]+(\d+)\b", re.MULTILINE)
_NO_AVX2_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+BEAMGEN_NO_AVX2\b", re.MULTILINE)
_DRIVEN_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+BEAMGEN_DRIVEN\b", re.MULTILINE)

#: Longest compiler stderr quoted in a BuildError (the first errors are the useful ones).
MAX_STDERR_CHARS = 4000
COMPILE_TIMEOUT_S = int(os.environ.get("BEAMGEN_COMPILE_TIMEOUT", "1200"))

_NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")
_PROBE_SOURCE = "int beamgen_probe(int x) { return x + 1; }\n"


class BuildError(Exception):
    """A kernel could not be built or cached. The message quotes the compiler's own stderr when it failed."""


class NoCompilerError(BuildError):
    """No working C compiler was found ($CC, else cc, gcc, clang on PATH)."""


# ---------------------------------------------------------------------------------------------------------------
# Cache directory and compiler discovery
# ---------------------------------------------------------------------------------------------------------------


def cache_dir() -> pathlib.Path:
    """$BEAMGEN_CACHE_DIR if set, else $XDG_CACHE_HOME/beamgen, else ~/.cache/beamgen. Not created here."""
    explicit = os.environ.get("BEAMGEN_CACHE_DIR")
    if explicit:
        return pathlib.Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = pathlib.Path(xdg).expanduser() if xdg else pathlib.Path.home() / ".cache"
    return base / "beamgen"


_compiler_cache: dict[tuple[str | None, str | None], str] = {}
_identity_cache: dict[tuple[str, str], str] = {}


def _probe(cc: str) -> str | None:
    """Compile a trivial shared library with ``cc``; return None if it works, else a one-line reason."""
    with tempfile.TemporaryDirectory(prefix="beamgen-probe-") as tmp:
        src = os.path.join(tmp, "probe.c")
        out = os.path.join(tmp, "probe.so")
        with open(src, "w", encoding="utf-8") as fh:
            fh.write(_PROBE_SOURCE)
        try:
            proc = subprocess.run(
                [cc, *REQUIRED_CFLAGS, "-o", out, src],
                stdin=subprocess.DEVNULL,
                capture_output=True,
                text=True,
                timeout=60,
            )
        except (OSError, subprocess.SubprocessError) as exc:
            return f"cannot run: {exc}"
        if proc.returncode != 0 or not os.path.exists(out):
            first = (proc.stderr or proc.stdout or "").strip().splitlines()
            return f"exit {proc.returncode}" + (f": {first[0]}" if first else "")
    return None


def find_compiler() -> str:
    """Absolute path of a working C compiler.

    $CC is used if set (a program name or path; if it does not work that is an error, no silent fallback).
    Otherwise the first of cc, gcc, clang on PATH that compiles a trivial shared library. The answer is cached
    per process for the current ($CC, $PATH). Raises NoCompilerError with a one-line message.
    """
    env_cc = os.environ.get("CC") or None
    env_path = os.environ.get("PATH")
    memo_key = (env_cc, env_path)
    if memo_key in _compiler_cache:
        return _compiler_cache[memo_key]

    if env_cc is not None:
        resolved = shutil.which(env_cc)
        if resolved is None:
            raise NoCompilerError(f"no working C compiler: CC={env_cc!r} is not an executable on PATH")
        reason = _probe(resolved)
        if reason is not None:
            raise NoCompilerError(f"no working C compiler: CC={env_cc!r} failed on a trivial file ({reason})")
        found = resolved
    else:
        tried = []
        found = None
        for name in COMPILER_CANDIDATES:
            resolved = shutil.which(name)
            if resolved is None:
                tried.append(f"{name}: not on PATH")
                continue
            reason = _probe(resolved)
            if reason is None:
                found = resolved
                break
            tried.append(f"{name}: {reason}")
        if found is None:
            raise NoCompilerError(
                "no working C compiler found (set $CC or install cc/gcc/clang; tried " + "; ".join(tried) + ")"
            )
    _compiler_cache[memo_key] = found
    return found


def compiler_identity(cc: str) -> str:
    """'<resolved path> :: <first line of `cc --version`>', cached per process. Part of the cache key."""
    resolved = shutil.which(cc) or cc
    resolved = os.path.realpath(resolved)
    memo_key = (cc, resolved)
    if memo_key in _identity_cache:
        return _identity_cache[memo_key]
    try:
        proc = subprocess.run(
            [cc, "--version"], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60
        )
    except (OSError, subprocess.SubprocessError) as exc:
        raise NoCompilerError(f"cannot run C compiler {cc!r}: {exc}") from exc
    lines = (proc.stdout or proc.stderr or "").strip().splitlines()
    version = lines[0].strip() if lines else f"unknown version (exit {proc.returncode})"
    identity = f"{resolved} :: {version}"
    _identity_cache[memo_key] = identity
    return identity


def effective_cflags(cflags: Sequence[str] | None = None) -> tuple[str, ...]:
    """The flag list used: ``cflags`` if given, else shlex-split $BEAMGEN_CFLAGS if set, else DEFAULT_CFLAGS;
    REQUIRED_CFLAGS missing from it are appended."""
    if cflags is not None:
        flags = list(cflags)
    elif os.environ.get("BEAMGEN_CFLAGS") is not None:
        flags = shlex.split(os.environ["BEAMGEN_CFLAGS"])
    else:
        flags = list(DEFAULT_CFLAGS)
    for required in REQUIRED_CFLAGS:
        if required not in flags:
            flags.append(required)
    return tuple(flags)


def headers_digest(include_dirs: Sequence[pathlib.Path]) -> str:
    """sha256 over the names and bytes of the headers (*.h) in ``include_dirs``: a source that includes them
    builds to another binary when one changes."""
    digest = hashlib.sha256()
    for directory in include_dirs:
        for path in sorted(pathlib.Path(directory).glob("*.h")):
            digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def cache_key(source: str, identity: str, flags: Sequence[str], headers: str = "") -> str:
    """sha256 (hex) of everything that determines the binary (``headers``: :func:`headers_digest`)."""
    payload = json.dumps(
        {"format": CACHE_FORMAT, "compiler": identity, "flags": list(flags), "ldlibs": list(LDLIBS), "source": source,
         "headers": headers},
        sort_keys=True,
        ensure_ascii=False,
        separators=(",", ":"),
    )
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------------------------------------------------
# Cache entries
# ---------------------------------------------------------------------------------------------------------------


def _sha256_file(path: pathlib.Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _read_manifest(entry: pathlib.Path) -> dict | None:
    try:
        with open(entry / MANIFEST_NAME, encoding="utf-8") as fh:
            manifest = json.load(fh)
    except (OSError, ValueError):
        return None
    return manifest if isinstance(manifest, dict) else None


def entry_is_valid(entry: pathlib.Path, key: str | None = None) -> bool:
    """True if ``entry`` has a parseable manifest (with ``key``, if given) and its artefact (lib.so, or loops.o of
    a loop object) matches the sha256 the manifest records."""
    entry = pathlib.Path(entry)
    manifest = _read_manifest(entry)
    if manifest is None:
        return False
    recorded_key = manifest.get("key")
    if not isinstance(recorded_key, str) or (key is not None and recorded_key != key):
        return False
    if not entry.name.endswith("-" + recorded_key[:16]) or manifest.get("artifact") not in ARTIFACTS:
        return False
    try:
        return _sha256_file(entry / manifest["artifact"]) == manifest.get("sha256")
    except OSError:
        return False


def _entry_dirs(root: pathlib.Path) -> list[pathlib.Path]:
    try:
        return sorted(p for p in root.iterdir() if p.is_dir() and (p / LOCK_NAME).exists())
    except OSError:
        return []


def entries() -> list[pathlib.Path]:
    """The libraries' entry directories in the cache (valid or not), sorted by name. Empty if the cache does not
    exist."""
    return _entry_dirs(cache_dir())


def loop_entries() -> list[pathlib.Path]:
    """The loop objects' entry directories (cache_dir()/loops), valid or not, sorted by name."""
    return _entry_dirs(cache_dir() / LOOPS_DIR)


def _unlink_quietly(path) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def _trim(text: str, limit: int = MAX_STDERR_CHARS) -> str:
    text = text.strip()
    if len(text) <= limit:
        return text
    return text[:limit].rstrip() + f"\n... ({len(text) - limit} more characters of compiler output)"


def _compile(cc: str, flags: Sequence[str], source_path: str, out_path: str, name: str,
             include_dirs: Sequence[pathlib.Path] = (), *, objects: Sequence[str] = (),
             compile_only: bool = False) -> None:
    """Run the compiler (list arguments, no shell, no chdir): ``source_path`` (and ``objects``) to a shared library,
    or to an object with ``compile_only``. Raises BuildError quoting its stderr."""
    cmd = [cc, *flags, *(f"-I{d}" for d in include_dirs), *(["-c"] if compile_only else []), "-o", out_path,
           source_path, *objects, *(() if compile_only else LDLIBS)]
    try:
        proc = run_killed_after(cmd, COMPILE_TIMEOUT_S)  # the driver's cc1 and as die with it on a timeout
    except OSError as exc:
        raise BuildError(f"could not run the C compiler for {name!r}: {exc}") from exc
    if proc is None:
        raise BuildError(f"the C compiler did not finish building {name!r} within {COMPILE_TIMEOUT_S} s")
    if proc.returncode != 0:
        output = _trim(proc.stderr or proc.stdout or "(no output)")
        raise BuildError(
            f"C compiler failed (exit {proc.returncode}) building {name!r}\n"
            f"command: {shlex.join(cmd)}\n{output}"
        )


def _unwritable(directory: pathlib.Path, exc: OSError) -> BuildError:
    reason = exc.strerror or type(exc).__name__
    return BuildError(f"kernel cache directory {str(directory)!r} is not writable ({reason}); set BEAMGEN_CACHE_DIR")


@contextmanager
def _locked(entry: pathlib.Path, root: pathlib.Path) -> Iterator[None]:
    """The entry's flock, held in the block (the entry directory is created first)."""
    try:
        entry.mkdir(parents=True, exist_ok=True)
        lock_fd = os.open(entry / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise _unwritable(root, exc) from exc
    try:
        fcntl.flock(lock_fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(lock_fd)  # releases the flock


# ---------------------------------------------------------------------------------------------------------------
# The time loops, compiled once for each state count (beamgen_loops.h)
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LoopObject:
    """One build of one time loop for the kernels of one state count: its source, flags, key and entry."""

    label: str  # e.g. "n20-radau5-avx2"
    source: str
    flags: tuple[str, ...]
    key: str
    entry: pathlib.Path

    @property
    def path(self) -> pathlib.Path:
        return self.entry / OBJECT_NAME


@dataclass(frozen=True)
class _Loops:
    """What a kernel source tells its time loops (beamgen_loops.h): its state count (None: any) and whether it
    asks for the baseline build alone."""

    states: int | None
    no_avx2: bool
    #: a driven hub's kernel (beamgen_driven.h): its loops read the motion program's channels as they stand
    driven: bool = False


def _loops_of(source: str, include_dirs: Sequence[pathlib.Path]) -> _Loops | None:
    """The loop configuration of a kernel source that can be linked with the loop objects; None for a source to
    compile all in one: one that does not include beamgen_integrators.h, defines other loop macros than
    :data:`LINKABLE_MACROS`, or is compiled without beamgen_loops.h on its include path."""
    if not _INTEGRATORS_RE.search(source) or not any((pathlib.Path(d) / LOOPS_HEADER).is_file()
                                                     for d in include_dirs):
        return None
    if not set(_LOOP_MACRO_RE.findall(source)) <= LINKABLE_MACROS:
        return None
    states = _STATES_RE.findall(source)  # the last: a driven kernel's source holds its base kernel's before its own
    return _Loops(int(states[-1]) if states else None, bool(_NO_AVX2_RE.search(source)),
                  bool(_DRIVEN_RE.search(source)))


_cpu_avx2: list[bool] = []


def native_isa() -> str:
    """The ISA build of a library for this machine: "avx2" where the CPU has AVX2 (its flags in /proc/cpuinfo,
    which list what the operating system enables), else "base"."""
    if not _cpu_avx2:
        try:
            with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
                flags = next((line for line in fh if line.startswith("flags")), "")
        except OSError:
            flags = ""
        _cpu_avx2.append("avx2" in flags.split())
    return "avx2" if _cpu_avx2[0] else "base"


_avx2_memo: dict[tuple, bool] = {}


def _has_avx2_build(cc: str, flags: Sequence[str], include_dirs: Sequence[pathlib.Path], no_avx2: bool) -> bool:
    """Whether this compiler and flags give the time loops their AVX2 build (beamgen_support.h defines BEAMGEN_AVX2:
    GCC on x86-64 Linux, without BEAMGEN_NO_AVX2): asked of the preprocessor, once per process."""
    memo_key = (cc, tuple(flags), tuple(str(d) for d in include_dirs), no_avx2)
    if memo_key not in _avx2_memo:
        probe = ("#define BEAMGEN_PREFIX beamgen_probe\n" + ("#define BEAMGEN_NO_AVX2 1\n" if no_avx2 else "")
                 + '#include "beamgen_support.h"\n#ifdef BEAMGEN_AVX2\nbeamgen_avx2_build\n#endif\n')
        cmd = [cc, *(f for f in flags if f != "-shared"), *(f"-I{d}" for d in include_dirs), "-E", "-P", "-x", "c",
               "-"]
        try:
            proc = subprocess.run(cmd, input=probe, capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.SubprocessError) as exc:
            raise BuildError(f"could not run the C preprocessor: {exc}") from exc
        if proc.returncode != 0:
            raise BuildError(f"C preprocessor failed (exit {proc.returncode})\ncommand: {shlex.join(cmd)}\n"
                             f"{_trim(proc.stderr or '(no output)')}")
        _avx2_memo[memo_key] = "beamgen_avx2_build" in proc.stdout
    return _avx2_memo[memo_key]


def loop_objects(loops: _Loops, isa: str, cc: str, identity: str, flags: Sequence[str],
                 include_dirs: Sequence[pathlib.Path], headers: str) -> list[LoopObject]:
    """The loop objects a kernel library of ``isa`` ("avx2", "base", "portable") links, for a kernel whose source
    says ``loops`` and which is compiled with ``flags`` (the library's, with BEAMGEN_LOOPS_EXTERN and the ISA's
    macro)."""
    own = tuple(f for f in flags if f not in ("-DBEAMGEN_LOOPS_EXTERN", "-DBEAMGEN_AVX2_ONLY"))
    if isa == "base" or not _has_avx2_build(cc, flags, include_dirs, loops.no_avx2):
        builds = ("base",)
    else:
        builds = ("avx2",) if isa == "avx2" else ("base", "avx2")
    n = "any" if loops.states is None else str(loops.states)
    objects = []
    for loop, title in LOOPS.items():
        for build in builds:
            lines = [f"/* The {title} loop, {build} build, of the kernels with {n} states (beamgen_loops.h) */"]
            if loops.states is not None:
                lines.append(f"#define BEAMGEN_FIXED_STATES {loops.states}")
            if loops.no_avx2:
                lines.append("#define BEAMGEN_NO_AVX2 1")
            if loops.driven:
                lines.append("#define BEAMGEN_DRIVEN 1")
            lines.append(f"#define BEAMGEN_LOOP_{loop.upper()} 1")
            if build == "avx2":
                lines.append("#define BEAMGEN_LOOP_AVX2 1")
            lines.append(f'#include "{LOOPS_HEADER}"')
            source = "\n".join(lines) + "\n"
            key = cache_key(source, identity, (*own, "-c"), headers)
            label = f"n{n}-{loop}-{build}" + ("-driven" if loops.driven else "")
            objects.append(LoopObject(label, source, own, key, cache_dir() / LOOPS_DIR / f"{label}-{key[:16]}"))
    return objects


def _build_object(obj: LoopObject, cc: str, identity: str, include_dirs: Sequence[pathlib.Path]) -> None:
    """A valid entry for ``obj``, compiled now unless one exists (its own lock: two kernels of its state count built
    at once compile it once)."""
    if entry_is_valid(obj.entry, obj.key):
        return
    with _locked(obj.entry, cache_dir()):
        if not entry_is_valid(obj.entry, obj.key):
            _build_entry(obj.entry, obj.source, f"loops {obj.label}", cc, identity, obj.flags, obj.key, include_dirs,
                         artifact=OBJECT_NAME)


# ---------------------------------------------------------------------------------------------------------------
# Building a library
# ---------------------------------------------------------------------------------------------------------------


def build_library(source: str, name: str, cflags: Sequence[str] | None = None,
                  include_dirs: Sequence[pathlib.Path] | None = None, *,
                  expected_s: float | None = None, portable: bool = False) -> pathlib.Path:
    """Path of ``lib.so`` built from ``source``, from the cache if a valid entry exists, else compiled now.

    ``include_dirs`` (default: the time loops' headers, generator/runtime/c) are on the include path, and their
    headers' bytes are part of the key. A kernel source is linked with the shared loop objects (module docstring),
    built for this machine's CPU, or for any x86-64 CPU with ``portable``.

    ``name`` (letters, digits, ``_.-``) only labels the entry directory. Concurrent builds of the same entry, in
    threads or processes, are serialised by an flock on the entry's lock file: one compiles, the others then find
    the valid entry (the same for each loop object). Raises NoCompilerError, BuildError (compiler failed;
    unwritable cache, naming the directory).

    A compile that a caller expects to take ``expected_s`` seconds (contract.build_seconds: with the loops cached)
    is announced first (:func:`generator.progress.build_notice`), with the first build of its loop objects where
    they are missing (contract.loop_build_seconds); without ``expected_s``, only a loop build is announced (a
    caller that announced the kernel's build already, or a benchmark that reports its own progress).
    """
    if not _NAME_RE.match(name):
        raise ValueError(f"kernel name {name!r} must match {_NAME_RE.pattern}")
    cc = find_compiler()
    identity = compiler_identity(cc)
    user_flags = flags = effective_cflags(cflags)
    include_dirs = [runtime_headers()] if include_dirs is None else [pathlib.Path(d) for d in include_dirs]
    loops = _loops_of(source, include_dirs)
    isa = "portable" if portable else native_isa()
    if loops is not None:
        flags = (*flags, "-DBEAMGEN_LOOPS_EXTERN", *ISA_FLAGS[isa])
    headers = headers_digest(include_dirs)
    key = cache_key(source, identity, flags, headers)
    root = cache_dir()
    entry = root / f"{name}-{key[:16]}"
    lib_path = entry / LIB_NAME

    if entry_is_valid(entry, key):  # fast path: no lock, no writes (works on a read-only cache)
        return lib_path

    with _locked(entry, root):
        if entry_is_valid(entry, key):  # another process finished it while we waited
            return lib_path
        objects = [] if loops is None else loop_objects(loops, isa, cc, identity, flags, include_dirs, headers)
        _announce(name, expected_s, loops, [o for o in objects if not entry_is_valid(o.entry, o.key)], isa)
        _build_entry(entry, source, name, cc, identity, flags, key, include_dirs, objects=objects,
                     extra={"isa": isa if loops is not None else "as written", "user_flags": list(user_flags),
                            "loops": [{"label": o.label, "key": o.key} for o in objects]})
    return lib_path


def portable_library(path) -> pathlib.Path:
    """The portable build (both ISA builds, one picked when called) of the cached library at ``path``: ``path``
    itself where it is one, else built now from the entry's source and flags (its loop objects cached as any)."""
    entry = pathlib.Path(path).parent
    manifest = _read_manifest(entry)
    if manifest is None or manifest.get("isa") not in ("avx2", "base"):
        return pathlib.Path(path)
    return build_library((entry / SOURCE_NAME).read_text(encoding="utf-8"), manifest["name"], manifest["user_flags"],
                         manifest["include_dirs"], portable=True)


def _announce(name: str, expected_s: float | None, loops: _Loops | None, missing: Sequence[LoopObject],
              isa: str) -> None:
    """The build notice: the kernel's compile where the caller expects one, and the first build of its loop
    objects where they are missing."""
    from ..contract import loop_build_seconds

    if missing:
        n = "any number of" if loops.states is None else str(loops.states)
        seconds = loop_build_seconds(loops.states, portable=isa == "portable")
        if expected_s is None:
            build_notice(f"compiling the time loops for kernels of {n} states (first use", seconds)
        else:
            build_notice(f"compiling kernel {name} and the time loops for {n} states (first use", expected_s + seconds)
    elif expected_s is not None:
        build_notice(f"compiling kernel {name} (first use", expected_s)


def _build_entry(entry, source, name, cc, identity, flags, key, include_dirs, *, artifact: str = LIB_NAME,
                 objects: Sequence[LoopObject] = (), extra: dict | None = None) -> None:
    """Compile into temporaries inside ``entry`` and move them into place; the manifest goes last. Lock held.

    With ``objects`` (a kernel linked with the loop objects): the source is compiled to an object while the missing
    loop objects compile, each in its own entry, one compiler per core; then the library is linked."""
    _unlink_quietly(entry / MANIFEST_NAME)  # whatever is there is invalid: make sure it stays so until the end
    for stale in entry.glob(".*"):  # a killed build's temporaries: only a build holding the lock writes them
        if stale.name != LOCK_NAME:
            _unlink_quietly(stale)
    tmp_paths = []
    try:
        try:
            fd, src_tmp = tempfile.mkstemp(dir=entry, prefix=".source.", suffix=".c")
            tmp_paths.append(src_tmp)
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(source)
            suffix = pathlib.Path(artifact).suffix
            fd, out_tmp = tempfile.mkstemp(dir=entry, prefix=f".{artifact}.", suffix=suffix)
            tmp_paths.append(out_tmp)
            os.close(fd)
            if objects:
                fd, own_tmp = tempfile.mkstemp(dir=entry, prefix=".kernel.", suffix=".o")
                tmp_paths.append(own_tmp)
                os.close(fd)
        except OSError as exc:
            raise _unwritable(entry, exc) from exc

        if objects:
            jobs = [lambda: _compile(cc, flags, src_tmp, own_tmp, name, include_dirs, compile_only=True)]
            jobs += [lambda o=o: _build_object(o, cc, identity, include_dirs) for o in objects]
            with ThreadPoolExecutor(max_workers=min(len(jobs), _cores())) as pool:
                for future in [pool.submit(job) for job in jobs]:
                    future.result()  # the first failure, with the compiler's message
            _compile(cc, flags, own_tmp, out_tmp, name, objects=[str(o.path) for o in objects])
        else:
            _compile(cc, flags, src_tmp, out_tmp, name, include_dirs, compile_only=artifact == OBJECT_NAME)
        sha = _sha256_file(pathlib.Path(out_tmp))
        os.chmod(out_tmp, 0o755 if artifact == LIB_NAME else 0o644)
        os.chmod(src_tmp, 0o644)
        os.replace(out_tmp, entry / artifact)
        os.replace(src_tmp, entry / SOURCE_NAME)
        manifest = {
            "format": CACHE_FORMAT,
            "name": name,
            "key": key,
            "artifact": artifact,
            "sha256": sha,
            "flags": list(flags),
            "ldlibs": list(LDLIBS),
            "include_dirs": [str(d) for d in include_dirs],
            "compiler": cc,
            "compiler_identity": identity,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            **(extra or {}),
        }
        write_atomic(entry / MANIFEST_NAME, json.dumps(manifest, indent=2, sort_keys=True) + "\n", fsync=True)
    finally:
        for tmp in tmp_paths:
            _unlink_quietly(tmp)


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------------------------------------------


def load_library(path) -> ctypes.CDLL:
    """ctypes.CDLL of a built library (normally the path ``build_library`` returned)."""
    try:
        return ctypes.CDLL(os.fspath(path))
    except OSError as exc:
        raise BuildError(f"cannot load shared library {os.fspath(path)!r}: {exc}") from exc
