"""``frequencies``: natural frequencies about the steady state at constant spin rates, Campbell diagrams."""
from __future__ import annotations

from ..checks import MAX_SPIN_RATE, MAX_SPIN_RATES, compact, positive_integer, spin_rates
from ..errors import InputError
from ..files import write_json
from .options import (EXIT_OK, add_backend, add_figure_format, add_method, add_modes, add_scene, command,
                      figure_formats, log, made, modes, output_path)


def _omegas(text: str) -> list[float]:
    parts = text.split(",")
    values = []
    for part in parts:
        try:
            values.append(float(part))
        except ValueError:
            raise InputError(f"--omega: expected comma-separated numbers, got {part.strip()!r}") from None
    return spin_rates("--omega", values, parts)


def add(sub) -> None:
    parser = command(sub, "frequencies", "natural frequencies about the steady state against spin rate",
                     description="Natural frequencies (rad/s) of the small vibrations about the steady state at each "
                                 "constant spin rate, from the kernel's Jacobian; or the critical speed (--critical), "
                                 "or the Campbell diagrams (--campbell).")
    add_scene(parser, "not needed with --campbell")
    parser.add_argument("--omega", metavar="W1,W2,...",
                        help=f"constant spin rates in rad/s, each in [0, {compact(MAX_SPIN_RATE)}], at most "
                             f"{MAX_SPIN_RATES} of them (needed unless --critical or --campbell)")
    add_method(parser)
    add_modes(parser)
    parser.add_argument("--count", type=int, default=None, metavar="K",
                        help="report the lowest K frequencies, K >= 1 (default: all; a K above their number gives "
                             "all)")
    parser.add_argument("--json", metavar="FILE",
                        help="also write the results as JSON: omega, gamma, frequencies, lambda (docs/cli.md)")
    add_backend(parser)
    parser.add_argument("--critical", action="store_true",
                        help="also find the speed where the straight state loses stability, and check it by "
                             "constant-spin runs at 0.95 and 1.05 times it")
    parser.add_argument("--campbell", metavar="DIR",
                        help="write the Campbell diagram of SCENE into DIR, made if need be, with the methods of "
                             "the paper's figure for its support kind and --method; with no SCENE, those of both "
                             "paper scenes")
    add_figure_format(parser)
    parser.set_defaults(run=main)


def main(args) -> int:
    from ..analysis.frequencies import kernel_dynamics, results_dict, spectra
    from ..api import kernel_for_run
    from ..model.scene import load_scene, with_counts
    from ..studies.campbell import campbell, campbell_methods, critical_report, format_table

    formats = figure_formats(args.formats)
    campbell_dir = output_path("--campbell", args.campbell, directory=True) if args.campbell else None
    json_path = output_path("--json", args.json, directory=False) if args.json else None
    if args.scene is None:
        if campbell_dir is None:
            raise InputError("frequencies: give SCENE (or --campbell DIR)")
        for p in campbell(made(campbell_dir), backend=args.backend, formats=formats):
            log(f"wrote {p}")
        return EXIT_OK
    if args.omega is None and not args.critical and campbell_dir is None:
        raise InputError("frequencies: give --omega W1,W2,... (rad/s)")
    if args.count is not None:
        positive_integer("--count", args.count)
    scene = load_scene(args.scene)
    if scene.driven:
        from ..pipeline import _prescribed_only

        _prescribed_only(scene, "frequencies")
    if args.modes:
        scene = with_counts(scene, modes(args.modes, args.method))
    counts = scene.counts.as_tuple()
    omegas = _omegas(args.omega) if args.omega is not None else None
    if campbell_dir is not None:
        for p in campbell(made(campbell_dir), backend=args.backend, formats=formats,
                          scenes=[(scene, campbell_methods(scene, args.method))]):
            log(f"wrote {p}")
    if omegas is None and not args.critical:
        return EXIT_OK
    dyn = kernel_dynamics(kernel_for_run(scene, args.method, backend=args.backend, specialize=False), scene)
    if omegas is not None:
        res = results_dict(scene, args.method, counts, spectra(dyn, omegas, scene.beam.L), args.count, dyn)
        print(format_table(res))
        if json_path is not None:
            write_json(json_path, res)
    if args.critical:
        print(critical_report(dyn, scene))
    return EXIT_OK
