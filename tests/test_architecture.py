"""The import rules of the pipeline's layers, read statically from every module's source (``ast``).

    base (errors, checks, names, contract, files, timing, formatting, paths, progress, version)
      <- model <- symbolic <- codegen
      <- model <- runtime <- analysis
    pipeline (kernels on demand: runtime first, codegen on a miss) <- studies <- api <- cli

A layer may import only the layers listed for it in ALLOWED (imports inside functions count too). The runtime,
the model and the analysis never import SymPy or jinja2; the base layer imports no third-party package. No
module imports itself through a circle. The checker is tested on a made-up package that breaks each rule.
"""
from __future__ import annotations

import ast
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
    "api": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline", "validation", "studies", "api"},
    "cli": {"base", "model", "symbolic", "codegen", "runtime", "analysis", "pipeline", "validation", "studies", "api",
            "cli"},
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
