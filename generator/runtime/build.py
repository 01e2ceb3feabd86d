"""Compile C source to a shared library in a content-addressed cache and load it with ctypes.

This module is on the ready (fast) path: it imports only the standard library and numpy, never SymPy or jinja2.

Cache layout (``cache_dir()``)::

    <cache>/<name>-<key[:16]>/
        lib.so          the shared library
        source.c        the source it was built from (for debuggers and curious readers)
        manifest.json   {"key", "lib_sha256", "flags", "compiler", "compiler_identity", "created", ...}
        .lock           flock(2) target serialising concurrent builds of this entry

``key`` is the sha256 of (cache format version, compiler identity, full flag list, source text, included
headers): everything that determines the binary. An entry is valid only if ``manifest.json`` parses, records the same key, and the sha256 of
``lib.so`` matches the one it records. Everything is written to a temporary file in the entry directory and moved
into place with ``os.replace``; the manifest is written last, so a crash at any point leaves either a valid entry or
one that is detected as invalid and rebuilt, never one that is loaded half-written.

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
from typing import Sequence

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
    "load_library",
    "entries",
    "entry_is_valid",
]

#: Bump when the cache layout or the meaning of the key changes; old entries are then simply not found.
CACHE_FORMAT = 1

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
MANIFEST_NAME = "manifest.json"
SOURCE_NAME = "source.c"
LOCK_NAME = ".lock"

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
    """True if ``entry`` has a parseable manifest (with ``key``, if given) and lib.so matches its sha256."""
    entry = pathlib.Path(entry)
    manifest = _read_manifest(entry)
    if manifest is None:
        return False
    recorded_key = manifest.get("key")
    if not isinstance(recorded_key, str) or (key is not None and recorded_key != key):
        return False
    if not entry.name.endswith("-" + recorded_key[:16]):
        return False
    try:
        return _sha256_file(entry / LIB_NAME) == manifest.get("lib_sha256")
    except OSError:
        return False


def entries() -> list[pathlib.Path]:
    """All entry directories in the cache (valid or not), sorted by name. Empty if the cache does not exist."""
    root = cache_dir()
    try:
        return sorted(p for p in root.iterdir() if p.is_dir() and (p / LOCK_NAME).exists())
    except OSError:
        return []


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
             include_dirs: Sequence[pathlib.Path] = ()) -> None:
    """Run the compiler (list arguments, no shell, no chdir). Raises BuildError quoting its stderr."""
    cmd = [cc, *flags, *(f"-I{d}" for d in include_dirs), "-o", out_path, source_path, *LDLIBS]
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


def build_library(source: str, name: str, cflags: Sequence[str] | None = None,
                  include_dirs: Sequence[pathlib.Path] | None = None, *,
                  expected_s: float | None = None) -> pathlib.Path:
    """Path of ``lib.so`` built from ``source``, from the cache if a valid entry exists, else compiled now.

    ``include_dirs`` (default: the time loops' headers, generator/runtime/c) are on the include path, and their
    headers' bytes are part of the key.

    ``name`` (letters, digits, ``_.-``) only labels the entry directory. Concurrent builds of the same entry, in
    threads or processes, are serialised by an flock on the entry's lock file: one compiles, the others then find
    the valid entry. Raises NoCompilerError, BuildError (compiler failed; unwritable cache, naming the directory).

    A compile that a caller expects to take ``expected_s`` seconds (contract.build_seconds) is announced first
    (:func:`generator.progress.build_notice`); without it, nothing is said (a caller that announced the whole
    build already, or a benchmark that reports its own progress).
    """
    if not _NAME_RE.match(name):
        raise ValueError(f"kernel name {name!r} must match {_NAME_RE.pattern}")
    cc = find_compiler()
    identity = compiler_identity(cc)
    flags = effective_cflags(cflags)
    include_dirs = [runtime_headers()] if include_dirs is None else [pathlib.Path(d) for d in include_dirs]
    key = cache_key(source, identity, flags, headers_digest(include_dirs))
    root = cache_dir()
    entry = root / f"{name}-{key[:16]}"
    lib_path = entry / LIB_NAME

    if entry_is_valid(entry, key):  # fast path: no lock, no writes (works on a read-only cache)
        return lib_path

    try:
        entry.mkdir(parents=True, exist_ok=True)
        lock_fd = os.open(entry / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise _unwritable(root, exc) from exc
    try:
        fcntl.flock(lock_fd, fcntl.LOCK_EX)
        if entry_is_valid(entry, key):  # another process finished it while we waited
            return lib_path
        if expected_s is not None:
            build_notice(f"compiling kernel {name} (first use", expected_s)
        _build_entry(entry, source, name, cc, identity, flags, key, include_dirs)
    finally:
        os.close(lock_fd)  # releases the flock
    return lib_path


def _build_entry(entry, source, name, cc, identity, flags, key, include_dirs) -> None:
    """Compile into temporaries inside ``entry`` and move them into place; the manifest goes last. Lock held."""
    _unlink_quietly(entry / MANIFEST_NAME)  # whatever is there is invalid: make sure it stays so until the end
    tmp_paths = []
    try:
        try:
            fd, src_tmp = tempfile.mkstemp(dir=entry, prefix=".source.", suffix=".c")
            tmp_paths.append(src_tmp)
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(source)
            fd, lib_tmp = tempfile.mkstemp(dir=entry, prefix=".lib.", suffix=".so")
            tmp_paths.append(lib_tmp)
            os.close(fd)
        except OSError as exc:
            raise _unwritable(entry, exc) from exc

        _compile(cc, flags, src_tmp, lib_tmp, name, include_dirs)
        lib_sha = _sha256_file(pathlib.Path(lib_tmp))
        os.chmod(lib_tmp, 0o755)
        os.chmod(src_tmp, 0o644)
        os.replace(lib_tmp, entry / LIB_NAME)
        os.replace(src_tmp, entry / SOURCE_NAME)
        manifest = {
            "format": CACHE_FORMAT,
            "name": name,
            "key": key,
            "lib_sha256": lib_sha,
            "flags": list(flags),
            "ldlibs": list(LDLIBS),
            "compiler": cc,
            "compiler_identity": identity,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        write_atomic(entry / MANIFEST_NAME, json.dumps(manifest, indent=2, sort_keys=True) + "\n", fsync=True)
    finally:
        for tmp in tmp_paths:
            _unlink_quietly(tmp)


# ---------------------------------------------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------------------------------------------


def load_library(path) -> ctypes.CDLL:
    """ctypes.CDLL of a built library (normally the path ``build_library`` returned)."""
    try:
        return ctypes.CDLL(os.fspath(path))
    except OSError as exc:
        raise BuildError(f"cannot load shared library {os.fspath(path)!r}: {exc}") from exc
