"""``demo``: the paper's two examples (Figs. 3 and 5), or the convergence and strain-basis studies."""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import InputError
from .options import EXIT_OK, add_figure_format, choice, figure_formats, log, quiet


def add(sub) -> None:
    from ..studies.demo import DEFAULT_ATOL, DEFAULT_RTOL

    p = sub.add_parser("demo", help="reproduce the paper's Figs. 3 and 5: figures, CSVs and a summary")
    p.add_argument("--out", default="demo-output", help="output directory (default: ./demo-output)")
    p.add_argument("--backend", type=choice("backend", "--backend"), default="c",
                   help="c (default; falls back to numpy without a compiler) or numpy")
    p.add_argument("--rtol", type=float, default=DEFAULT_RTOL, help=f"relative tolerance (default {DEFAULT_RTOL:g})")
    p.add_argument("--atol", type=float, default=DEFAULT_ATOL, help=f"absolute tolerance (default {DEFAULT_ATOL:g})")
    p.add_argument("--docs", action="store_true",
                   help="also copy the figures into docs/figures/ of the source tree (as the README shows them)")
    p.add_argument("--study", choices=("convergence", "strain-basis", "all"),
                   help="run the mode-convergence and/or strain-basis study instead (docs/convergence.md)")
    add_figure_format(p)
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=main)


def main(args) -> int:
    from ..studies import convergence, demo

    for name in ("rtol", "atol"):
        v = getattr(args, name)
        if not math.isfinite(v) or not 0 < v < 1:
            raise InputError(f"--{name}: must be a number in (0, 1), got {v!r}")
    formats = figure_formats(args.formats)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    say = quiet if args.quiet else log
    if args.study:
        figures = convergence.study(args.study, out, args.backend, say=say, formats=formats)
    else:
        text, figures = demo.demo(out, args.backend, args.rtol, args.atol, say, formats=formats)
        if not args.quiet:
            print(text)
            log(f"wrote {', '.join(sorted(p.name for p in out.iterdir()))} into {out}")
    if args.docs:
        for copy in demo.copy_to_docs(figures):
            say(f"copied {copy.name} -> {copy}")
    return EXIT_OK
