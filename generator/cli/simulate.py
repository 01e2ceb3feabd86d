"""``simulate``: integrate a scene and write t, u1, u2 as CSV."""
from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from ..progress import task
from .options import EXIT_FAILED, EXIT_OK, RUN_FLAGS, add_form, add_method, choice, log, positive_float, scene_with_counts


def add(sub) -> None:
    p = sub.add_parser("simulate", help="integrate a scene and write t,u1,u2 as CSV")
    p.add_argument("scene", help="cantilever, simply-supported, or a TOML scene file")
    add_method(p)
    p.add_argument("--modes", metavar="MU1,MU2,NU1,NU2", help="mode counts (default: the scene's)")
    p.add_argument("--backend", type=choice("backend", "--backend"), default="c",
                   help="c (default; falls back to numpy without a compiler) or numpy")
    p.add_argument("--t-end", type=positive_float("--t-end"), help="end time in s (default: the scene's)")
    p.add_argument("--dt-out", type=positive_float("--dt-out"), default=0.01, help="output step in s")
    p.add_argument("--rtol", type=positive_float("--rtol"), default=1e-6)
    p.add_argument("--atol", type=positive_float("--atol"), default=1e-9)
    p.add_argument("--integrator", type=choice("integrator", "--integrator"),
                   help="native (compiled Radau IIA; default with C), rodas (compiled Rodas5P), radau, bdf, lsoda, "
                        "rk45, dop853")
    p.add_argument("--energy", action="store_true", help="add the columns T, V and the Jacobi integral h")
    p.add_argument("--no-specialize", action="store_true", help="use the general kernel, not one specialised to the scene")
    p.add_argument("--out", default="-", help="CSV file, or - for stdout")
    p.add_argument("--max-deflection", type=positive_float("--max-deflection"), default=None,
                   help="deflection (m) beyond which the run counts as diverged (default: the beam length)")
    add_form(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..api import simulate
    from ..runtime.simulate import check_run, write_csv

    scene = scene_with_counts(args)
    t_end = check_run(scene, args.t_end, args.dt_out, args.rtol, args.atol, args.integrator, args.max_deflection,
                      RUN_FLAGS)
    out_path = None if args.out == "-" else Path(args.out)
    if out_path is not None and out_path.parent and not out_path.parent.exists():
        raise InputError(f"--out: directory {str(out_path.parent)!r} does not exist")
    with task(f"simulate {args.method} {','.join(map(str, scene.counts.as_tuple()))}", t_end, "s",
              count_format=".2f") as bar:
        result = simulate(scene, method=args.method, backend=args.backend, integrator=args.integrator,
                          rtol=args.rtol, atol=args.atol, dt_out=args.dt_out, t_end=t_end, energy=args.energy,
                          specialize=not args.no_specialize, form=args.form, max_deflection=args.max_deflection,
                          progress=bar.update)
    write_csv(result, sys.stdout if out_path is None else out_path)
    if not result.ok:
        log(f"error: integration failed at t = {result.t_failed:.6g} s: {result.message} "
            f"({len(result.t)} rows written)")
        return EXIT_FAILED
    return EXIT_OK
