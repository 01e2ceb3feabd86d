"""Where ready kernels are found: the committed ``generated/`` and the source cache (numpy and stdlib only).

A kernel is three files, ``<name>.c``, ``<name>.py`` and ``<name>.json``; the ``.json`` records the sha256 of the
other two (``contract.with_hashes``), so a truncated or edited file is detected and the kernel is not used. An
entry of the source cache also records the fingerprint of the generator code that wrote it (``<name>.made-by``)
and is stale under other code, even at the same version number. generated/ is not checked that way: the golden
test keeps it current.
"""
from __future__ import annotations

import hashlib
import json
import warnings
from functools import lru_cache
from pathlib import Path

from ..version import __version__
from ..contract import sha256_text
from ..errors import BeamgenWarning
from ..files import write_files_atomic
from ..paths import PACKAGE, generated_dir, template_root
from .build import cache_dir

MADE_BY = "made-by"  # extension of the cache file that holds generator_fingerprint()


def source_cache_dir() -> Path:
    return cache_dir() / "source"


@lru_cache(maxsize=1)
def generator_fingerprint() -> str:
    """sha256 over the generator's Python sources, templates and the time loops' headers (generator/runtime/c, inside
    the package): the code that writes a kernel and what it includes."""
    templates = template_root()
    roots = [PACKAGE] if PACKAGE in templates.parents else [PACKAGE, templates]  # installed: inside the package
    digest = hashlib.sha256()
    for root in roots:
        for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".j2", ".h") and "__pycache__" not in p.parts):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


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
    if any(hashes.get(ext) != sha256_text(text) for ext, text in sources.items()):
        return None
    if meta.get("generator") != __version__:  # made by another generator: its runtime may differ (tables_numpy)
        return None
    return meta, sources


def find_sources(name: str) -> tuple[dict, dict[str, str], str] | None:
    """(meta, {"c": text, "py": text}, where) of a valid copy of the kernel ``name``, or None: generated/ first,
    then the source cache. A damaged copy in generated/ is reported with a warning and skipped."""
    for where, directory in (("generated", generated_dir()), ("cache", source_cache_dir())):
        found = _read_valid(directory, name, generator_fingerprint() if where == "cache" else None)
        if found is not None:
            return found[0], found[1], where
        if where == "generated" and (directory / f"{name}.json").exists():
            warnings.warn(f"generated/{name} is damaged (hash mismatch); regenerating into the cache",
                          BeamgenWarning, stacklevel=2)
    return None


def store(name: str, files: dict[str, str]) -> None:
    """A generated kernel's files into the source cache, with the fingerprint of the code that wrote them
    (also repairs a damaged cached copy). Raises OSError where the cache is not writable."""
    write_files_atomic(source_cache_dir(), dict(files, **{f"{name}.{MADE_BY}": generator_fingerprint()}))
