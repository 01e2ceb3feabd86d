"""``validate``: every method against a geometrically exact reference (docs/validation.md)."""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..names import METHODS
from .options import (EXIT_OK, add_figure_format, add_method, add_modes, command, figure_formats, log, made, modes,
                      output_path, positive_float)

LEVELS_HELP = ("Exudyn's refinement ladder as ELEMENTS/STEP pairs, coarse to fine (default "
               "8/2e-3,16/1e-3,32/5e-4,64/2.5e-4,128/1.25e-4: about 4 min of CPU on the cantilever)")


def _levels(text: str) -> tuple[tuple[int, float], ...]:
    out = []
    for part in text.split(","):
        try:
            ne, h = part.split("/")
            ne, h = int(ne), float(h)
        except ValueError:
            raise InputError(f"--levels: expected ELEMENTS/STEP pairs such as 16/1e-3, got {part.strip()!r}") from None
        if ne < 1 or not 0 < h < 1:
            raise InputError(f"--levels: need ELEMENTS >= 1 and 0 < STEP < 1 s, got {part.strip()!r}")
        out.append((ne, h))
    if len(out) < 2:
        raise InputError("--levels: give at least two levels (the error estimate compares the last two)")
    return tuple(out)


def add(sub) -> None:
    p = command(sub, "validate", "every method against a geometrically exact reference (Exudyn ANCF)",
                description="Compares each method's run with the converged response of a geometrically exact "
                                   "finite-element model of the same scene: a committed reference curve where one "
                                   "matches the scene's physics, else an Exudyn run made now (pip install -e "
                                   "\".[validate]\").")
    p.add_argument("scene", metavar="SCENE", nargs="?",
                   help="cantilever, simply-supported, a scene of docs/validation/scenes (e.g. "
                        "cantilever-spin-up-2s), or a TOML scene file; not needed with --docs")
    add_method(p, None)
    add_modes(p)
    p.add_argument("--reference", choices=("auto", "committed", "exudyn"), default="auto",
                   help="auto (default): the committed curve if one matches, else Exudyn; committed: only a "
                        "committed curve; exudyn: compute it now")
    p.add_argument("--levels", type=_levels, default=None, metavar="E/S,E/S,...", help=LEVELS_HELP)
    p.add_argument("--rtol", type=positive_float("--rtol"), default=None, metavar="R",
                   help="relative tolerance of the runs (default 1e-8: far below the model errors)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="directory for SCENE.md (the table) and SCENE.png (default: ./validation; with --docs, the "
                        "checkout's docs/)")
    p.add_argument("--save-reference", metavar="DIR", default=None,
                   help="also write the reference curve and its record (CSV + JSON) into DIR")
    p.add_argument("--docs", action="store_true",
                   help="instead: the whole study of docs/validation.md (all committed scenes, the exact method's "
                        "convergence with the mode count) into --out")
    add_figure_format(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..studies import validation as study

    formats = figure_formats(args.formats)
    if args.docs:
        from ..paths import PACKAGE
        from ..studies.validation_docs import write_docs

        out = Path(args.out) if args.out else PACKAGE.parent / "docs"
        if not out.is_dir():
            raise InputError(f"--docs: no docs directory at {out} (give --out DIR)")
        for path in write_docs(out, log=log, formats=formats):
            log(f"wrote {path}")
        return EXIT_OK
    if args.scene is None:
        raise InputError("validate: give SCENE (or --docs)")
    out = output_path("--out", args.out or "validation", directory=True)
    saved = output_path("--save-reference", args.save_reference, directory=True) if args.save_reference else None
    scene = study.scene_by_name(args.scene)
    counts = modes(args.modes, args.method).as_tuple() if args.modes else None
    rtol = args.rtol if args.rtol is not None else study.RTOL
    v = study.validate(scene, methods=tuple(args.method or METHODS), counts=counts, source=args.reference,
                       rtol=rtol, atol=rtol * 1e-2, log=log, levels=args.levels)
    text, files = study.write_report(v, made(out), formats)
    if saved is not None:
        from ..validation.reference import write

        files += write(v.reference, made(saved))
    print(text, end="")
    for path in files:
        log(f"wrote {path}")
    return EXIT_OK
