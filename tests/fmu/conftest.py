"""The FMUs the tests share: built once per session (and per xdist worker; the build is cached like a kernel's, so
a second worker links nothing new), in a session directory."""
from __future__ import annotations

import pytest

import generator as bg

REST_SCENE = """name = "rest"
[motion]
profile = "constant"
Omega_s = 0.0
"""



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
def rest_fmu(fmu_dir):
    """A cantilever at rest (constant spin 0, so the general kernel, with the base inputs), FMI 2.0: driven by its
    inputs alone."""
    path = fmu_dir / "rest.toml"
    path.write_text(REST_SCENE)
    return bg.export_fmu(str(path), fmu_dir / "rest.fmu")
