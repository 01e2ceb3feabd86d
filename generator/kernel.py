"""Load a ready kernel: from ``generated/``, from the source cache, or freshly generated.

The ready path (a kernel already in ``generated/`` or in the cache) imports neither SymPy nor jinja2 and does
no derivation; only a miss imports ``emit``. Each kernel's ``.json`` records the sha256 of its ``.c`` and
``.py`` files, so a truncated or edited file is detected and the kernel regenerated into the cache.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib.util
import json
import os
import sys
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from . import __version__, build

REPO_GENERATED = Path(__file__).resolve().parent.parent / "generated"


def generated_dir() -> Path:
    if REPO_GENERATED.is_dir():
        return REPO_GENERATED
    from importlib.resources import files

    return Path(str(files("generator.generated")))


def source_cache_dir() -> Path:
    return build.cache_dir() / "source"


#: Kernel forms: ``unrolled`` prints every term as straight-line code after CSE (fastest per call while the
#: compiler copes); ``tables`` keeps the equations as coefficient tables walked by loops (``tables``), which
#: generates and compiles in seconds at any mode count. ``auto`` picks tables above TABLES_ABOVE coordinates.
FORMS = ("auto", "unrolled", "tables")
TABLES_ABOVE = 16


def resolve_form(method: str, counts, form: str = "auto") -> str:
    """The form a kernel is emitted in: ``auto`` becomes tables when mu1 + mu2 > TABLES_ABOVE."""
    if form not in FORMS:
        raise ValueError(f"unknown kernel form {form!r} (known: {', '.join(FORMS)})")
    if form != "auto":
        return form
    mu1, mu2 = (int(c) for c in list(counts)[:2])
    return "tables" if mu1 + mu2 > TABLES_ABOVE else "unrolled"


def kernel_name(method: str, counts, scene: str | None = None, form: str = "auto") -> str:
    """e.g. mixed_5_5_5_5; the strain counts nu1, nu2 exist only for the mixed method (nnc_5_5).

    Tables-form kernels carry the suffix ``_tables`` (mixed_20_20_20_20_tables).
    """
    counts = [int(c) for c in counts]
    base = f"{method}_" + "_".join(str(c) for c in (counts if method == "mixed" else counts[:2]))
    base += "_tables" if resolve_form(method, counts, form) == "tables" else ""
    return base if scene is None else f"{base}__{scene.replace('-', '_').replace('.', '_')}"


def scene_tag(scene) -> str:
    """Name + fingerprint of what a specialised kernel folds in (beam, supports, bases, output point, profile)."""
    b = scene.beam
    data = repr((b.rho, b.E, b.A, b.I, b.L, scene.supports, scene.strain_basis1, scene.strain_basis2,
                 scene.output_x, scene.motion.profile, scene.motion.uses_translation))
    return f"{scene.name[:24]}-{_sha(data)[:10]}"


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def with_hashes(files: dict[str, str]) -> dict[str, str]:
    """Add the sha256 of the .c and .py sources to the kernel's .json (written last)."""
    name = next(k[:-5] for k in files if k.endswith(".json"))
    meta = json.loads(files[f"{name}.json"])
    meta["sha256"] = {ext: _sha(files[f"{name}.{ext}"]) for ext in ("c", "py")}
    out = dict(files)
    out[f"{name}.json"] = json.dumps(meta, sort_keys=True, indent=1) + "\n"
    return out


@lru_cache(maxsize=1)
def generator_fingerprint() -> str:
    """sha256 over the generator's Python sources and templates, the code that writes a kernel.

    A kernel in the source cache records it (``<name>.made-by``), and is stale once the code has changed, even
    at the same version number. generated/ is not checked this way: the golden test keeps it current."""
    from .templating import template_root

    package, templates = Path(__file__).resolve().parent, template_root()
    roots = [package] if package in templates.parents else [package, templates]  # installed: inside the package
    digest = hashlib.sha256()
    for root in roots:
        for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".j2") and "__pycache__" not in p.parts):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


MADE_BY = "made-by"  # extension of the cache file that holds generator_fingerprint()


def _read_valid(directory: Path, name: str, made_by: str | None = None) -> tuple[dict, dict[str, str]] | None:
    """The kernel's meta and sources if all three files exist and match their recorded hashes, and, with
    ``made_by``, if the entry was written by the code with that fingerprint."""
    try:
        meta = json.loads((directory / f"{name}.json").read_text())
        sources = {ext: (directory / f"{name}.{ext}").read_text() for ext in ("c", "py")}
        if made_by is not None and (directory / f"{name}.{MADE_BY}").read_text() != made_by:
            return None
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    hashes = meta.get("sha256", {}) if isinstance(meta, dict) else {}
    if any(hashes.get(ext) != _sha(text) for ext, text in sources.items()):
        return None
    if meta.get("generator") != __version__:  # made by another generator: its runtime may differ (tables_numpy)
        return None
    return meta, sources


def write_to_source_cache(name: str, files: dict[str, str]) -> None:
    """A generated kernel's files into the source cache, with the fingerprint of the code that wrote them."""
    write_atomic(source_cache_dir(), dict(files, **{f"{name}.{MADE_BY}": generator_fingerprint()}))


def write_atomic(directory: Path, files: dict[str, str]) -> None:
    """Write files so a reader never sees a partial one: temp file in the same directory, then rename.

    The .json goes last: it holds the hashes that make the entry valid.
    """
    directory.mkdir(parents=True, exist_ok=True)
    for fname in sorted(files, key=lambda f: f.endswith(".json")):
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{fname}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(files[fname])
            os.replace(tmp, directory / fname)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def kernel_sources(method: str, counts, scene=None, specialize: bool = False,
                   form: str = "auto") -> tuple[dict, dict[str, str], str]:
    """(meta, {"c": text, "py": text}, where) for a kernel, generating it only when no valid copy exists."""
    form = resolve_form(method, counts, form)
    name = kernel_name(method, counts, scene_tag(scene) if (specialize and scene is not None) else None, form)
    for where, directory in (("generated", generated_dir()), ("cache", source_cache_dir())):
        found = _read_valid(directory, name, generator_fingerprint() if where == "cache" else None)
        if found is not None:
            return found[0], found[1], where
        if (directory / f"{name}.json").exists() and where == "generated":
            print(f"warning: generated/{name} is damaged (hash mismatch); regenerating into the cache", file=sys.stderr)
    if name not in _FRESH:
        from .emit import generate  # the slow path: SymPy and jinja2 load only here

        if form == "unrolled" and resolve_form(method, counts) == "tables":
            print(f"note: generating the unrolled form of {name}; above {TABLES_ABOVE} coordinates this takes "
                  "minutes (--form tables builds in seconds)", file=sys.stderr)

        # Kept for this process: with an unwritable cache the numpy fallback must not generate again.
        _FRESH[name] = with_hashes(generate(method, counts, scene=scene if specialize else None, form=form)[1])
    files = _FRESH[name]
    try:
        write_to_source_cache(name, files)  # also repairs a damaged cached copy
    except OSError as exc:
        print(f"warning: cannot write the kernel source cache {source_cache_dir()}: {exc.strerror}", file=sys.stderr)
    meta = json.loads(files[f"{name}.json"])
    return meta, {"c": files[f"{name}.c"], "py": files[f"{name}.py"]}, "fresh"


_FRESH: dict[str, dict[str, str]] = {}


@dataclass
class RuntimeKernel:
    """The four kernel functions, with outputs written into caller arrays (see docs/architecture.md)."""

    meta: dict
    backend: str
    rhs: Callable
    jac: Callable
    out: Callable
    energy: Callable
    library: object = None
    prefix: str = ""

    @property
    def states(self) -> int:
        return int(self.meta["states"])


def _load_numpy(meta: dict, source: str, name: str) -> RuntimeKernel:
    spec = importlib.util.spec_from_loader(f"beamgen_kernel_{name}", loader=None)
    module = importlib.util.module_from_spec(spec)
    exec(compile(source, f"<beamgen kernel {name}>", "exec"), module.__dict__)  # generated code, hash-checked
    return RuntimeKernel(meta, "numpy", module.rhs, module.jac, module.out, module.energy)


def _load_c(meta: dict, source: str, name: str) -> RuntimeKernel:
    path = build.build_library(source, name)
    lib = build.load_library(path)
    prefix = "bg_" + name
    fns = {}
    for fname in ("rhs", "jac", "out", "energy"):
        f = getattr(lib, f"{prefix}_{fname}")
        # Plain addresses (c_void_p from ndarray.ctypes.data) cost far less per call than data_as pointers.
        f.argtypes = [ctypes.c_void_p] * 4
        f.restype = None
        fns[fname] = f
    sizes = {"rhs": meta["states"], "jac": meta["states"] ** 2, "out": 2, "energy": 3}

    def wrap(fname: str):
        f, size = fns[fname], sizes[fname]

        def call(y, u, par, out=None):
            # The C side reads raw pointers: insist on contiguous float64 (no copy when already so).
            y = np.ascontiguousarray(y, dtype=np.float64)
            u = np.ascontiguousarray(u, dtype=np.float64)
            if out is None:
                out = np.empty(size)
            f(y.ctypes.data, u.ctypes.data, par.ctypes.data, out.ctypes.data)
            return out

        call.raw = f
        return call

    return RuntimeKernel(meta, "c", *(wrap(f) for f in ("rhs", "jac", "out", "energy")), library=lib, prefix=prefix)


def load_kernel(method: str, counts, backend: str = "c", scene=None, specialize: bool = False,
                form: str = "auto") -> RuntimeKernel:
    """A ready-to-call kernel; ``backend`` 'c' raises build.BuildError when no compiler works."""
    meta, sources, _ = kernel_sources(method, counts, scene, specialize, form)
    name = meta["kernel"]
    if backend == "numpy":
        return _load_numpy(meta, sources["py"], name)
    if backend == "c":
        return _load_c(meta, sources["c"], name)
    raise ValueError(f"unknown backend {backend!r}")
