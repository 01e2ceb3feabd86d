"""What the commands share: the parser with one-line errors and complete help, option types, exit codes, the
log line."""
from __future__ import annotations

import argparse
import os
import re
import textwrap
from pathlib import Path

from ..checks import COUNT_RANGE, option_number
from ..errors import InputError
from ..names import check_choice, choices

EXIT_OK, EXIT_INPUT, EXIT_FAILED = 0, 2, 3
#: Ctrl-C (128 + SIGINT, as a shell reports it)
EXIT_INTERRUPTED = 130

#: The run options' field names as the command line spells them (runtime.simulate.check_run names them).
RUN_FLAGS = {"t_end": "--t-end", "dt_out": "--dt-out", "rtol": "--rtol", "atol": "--atol",
             "integrator": "--integrator", "max_deflection": "--max-deflection"}


def shown(value: object) -> str:
    """A default as the help shows it: numbers compact (1e-6, 0.01), sequences comma-separated."""
    if isinstance(value, float):
        return re.sub(r"e([+-])0*(\d)", lambda m: f"e{m.group(1).replace('+', '')}{m.group(2)}", f"{value:g}")
    if isinstance(value, (list, tuple)):
        return ",".join(shown(v) for v in value)
    return str(value)


def stated_default(action: argparse.Action) -> bool:
    """Whether the help must show the action's default: an option that takes a value and has one (a flag's
    False, a None and an empty list say nothing)."""
    return (bool(action.option_strings) and action.nargs != 0 and action.default not in (None, argparse.SUPPRESS)
            and action.default is not False and action.default != [])


def choices_of(action: argparse.Action) -> tuple[str, ...]:
    """The fixed set of values an action takes: argparse's ``choices`` or those of a :func:`choice` type."""
    if action.choices is not None and not isinstance(action.choices, dict):
        return tuple(str(c) for c in action.choices)
    return tuple(getattr(action.type, "known", ()))


def mentions(text: str, word: str) -> bool:
    """Whether ``word`` stands in ``text`` as a word of its own (not inside another name)."""
    return re.search(rf"(?<![\w.-]){re.escape(word)}(?![\w-])", text) is not None


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the line breaks of descriptions and epilogs, and completes each option's help: the values it takes
    where the text does not name them all, and its default where the text does not state one."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        extra = []
        names = choices_of(action)
        if names and not all(mentions(text, n) for n in names):
            extra.append("one of " + ", ".join(names))
        if stated_default(action) and "default" not in text:
            extra.append(f"default: {shown(action.default)}")
        return text + (f" ({'; '.join(extra)})".replace("%", "%%") if extra else "")


def paragraph(text: str) -> str:
    """Text of an epilog, wrapped to 79 columns and indented by two."""
    return textwrap.fill(text, 79, initial_indent="  ", subsequent_indent="  ")


def listing(rows, width: int = 8) -> str:
    """(name, text) rows of an epilog: the names in a column ``width`` wide, the texts wrapped beside them."""
    return "\n".join(textwrap.fill(text, 79, initial_indent=f"  {str(name):{width - 1}s} ",
                                    subsequent_indent=" " * (width + 2)) for name, text in rows)


def exit_status(failed: str, extra=()) -> str:
    """The exit-status section of an epilog; ``failed`` says when a run exits 3, ``extra`` adds (code, text)."""
    rows = ((EXIT_OK, "success"),
            (EXIT_INPUT, "bad input: one line on stderr names the option, or the file and its field; nothing is run"),
            (EXIT_FAILED, failed), *extra)
    return "exit status\n" + listing(sorted(rows), max(len(str(code)) for code, _ in rows) + 2)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), exit status 2, and :class:`HelpFormatter`."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # noqa: D401 - argparse API
        # argparse quotes the user's tokens as they are: a carriage return or a newline in one would break the
        # line (found by tests/fuzz), so they show escaped, as a repr shows them
        shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)
        raise InputError(f"{self.prog}: {shown}")


def command(sub, name: str, summary: str, **kwargs) -> Parser:
    """A command's parser: ``summary`` is its line in the top-level help and, unless ``description`` is given,
    the first line of its own."""
    kwargs.setdefault("description", summary[0].upper() + summary[1:] + ".")
    return sub.add_parser(name, help=summary, **kwargs)


def positive_float(name: str):
    """An option type: a finite positive number (checks.option_number, quoting the text as typed)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{name}: expected a number, got {text!r}") from None
        return option_number(name, value, shown=repr(text))

    return parse


def run_number(text: str) -> float | str:
    """An option type for the run options: the number, or the text when it is none, so that the run's one
    validation (``runtime.simulate.check_run``) judges it and words the error as the API's."""
    try:
        return float(text)
    except ValueError:
        return text


class choice:  # noqa: N801 - used as an argparse type, like int
    """An option type: one of the names of ``kind`` (names.check_choice); ``known`` lists them for the help."""

    def __init__(self, kind: str, flag: str) -> None:
        self.kind, self.flag, self.known = kind, flag, choices(kind)

    def __call__(self, text: str) -> str:
        return check_choice(self.kind, text, self.flag)


def add_method(p, default: str | None = "mixed", repeatable_default: str = "all five") -> None:
    """--method: one method (``default``), or repeatable when ``default`` is None (then ``repeatable_default``
    says what no --method means)."""
    from ..names import METHODS

    names = ", ".join(METHODS)
    if default is None:
        p.add_argument("--method", type=choice("method", "--method"), action="append",
                       help=f"modelling method: {names} (repeatable; default {repeatable_default})")
    else:
        p.add_argument("--method", type=choice("method", "--method"), default=default,
                       help=f"modelling method: {names} (default {default}; mixed is the paper's mixed-variable "
                            "method, exact the mixed method with exact geometry, docs/physics.md §10)")


MODES_HELP = ("axial and bending modes mu1, mu2, strain modes nu1, nu2 (integers {low}-{high}; nnc, hdv and cl "
              "use mu1, mu2 only, and take MU1,MU2 alone, as 5,5; default: the scene's)")


def add_modes(p, what: str = "mode counts") -> None:
    """--modes MU1,MU2,NU1,NU2 (or MU1,MU2 for the methods without strain counts; read it with :func:`modes`)."""
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2",
                   help=f"{what}: " + MODES_HELP.format(low=COUNT_RANGE[0], high=COUNT_RANGE[1]))


def modes(text: str, methods, field: str = "--modes"):
    """The counts of a ``--modes`` option (model.scene.Counts): four, or two (MU1,MU2) where every one of
    ``methods`` (a name, or names; None for every method) has no strain counts; those two stand for MU1,MU2,MU1,MU2, as the API reads them
    (pipeline: a kernel of such a method has no nu1, nu2)."""
    from ..contract import STRAIN_COUNT_METHODS
    from ..model.scene import parse_counts

    names = [methods] if isinstance(methods, str) else list(methods or ())  # none: every method
    parts = text.split(",")
    if len(parts) == 2 and names and not any(m in STRAIN_COUNT_METHODS for m in names):
        text = ",".join(parts * 2)
    return parse_counts(text, field)


def add_backend(p) -> None:
    """--backend c|numpy."""
    p.add_argument("--backend", type=choice("backend", "--backend"), default="c",
                   help="where the kernel runs: c (compiled; default, falls back to numpy with a warning when no "
                        "C compiler works) or numpy (generated numpy code)")


def add_form(p) -> None:
    """--form auto|unrolled|tables|quadrature."""
    p.add_argument("--form", type=choice("form", "--form"), default="auto",
                   help="kernel form: unrolled (straight-line code), tables (coefficient tables), quadrature (field "
                        "values at Gauss-Legendre nodes; the exact method's only form), or auto (default: the "
                        "fastest measured at the counts, contract.resolve_form)")


def add_scene(p, optional: str | None = None) -> None:
    """The SCENE argument; ``optional`` says when it may be left out."""
    text = "cantilever, simply-supported, or the path of a TOML scene file (docs/scenes.md)"
    if optional is None:
        p.add_argument("scene", metavar="SCENE", help=text)
    else:
        p.add_argument("scene", metavar="SCENE", nargs="?", help=f"{text}; {optional}")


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
    from ..model.scene import load_scene, with_counts

    scene = load_scene(args.scene)
    if getattr(args, "modes", None):
        scene = with_counts(scene, modes(args.modes, args.method))
    return scene


def output_path(flag: str, text: str, directory: bool, made_with: str | None = None) -> Path:
    """A path a command writes (its ``--out``, ``--json`` or DIR), checked before any work, the same way in every
    command: a directory (``directory``) may exist as one or be made with its missing parents, a file may exist
    as one or be made in a directory that exists, or in ``made_with``, the directory the command makes (bench's
    ``--json OUT/bench.json`` beside ``--out OUT``); either way the directory it lands in must be writable.
    Anything else is one line naming ``flag``. Nothing is made here: a command makes its directory once its own
    checks have passed (:func:`made`)."""
    path = Path(text)
    shown = repr(str(path))  # a repr escapes what would break the line
    if "\0" in str(path):  # no file system takes one (pathlib's tests answer False for it)
        raise InputError(f"{flag}: {shown} holds a NUL character")
    try:
        if path.is_dir() and not directory:
            raise InputError(f"{flag}: {shown} is a directory, not a file")
        if path.exists() and directory and not path.is_dir():
            raise InputError(f"{flag}: {shown} exists and is not a directory")
        parent = path.absolute().parent
        in_made = made_with is not None and parent == Path(made_with).absolute()
        if not directory and not parent.exists() and not in_made:
            raise InputError(f"{flag}: directory {str(path.parent)!r} does not exist")
        existing = path.absolute() if directory else parent
        while not existing.exists():  # the nearest folder that is there: the new ones are made in it
            existing = existing.parent
    except OSError as exc:  # a name too long for the file system, say
        raise InputError(f"{flag}: {shown}: {exc.strerror}") from None
    if not existing.is_dir():
        raise InputError(f"{flag}: cannot make {shown}: {str(existing)!r} is a file, not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"{flag}: cannot write into {str(existing)!r} (permission denied)")
    return path


def made(directory: Path) -> Path:
    """A directory that :func:`output_path` checked, made (with its parents) where it is not there yet."""
    directory.mkdir(parents=True, exist_ok=True)
    return directory


def add_progress(p) -> None:
    """--quiet and --progress, on every command (generator.progress shows what they select)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true",
                       help="no build notices and no progress bars on stderr (errors, warnings and results still show)")
    group.add_argument("--progress", action="store_true",
                       help="progress bars (with the rate and the time left) even where stderr is no terminal "
                            "(default: bars on a terminal only; build notices always)")


def log(message: str) -> None:
    """A progress line on stderr (a notice: silenced by --quiet)."""
    from ..progress import notice

    notice(message)
