"""docs/validation.md: the validation study over the committed scenes (``python -m generator validate --docs``).

It joins the per-scene validations (``studies.validation``), the exact method's convergence with the mode count,
and the side-by-side timing against Exudyn that ``bench --exudyn`` recorded (``studies.bench.exudyn``).
"""
from __future__ import annotations

from pathlib import Path

from ..files import write_atomic
from ..formatting import sig
from .bench.exudyn import report as speed_report
from .common import markdown_table
from .figures import DEFAULT_FORMATS
from .validation import DOC_SCENES, convergence, convergence_table, figure, scene_by_name, table, validate


def _reference_rows(results: dict) -> list[str]:
    rows = []
    for name, (v, _) in results.items():
        r, m = v.reference, v.scene.motion
        last = r.record["records"][-1]
        rich = r.record.get("richardson_error_u2")
        rows.append((name, f"{m.profile} to {m.Omega_s:g} rad/s in {m.T_s:g} s",
                     f"{last['elements']} elements, step {last['step']:g} s", sig(r.error_rel, 2),
                     "-" if rich is None else sig(rich / r.peak_u2, 2), f"{r.cpu_s:.0f}", sig(r.peak_u2, 7)))
    return markdown_table(["scene", "motion", "finest level", "estimated error", "Richardson estimate",
                           "ladder CPU (s)", "peak \\|u2\\| (m)"], rows)


#: The 3-D references (generator/validation/exudyn_cable3d.py) and their scenes, in the order of the page.
SCENES_3D = ("blade-gravity", "blade-gravity-precone")

#: What was found for Exudyn's 3-D geometrically exact beam (measured once with
#: exudyn_cable3d.torsion_frequency; tests/validation/test_cable3d.py repeats the 8- and 16-element runs).
TORSION_NOTE = (
    "Exudyn's 3-D geometrically exact beam (`ObjectBeamGeometricallyExact`, rigid-body nodes "
    "`NodeRigidBodyRotVecLG`, section stiffness diag(EA, GA, GA, GJ, EI, EI)) runs in Exudyn 1.13.6 and has "
    "torsion. On a clamped-free steel shaft (L = 1 m, radius 0.01 m; `exudyn_cable3d.torsion_frequency`) its "
    "first torsional frequency from the linearised system is 809.66, 805.77, 804.80 and 804.56 Hz with 4, 8, 16 "
    "and 32 elements against sqrt(G/rho)/(4L) = 804.48 Hz: errors 6.4e-3, 1.6e-3, 4.0e-4, 1.0e-4, second order "
    "in the element length (its elements are linear); the second torsional mode at 32 elements is 2415.6 Hz "
    "against 3 x 804.48 = 2413.4 Hz. A free torsional vibration integrated in time (16 elements, "
    "generalized-alpha, steps 1e-5 and 5e-6 s, started in the exact mode shape) gives 804.63 and 804.76 Hz "
    "(toward the 16-element eigenvalue 804.80 Hz) with the amplitude w0/omega1 within 3.3e-4, and static tip "
    "torques GJ/L x 1 and x 3 rad give tip twists of 1 and 3 rad to machine precision. So it can serve as a "
    "torsion reference; none is committed yet: a rotating one needs a root drive for rigid-body nodes (a "
    "prescribed rotation of the root node instead of the cable's slope rows) and scenes with pitch and unequal "
    "section inertias, where the propeller moment acts.")


def cable3d_section(directory: Path | None = None) -> list[str]:
    """The page's section on the 3-D references: the model, its limits, the ladder of each committed curve
    (from its JSON record) and what was found for the geometrically exact 3-D beam."""
    from ..validation.reference import committed

    refs = {r.name: r for r in committed(directory) if r.u3 is not None}
    lines = ["## The 3-D references", "",
             "The 3-D beam (issue 27) is checked against Exudyn's 3-D ANCF cable (`ObjectANCFCable`, nodes "
             "`NodePointSlope1`; generator/validation/exudyn_cable3d.py states it in full): the planar cable's "
             "exact kinematics and strains (axial strain |r'| - 1, the material curvature) in space, bending in "
             "both directions with one EI (isotropic), stretching, no shear and no rotary inertia. It has no "
             "torsion: no twist coordinate, so pitch, pre-twist, elastic twist, the sections' mass moments and "
             "the propeller moment are outside it, and EI_flap = EI_lag. The root is clamped at the precone and "
             "driven by the spin: r(0) = r a1(t), and the root slope held along b1(t) by r'(0).a2 = 0 and "
             "r'(0).b3 = 0 (b3 = -sin(beta) a1 + cos(beta) a3); gravity is Exudyn's mass-proportional load. "
             "The curves (t, u1, u2, u3) are the tip's displacement in frame B (docs/validation/references/"
             "blade-gravity*.csv; scenes docs/validation/scenes/blade-gravity*.toml): the paper's beam, spun up "
             "to 6 rad/s in 15 s, with gravity -9.81 m/s^2 along the spin axis, released straight and at rest at "
             "t = 0; the second with a precone of 5 degrees. With gravity off and no precone the 3-D cable is the "
             "planar one: at equal elements and step (16, 1e-3 s, 0..10 s) the two give the same curve within 1.5e-9 m, and at 32 "
             "elements, step 5e-4 s, it reproduces the committed `cantilever` curve within 2.1e-6 m (u2; 1.0e-7 m in u1) with u3 = 0 "
             "(tests/validation/test_cable3d.py).", "",
             "The ladder refines elements and step together by 2. The estimated error is the last level's "
             "max |Δu| over 0..30 s to the level before, as a share of that component's peak; the peaks "
             "themselves change far less. The differences fall by 2.3-3.4 per level, not by 4 as in the planar "
             "spin-ups: the release at t = 0 excites every bending mode at once (a smooth spin-up does not), and "
             "the time step's phase error in the high ones converges more slowly. The step dominates (blade-gravity "
             "over 0..2 s: at step 2.5e-4 s, 32 and 64 elements differ from 128 by 4.1e-6 and 5.4e-7 m in u3; "
             "at 64 elements, steps 2.5e-4 and 1.25e-4 s differ from 6.25e-5 s by 2.3e-5 and 7.0e-6 m). With a ratio above 2 the last difference is larger than the finest "
             "level's error (Richardson: difference / (ratio - 1)).", ""]
    rows = []
    for name in SCENES_3D:
        r = refs.get(name)
        if r is None:
            continue
        rec, last = r.record, r.record["records"][-1]
        prev = r.record["records"][-2]
        rows.append((name, f"{rec['beam']['precone_deg']:g}", f"{last['elements']} elements, step {last['step']:g} s",
                     sig(last["max_du2"] / last["peak_abs_u2"], 2), sig(last["max_du3"] / last["peak_abs_u3"], 2),
                     sig(abs(last["peak_abs_u2"] - prev["peak_abs_u2"]) / last["peak_abs_u2"], 2),
                     sig(abs(last["peak_abs_u3"] - prev["peak_abs_u3"]) / last["peak_abs_u3"], 2),
                     f"{sig(last['peak_abs_u2'], 7)} at {last['t_peak_u2']:.2f} s",
                     f"{sig(last['peak_abs_u3'], 7)} at {last['t_peak_u3']:.2f} s",
                     f"{sig(last['ratio_du2'], 3)}, {sig(last['ratio_du3'], 3)}", f"{r.cpu_s:.0f}"))
    lines += markdown_table(["scene", "precone (deg)", "finest level", "error u2", "error u3",
                             "change of peak \\|u2\\|", "change of peak \\|u3\\|", "peak \\|u2\\| (m)",
                             "peak \\|u3\\| (m)", "last ratios u2, u3", "ladder CPU (s)"], rows)
    lines += ["", "![3-D references](figures/validation_blade-gravity.png)", "",
              "The 3-D beam's methods against these curves: [blade.md](blade.md) (`python -m generator demo --study "
              "blade`).", "", "### Torsion", "", TORSION_NOTE, ""]
    return lines


def figure_3d(path: Path, directory: Path | None = None, formats=DEFAULT_FORMATS) -> list[Path]:
    """u1, u2, u3 of the committed 3-D references against t, one panel per component."""
    from ..validation.reference import committed
    from .figures import pyplot, save

    refs = {r.name: r for r in committed(directory) if r.u3 is not None}
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.2), sharex=True)
    styles = {"blade-gravity": dict(color="black", linewidth=1.0),
              "blade-gravity-precone": dict(color="#D55E00", linewidth=1.0, linestyle="--")}
    for name in SCENES_3D:
        if name in refs:
            r = refs[name]
            for ax, u in zip(axes, (r.u1, r.u2, r.u3), strict=True):
                ax.plot(r.t, u, label=f"{name} ({r.record['beam']['precone_deg']:g} deg precone)", **styles[name])
    for ax, c in zip(axes, ("u1 (m, along b1)", "u2 (m, lag)", "u3 (m, flap)"), strict=True):
        ax.set_ylabel(c)
        ax.grid(True, linewidth=0.3)
    axes[0].legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("3-D references: the paper's beam spun up in 15 s under gravity (Exudyn ANCF cable)",
                      fontsize=9)
    axes[-1].set_xlim(0.0, 30.0)
    return save(fig, path, formats=formats)


#: The records of the error-estimate and accuracy studies (docs/validation/), written by their ``--json``.
ESTIMATE_RECORD, ACCURACY_RECORD = "error_estimate.json", "accuracy.json"


def estimate_sections(directory: Path) -> list[str]:
    """The page's sections "Error estimates" and "Accuracy on request", from the studies' committed records in
    ``directory`` (docs/validation; ``studies.error_estimate``, ``studies.accuracy``), where they exist: so
    ``validate --docs``, which does not run those studies, keeps them."""
    import json

    from . import accuracy, error_estimate

    lines = []
    for name, study in ((ESTIMATE_RECORD, error_estimate), (ACCURACY_RECORD, accuracy)):
        path = Path(directory) / name
        if path.is_file():
            lines += study.section(json.loads(path.read_text())) + [""]
    return lines


def docs_markdown(results: dict, speed: dict | None, estimates: list[str] | None = None) -> str:
    """docs/validation.md from the study's results (and ``bench --exudyn``'s, where given), then ``estimates``
    (:func:`estimate_sections`)."""
    lines = ["# Validation against a geometrically exact reference", "",
             "Generated by `python -m generator validate --docs` (the tables and figures; the reference curves are "
             "docs/validation/references, their scenes docs/validation/scenes). The reference model is Exudyn's "
             "ANCF cable element (`ObjectANCFCable2D`): exact kinematics, axial strain |r'| - 1 and the material "
             "curvature, no shear and no rotary inertia, the same beam as docs/physics.md §1 without the "
             "von Kármán truncation (generator/validation/exudyn_model.py states it in full). Its root is driven by "
             "the prescribed rotation through constraints on the first node's position and slope direction.", "",
             "## The references", "",
             "Each reference refines elements and time step together by factors of 2 until two levels agree to "
             "1e-5 of the peak |u2| (the successive differences fall by 3.6-4.0 per level: second order in the "
             "step, which dominates). The estimated error is the last difference; for the fast spin-ups the last "
             "levels refine the step alone, and the mesh error of the finest step was bounded apart (the "
             "records in the JSON files).", ""]
    lines += _reference_rows(results)
    lines += [""] + cable3d_section()
    lines += ["## Every method at the scenes' default counts", "",
              "The bar is max |Δu2| over 0..30 s as a share of the reference's peak |u2|, and the same over the "
              "spin-up alone; u1 is on the same scale. Runs use rtol 1e-8, atol 1e-10, far below these errors. A "
              "run that stopped is compared up to where it stopped.", ""]
    for name, (v, _) in results.items():
        lines += [f"### {name}", "", table(v), f"![{name}](figures/validation_{name}.png)", ""]
    lines += ["## The exact method's convergence with the mode count", "",
              "Counts (n, n, n, n); the simply-supported beam's strain basis holds a constant besides the rod "
              "modes' derivatives, so nu1 = n + 1 there.", ""]
    for name, (_, rows) in results.items():
        lines += [convergence_table(name, rows), ""]
    if speed is not None:
        lines += ["## Speed against Exudyn at equal error", "",
                  "From `python -m generator bench --exudyn --json docs/validation/exudyn.json`:", ""]
        lines += speed_report(speed).split("\n")[2:]
    if estimates:
        lines += [""] + estimates
    return "\n".join(lines).rstrip() + "\n"


def write_docs(out: Path, log=lambda m: None, scenes=DOC_SCENES, formats=DEFAULT_FORMATS) -> list[Path]:
    """Run the study and write docs/validation.md and its figures (docs/figures/validation_<scene>.png) under
    the docs directory ``out`` (a checkout's docs/)."""
    import json

    out = Path(out)
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    results = {}
    written = []
    for name in scenes:
        scene = scene_by_name(name)
        v = validate(scene, log=log, source="committed")
        written += figure(v, figures / f"validation_{name}.png", formats)
        results[name] = (v, convergence(scene, v.reference, log=log))
    written += figure_3d(figures / "validation_blade-gravity.png", formats=formats)
    speed_file = out / "validation" / "exudyn.json"
    speed = json.loads(speed_file.read_text()) if speed_file.is_file() else None
    page = out / "validation.md"
    write_atomic(page, docs_markdown(results, speed, estimate_sections(out / "validation")))
    return [page, *written]
