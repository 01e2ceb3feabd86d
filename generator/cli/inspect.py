"""``inspect``: the derived equations of motion in the paper's notation, the op counts, and the legend of the
symbols (``--legend``, the same table as docs/legend.md)."""
from __future__ import annotations

from ..errors import InputError
from .options import EXIT_OK, add_form, add_method, add_modes, add_scene, command, scene_with_counts


def add(sub) -> None:
    p = command(sub, "inspect", "print the derived equations of motion and the op counts",
                description="Prints the equations of motion M qdd = f that the method derives at the counts, in the "
                            "paper's notation, and the operation counts of the emitted code; or the legend of the "
                            "symbols (--legend, docs/legend.md).")
    add_scene(p, "not needed with --legend")
    add_method(p)
    add_modes(p)
    p.add_argument("--format", choices=("text", "latex", "markdown"), default="text",
                   help="text (default) or latex (an amsmath align* fragment); markdown only with --legend")
    p.add_argument("--ops", action="store_true", help="only 'ops NAME N' per emitted function")
    p.add_argument("--no-specialize", action="store_true", help="the general kernel instead of the specialised one")
    p.add_argument("--legend", action="store_true",
                   help="print what every symbol stands for (its integral, Eqs. 29-41) instead; no SCENE needed")
    add_form(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from .notation import legend, render

    if args.legend:
        print(legend(args.format))
        return EXIT_OK
    if args.format == "markdown":
        raise InputError("--format: markdown is only for --legend (the equations print as text or latex)")
    if args.scene is None:
        raise InputError("inspect: give SCENE (or --legend)")
    from ..codegen.inspection import inspection

    scene = scene_with_counts(args)
    inspected = inspection(scene, args.method, scene.counts.as_tuple(), not args.no_specialize, args.form)
    print(render(inspected, args.format, args.ops))
    return EXIT_OK
