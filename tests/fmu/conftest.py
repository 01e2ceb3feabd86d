"""The FMUs the tests share: built once per session (and per xdist worker; the build is cached like a kernel's, so
a second worker links nothing new), in a session directory."""
from __future__ import annotations

import pytest

import generator as bg

@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fmu")


@pytest.fixture(scope="session")
def cantilever_fmu2(fmu_dir):
    """The paper's cantilever (its specialised kernel), FMI 2.0."""
    return bg.export_fmu("cantilever", fmu_dir / "beam.fmu")


@pytest.fixture(scope="session")
def cantilever_fmu3(fmu_dir):
    return bg.export_fmu("cantilever", fmu_dir / "beam3.fmu", fmi=3)


@pytest.fixture(scope="session")
def general_fmu(fmu_dir):
    """The cantilever on the general kernel (the scene's numbers as its embedded parameter array), so with the base
    inputs, FMI 2.0; with the start value motion.Omega_s = 0 it is a beam at rest, driven by its inputs alone."""
    return bg.export_fmu("cantilever", fmu_dir / "general.fmu", kernel="general")
