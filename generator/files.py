"""The one way the project writes files: atomically, so that a reader never sees a partial file.

Each file is written to a temporary file in its own directory and moved into place with ``os.replace``. A set
of files is written in an order the caller chooses (``last``), so that the file that makes the set valid (a
kernel's ``.json``, which holds the hashes of the others) lands last. A process killed mid-write leaves the old
file (and at most a stray ``.NAME.*.tmp`` beside it), never a torn one (tests/studies/test_kill_mid_write.py).

Two writes are not whole files and so not here: a sweep's table while it runs, a journal of whole lines that the
sweep rewrites through this module once it completes (studies/sweep/run.py); and the scratch files a compiler
reads in a private temporary directory (runtime/build.py's probe, the kernels bench's C harness), which no one
else can see before they are complete.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Callable, Mapping


def write_atomic(path: str | Path, data: str | bytes, mode: int = 0o644, fsync: bool = False) -> None:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` so that ``path`` is either absent, the old file, or
    the whole new file. ``mode`` is set before the move (mkstemp makes 0600); ``fsync`` flushes to disk first."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, data, sort_keys: bool = False) -> None:
    """``data`` as JSON (one-space indent, a final newline) to ``path``, atomically."""
    write_atomic(path, json.dumps(data, indent=1, sort_keys=sort_keys) + "\n")


def write_files_atomic(directory: str | Path, files: Mapping[str, str | bytes],
                       last: Callable[[str], bool] = lambda name: name.endswith(".json")) -> None:
    """Each of ``files`` ({name: content}) into ``directory`` (created), atomically; names for which ``last``
    is true go after the others."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for name in sorted(files, key=last):
        write_atomic(directory / name, files[name])
