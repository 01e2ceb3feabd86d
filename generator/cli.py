"""beamgen: rotating-beam equations of motion, derived, generated, checked and integrated.

Usage: ``python -m generator COMMAND ...``; every command has ``--help``.

Bad input exits 2 with one line on stderr; a failed integration exits 3 naming the time, after writing the
rows computed so far.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .errors import InputError

EXIT_OK, EXIT_INPUT, EXIT_FAILED = 0, 2, 3


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise InputError(f"{self.prog}: {message}")


def _positive_float(name: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{name}: expected a number, got {text!r}") from None
        if not math.isfinite(value) or value <= 0:
            raise InputError(f"{name}: must be a finite positive number, got {text!r}")
        return value

    return parse


def _method(text: str) -> str:
    from .methods import METHODS

    if text not in METHODS:
        raise InputError(f"--method: unknown method {text!r} (known: {', '.join(METHODS)})")
    return text


def _load_scene(spec: str):
    from .scene import load_scene

    return load_scene(spec)


def _counts(scene, text: str | None):
    from .scene import parse_counts

    return scene.counts if text is None else parse_counts(text)


def _scene_with(args):
    from .scene import with_counts

    scene = _load_scene(args.scene)
    if getattr(args, "modes", None):
        scene = with_counts(scene, _counts(scene, args.modes))
    return scene


def _form(text: str) -> str:
    from .kernel import FORMS

    if text not in FORMS:
        raise InputError(f"--form: unknown kernel form {text!r} (known: {', '.join(FORMS)})")
    return text


def _add_form(p) -> None:
    p.add_argument("--form", type=_form, default="auto",
                   help="kernel form: unrolled (straight-line code, fastest per call), tables (coefficient tables, "
                        "builds in seconds at any mode count), or auto (default: tables above 16 coordinates)")


# ------------------------------------------------------------------------------------------- simulate
def _add_simulate(sub):
    p = sub.add_parser("simulate", help="integrate a scene and write t,u1,u2 as CSV")
    p.add_argument("scene", help="cantilever, simply-supported, or a TOML scene file")
    p.add_argument("--method", type=_method, default="mixed")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2", help="mode counts (default: the scene's)")
    p.add_argument("--backend", default="c", help="c (default; falls back to numpy without a compiler) or numpy")
    p.add_argument("--t-end", type=_positive_float("--t-end"), help="end time in s (default: the scene's)")
    p.add_argument("--dt-out", type=_positive_float("--dt-out"), default=0.01, help="output step in s")
    p.add_argument("--rtol", type=_positive_float("--rtol"), default=1e-6)
    p.add_argument("--atol", type=_positive_float("--atol"), default=1e-9)
    p.add_argument("--integrator", help="native (compiled Radau IIA; default with C), rodas (compiled Rodas5P), radau, bdf, lsoda, rk45, dop853")
    p.add_argument("--energy", action="store_true", help="add the columns T, V and the Jacobi integral h")
    p.add_argument("--no-specialize", action="store_true", help="use the general kernel, not one specialised to the scene")
    p.add_argument("--out", default="-", help="CSV file, or - for stdout")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--max-deflection", type=_positive_float("--max-deflection"), default=None,
                   help="deflection (m) beyond which the run counts as diverged (default: the beam length)")
    _add_form(p)
    p.set_defaults(run=_simulate)


def _simulate(args) -> int:
    from .simulate import BACKENDS, INTEGRATORS, run, write_csv

    if args.backend not in BACKENDS:
        raise InputError(f"--backend: unknown backend {args.backend!r} (known: {', '.join(BACKENDS)})")
    if args.integrator is not None and args.integrator not in INTEGRATORS:
        raise InputError(f"--integrator: unknown integrator {args.integrator!r} (known: {', '.join(INTEGRATORS)})")
    if args.rtol >= 1:
        raise InputError(f"--rtol: must be below 1, got {args.rtol:g}")
    scene = _scene_with(args)
    t_end = args.t_end if args.t_end is not None else scene.t_end
    if args.dt_out > t_end:
        raise InputError(f"--dt-out: {args.dt_out:g} s exceeds the end time {t_end:g} s")
    if t_end / args.dt_out > 1e7:
        raise InputError(f"--dt-out: {args.dt_out:g} s gives more than 1e7 output rows")
    out_path = None if args.out == "-" else Path(args.out)
    if out_path is not None and out_path.parent and not out_path.parent.exists():
        raise InputError(f"--out: directory {str(out_path.parent)!r} does not exist")
    result = run(scene, args.method, scene.counts.as_tuple(), args.backend, args.integrator, args.rtol, args.atol,
                 args.dt_out, t_end, args.energy, not args.no_specialize, progress=not args.quiet,
                 max_deflection=args.max_deflection, form=args.form)
    if out_path is None:
        write_csv(result, sys.stdout)
    else:
        with open(out_path, "w") as fh:
            write_csv(result, fh)
    if not result.ok:
        print(f"error: integration failed at t = {result.t_failed:.6g} s: {result.message} "
              f"({len(result.t)} rows written)", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


# ------------------------------------------------------------------------------------------- generate
def _add_generate(sub):
    p = sub.add_parser("generate", help="write kernels (C, numpy, metadata) into a directory")
    p.add_argument("--all", action="store_true", help="everything generated/ holds")
    p.add_argument("--out", default=None, help="target directory (default: generated/ with --update, else required)")
    p.add_argument("--update", action="store_true", help="rewrite generated/ in place")
    p.add_argument("--scene", default=None, help="scene whose kernels to generate")
    p.add_argument("--method", type=_method, action="append", help="method (repeatable; default all four)")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2", help="mode counts (default: the scene's)")
    p.add_argument("--no-specialize", action="store_true", help="only the general kernel")
    _add_form(p)
    p.set_defaults(run=_generate)


def _generate(args) -> int:
    from .golden import generate_all, generate_for, write_all

    if args.update:
        from .kernel import REPO_GENERATED

        out = REPO_GENERATED
        args.all = args.all or args.scene is None
    elif args.out:
        out = Path(args.out)
    else:
        raise InputError("generate: give --out DIR (or --update to rewrite generated/)")
    if args.all:
        if args.form != "auto":
            raise InputError("--form: generated/ holds each kernel in its automatic form; drop --form with --all/--update")
        files = generate_all()
    else:
        scene = _load_scene(args.scene or "cantilever")
        from .scene import with_counts

        if args.modes:
            scene = with_counts(scene, _counts(scene, args.modes))
        files = generate_for(scene, args.method or None, not args.no_specialize, args.form)
    write_all(out, files)
    print(f"wrote {len(files)} files to {out}", file=sys.stderr)
    return EXIT_OK


# ------------------------------------------------------------------------------------------- check
def _add_check(sub):
    p = sub.add_parser("check", help="compare the symbolic equations with the hand-derived Eqs. 27-28")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2", help="one set of counts (default: the standard set)")
    p.add_argument("--method", type=_method, action="append", help="method (repeatable; default all four)")
    p.add_argument("--quick", action="store_true", help="skip the n = 10 numeric comparison")
    p.set_defaults(run=_check)


def _check(args) -> int:
    from .check import run_checks
    from .scene import parse_counts
    from .methods import METHODS

    counts = parse_counts(args.modes).as_tuple() if args.modes else None
    results = run_checks(args.method or METHODS, counts, quick=args.quick)
    for r in results:
        print(f"{'ok  ' if r.ok else 'FAIL'} {r.kind:16s} {r.method:6s} {','.join(map(str, r.counts)):12s} {r.detail}")
    failed = sum(not r.ok for r in results)
    print(f"{len(results) - failed} passed, {failed} failed")
    return EXIT_OK if failed == 0 else 1


# ------------------------------------------------------------------------------------------- inspect
def _add_inspect(sub):
    p = sub.add_parser("inspect", help="print the derived equations of motion and the op counts")
    p.add_argument("scene")
    p.add_argument("--method", type=_method, default="mixed")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2")
    p.add_argument("--format", choices=("text", "latex"), default="text")
    p.add_argument("--ops", action="store_true", help="only 'ops NAME N' per emitted function")
    p.add_argument("--no-specialize", action="store_true", help="the general kernel instead of the specialised one")
    _add_form(p)
    p.set_defaults(run=_inspect)


def _inspect(args) -> int:
    from .inspect_equations import inspect

    scene = _scene_with(args)
    print(inspect(scene, args.method, scene.counts.as_tuple(), args.format, args.ops, not args.no_specialize,
                  args.form))
    return EXIT_OK


# ------------------------------------------------------------------------------------------- others
def _add_module(sub, name: str, module: str, help_text: str):
    """Commands whose arguments and work live in their own module (add_arguments / main)."""
    import importlib

    mod = importlib.import_module(f"generator.{module}")
    p = sub.add_parser(name, help=help_text)
    mod.add_arguments(p)
    p.set_defaults(run=mod.main)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m generator", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)
    _add_simulate(sub)
    _add_generate(sub)
    _add_check(sub)
    _add_inspect(sub)
    for name, module, help_text in (
        ("demo", "demo", "reproduce the paper's Figs. 3 and 5: figures, CSVs and a summary"),
        ("frequencies", "frequencies", "natural frequencies about the steady state against spin rate"),
        ("bench", "bench", "work-precision benchmark: run time against error"),
        ("stress", "stress", "numerical stability under stress"),
    ):
        try:
            _add_module(sub, name, module, help_text)
        except ModuleNotFoundError as exc:
            if exc.name != f"generator.{module}":
                raise
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.run(args) or 0)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
