"""``stress``: numerical stability under stress (many modes, harsh motion, long runs, bad bases, tolerances)."""
from __future__ import annotations

import time

from ..errors import InputError
from ..names import program
from ..progress import task
from .options import EXIT_OK, command, log, output_path


def add(sub) -> None:
    from ..studies.stress import CASES

    parser = command(sub, "stress", "numerical stability under stress",
                     description="Runs the stress cases (many modes, harsh motion, long runs, bad bases, tight and "
                                 "loose tolerances) and writes the report of docs/stress.md.")
    parser.add_argument("--quick", action="store_true", help="a small subset, well under a minute")
    parser.add_argument("--out", default="stress-out", metavar="DIR", help="directory for stress.md and stress.csv")
    parser.add_argument("--case", action="append", metavar="CASE",
                        help=f"run only this case, one of {', '.join(CASES)} (repeatable; default: all)")
    parser.set_defaults(run=main)


def main(args) -> int:
    from ..studies.stress import CASES, to_markdown, write_report

    chosen = args.case or list(CASES)
    unknown = [c for c in chosen if c not in CASES]
    if unknown:
        raise InputError(f"--case: unknown case {unknown[0]!r} (known: {', '.join(CASES)})")
    out = output_path("--out", args.out, directory=True)
    invocation = f"{program()} stress" + (" --quick" if args.quick else "") + f" --out {args.out}" + "".join(
        f" --case {c}" for c in (args.case or []))
    start = time.perf_counter()
    rows = []
    with task("stress", len(chosen), "cases") as bar:
        for k, name in enumerate(chosen):
            bar.update(k)
            new = CASES[name](args.quick)
            for r in new:
                log(f"{r.case:16s} {r.setting:58s} {r.outcome:10s} {r.figure}")
            rows += new
        bar.update(len(chosen))
    total = time.perf_counter() - start
    write_report(rows, out, invocation, total)
    print(to_markdown(rows, invocation, total))
    return EXIT_OK
