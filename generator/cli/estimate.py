"""simulate's error options: ``--estimate-error``, ``--accuracy`` and ``--summary`` (docs/cli.md, "simulate").

Kept apart from simulate.py so that the command's own module only adds them and calls :func:`run`."""
from __future__ import annotations

import sys

from ..errors import InputError
from ..progress import notice
from .options import run_number

#: The target is out of reach of the model: the best run is written (docs/cli.md, "Exit status").
EXIT_OUT_OF_REACH = 4
EXIT_ROW = (EXIT_OUT_OF_REACH, "--accuracy is out of reach of the model: the run with the smallest estimate is "
                               "written, and one line says what it reached")

HELP_EPILOG = ("--estimate-error estimates the run's error in u1, u2 (u3, phi in 3-D) as shares of each one's "
               "peak, split into modal truncation (the next two rungs of counts), integration (a tenth of the "
               "tolerances) and, for mixed, nnc, hdv and cl, the model (against exact at the same counts); "
               "--accuracy A picks the cheapest counts and tolerances whose estimate is at most A, says what it "
               "chose on stderr, and exits 4 with the best run written where A is out of reach of the model. "
               "docs/validation.md, \"Error estimates\", shows how they hold against the references.")


def add_options(p) -> None:
    """The three options on simulate's parser."""
    p.add_argument("--estimate-error", action="store_true",
                   help="estimate the run's error (3-4 more runs; one line on stderr, and in --summary): its modal "
                        "truncation, integration and model parts as shares of each output's peak")
    p.add_argument("--accuracy", type=run_number, metavar="A",
                   help="a target error, as a share of the peak of every output (0 < A < 1, e.g. 1e-3): picks the "
                        "cheapest mode counts and tolerances whose estimated error meets it, in place of --modes, "
                        "--rtol and --atol, and says what it chose; exit 4 if it is out of reach")
    p.add_argument("--summary", action="store_true",
                   help="print the run's summary on stderr: what ran, the peaks, the error estimate, the cost")


def check(args) -> float | None:
    """The validated --accuracy (None without it): one-line InputErrors, before anything runs. The run's own
    checks (pipeline.simulate) then refuse it beside explicit counts; here the flags are named."""
    if args.accuracy is None:
        return None
    from ..analysis.accuracy import check_accuracy

    target = check_accuracy(args.accuracy, "--accuracy")
    if args.modes:
        raise InputError("--accuracy: it picks the mode counts; give it or --modes, not both")
    if args.kernel == "specialised":
        raise InputError("--accuracy: its runs take the kernel --kernel auto picks; drop --kernel specialised")
    return target


def report(args, result) -> int | None:
    """On stderr: what --accuracy chose (or, out of reach, the best it reached: shown with --quiet too), the
    estimate's line (--estimate-error) and the summary (--summary); the exit status --accuracy asks for, or None."""
    chosen = result.stats.get("accuracy")
    if chosen is not None:
        if chosen["reached"]:
            notice(chosen["line"])
        else:
            print(chosen["line"], file=sys.stderr)
    estimate = result.stats.get("error_estimate")
    if estimate and args.estimate_error and not args.summary:
        print(estimate["line"], file=sys.stderr)
    if args.summary:
        print(result.summary(), file=sys.stderr)
    return None if chosen is None or chosen["reached"] else EXIT_OUT_OF_REACH
