"""``linearize``: a linear state-space model A, B, C, D of a scene, for control design (docs/control.md)."""
from __future__ import annotations

from ..checks import MAX_SPIN_RATE, compact
from ..errors import InputError
from .options import EXIT_OK, add_backend, add_method, add_modes, add_scene, command, log, output_path, paragraph

FORMATS = (".npz", ".json", ".mat")


def epilog() -> str:
    from ..analysis.linearize import INPUTS

    return "\n\n".join((
        paragraph("states: q (the modal coordinates, q1_* axial, q2_* lag; q3_* flap and q4_* twist in 3-D), theta "
                  "(the hub angle), their rates qd_*, omega; deviations from the equilibrium."),
        paragraph(f"inputs (--inputs): {', '.join(INPUTS)}. torque is a driven hub's ([hub], [drive]); omega_dot "
                  "is a prescribed motion's hub acceleration; a1, a2, a3 the root's acceleration relative to the "
                  "field in frame A. Default: torque or omega_dot, a1, a2 (and a3 in 3-D)."),
        paragraph("outputs (--outputs): u1, u2 (u3, phi in 3-D) at the output point, theta, omega, tip (the tip's "
                  "transverse position (r + L) theta + u2), and the root loads of simulate --loads: N_root, V_root, "
                  "M_root (V3_root, M3_root in 3-D), torque. Default: all."),
        paragraph("The file holds arrays A, B, C, D and the name lists states, inputs, outputs (and about, omega): "
                  ".npz (numpy), .json, or .mat (MATLAB, through scipy.io). From Python, generator.linearize returns "
                  "the model, with state_space() (scipy.signal.StateSpace) and control() (control.StateSpace with "
                  "the names; the [control] extra)."),
        "The command line's contract: docs/cli.md."))


def add(sub) -> None:
    p = command(sub, "linearize", "linear model A, B, C, D about rest or a steady spin",
                description="A linear state-space model of SCENE about the rest state or the steady spin at a "
                            "constant rate, from the generated kernels' Jacobians (docs/control.md).",
                epilog=epilog())
    add_scene(p)
    p.add_argument("--about", choices=("rest", "steady"), default="rest",
                   help="the equilibrium: rest (default), or steady (the steady spin at --omega)")
    p.add_argument("--omega", type=float, default=None, metavar="W",
                   help=f"the steady spin rate in rad/s, in [0, {compact(MAX_SPIN_RATE)}] (--about steady; default: "
                        "the scene's constant [motion] profile's Omega_s)")
    p.add_argument("--inputs", metavar="A,B", help="the inputs by name (below)")
    p.add_argument("--outputs", metavar="A,B", help="the outputs by name (below)")
    add_method(p)
    add_modes(p)
    add_backend(p)
    p.add_argument("--out", required=True, metavar="FILE", help="the model's file: .npz, .json or .mat")
    p.set_defaults(run=main)


def main(args) -> int:
    from pathlib import Path

    from ..api import linearize
    from ..checks import spin_rates
    from .options import scene_with_counts

    suffix = Path(args.out).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"--out: {args.out} must end in {', '.join(FORMATS)}")
    out = output_path("--out", args.out, directory=False)
    if args.omega is not None:
        spin_rates("--omega", [args.omega], [str(args.omega)])
        if args.about != "steady":
            raise InputError("--omega: the rest state has no spin rate; add --about steady")
    scene = scene_with_counts(args)
    model = linearize(scene, about=args.about, omega=args.omega, inputs=args.inputs, outputs=args.outputs,
                      method=args.method, backend=args.backend)
    model.write(out)
    log(f"wrote {out}: {len(model.states)} states, inputs {','.join(model.inputs)}, outputs {','.join(model.outputs)}")
    return EXIT_OK
