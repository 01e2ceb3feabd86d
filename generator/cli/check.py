"""``check``: the symbolic equations against the hand-derived Eqs. 27-28 (exit 0 if and only if they agree)."""
from __future__ import annotations

from ..progress import Counter, println
from .options import EXIT_OK, add_method, command


def add(sub) -> None:
    p = command(sub, "check", "compare the symbolic equations with the hand-derived Eqs. 27-28",
                description="Compares the equations of motion that SymPy derives with the hand-derived Eqs. "
                            "27-28, symbolically and numerically. Exit 0 if and only if they agree, 1 if not.")
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2",
                   help="one set of mode counts mu1, mu2, nu1, nu2 (default: the standard set of symbolic/check.py)")
    add_method(p, None)
    p.add_argument("--quick", action="store_true", help="skip the n = 10 numeric comparison")
    p.set_defaults(run=main)


def main(args) -> int:
    from ..model.scene import parse_counts
    from ..names import METHODS
    from ..symbolic.check import run_checks

    counts = parse_counts(args.modes).as_tuple() if args.modes else None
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
