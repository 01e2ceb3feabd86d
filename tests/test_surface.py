"""The Python surface a new user meets first (issue 25): what ``dir`` and ``help`` show, one keyword for the mode
counts in Python and on the command line, what ``simulate`` accepts, and what a run's result says about itself."""
from __future__ import annotations

import pydoc
import subprocess
import sys

import generator as bg


def test_dir_and_help_show_the_public_api_not_the_submodules():
    import generator.cli  # noqa: F401 -- a submodule imported: dir(generator) must still not list it

    names = dir(bg)
    for name in ("simulate", "load_scene", "kernel", "derive", "generate", "load", "frequencies", "write_csv",
                 "InputError", "__version__"):
        assert name in names
    assert not {"api", "cli", "pipeline", "runtime", "version"} & set(names)
    for name in bg.__all__:
        assert name in bg.__doc__, f"the module docstring does not list {name}"
    page = pydoc.render_doc(bg, renderer=pydoc.plaintext)
    assert "simulate(scene" in page and "load_scene(" in page and "kernel(" in page


def test_import_generator_stays_light():
    """``dir`` lists the lazy names without importing them: numpy and SymPy stay out until one is used."""
    code = "import sys, generator; dir(generator); print('numpy' in sys.modules, 'sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_a_scene_of_the_wrong_type_is_named_with_what_is_accepted():
    import pytest

    for value, shown in ((123, "123 (integer)"), (None, "None (NoneType)"), (["cantilever"], "['cantilever'] (array)")):
        for call in (bg.simulate, bg.load_scene):
            with pytest.raises(bg.InputError) as raised:
                call(value)
            assert str(raised.value) == ("scene: give a built-in scene name (cantilever, simply-supported), the path "
                                         f"of a TOML scene file or a Scene, got {shown}")


def test_modes_is_the_keyword_in_python_as_on_the_command_line_and_counts_its_alias():
    import pytest

    a = bg.simulate("cantilever", modes=(2, 2, 2, 2), t_end=0.2, backend="numpy")
    b = bg.simulate("cantilever", counts=[2, 2, 2, 2], t_end=0.2, backend="numpy")
    assert a.states.shape == b.states.shape == (21, 8)  # 2 + 2 coordinates and their rates: the counts arrived
    assert (a.table == b.table).all()
    same = bg.simulate("cantilever", modes=(2, 2, 2, 2), counts="2,2,2,2", t_end=0.2, backend="numpy")
    assert (same.table == a.table).all()  # the two names agree: accepted
    with pytest.raises(bg.InputError) as raised:
        bg.simulate("cantilever", modes=(2, 2, 2, 2), counts=(3, 3, 3, 3))
    assert str(raised.value) == ("modes: given as modes=(2, 2, 2, 2) and as counts=(3, 3, 3, 3) (counts is another "
                                 "name for modes): give one")
    with pytest.raises(bg.InputError, match=r"^modes must be 4 integers mu1, mu2, nu1, nu2, got \[5, 5, 5\]"):
        bg.simulate("cantilever", modes=(5, 5, 5))  # the message names the keyword given
    assert bg.kernel("nnc", modes=(2, 2), backend="numpy").name == bg.kernel("nnc", counts=(2, 2),
                                                                              backend="numpy").name == "nnc_2_2"
    assert bg.derive("mixed", modes=(2, 1, 2, 1)).counts == bg.derive("mixed", counts=(2, 1, 2, 1)).counts \
        == (2, 1, 2, 1)
    assert bg.derive("mixed", (2, 1, 2, 1)).counts == (2, 1, 2, 1)  # positional, as before
    with pytest.raises(bg.InputError, match="^modes: given as"):
        bg.derive("mixed", modes=(2, 2, 2, 2), counts=(1, 1, 1, 1))
    low = bg.frequencies("cantilever", omega=[0.0], modes=(2, 2, 2, 2), backend="numpy")
    assert low == bg.frequencies("cantilever", omega=[0.0], counts=(2, 2, 2, 2), backend="numpy")
    assert len(low["frequencies"][0]) == 4  # the 2 + 2 coordinates' frequencies: the counts arrived


def test_a_result_records_what_ran_and_says_it_briefly():
    import re

    import numpy as np

    result = bg.simulate("cantilever", method="nnc", modes=(3, 3), t_end=2.0)
    assert (result.method, result.counts, result.scene, result.integrator) == ("nnc", (3, 3, 0, 0), "cantilever",
                                                                                "native")
    assert result.ok and result.message == result.stats["message"] == "ok"
    shown = repr(result)
    assert "\n" not in shown and "array" not in shown and len(shown) < 160
    assert shown.startswith("<SimResult nnc 3,3,0,0 on cantilever (native, c): ok; 201 rows")
    lines = result.summary().splitlines()
    k = int(np.argmax(np.abs(result.u2)))
    peak, when = re.fullmatch(r"peak u2 (\S+) m at t = (\S+) s", lines[2]).groups()
    assert float(peak) == float(f"{result.u2[k]:.6g}") and float(when) == result.t[k]
    assert lines[3] == "error estimate: none computed"
    s = result.stats
    assert lines[4].startswith(f"cost: {s['n_accepted']} steps ({s['n_rejected']} rejected), {s['nfev']} rhs calls, "
                               f"{s['njev']} jac calls")
    scipy_run = bg.simulate("cantilever", modes=(2, 2, 2, 2), t_end=0.5, integrator="radau", backend="numpy")
    assert scipy_run.message == scipy_run.stats["message"] == "ok"
    assert scipy_run.summary().splitlines()[-1].startswith(f"cost: {scipy_run.stats['nfev']} rhs calls")


def test_a_failed_result_says_the_same_in_both_places():
    result = bg.simulate("cantilever", modes=(2, 2, 2, 2), t_end=5.0, max_deflection=1e-3)
    assert not result.ok and result.message.startswith("diverged") and result.stats["message"] == result.message
    assert f"failed at t = {result.t_failed:g} s: diverged" in repr(result)
    assert result.summary().splitlines()[0].endswith(result.message)


def test_import_beamgen_is_the_package_generator():
    """The documented name: the same module, and a submodule through it is the one generator has (one InputError
    class). Run in a fresh interpreter: the first ``import beamgen`` is what is checked."""
    code = ("import beamgen, generator\n"
            "from beamgen.errors import InputError\n"
            "import generator.errors, generator.model.scene, beamgen.model.scene\n"
            "assert beamgen is generator and beamgen.simulate is generator.simulate\n"
            "assert InputError is generator.errors.InputError and beamgen.model.scene is generator.model.scene\n"
            "assert generator.errors.__spec__.name == 'generator.errors'\n"
            "try:\n"
            "    beamgen.load_scene(123)\n"
            "except generator.InputError as exc:\n"
            "    print(type(exc).__module__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["generator.errors"]


def test_the_readme_python_examples_import_beamgen():
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) >= 2
    for block in blocks:
        assert "import beamgen as bg" in block and "import generator" not in block
