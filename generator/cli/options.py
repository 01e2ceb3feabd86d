"""What the commands share: the parser with one-line errors, option types, exit codes, the log line."""
from __future__ import annotations

import argparse
import math
import sys

from ..errors import InputError
from ..names import check_choice

EXIT_OK, EXIT_INPUT, EXIT_FAILED = 0, 2, 3

#: The run options' field names as the command line spells them (runtime.simulate.check_run names them).
RUN_FLAGS = {"t_end": "--t-end", "dt_out": "--dt-out", "rtol": "--rtol", "atol": "--atol",
             "integrator": "--integrator", "max_deflection": "--max-deflection"}


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise InputError(f"{self.prog}: {message}")


def number(name: str):
    """An option type: a finite number (checked further by the run's validation)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{name}: expected a number, got {text!r}") from None
        if not math.isfinite(value):
            raise InputError(f"{name}: must be a finite number, got {text!r}")
        return value

    return parse


def positive_float(name: str):
    """An option type: a finite positive number."""
    parse_number = number(name)

    def parse(text: str) -> float:
        value = parse_number(text)
        if value <= 0:
            raise InputError(f"{name}: must be a finite positive number, got {text!r}")
        return value

    return parse


def choice(kind: str, flag: str):
    """An option type: one of the names of ``kind`` (names.check_choice)."""
    return lambda text: check_choice(kind, text, flag)


def add_method(p, default: str | None = "mixed", repeatable_default: str = "all five") -> None:
    """--method: one method (``default``), or repeatable when ``default`` is None (then ``repeatable_default``
    says what no --method means)."""
    from ..names import METHODS

    names = ", ".join(METHODS)
    if default is None:
        p.add_argument("--method", type=choice("method", "--method"), action="append",
                       help=f"method: {names} (repeatable; default {repeatable_default})")
    else:
        p.add_argument("--method", type=choice("method", "--method"), default=default,
                       help=f"method: {names} (default {default}; exact is the mixed method with exact geometry, "
                            "docs/physics.md §10)")


def add_form(p) -> None:
    p.add_argument("--form", type=choice("form", "--form"), default="auto",
                   help="kernel form: unrolled (straight-line code), tables (coefficient tables), quadrature (field "
                        "values at Gauss-Legendre nodes; the exact method's only form), or auto (default: the "
                        "fastest measured at the counts, contract.resolve_form)")


def add_figure_format(p) -> None:
    """--format png|pdf|svg: the format(s) of the figures a command writes (one file per format, same name); the
    one definition every figure-writing command reuses. Read it with :func:`figure_formats`."""
    p.add_argument("--format", action="append", metavar="png|pdf|svg", dest="formats",
                   help="figure format: png (default), pdf or svg; repeat it or give a comma-separated list "
                        "(--format png,pdf) for several")


def figure_formats(values: list[str] | None) -> tuple[str, ...]:
    """The --format values (repeated and/or comma-separated) as figure formats, in order; png when none."""
    from ..studies.figures import DEFAULT_FORMATS, FORMATS

    if not values:
        return DEFAULT_FORMATS
    out: list[str] = []
    for value in values:
        for part in value.split(","):
            name = part.strip().lower()
            if name not in FORMATS:
                raise InputError(f"--format: must be {', '.join(FORMATS[:-1])} or {FORMATS[-1]} (repeated or "
                                 f"comma-separated), got {part.strip()!r}")
            if name not in out:
                out.append(name)
    return tuple(out)


def scene_with_counts(args):
    """The scene of ``args.scene``, with ``args.modes`` if given."""
    from ..model.scene import load_scene, parse_counts, with_counts

    scene = load_scene(args.scene)
    if getattr(args, "modes", None):
        scene = with_counts(scene, parse_counts(args.modes))
    return scene


def log(message: str) -> None:
    """A progress line on stderr."""
    print(message, file=sys.stderr, flush=True)


def quiet(message: str) -> None:
    """No progress."""
