"""Where the jinja2 templates are, and the one environment that renders them (jinja2 loads only when used)."""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path


def double_literal(value: float) -> str | None:
    """repr of a finite double, always with a '.' or an exponent (so C reads it as a double, and Python's
    shortest round-trip repr makes it the same bits); None if not finite."""
    if not math.isfinite(value):
        return None
    text = repr(float(value))
    if "." not in text and "e" not in text:
        text += ".0"
    return text


def template_root() -> Path:
    """templates/ at the top of the repository, or the installed package generator.templates."""
    root = Path(__file__).resolve().parent.parent / "templates"
    if root.is_dir():
        return root
    from importlib.resources import files

    return Path(str(files("generator.templates")))


@lru_cache(maxsize=1)
def environment():
    """Strict (an undefined name is an error), no autoescape, trailing newlines kept: layout only."""
    import jinja2

    from .rosenbrock import template_values

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_root())),
        keep_trailing_newline=True,
        trim_blocks=False,
        undefined=jinja2.StrictUndefined,
        autoescape=False,
    )
    env.globals["rodas5p"] = template_values()  # the Rosenbrock coefficients, one source (rosenbrock.py)
    return env
