"""``simulate``: integrate a scene and write t, u1, u2 as CSV."""
from __future__ import annotations

import sys

from ..checks import MAX_ATOL, MAX_ROWS, MAX_T_END, compact
from ..errors import InputError
from ..names import COMPILED_INTEGRATORS, DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_RTOL, SCIPY_INTEGRATORS
from ..progress import notice, task
from .estimate import EXIT_ROW, HELP_EPILOG, add_options, check as check_accuracy, report
from .options import (EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, RUN_FLAGS, add_backend, add_form, add_method, add_modes,
                      add_scene, choice, command, exit_status, listing, output_path, paragraph, run_number,
                      scene_with_counts)


def epilog() -> str:
    """What ``simulate --help`` says after the options: the columns, the integrators and the exit status."""
    columns = listing((
        ("t", "time in s: 0, S, 2S, ... up to --t-end, S = --dt-out"),
        ("u1", "axial displacement in m of the scene's output point, along a1"),
        ("u2", "transverse (lateral) displacement in m of the output point, along a2"),
        ("u3, phi", "a 3-D scene's flap displacement in m along b3 and, with twist modes, its twist in rad"),
        ("theta, omega", "a driven hub's ([hub], [drive]) angle in rad and rate in rad/s"),
        ("T, V, h", "with --energy: the kinetic and strain energy and the Jacobi integral, in J (a driven hub: "
                    "T with the hub's, and h = T + V)"),
        ("N_root, ...", "with --loads: the root loads and the drive's torque (see --loads)")), 9)
    return "\n\n".join((
        "output: CSV with one header row, then one row per output time\n" + columns + "\n" + paragraph(
            "u1 and u2 are components in the rotating frame A: a1 along the undeformed beam, a2 normal to it in "
            "the plane of rotation (docs/physics.md §1); they are the Cartesian displacements for every method. "
            "The output point is the tip x=L of a cantilever and mid-span x=L/2 of a simply supported beam, "
            "unless the scene file sets [output] x. A 3-D scene's u1, u2, u3 are components in frame B: b1 along "
            "the undeformed beam (tilted by the precone), b2 = a2 in the plane of rotation, b3 = b1 x b2 "
            "(docs/physics.md §11)."),
        "integrators (--integrator)\n" + listing({**COMPILED_INTEGRATORS, **SCIPY_INTEGRATORS}.items(), 9) + "\n"
        + paragraph(f"{' and '.join(COMPILED_INTEGRATORS)} are compiled into the C kernel; "
                    f"{', '.join(SCIPY_INTEGRATORS)} are scipy.integrate.solve_ivp's methods (slower; the "
                    "reference). Without --integrator: native with the C backend, radau with numpy."),
        exit_status("the integration failed, the state became non-finite, or the deflection passed "
                    "--max-deflection: one line on stderr names the time, and the rows up to it are written",
                    ((EXIT_INTERRUPTED, "Ctrl-C: a compiled loop stops and its rows up to then are written"),
                     EXIT_ROW)),
        paragraph(HELP_EPILOG),
        "The command line's contract: docs/cli.md."))


def add(sub) -> None:
    p = command(sub, "simulate", "integrate a scene from rest and write t,u1,u2 as CSV", epilog=epilog())
    add_scene(p)
    add_method(p)
    add_modes(p)
    add_backend(p)
    p.add_argument("--t-end", type=run_number, metavar="S",
                   help=f"end time in s, at most {compact(MAX_T_END)} (default: the scene's run.t_end; 30 s for the "
                        "built-in scenes)")
    p.add_argument("--dt-out", type=run_number, default=DEFAULT_DT_OUT, metavar="S",
                   help=f"output step in s, at most --t-end: one CSV row every S seconds, at most "
                        f"{compact(MAX_ROWS)} rows in all")
    p.add_argument("--rtol", type=run_number, default=DEFAULT_RTOL, metavar="R",
                   help="relative tolerance of the integrator's local error, 0 < R < 1")
    p.add_argument("--atol", type=run_number, default=DEFAULT_ATOL, metavar="A",
                   help="absolute tolerance of the integrator's local error on each state, the modal coordinates "
                        f"(m) and their rates (m/s): 0 < A <= {compact(MAX_ATOL)}")
    p.add_argument("--integrator", type=choice("integrator", "--integrator"), metavar="NAME",
                   help="time integrator: native (compiled Radau IIA), rodas (compiled Rodas5P), or scipy's radau, "
                        "bdf, lsoda, rk45, dop853 (default: native with the C backend, radau with numpy; see below)")
    p.add_argument("--energy", action="store_true", help="add the columns T, V and the Jacobi integral h (J)")
    p.add_argument("--loads", action="store_true",
                   help="add the root loads: N_root (axial force, tension positive, N), V_root (shear in the plane, N), "
                        "M_root (moment about the spin axis, N m) and, in 3-D, V3_root and M3_root (flap shear and "
                        "moment); then torque, the torque the drive supplies (for a prescribed motion: must "
                        "supply), N m (docs/cli.md, 'Root loads')")
    p.add_argument("--kernel", type=choice("kernel", "--kernel"), default="auto",
                   help="which kernel runs: specialised (to the scene's numbers; built on first use), general (one "
                        "per method and counts, the scene's numbers as parameters), or auto (default: the "
                        "specialised one if it is built, else the general one, with a notice)")
    p.add_argument("--no-specialize", action="store_true", help="the same as --kernel general")
    p.add_argument("--out", default="-", metavar="FILE", help="the CSV file to write, or - for stdout")
    p.add_argument("--max-deflection", type=run_number, default=None, metavar="M",
                   help="deflection in m at the output point, M > 0, beyond which the run counts as diverged and "
                        "ends with exit 3 (default: the beam length L)")
    add_form(p)
    add_options(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..api import simulate
    from ..runtime.integrators import INTERRUPTED, RETURN_CODES
    from ..runtime.simulate import check_run, write_csv

    if args.no_specialize and args.kernel == "specialised":
        raise InputError("--no-specialize: it asks for the general kernel, but --kernel specialised for the "
                         "specialised one")
    kind = "general" if args.no_specialize else args.kernel
    specialize = {"auto": "auto", "general": False, "specialised": True}[kind]
    out_path = None if args.out == "-" else output_path("--out", args.out, directory=False)
    scene = scene_with_counts(args)
    t_end = check_run(scene, args.t_end, args.dt_out, args.rtol, args.atol, args.integrator, args.max_deflection,
                      RUN_FLAGS)
    accuracy = check_accuracy(args)
    with task(f"simulate {args.method} {','.join(map(str, scene.counts.as_tuple()))}", t_end, "s",
              count_format=".2f") as bar:
        result = simulate(scene, method=args.method, backend=args.backend, integrator=args.integrator,
                          rtol=args.rtol, atol=args.atol, dt_out=args.dt_out, t_end=t_end, energy=args.energy,
                          specialize=specialize, form=args.form, max_deflection=args.max_deflection,
                          progress=bar.update, estimate_error=args.estimate_error, accuracy=accuracy,
                          loads=args.loads)
        if len(result.t):
            bar.update(result.t[-1])  # the compiled loops report every 256 steps: end on the time reached
    notice(f"kernel: {result.stats['kernel']} ({result.stats['kernel_kind']})")
    status = report(args, result)
    write_csv(result, sys.stdout if out_path is None else out_path)
    if not result.ok and result.message == RETURN_CODES[INTERRUPTED]:  # Ctrl-C in a compiled loop: its rows are kept
        print(f"interrupted at t = {result.t_failed:.6g} s ({len(result.t)} rows written)", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not result.ok:
        print(f"error: integration failed at t = {result.t_failed:.6g} s: {result.message} "  # shown with --quiet too
              f"({len(result.t)} rows written)", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK if status is None else status
