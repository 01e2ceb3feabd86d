"""``check``: the symbolic equations against the hand-derived Eqs. 27-28 (exit 0 if and only if they agree)."""
from __future__ import annotations

from ..checks import COUNT_RANGE
from ..progress import Counter, println
from .options import EXIT_OK, MODES_HELP, add_method, command, modes


def add(sub) -> None:
    p = command(sub, "check", "compare the symbolic equations with the hand-derived Eqs. 27-28",
                description="Compares the equations of motion that SymPy derives with the hand-derived Eqs. "
                            "27-28, symbolically and numerically. Exit 0 if and only if they agree, 1 if not.")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2",
                   help="one set of mode counts: " + MODES_HELP.format(low=COUNT_RANGE[0], high=COUNT_RANGE[1]).replace(
                       "default: the scene's", "default: the standard set of symbolic/check.py"))
    add_method(p, None)
    p.add_argument("--quick", action="store_true", help="skip the n = 10 numeric comparison and the 3-D LagrangesMethod route")
    p.set_defaults(run=main)


def main(args) -> int:
    from ..names import METHODS
    from ..symbolic.check import run_checks

    counts = modes(args.modes, args.method).as_tuple() if args.modes else None
    progress = Counter("check", "checks")

    def report(r) -> None:
        counts = ",".join(map(str, r.counts))
        println(f"{'ok  ' if r.ok else 'FAIL'} {r.kind:16s} {r.method:6s} {counts:12s} {r.detail}")

    try:
        results = run_checks(args.method or METHODS, counts, quick=args.quick, progress=progress, report=report)
    finally:
        progress.close()
    failed = sum(not r.ok for r in results)
    print(f"{len(results) - failed} passed, {failed} failed")
    return EXIT_OK if failed == 0 else 1
