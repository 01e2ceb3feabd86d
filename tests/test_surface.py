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
