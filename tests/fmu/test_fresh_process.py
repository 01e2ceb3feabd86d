"""An FMU built here runs in a fresh process that has neither SymPy nor the project: a venv without either, whose
only packages are FMPy and what FMPy imports (numpy, lxml, attrs), taken from this environment by symbolic link so
that the test needs no download (installing fmpy from PyPI into an empty venv takes about a minute: docs/fmu.md)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

fmpy = pytest.importorskip("fmpy")

ONLY = ("fmpy", "numpy", "numpy.libs", "lxml", "attr", "attrs")

SCRIPT = """
import importlib.util, sys
assert not any(importlib.util.find_spec(m) for m in ("sympy", "generator", "beamgen", "scipy", "jinja2"))
import fmpy
r = fmpy.simulate_fmu(sys.argv[1], fmi_type="CoSimulation", stop_time=8.0, output_interval=0.01, output=["u2"])
assert "sympy" not in sys.modules and "generator" not in sys.modules
print(repr(float(r["u2"].min())))
"""


def test_the_fmu_runs_where_only_fmpy_is_installed(cantilever_fmu2, tmp_path):
    import numpy

    site = Path(numpy.__file__).resolve().parents[1]
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    only = tmp_path / "only"
    only.mkdir()
    for name in ONLY:
        if (site / name).exists():
            (only / name).symlink_to(site / name)
    python = venv / "bin" / "python"
    venv_site = Path(subprocess.run([str(python), "-c", "import site; print(site.getsitepackages()[0])"],
                                    capture_output=True, text=True, check=True).stdout.strip())
    (venv_site / "only.pth").write_text(f"{only}\n")
    run = subprocess.run([str(python), "-I", "-c", SCRIPT, str(cantilever_fmu2)], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    import generator as bg

    assert abs(float(run.stdout.strip()) - float(bg.simulate("cantilever", t_end=8.0).u2.min())) < 1e-6
