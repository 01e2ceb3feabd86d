"""Where the project's files are, in a checkout and in an installed package (standard library only).

A checkout keeps templates/, generated/, docs/validation/references and the measurements of docs/ at its top; an
installed package has them inside the package, as the sub-packages that pyproject.toml's package-dir maps them to
(generator.templates, generator.generated, generator.references, generator.docs), so they are found as folders of
:data:`PACKAGE` there.
"""
from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: generated/ at the top of a checkout (``generate --update`` rewrites it)
REPO_GENERATED = PACKAGE.parent / "generated"
#: docs/ at the top of a checkout (``demo --docs`` and the other studies' ``--docs`` write there)
REPO_DOCS = PACKAGE.parent / "docs"


def template_root() -> Path:
    """templates/ at the top of the repository, or the installed package generator.templates."""
    root = PACKAGE.parent / "templates"
    return root if root.is_dir() else PACKAGE / "templates"


def runtime_headers() -> Path:
    """The hand-written C of the compiled time loops, generator/runtime/c: kernels compile with -I on it. It is
    package data (pyproject.toml), so a checkout and an installed package find it at the same place."""
    return PACKAGE / "runtime" / "c"


def generated_dir() -> Path:
    """The committed kernels: generated/ in a checkout, or the installed package generator.generated."""
    return REPO_GENERATED if REPO_GENERATED.is_dir() else PACKAGE / "generated"


#: docs/validation/references at the top of a checkout: the committed reference curves (``validate --update``)
REPO_REFERENCES = PACKAGE.parent / "docs" / "validation" / "references"


def references_dir() -> Path:
    """The committed reference curves: docs/validation/references in a checkout, or generator.references."""
    # not importlib.resources: generator.references has no __init__.py, and str() of the namespace package's
    # MultiplexedPath is its repr, not a path
    return REPO_REFERENCES if REPO_REFERENCES.is_dir() else PACKAGE / "references"


def measurement(name: str) -> Path:
    """A committed measurement that the code reads, docs/<name> (build-times.json, kernels-forms.json): in a checkout,
    or in the installed package generator.docs (pyproject.toml packages these)."""
    path = REPO_DOCS / name
    return path if path.is_file() else PACKAGE / "docs" / name
