"""``bench``: the work-precision study (run time against error), or per-call kernel costs (``--kernels``)."""
from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError
from ..files import write_atomic, write_json
from ..names import FORMS
from .options import add_figure_format, command, figure_formats, log, made, output_path


def add(sub) -> None:
    from ..studies.bench.work_precision import TIMEOUT_S

    parser = command(sub, "bench", "work-precision benchmark: run time against error, or one of the other studies",
                     description="Runs the work-precision study (docs/benchmarks.md), or with one of the options "
                                 "marked 'instead' another study. Progress goes to stderr, the tables to stdout.")
    # the studies run instead of the work-precision study: one at a time (argparse: "not allowed with", exit 2)
    study = parser.add_mutually_exclusive_group()
    parser.add_argument("--quick", action="store_true", help="only the cantilever at its default counts (minutes)")
    parser.add_argument("--json", default=None, metavar="FILE",
                        help="write the rows as JSON to FILE (default: OUT/bench.json, OUT/kernels.json or "
                             "OUT/exudyn.json; with --sweep, only when given)")
    parser.add_argument("--out", default="bench-output", metavar="DIR",
                        help="directory for the table, JSON and figures")
    parser.add_argument("--repeats", type=int, default=3, metavar="N",
                        help="runs per point, at least 1: the median is reported")
    parser.add_argument("--no-lambdify", action="store_true", help="skip the sympy.lambdify baseline")
    parser.add_argument("--explicit", action="store_true", help="add scipy DOP853 at rtol 1e-6 (~90 s per scene)")
    study.add_argument("--kernels", action="store_true",
                       help="instead: per-call costs, generation and compile time, and wall time against n")
    parser.add_argument("--timeout", type=float, default=None, metavar="S",
                        help=f"CPU-time cap per scipy run in s (default {TIMEOUT_S:g})")
    parser.add_argument("--sizes", default="2,3,5,8,10,20", metavar="N,N,...",
                        help="with --kernels: the n of counts n,n,n,n")
    parser.add_argument("--forms", default="unrolled,tables,quadrature", metavar="FORM,...",
                        help="with --kernels: the kernel forms to measure, some of unrolled, tables, quadrature; "
                             "unrolled runs only up to --unrolled-max")
    parser.add_argument("--unrolled-max", type=int, default=10, metavar="N",
                        help="with --kernels: the largest n for the unrolled form; n = 20 takes ~4 min to build")
    study.add_argument("--from-json", nargs="+", default=None, metavar="FILE",
                       help="re-render the table and figures of earlier runs' JSON (merged) without running anything")
    parser.add_argument("--cases", default=None, metavar="SCENE:MU1,MU2,NU1,NU2;...",
                        help="run only these cases, e.g. 'cantilever:10,10,10,10' (default: the study's four)")
    study.add_argument("--derive", metavar="N,N,...", default=None,
                       help="instead: the derivation's time and size at counts n,n,n,n (e.g. 5,10,20)")
    study.add_argument("--exudyn", action="store_true",
                       help="instead: the exact method against Exudyn at equal error, side by side (needs the "
                            "validate extra; about 2 min)")
    study.add_argument("--exact-cost", action="store_true",
                       help="instead: a compiled exact run against a compiled mixed run, side by side (under a "
                            "minute)")
    study.add_argument("--sweep", action="store_true",
                       help="instead: sweep throughput, threads and Dask (about a minute; Dask needs the dask extra)")
    study.add_argument("--build-times", action="store_true",
                       help="instead: generate and compile times of the cantilever's specialised kernels against n "
                            "(what a first simulate waits for; about 5 min)")
    study.add_argument("--loop-variants", action="store_true",
                       help="instead: the compiled Radau loop against its variants (scipy's step-size controller, "
                            "LU solves), side by side on the rtol grid (about 3 min)")
    study.add_argument("--specialization", action="store_true",
                       help="instead: general against specialised kernels (op counts, per-call cost, 30 s runs)")
    add_figure_format(parser)
    parser.set_defaults(run=main)


def main(args) -> int:
    from ..studies.bench import work_precision as wp
    from ..studies.bench.kernels import kernel_study
    from ..studies.bench.report import kernel_tables, plot, tables

    formats = figure_formats(args.formats)
    if args.repeats < 1:
        raise InputError(f"--repeats: must be at least 1, got {args.repeats}")
    json_path = output_path("--json", args.json, directory=False, made_with=args.out) if args.json else None
    if args.sweep:
        from ..studies.bench import sweep as sweep_bench
        from ..studies.sweep.distributed import dask_available

        result = sweep_bench.study(repeats=args.repeats, dask_workers=(1, 2) if dask_available() else ())
        print(sweep_bench.table(result))
        if json_path is not None:
            write_json(_made_parent(json_path), result)
        return 0
    if args.build_times:
        from ..studies.bench import build_times

        result = build_times.study(log=log)
        if json_path is not None:
            write_json(_made_parent(json_path), result, sort_keys=True)
        print(build_times.table(result))
        return 0
    if args.exact_cost:
        from ..studies.bench import exact_cost

        print(exact_cost.table(exact_cost.study(max(args.repeats, 7))))
        return 0
    if args.loop_variants:
        from ..studies.bench import loop_variants

        rows = loop_variants.study(max(args.repeats, 7), log=log)
        if json_path is not None:
            write_json(_made_parent(json_path), rows)
        print(loop_variants.table(rows))
        return 0
    if args.derive:
        from ..studies.bench.derivation import report

        try:
            sizes = [int(s) for s in args.derive.split(",")]
        except ValueError:
            raise InputError(f"--derive: expected integers like 5,10,20, got {args.derive!r}") from None
        if any(not 1 <= n <= 40 for n in sizes):
            raise InputError(f"--derive: each n must lie in 1..40, got {args.derive!r}")
        print(report(sizes))
        return 0
    if args.specialization:
        from ..studies.bench.specialization import report

        print(report(max(args.repeats, 1)))
        return 0
    out = output_path("--out", args.out, directory=True)  # made once the study's own checks have passed
    if args.exudyn:
        from ..studies.bench import exudyn as ex
        from ..validation.reference import exudyn_available

        if not exudyn_available():
            raise InputError('--exudyn: Exudyn is not installed (pip install -e ".[validate]")')
        made(out)
        result = ex.study(repeats=max(args.repeats, 1), log=log)
        markdown = ex.report(result)
        path = json_path or out / "exudyn.json"
        write_json(_made_parent(path), result, sort_keys=True)
        write_atomic(out / "exudyn.md", markdown)
        print(markdown)
        log(f"wrote {path} and {out / 'exudyn.md'}")
        return 0
    if args.kernels:
        try:
            sizes = sorted({int(s) for s in args.sizes.split(",")})
        except ValueError:
            raise InputError(f"--sizes: expected integers like 2,3,5, got {args.sizes!r}") from None
        forms = [f.strip() for f in args.forms.split(",") if f.strip()]
        concrete = tuple(f for f in FORMS if f != "auto")
        bad = [f for f in forms if f not in concrete]
        if bad or not forms:
            raise InputError(f"--forms: expected some of {', '.join(concrete)}, got {args.forms!r}")
        result = kernel_study(sizes, args.repeats, partial=made(out) / "kernels.partial.json", forms=forms,
                              unrolled_max=args.unrolled_max, log=log)
        _write(out, json_path or out / "kernels.json", result, kernel_tables(result))
        return 0
    if args.from_json:
        parts = [json.loads(Path(f).read_text()) for f in args.from_json]
        made(out)
        result = parts[0]
        for extra in parts[1:]:
            for k in ("rows", "cases"):
                result[k] += extra.get(k, [])
            result.get("speedup_at_1e-6", {}).update({k: v for k, v in extra.get("speedup_at_1e-6", {}).items()
                                                      if k not in result.get("speedup_at_1e-6", {})})
        if "per_call" in result:
            write_atomic(out / "kernels.md", kernel_tables(result))
        else:
            for case in result["cases"]:  # recompute the derived figures (older JSON may lack some)
                rows = [r for r in result["rows"] if r["scene"] == case["scene"] and r["modes"] == case["modes"]]
                case["summary"]["interpolated_at_1e-6"] = wp.interpolated(rows)
                case["summary"]["interpolated_at_1e-6_cpu"] = wp.interpolated(rows, key="cpu_s")
                result["summary"][f"{case['scene']}@{','.join(map(str, case['modes']))}"] = case["summary"]
            if json_path is not None:
                write_json(_made_parent(json_path), result, sort_keys=True)
            write_atomic(out / "bench.md", tables(result))
            plot(result, out, formats)
        return 0
    if args.timeout is not None:
        wp.TIMEOUT_S = float(args.timeout)
    cases = None
    if args.cases:
        from ..model.scene import builtin_names, parse_counts

        try:
            cases = [(c.split(":")[0].strip(), parse_counts(c.split(":")[1], "--cases").as_tuple())
                     for c in args.cases.split(";")]
        except IndexError:
            raise InputError(f"--cases: expected SCENE:MU1,MU2,NU1,NU2, got {args.cases!r}") from None
        unknown = [name for name, _ in cases if name not in builtin_names()]
        if unknown:
            raise InputError(f"--cases: unknown scene {unknown[0]!r} (known: {', '.join(builtin_names())})")
    result = wp.study(quick=args.quick, repeats=args.repeats, lambdify=not args.no_lambdify, explicit=args.explicit,
                      partial=made(out) / "bench.partial.json", cases=cases, log=log)
    _write(out, json_path or out / "bench.json", result, tables(result))
    plot(result, out, formats)
    return 0


def _made_parent(path: Path) -> Path:
    """``path``, its directory made: a --json inside --out (``output_path``'s ``made_with``)."""
    made(path.parent)
    return path


def _write(out: Path, json_path, result: dict, markdown: str) -> None:
    write_json(_made_parent(json_path), result, sort_keys=True)
    write_atomic(out / ("kernels.md" if "per_call" in result else "bench.md"), markdown)
    print(markdown)
    log(f"wrote {json_path} and {out}")
