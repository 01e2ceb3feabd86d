"""``generate``: write kernels (C, numpy, metadata) into a directory, or rewrite generated/."""
from __future__ import annotations

from ..errors import InputError
from ..progress import Counter
from .options import EXIT_OK, add_form, add_method, add_modes, command, log, modes, output_path


def add(sub) -> None:
    p = command(sub, "generate", "write kernels (C, numpy, metadata) into a directory",
                description="Writes the C and numpy source and the metadata of kernels into a directory: those of "
                            "one scene (the general kernel and the one specialised to it), or with --all "
                            "everything generated/ holds.")
    p.add_argument("--all", action="store_true", help="everything generated/ holds")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="target directory (default: generated/ with --update, else required)")
    p.add_argument("--update", action="store_true", help="rewrite generated/ in place (implies --all without --scene)")
    p.add_argument("--scene", default=None, metavar="SCENE",
                   help="scene whose kernels to generate: cantilever, simply-supported or a TOML scene file "
                        "(default: cantilever)")
    add_method(p, None)
    add_modes(p)
    p.add_argument("--no-specialize", action="store_true",
                   help="only the general kernel, none specialised to the scene")
    add_form(p)
    p.set_defaults(run=main)


def main(args) -> int:
    from ..codegen.golden import generate_all, generate_for, write_all
    from ..model.scene import load_scene, with_counts
    from ..paths import REPO_GENERATED

    if args.update:
        out = REPO_GENERATED
        args.all = args.all or args.scene is None
    elif args.out:
        out = output_path("--out", args.out, directory=True)
    else:
        raise InputError("generate: give --out DIR (or --update to rewrite generated/)")
    if args.all:
        if args.form != "auto":
            raise InputError("--form: generated/ holds each kernel in its automatic form; drop --form with "
                             "--all/--update")
        files = generate_all(progress=Counter("generate", "kernels"))
    else:
        scene = load_scene(args.scene or "cantilever")
        if args.modes:
            scene = with_counts(scene, modes(args.modes, args.method))
        files = generate_for(scene, args.method or None, not args.no_specialize, args.form, progress=Counter("generate", "kernels"))
    write_all(out, files)
    log(f"wrote {len(files)} files to {out}")
    return EXIT_OK

