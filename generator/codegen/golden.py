"""The committed kernels of ``generated/``: what they are, and regenerating them byte for byte."""
from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..contract import kernel_name, scene_features, scene_tag, with_hashes
from ..files import write_files_atomic
from ..names import METHODS

PAPER_SCENES = ("cantilever", "simply-supported")
#: The 3-D beam's committed kernels: the general ones of the gravity scene (docs/validation/scenes), at its
#: default counts (5 modes per bending field), for the methods docs/validation.md compares there
SPATIAL_SCENE = "blade-gravity"
SPATIAL_METHODS = ("mixed", "hdv", "exact")
INIT_TEXT = '''"""Committed kernels of the paper's scenes and the 3-D gravity scene. Do not edit: `python -m generator generate --update` rewrites them."""\n'''


def spatial_scene():
    """The 3-D scene whose general kernels generated/ holds (:data:`SPATIAL_SCENE`, docs/validation/scenes)."""
    from ..model.scene import load_scene
    from ..paths import REPO_DOCS

    return load_scene(str(REPO_DOCS / "validation" / "scenes" / f"{SPATIAL_SCENE}.toml"))


def kernels_for(scene, methods=None, specialize: bool = True) -> list[tuple[str, tuple, object]]:
    """(method, counts, scene or None) of the kernels a scene's runs use: general, and specialised if asked."""
    out = []
    for method in methods or METHODS:
        counts = scene.counts.as_tuple()
        out.append((method, counts, None))
        if specialize:
            out.append((method, counts, scene))
    return out


def _jobs(scene, methods=None, specialize: bool = True, form: str = "auto") -> dict[str, tuple]:
    """{kernel name: (method, counts, scene or None, form, features)} of the kernels a scene's runs use."""
    jobs: dict[str, tuple] = {}
    features = scene_features(scene)
    for method, counts, sc in kernels_for(scene, methods, specialize):
        name = kernel_name(method, counts, None if sc is None else scene_tag(sc), form, features)
        jobs.setdefault(name, (method, counts, sc, form, features))
    return jobs


def _generate_one(job: tuple) -> dict[str, str]:
    from .emit import generate

    method, counts, sc, form, features = job
    return with_hashes(generate(method, counts, scene=sc, form=form, features=features).files)


def _generate_jobs(jobs: dict[str, tuple], progress=None) -> dict[str, str]:
    """The files of each job, generated on one process per core where there are several jobs (the derivation and
    CSE are SymPy, single-threaded); ``progress`` in the jobs' order, as each finishes after those before it. Each
    kernel's text does not depend on the process that made it (the golden test runs under other hash seeds)."""
    items = list(jobs.items())
    workers = min(len(items), os.cpu_count() or 1)
    files: dict[str, str] = {}
    if workers < 2:
        results = (_generate_one(job) for _, job in items)
        pool = None
    else:  # spawned, not forked: a fork of a process with threads (a test runner's, a progress bar's) can hang
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
        results = (future.result() for future in [pool.submit(_generate_one, job) for _, job in items])
    try:
        for k, ((name, _), result) in enumerate(zip(items, results, strict=True)):
            if progress is not None:
                progress(k, len(items), name)
            files.update(result)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    if progress is not None:
        progress(len(items), len(items), "")
    return files


def generate_for(scene, methods=None, specialize: bool = True, form: str = "auto",
                 progress=None) -> dict[str, str]:
    """The files of the kernels a scene's runs use ({file name: text}); ``progress(done, total, name)`` before
    each kernel and once at the end."""
    return _generate_jobs(_jobs(scene, methods, specialize, form), progress)


def generate_all(progress=None) -> dict[str, str]:
    """Everything generated/ holds: both paper scenes, all five methods (the paper's four and exact), default
    counts; each kernel once (the scenes share general kernels); and the 3-D gravity scene's general kernels
    (:data:`SPATIAL_METHODS`). ``progress`` as for :func:`generate_for`."""
    from ..model.scene import builtin

    jobs: dict[str, tuple] = {}
    for name in PAPER_SCENES:
        for kernel, job in _jobs(builtin(name)).items():
            jobs.setdefault(kernel, job)
    jobs.update(_jobs(spatial_scene(), SPATIAL_METHODS, specialize=False))
    files = {"__init__.py": INIT_TEXT, **_generate_jobs(jobs, progress)}
    return dict(sorted(files.items()))


def write_all(directory: Path, files: dict[str, str]) -> None:
    write_files_atomic(Path(directory), files)
