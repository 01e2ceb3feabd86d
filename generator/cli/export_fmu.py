"""``export-fmu``: write the beam of a scene as an FMU (FMI 2.0 or 3.0; model exchange and co-simulation)."""
from __future__ import annotations

from ..progress import notice
from .options import EXIT_OK, add_form, add_method, add_modes, add_scene, choice, command, paragraph, scene_with_counts

#: The options' field names as the command line spells them (the API's: out, fmi, kernel)
FLAGS = {"out": "--out", "fmi": "--fmi", "kernel": "--kernel", "portable": "--portable"}


def epilog() -> str:
    return "\n\n".join((
        paragraph("The FMU holds modelDescription.xml, the binary for this platform (binaries/linux64 for FMI 2, "
                  "binaries/x86_64-linux for FMI 3) and its C sources (sources/) with every header they include, "
                  "to rebuild it elsewhere. Inputs: hub.omega_dot (rad/s^2, added to the scene's spin profile) and, "
                  "where the kernel takes the root's motion, base.ax, base.ay (m/s^2, inertial frame). Outputs: "
                  "u1, u2 (m, frame A, at the scene's output point), hub.angle (rad), hub.rate (rad/s)."),
        "The guide, with a co-simulation master in Python: docs/fmu.md. The command line's contract: docs/cli.md."))


def add(sub) -> None:
    p = command(sub, "export-fmu", "write a scene's beam as an FMU for FMI 2.0 or 3.0 (model exchange and "
                "co-simulation in one file)", epilog=epilog())
    add_scene(p)
    p.add_argument("--out", required=True, metavar="FILE.fmu",
                   help="the FMU to write; the name before .fmu is its model identifier (a C identifier)")
    p.add_argument("--fmi", default="2", metavar="2|3", help="the FMI version: 2 (FMI 2.0, the default) or 3 (FMI 3.0)")
    add_method(p)
    add_modes(p)
    p.add_argument("--kernel", type=choice("kernel", "--kernel"), default="auto",
                   help="which kernel the FMU wraps: specialised (to the scene's numbers), general (the scene's "
                        "numbers embedded as its parameter array), or auto (default: as simulate picks, but the "
                        "general one for a constant spin, whose specialised kernel has no omega3_dot)")
    p.add_argument("--portable", action="store_true",
                   help="build the binary for any x86-64 CPU (both ISA builds, one picked at run time) instead of for "
                        "this machine's, as the kernels are (an FMU built for AVX2 refuses to start without it)")
    add_form(p)
    p.set_defaults(run=main)


def fmi_version(text: str) -> int | str:
    """--fmi as the API's fmi= (2 or 3); other text is passed on for export_fmu's one check to name."""
    return int(text) if text in ("2", "3") else text


def main(args) -> int:
    from ..api import export_fmu

    scene = scene_with_counts(args)
    path = export_fmu(scene, args.out, fmi=fmi_version(args.fmi), method=args.method, kernel=args.kernel,
                      form=args.form, portable=args.portable, fields=FLAGS)
    notice(f"wrote {path} (FMI {args.fmi}.0, model exchange and co-simulation)")
    return EXIT_OK
