"""simulate's error options: ``--estimate-error``, ``--accuracy`` and ``--summary FILE`` (docs/cli.md, "simulate").

Kept apart from simulate.py so that the command's own module only adds them, checks them and calls
:func:`report`."""
from __future__ import annotations

import json
import math
import sys

from ..errors import InputError
from ..names import DEFAULT_ATOL, DEFAULT_RTOL
from ..progress import notice
from .options import output_path, run_number

#: The target is out of reach of the model: the best run is written (docs/cli.md, "Exit status").
EXIT_OUT_OF_REACH = 4
EXIT_ROW = (EXIT_OUT_OF_REACH, "--accuracy is out of reach of the model: the run with the smallest estimate is "
                               "written, and one line says what it reached")

HELP_EPILOG = ("--estimate-error estimates the run's error in u1, u2 (u3, phi in 3-D) as shares of each one's "
               "peak, split into modal truncation (the next two rungs of counts), integration (a tenth of the "
               "tolerances) and, for mixed, nnc, hdv and cl, the model (against exact at the same counts); "
               "--accuracy A picks the cheapest counts and tolerances whose estimate is at most A, says what it "
               "chose on stderr, and exits 4 with the best run written where A is out of reach of the model. "
               "--summary FILE writes the run's summary as JSON (the estimate's shares under \"error_estimate\": "
               "u2, u2_modal, u2_time, u2_model, ...; the pick under \"accuracy\"). docs/validation.md, \"Error "
               "estimates\", shows how they hold against the references.")


def add_options(p) -> None:
    """The three options on simulate's parser."""
    p.add_argument("--estimate-error", action="store_true",
                   help="estimate the run's error (3-4 more runs; one line on stderr, and in --summary): its modal "
                        "truncation, integration and model parts as shares of each output's peak")
    p.add_argument("--accuracy", type=run_number, metavar="A",
                   help="a target error, as a share of the peak of every output (0 < A < 1, e.g. 1e-3): picks the "
                        "cheapest mode counts and tolerances whose estimated error meets it, in place of --modes, "
                        "--rtol and --atol (not given with them, --energy, --form, --kernel or --loads), and says what it "
                        "chose; exit 4 if it is out of reach")
    p.add_argument("--summary", metavar="FILE",
                   help="write the run's summary as JSON to FILE (- for stdout, with --out FILE): what ran, the "
                        "peaks, the error estimate's shares and the --accuracy pick; its text goes to stderr")


def _given(value, default) -> bool:
    """Whether a run option was on the command line: argparse leaves the default object itself where it was
    not, and a value parsed from the command line is a new float even where it equals the default."""
    return value is not default


def check(args) -> float | None:
    """The --summary path and the validated --accuracy (None without it): one-line InputErrors, before anything
    runs. The run's own checks (pipeline.simulate) then refuse it beside explicit counts; here the flags are
    named. --accuracy picks the counts, tolerances and kernel, and its runs write t, u1, u2: the options it would
    override or ignore are refused."""
    if args.summary is not None:
        if args.summary == "-" and args.out == "-":
            raise InputError("--summary: - is stdout, where the CSV goes; give --out FILE or --summary FILE")
        if args.summary != "-":
            output_path("--summary", args.summary, directory=False)
    if args.accuracy is None:
        return None
    from ..analysis.accuracy import check_accuracy

    target = check_accuracy(args.accuracy, "--accuracy")
    if args.modes:
        raise InputError("--accuracy: it picks the mode counts; give it or --modes, not both")
    set_tolerances = [flag for flag, value, default in (("--rtol", args.rtol, DEFAULT_RTOL),
                                                         ("--atol", args.atol, DEFAULT_ATOL)) if _given(value, default)]
    if set_tolerances:
        raise InputError(f"--accuracy: it picks --rtol and --atol; give it or {' and '.join(set_tolerances)}, "
                         "not both")
    for flag, ignored in (("--energy", args.energy), ("--form", args.form != "auto"),
                          ("--kernel", args.kernel != "auto"), ("--no-specialize", args.no_specialize),
                          ("--loads", getattr(args, "loads", False))):
        if ignored:
            raise InputError(f"--accuracy: its runs take the kernel form auto picks and write t,u1,u2; drop "
                             f"{flag}")
    return target


def summary(args, result) -> dict:
    """The --summary JSON: what ran, how it ended, the peaks, the cost, the error estimate's shares (flat keys:
    ``analysis.error_estimate.flat``) and the --accuracy pick (docs/cli.md, "simulate")."""
    import numpy as np

    from ..analysis.error_estimate import flat

    chosen = result.stats.get("accuracy")
    estimate = result.stats.get("error_estimate")
    rtol, atol = (chosen["rtol"], chosen["atol"]) if chosen else (args.rtol, args.atol)
    peaks = {}
    for name in ("u1", "u2", "u3", "phi"):
        if name in result.columns and len(result.t):
            k = int(np.argmax(np.abs(result[name])))
            peaks[name] = {"value": float(result[name][k]), "t": float(result.t[k])}
    out = {"scene": result.scene, "method": result.method, "counts": list(result.counts), "rtol": rtol,
           "atol": atol, "integrator": result.integrator, "backend": result.backend, "ok": result.ok,
           "message": result.message, "t_end": float(result.t[-1]) if len(result.t) else None, "peaks": peaks,
           "cost": {"wall_s": result.wall_s, **{k: result.stats[k] for k in ("n_accepted", "n_rejected", "nfev",
                                                                               "njev", "nlu") if k in result.stats}},
           "error_estimate": None, "accuracy": None}
    if estimate:
        out["error_estimate"] = {**flat(estimate), "on_deflection": estimate["on_deflection"],
                                 "converged": estimate["converged"], "ratio": estimate["ratio"],
                                 "t_end": estimate["t_end"], "covers_run": estimate["covers_run"],
                                 "extra_runs": estimate["extra_runs"], "extra_wall_s": estimate["extra_wall_s"],
                                 "notes": estimate["notes"], "line": estimate["line"]}
    if chosen:
        out["accuracy"] = {"target": chosen["target"], "counts": chosen["counts"], "rtol": chosen["rtol"],
                           "atol": chosen["atol"], "met": chosen["reached"],
                           "estimate": estimate["on_deflection"] if estimate else None,
                           "candidates": len(chosen["tried"]), "tried": chosen["tried"], "line": chosen["line"]}
    return out


def report(args, result) -> int | None:
    """On stderr: what --accuracy chose (or, out of reach, the best it reached: shown with --quiet too), the
    estimate's line (--estimate-error) or the text summary (--summary, not with --quiet); the --summary JSON to
    its file; the exit status --accuracy asks for, or None."""
    from ..files import write_atomic

    chosen = result.stats.get("accuracy")
    if chosen is not None:
        if chosen["reached"]:
            notice(chosen["line"])
        else:
            print(chosen["line"], file=sys.stderr)
    estimate = result.stats.get("error_estimate")
    if estimate and args.estimate_error and args.summary is None:
        print(estimate["line"], file=sys.stderr)
    if args.summary is not None:
        notice(result.summary())
        text = json.dumps(_plain(summary(args, result)), indent=1, allow_nan=False) + "\n"
        if args.summary == "-":
            sys.stdout.write(text)
        else:
            write_atomic(args.summary, text)
    return None if chosen is None or chosen["reached"] else EXIT_OUT_OF_REACH


def _plain(value):
    """JSON-ready: numpy scalars as Python numbers, tuples as lists, a share that is not finite (no peak, no
    rung to compare) as null."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
