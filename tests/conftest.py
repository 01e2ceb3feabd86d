"""Shared test set-up: a private kernel cache for the whole session, so tests never touch the user's cache."""
import os
import shutil
from pathlib import Path

import pytest


def pytest_collection_modifyitems(items):
    """The modules with long runs (marked slow) first, each whole (so that its module fixtures are set up once), then
    the rest, in their order: the xdist workers (--dist worksteal, pyproject.toml) then start the long runs early and
    end on short tests, not with one worker on a long run while the other waits."""
    long = {item.module for item in items if item.get_closest_marker("slow") is not None}
    items.sort(key=lambda item: item.module not in long)


def run_directory(tmp_path_factory) -> Path:
    """A directory shared by all the xdist workers of this run (each worker's base temporary directory is a folder of
    the controller's), or the base temporary directory without xdist."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory) -> Path:
    """:func:`run_directory`: for what the workers build once per run and share (under a lock)."""
    return run_directory(tmp_path_factory)


@pytest.fixture(scope="session", autouse=True)
def private_kernel_cache(tmp_path_factory):
    """$BEAMGEN_CACHE_DIR if set (.ci/run sets a fresh one), else one cache for the session's xdist workers: each
    worker's base temporary directory is a folder of the controller's, and the cache beside them is shared, so a
    kernel compiles once per run, not once per worker (the cache is content-addressed and flock-safe:
    generator/runtime/build.py). pytest prunes old base directories (it keeps three), and the cache with them."""
    if os.environ.get("BEAMGEN_CACHE_DIR"):
        yield os.environ["BEAMGEN_CACHE_DIR"]
        return
    directory = run_directory(tmp_path_factory) / "beamgen-cache"
    directory.mkdir(exist_ok=True)
    os.environ["BEAMGEN_CACHE_DIR"] = str(directory)
    yield str(directory)
    del os.environ["BEAMGEN_CACHE_DIR"]
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(scope="session")
def cache_dir(private_kernel_cache):
    """The session's kernel cache directory (for tests that pass it on to subprocesses)."""
    return private_kernel_cache
