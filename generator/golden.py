"""The committed kernels of ``generated/``: what they are, and regenerating them byte for byte."""
from __future__ import annotations

from pathlib import Path

from .kernel import kernel_name, scene_tag, with_hashes, write_atomic
from .symbols import METHODS

PAPER_SCENES = ("cantilever", "simply-supported")
INIT_TEXT = '''"""Committed kernels of the paper's scenes. Do not edit: `python -m generator generate --update` rewrites them."""\n'''


def kernels_for(scene, methods=None, specialize: bool = True) -> list[tuple[str, tuple, object]]:
    """(method, counts, scene or None) of the kernels a scene's runs use: general, and specialised if asked."""
    out = []
    for method in methods or METHODS:
        counts = scene.counts.as_tuple()
        out.append((method, counts, None))
        if specialize and _specialization_available():
            out.append((method, counts, scene))
    return out


def _specialization_available() -> bool:
    from . import emit

    return getattr(emit, "SPECIALIZATION", False)


def generate_for(scene, methods=None, specialize: bool = True, form: str = "auto") -> dict[str, str]:
    from .emit import generate

    files: dict[str, str] = {}
    for method, counts, sc in kernels_for(scene, methods, specialize):
        name = kernel_name(method, counts, None if sc is None else scene_tag(sc), form)
        if f"{name}.json" in files:
            continue
        files.update(with_hashes(generate(method, counts, scene=sc, form=form)[1]))
    return files


def generate_all() -> dict[str, str]:
    """Everything generated/ holds: both paper scenes, all four methods, default counts."""
    from .scene import builtin

    files: dict[str, str] = {"__init__.py": INIT_TEXT}
    for name in PAPER_SCENES:
        for fname, text in generate_for(builtin(name)).items():
            files.setdefault(fname, text)
    return dict(sorted(files.items()))


def write_all(directory: Path, files: dict[str, str]) -> None:
    write_atomic(Path(directory), files)
