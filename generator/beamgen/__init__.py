"""``import beamgen``: the documented import name of the package ``generator``, and the same module
(``beamgen is generator``: ``beamgen.simulate`` is ``generator.simulate``). A submodule imported through it
(``from beamgen.errors import InputError``) is the one ``generator`` has, not a second copy, so its classes are
the same (an ``except beamgen.InputError`` catches what ``generator`` raises).

The code stays in ``generator/`` (the repository's layout); pyproject.toml installs this folder as the top-level
package ``beamgen`` (its package-dir).
"""
import importlib
import importlib.abc
import importlib.util
import sys

import generator


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``beamgen.X`` as the module ``generator.X``, imported once under its own name."""

    def find_spec(self, name, path=None, target=None):
        if not name.startswith("beamgen."):
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        module = importlib.import_module("generator" + spec.name[len("beamgen"):])
        spec.loader_state = module.__spec__  # the import machinery sets the alias's spec on the module next
        return module

    def exec_module(self, module):
        module.__spec__ = module.__spec__.loader_state  # the module keeps its own spec (importlib.reload needs it)


if not any(isinstance(finder, _Alias) for finder in sys.meta_path):
    sys.meta_path.insert(0, _Alias())
sys.modules[__name__] = generator
