"""beamgen: rotating-beam equations of motion, derived, generated, checked and integrated.

Usage: ``python -m generator COMMAND ...`` (or ``beamgen COMMAND ...``); every command has ``--help``, and
docs/cli.md is the contract of them all.

Bad input exits 2 with one line on stderr; a failed integration exits 3 naming the time, after writing the
rows computed so far. This package is the only place that prints to the user and picks an exit status: the
library raises :class:`generator.errors.InputError` and warns with :class:`generator.errors.BeamgenWarning`.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from ..errors import BeamgenWarning, InputError
from ..progress import end_line, reporting
from ..names import program
from ..version import __version__
from . import (bench, check, demo, export_fmu, frequencies, generate, inspect, linearize, simulate, stress, sweep,
               validate)
from .options import (EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED, EXIT_OK,  # noqa: F401 (the exit codes: contract)
                      Parser, add_progress, exit_status)

COMMANDS = (simulate, generate, check, inspect, demo, frequencies, linearize, bench, stress, validate, sweep, export_fmu)


EPILOG = exit_status("a run failed or diverged: one line on stderr names the time, and the rows up to it are "
                     "written", ((1, "check only: the symbolic and the hand-derived equations disagree"),)) + (
    "\n\nThe command line's contract: docs/cli.md.")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; its program name is the one the user invoked (names.program)."""
    parser = Parser(prog=program(), description=__doc__.splitlines()[0], epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"beamgen {__version__}",
                        help="print the version (beamgen X.Y.Z) and exit")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, required=True, metavar="COMMAND",
                                title="commands", help="run COMMAND --help for its options")
    for command in COMMANDS:
        command.add(sub)
    for command_parser in sub.choices.values():
        add_progress(command_parser)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A BeamgenWarning as one line on stderr ("warning: ..."), the others as Python shows them."""
    if issubclass(category, BeamgenWarning):
        end_line()
        print(f"warning: {message}", file=sys.stderr)
    else:
        _default_show(message, category, filename, lineno, file, line)


_default_show = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    warnings.showwarning = _show_warning
    try:
        parser = build_parser()
        if not (sys.argv[1:] if argv is None else argv):  # as git does: the commands, not one line about one
            print(parser.format_help(), end="", file=sys.stderr)
            return EXIT_INPUT
        args = parser.parse_args(argv)
        with reporting(quiet=args.quiet, bars=True if args.progress else None):
            return int(args.run(args) or 0)
    except InputError as exc:
        end_line()
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        end_line()
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader stopped early (| head): no traceback, and none at exit either
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    finally:
        warnings.showwarning = _default_show
