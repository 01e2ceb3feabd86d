"""``demo``: the paper's two examples (Figs. 3 and 5), or the convergence and strain-basis studies, or the 3-D
beam's gravity scenes (``--study blade``)."""
from __future__ import annotations

import math

from ..errors import InputError
from .options import EXIT_OK, add_backend, add_figure_format, command, figure_formats, log, made, output_path


def add(sub) -> None:
    from ..studies.demo import DEFAULT_ATOL, DEFAULT_RTOL

    p = command(sub, "demo", "reproduce the paper's Figs. 3 and 5: figures, CSVs and a summary")
    p.add_argument("--out", default="demo-output", metavar="DIR", help="output directory (default: ./demo-output)")
    add_backend(p)
    p.add_argument("--rtol", type=float, default=DEFAULT_RTOL, metavar="R",
                   help="relative tolerance of the runs, 0 < R < 1")
    p.add_argument("--atol", type=float, default=DEFAULT_ATOL, metavar="A",
                   help="absolute tolerance of the runs, 0 < A < 1")
    p.add_argument("--docs", action="store_true",
                   help="also copy the figures into docs/figures/ of the source tree (as the README shows them)")
    p.add_argument("--study", choices=("convergence", "strain-basis", "all", "blade"),
                   help="instead: the mode-convergence study, the strain-basis study, or both (all; "
                        "docs/convergence.md), or the 3-D beam's gravity scenes against the 3-D reference (blade; "
                        "docs/validation.md)")
    add_figure_format(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..studies import blade, convergence, demo

    for name in ("rtol", "atol"):
        v = getattr(args, name)
        if not math.isfinite(v) or not 0 < v < 1:
            raise InputError(f"--{name}: must be a number in (0, 1), got {v!r}")
    formats = figure_formats(args.formats)
    out = made(output_path("--out", args.out, directory=True))
    if args.study == "blade":
        figures = blade.study(out, args.backend, say=log, formats=formats)
    elif args.study:
        figures = convergence.study(args.study, out, args.backend, say=log, formats=formats)
    else:
        text, figures = demo.demo(out, args.backend, args.rtol, args.atol, log, formats=formats)
        if not args.quiet:
            print(text)
            log(f"wrote {', '.join(sorted(p.name for p in out.iterdir()))} into {out}")
    if args.docs:
        for copy in demo.copy_to_docs(figures):
            log(f"copied {copy.name} -> {copy}")
    return EXIT_OK
