"""``sweep``: many scenes from one kernel per structure, on all cores or on Dask (docs/sweeps.md)."""
from __future__ import annotations

import sys
from pathlib import Path

from ..checks import MAX_WORKERS
from ..errors import InputError
from ..progress import Counter
from .options import EXIT_OK, add_figure_format, command, figure_formats


def add(sub) -> None:
    p = command(sub, "sweep", "run a sweep file: a grid, list or Latin hypercube of scenes (docs/sweeps.md)",
                description="Runs every point of SWEEP.toml (a base scene and axes of scene fields) with one "
                            "general kernel per method, counts and structure, and writes one row per point to "
                            "OUT/sweep.csv as it finishes, then a figure OUT/sweep.png.")
    p.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file (TOML; docs/sweeps.md)")
    p.add_argument("--out", default="sweep-output", metavar="DIR", help="output folder (default ./sweep-output)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"threads in this process, 1 to {MAX_WORKERS} (default: one per core)")
    p.add_argument("--resume", action="store_true", help="skip the points already in OUT/sweep.csv")
    p.add_argument("--dask", default=None, metavar="local|ADDRESS",
                   help="run on a dask.distributed LocalCluster (local) or on the scheduler at ADDRESS "
                        "(pip install -e \".[dask]\")")
    add_figure_format(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..studies.sweep.report import figure
    from ..studies.sweep.run import read_table, run_sweep
    from ..studies.sweep.spec import read_sweep

    formats = figure_formats(args.formats)
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise InputError(f"--workers: must be from 1 to {MAX_WORKERS}, got {args.workers}")
    if args.dask is not None:
        from ..studies.sweep.distributed import dask_available

        if not dask_available():
            raise InputError("--dask: dask.distributed is not installed (pip install -e \".[dask]\")")
    spec = read_sweep(args.sweep)
    out = Path(args.out)
    progress = Counter("sweep", "points")
    try:
        summary = run_sweep(spec, out, workers=args.workers, resume=args.resume, progress=progress, dask=args.dask)
    finally:
        progress.close()
    rows = read_table(summary["path"])
    written = figure(rows, spec.axis_names, spec.kind, out / "sweep.png",
                     f"sweep of {spec.base_name}: peak |u2| at the output point", formats)
    bad = sum(1 for r in rows if r.get("status") != "ok")
    # the summary is the command's result (the kernel count included), shown with --quiet too
    print(f"{summary['ran']} points run, {summary['skipped']} already done, of {summary['points']}; "
          f"{bad} diverged or failed; {summary['wall_s']:.2f} s; kernels: {len(summary['kernels'])} "
          f"({', '.join(summary['kernels'])})", file=sys.stderr)
    print(f"wrote {summary['path']} and {', '.join(str(w) for w in written)}", file=sys.stderr)
    return EXIT_OK
