"""The import rules of the pipeline's layers, read statically from every module's source (``ast``).

    base (errors, checks, names, contract, files, timing, formatting, paths, progress, version)
      <- model <- symbolic <- codegen
      <- model <- runtime <- analysis
    pipeline (kernels on demand: runtime first, codegen on a miss) <- studies <- api <- cli

A layer may import only the layers listed for it in ALLOWED (imports inside functions count too). The runtime,
the model and the analysis never import SymPy or jinja2; the base layer imports no third-party package. No
module imports itself through a circle. The checker is tested on a made-up package that breaks each rule.

The rooms of what is no module (:func:`room_problems`, from pyproject.toml): templates/ holds jinja2 templates
only; every other file of the package (the time loops' C headers in runtime/c, the bench harness) is package data
of its package, every Python package is listed, and every data pattern matches a file, so that a non-editable
install has what a checkout has.
"""
from __future__ import annotations

import ast
import fnmatch
import tomllib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "generator"

BASE = {"errors", "checks", "names", "contract", "files", "timing", "formatting", "paths", "progress", "version"}
ALLOWED: dict[str, set[str]] = {
    "base": {"base"},
    "model": {"base", "model"},
    "symbolic": {"base", "model", "symbolic"},
    "codegen": {"base", "model", "symbolic", "codegen"},
    "runtime": {"base", "model", "runtime"},
    "analysis": {"base", "model", "runtime", "analysis"},
    "validation": {"base", "model", "runtime", "analysis", "pipeline", "validation"},
    "pipeline": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline"},
    "studies": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline", "validation", "studies"},
    # the FMU export (issue 29): renders with codegen's jinja2 environment, builds with the runtime's compiler
    "fmu": {"base", "model", "codegen", "runtime", "pipeline", "fmu"},
    "api": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline", "validation", "studies", "fmu",
            "api"},
    "cli": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline", "validation", "studies", "fmu",
            "api", "cli"},
}
FORBIDDEN_PACKAGES: dict[str, set[str]] = {
    "base": {"numpy", "scipy", "sympy", "jinja2", "matplotlib", "mpmath"},
    "model": {"sympy", "jinja2"},
    "runtime": {"sympy", "jinja2"},
    "analysis": {"sympy", "jinja2"},
}


def layer_of(module: str) -> str:
    """The layer of a module name such as generator.runtime.simulate."""
    parts = module.split(".")
    if module == "generator":
        return "api"  # the package facade re-exports the API (lazily)
    head = parts[1]
    if head == "beamgen":
        return "api"  # the documented import name: the facade itself (installed as the top-level beamgen)
    if head in BASE:
        return "base"
    if head == "__main__":
        return "cli"
    return head


def module_names(root: Path) -> dict[str, Path]:
    """{dotted module name: path} of every module under the package ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(module: str, path: Path, known: set[str]) -> tuple[set[str], set[str]]:
    """(modules of the package, top-level third-party names) that ``module`` imports anywhere in its source."""
    tree = ast.parse(path.read_text(), str(path))
    is_package = path.name == "__init__.py"
    ours, theirs = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                name = alias.name
                (ours if name.split(".")[0] == "generator" else theirs).add(name if name.startswith("generator")
                                                                            else name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                if not is_package:
                    base = base[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "generator":
                theirs.add(target.split(".")[0])
                continue
            ours.add(target)
            for alias in node.names:  # from . import build: the submodule, where there is one
                if f"{target}.{alias.name}" in known:
                    ours.add(f"{target}.{alias.name}")
    return {m for m in ours if m in known}, theirs


def check(root: Path) -> list[str]:
    """Every broken rule under ``root``, one line each."""
    names = module_names(root)
    known = set(names)
    graph = {}
    problems = []
    for module, path in names.items():
        ours, theirs = imports(module, path, known)
        graph[module] = ours - {module}
        layer = layer_of(module)
        for target in sorted(ours):
            if layer_of(target) not in ALLOWED[layer]:
                problems.append(f"{module} ({layer}) imports {target} ({layer_of(target)})")
        for package in sorted(theirs & FORBIDDEN_PACKAGES.get(layer, set())):
            problems.append(f"{module} ({layer}) imports {package}")
    problems += [f"import circle: {' -> '.join(c)}" for c in circles(graph)]
    return problems


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of ``graph`` (Tarjan's strongly connected components of more than one module)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_package_keeps_its_import_rules():
    problems = check(PACKAGE)
    assert not problems, "\n".join(problems)


def _fake_package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "generator"
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for d in [root, *[p for p in root.rglob("*") if p.is_dir()]]:
        (d / "__init__.py").touch()
    return root


def test_the_checker_reports_each_kind_of_broken_rule(tmp_path):
    """A made-up package: the runtime imports codegen and SymPy (inside a function, too), the base layer numpy,
    and two codegen modules import each other. Each is reported; a clean package reports nothing."""
    root = _fake_package(tmp_path, {
        "errors.py": "import numpy\n",
        "runtime/kernel.py": "def f():\n    from ..codegen import emit\n    import sympy\n",
        "codegen/emit.py": "from . import tables\n",
        "codegen/tables.py": "from .emit import x\n",
        "model/scene.py": "from ..errors import InputError\n",
    })
    problems = check(root)
    assert "generator.runtime.kernel (runtime) imports generator.codegen.emit (codegen)" in problems
    assert "generator.runtime.kernel (runtime) imports sympy" in problems
    assert "generator.errors (base) imports numpy" in problems
    assert "import circle: generator.codegen.emit -> generator.codegen.tables" in problems
    assert not any("model.scene" in p for p in problems)
    clean = _fake_package(tmp_path / "clean", {"model/scene.py": "from ..errors import InputError\n", "errors.py": ""})
    assert check(clean) == []


def _files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts)


def room_problems(root: Path) -> list[str]:
    """Every file out of its room in the project at ``root`` (pyproject.toml's packages, package-dir and
    package-data), one line each."""
    config = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    packages, dirs, data = config["packages"], config["package-dir"], config["package-data"]

    def folder(package: str) -> Path:
        head = max((p for p in dirs if package == p or package.startswith(p + ".")), key=len)
        return root / dirs[head] / Path(*package[len(head):].split(".")[1:])

    problems = []
    for path in _files(root / dirs["generator.templates"]):
        if path.suffix != ".j2" and path.name != "__init__.py":
            problems.append(f"{path.relative_to(root)}: templates/ holds jinja2 templates only")
    code = root / dirs["generator"]

    def package_of(directory: Path) -> str:
        """The package a folder installs as: by the package-dir entry of its nearest mapped folder."""
        head = max((p for p in dirs if root / dirs[p] == directory or root / dirs[p] in directory.parents),
                   key=lambda p: len((root / dirs[p]).parts))
        return ".".join((head, *directory.relative_to(root / dirs[head]).parts))

    for init in sorted(code.rglob("__init__.py")):
        package = package_of(init.parent)
        if package not in packages:
            problems.append(f"{package}: a package missing from pyproject.toml's packages")
    owners = {folder(p): p for p in packages if folder(p) == code or code in folder(p).parents}
    for path in _files(code):
        if path.suffix in (".py", ".pyc"):
            continue
        owner = max((f for f in owners if f in path.parents), key=lambda f: len(f.parts))
        rel = path.relative_to(owner).as_posix()
        if not any(fnmatch.fnmatch(rel, pattern) for pattern in data.get(owners[owner], ())):
            problems.append(f"{path.relative_to(root)}: not package data of {owners[owner]} (pyproject.toml)")
    for package, patterns in data.items():
        for pattern in patterns:
            if not any(fnmatch.fnmatch(p.relative_to(folder(package)).as_posix(), pattern)
                       for p in _files(folder(package))):
                problems.append(f"{package}: package data {pattern!r} matches no file")
    return problems


def test_every_file_is_in_its_room():
    problems = room_problems(PACKAGE.parent)
    assert not problems, "\n".join(problems)
    # the measurements the code reads from docs/ are installed with it
    from generator.contract import BUILD_TIMES

    config = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert {name for name, _ in BUILD_TIMES.values()} <= set(config["package-data"]["generator.docs"])


def test_the_rooms_checker_reports_each_kind_of_misplaced_file(tmp_path):
    """A made-up project: a header among the templates, a header and a sub-package that pyproject.toml does not
    declare, a data pattern left behind by a move. Each is reported; the declared layout reports nothing."""
    files = {"templates/__init__.py": "", "templates/c/kernel.c.j2": "", "generator/__init__.py": "",
             "generator/runtime/__init__.py": "", "generator/runtime/c/loop.h": ""}
    pyproject = """[tool.setuptools]
packages = ["generator", "generator.runtime", "generator.templates"%s]
[tool.setuptools.package-dir]
"generator" = "generator"
"generator.templates" = "templates"
[tool.setuptools.package-data]
"generator.templates" = ["c/*.j2"%s]
"generator.runtime" = ["c/*.h"]
"""
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    (tmp_path / "pyproject.toml").write_text(pyproject % ("", ""))
    assert room_problems(tmp_path) == []
    (tmp_path / "templates/c/support.h").write_text("")
    (tmp_path / "generator/studies/bench").mkdir(parents=True)
    for rel in ("generator/studies/__init__.py", "generator/studies/bench/__init__.py",
                "generator/studies/bench/harness.c"):
        (tmp_path / rel).write_text("")
    (tmp_path / "pyproject.toml").write_text(pyproject % (', "generator.studies"', ', "c/runtime/*.h"'))
    assert room_problems(tmp_path) == [
        "templates/c/support.h: templates/ holds jinja2 templates only",
        "generator.studies.bench: a package missing from pyproject.toml's packages",
        "generator/studies/bench/harness.c: not package data of generator.studies (pyproject.toml)",
        "generator.templates: package data 'c/runtime/*.h' matches no file",
    ]
