"""What the studies share: a private, empty kernel cache for timing builds, and their Markdown tables."""
from __future__ import annotations

import contextlib
import os
import tempfile
from typing import Iterable, Sequence


@contextlib.contextmanager
def fresh_cache():
    """A temporary, empty kernel cache ($BEAMGEN_CACHE_DIR) for the duration of the block, so that a build time
    is generate + compile, never a cache hit; the caller's cache setting is restored afterwards."""
    saved = os.environ.get("BEAMGEN_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="beamgen-study-cache-") as fresh:
        os.environ["BEAMGEN_CACHE_DIR"] = fresh
        try:
            yield fresh
        finally:
            if saved is None:
                os.environ.pop("BEAMGEN_CACHE_DIR", None)
            else:
                os.environ["BEAMGEN_CACHE_DIR"] = saved


def markdown_table(header: Sequence[str], rows: Iterable[Sequence]) -> list[str]:
    """The lines of a Markdown table: the header, the rule, one line per row. Cells are written as given
    (``str``), so a caller formats its numbers and escapes a ``|`` that belongs inside a cell."""
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows])
