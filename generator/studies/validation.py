"""``python -m generator validate``: every method against a geometrically exact reference (docs/validation.md).

For a scene, the reference is the committed curve of its physics (docs/validation/references, matched by
``validation.reference.physics_key``) or an Exudyn run made now (``--reference exudyn``, which refines elements
and step until two levels agree and reports the estimated error). Each method then runs at the scene's counts (or
the ones asked for), and the report gives max |Δu2| and max |Δu1| over 0..t_end as shares of the reference's
peak |u2|, the same over the spin-up alone, and CPU times, as a table and a figure. ``--docs`` runs the whole
study of docs/validation.md (``validation_docs``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..checks import NAMED_COUNTS
from ..contract import field_counts, is_spatial
from ..errors import InputError
from ..files import write_atomic
from ..formatting import sig
from ..names import METHODS
from .common import markdown_table
from .figures import DEFAULT_FORMATS, pyplot, save

#: Integration tolerances of the validation runs: far below the model errors being measured (a tenfold change
#: moves the exact method's deviation on the cantilever by under 1e-7 of the peak).
RTOL, ATOL = 1e-8, 1e-10
LABELS = {"mixed": "mixed (paper)", "nnc": "NNC", "hdv": "HDV", "cl": "CL", "exact": "exact geometry"}
COLOURS = {"mixed": "black", "nnc": "#0072B2", "hdv": "#D55E00", "cl": "#009E73", "exact": "#CC79A7"}
#: The scenes of docs/validation.md: the paper's two, then harsher spin-ups (docs/validation/scenes/*.toml).
DOC_SCENES = ("cantilever", "simply-supported", "cantilever-spin-10", "cantilever-spin-up-5s",
              "cantilever-spin-up-2s", "cantilever-spin-up-1s", "cantilever-hub-tip")
#: The exact method's convergence study: counts per scene family (the simply-supported beam's strain basis
#: holds a constant besides the rod modes' derivatives, so nu1 = mu1 + 1 there).
CONVERGENCE_N = (3, 5, 7, 10)


@dataclass
class MethodDeviation:
    """One method's run against the reference (``validation.compare.Deviation``) with its CPU time."""

    deviation: object
    cpu_s: float
    result: object  # runtime.simulate.SimResult


@dataclass
class Validation:
    scene: object
    reference: object  # validation.reference.Reference
    source: str  # "committed" or "exudyn"
    runs: dict[str, MethodDeviation]


def scene_by_name(name: str):
    """A built-in scene, a scene of docs/validation/scenes, or a TOML path."""
    from ..model.scene import builtin_names, load_scene
    from ..paths import REPO_REFERENCES

    if name in builtin_names():
        return load_scene(name)
    docs = REPO_REFERENCES.parent / "scenes" / f"{name}.toml"
    return load_scene(str(docs) if docs.is_file() else name)


def counts_for(scene, n: int) -> tuple[int, int, int, int]:
    """Counts (n, n, n or n + 1, n): the strain basis of the simply-supported beam adds a constant."""
    extra = 1 if scene.strain_basis1.startswith("constant+") else 0
    return (n, n, n + extra, n)


def find_reference(scene, source: str = "auto", log: Callable[[str], None] = lambda m: None, levels=None):
    """(reference, "committed" | "exudyn"): the committed curve of the scene's physics, or an Exudyn run."""
    from ..validation import reference as ref

    if source not in ("auto", "committed", "exudyn"):
        raise InputError(f"--reference: expected auto, committed or exudyn, got {source!r}")
    if source != "exudyn":
        found = ref.find_committed(scene)
        if found is not None:
            return found, "committed"
        if source == "committed":
            raise InputError(f"--reference committed: no committed reference has the physics of {scene.name!r} "
                             f"(committed: {', '.join(r.name for r in ref.committed())})")
    ref.computable(scene)  # its checks before the announcement
    log(f"{scene.name}: computing the Exudyn reference (refining elements and step until two levels agree "
        f"to {ref.CONVERGED_REL:g} of the peak |u2|)")
    return ref.compute(scene, levels=levels, log=log), "exudyn"


def run_method(scene, method: str, reference, counts=None, rtol: float = RTOL, atol: float = ATOL,
               backend: str = "c") -> MethodDeviation:
    """Run ``method`` on ``scene`` and compare it with ``reference`` (the kernel is loaded before the clock)."""
    from ..model.scene import counts_from, with_counts
    from ..pipeline import _counts, kernel_for_run, simulate
    from ..validation.compare import deviation

    if counts is not None:
        scene = with_counts(scene, counts_from(_counts(method, counts)))
    kernel = kernel_for_run(scene, method, backend=backend)
    cpu = time.process_time()
    result = simulate(scene, method=method, rtol=rtol, atol=atol, dt_out=0.01, kernel=kernel)
    cpu = time.process_time() - cpu
    spin_end = scene.motion.T_s if scene.motion.profile == "spin-up" else None
    dev = deviation(method, scene.counts.as_tuple(), result.t, result.u1, result.u2, reference,
                    completed=result.ok, spin_up_end=spin_end, message="" if result.ok else result.message,
                    u3=result["u3"] if scene.spatial else None)
    return MethodDeviation(dev, cpu, result)


def validate(scene, methods=METHODS, counts=None, source: str = "auto", rtol: float = RTOL, atol: float = ATOL,
             backend: str = "c", log: Callable[[str], None] = lambda m: None, levels=None) -> Validation:
    """The reference of ``scene`` and every method of ``methods`` against it."""
    reference, where = find_reference(scene, source, log, levels)
    if len(reference.t) < round(scene.t_end / 0.01) + 1:
        raise InputError(f"the reference {reference.name} ends before the scene's t_end = {scene.t_end:g} s")
    runs = {}
    for method in methods:
        log(f"{scene.name}: {method}")
        runs[method] = run_method(scene, method, reference, counts, rtol, atol, backend)
    return Validation(scene, reference, where, runs)


# ------------------------------------------------------------------------------------------------ report
def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.3g} %"


def short_counts(counts) -> str:
    """Mode counts as a table shows them: the planar four as they are, a 3-D beam's as its displacement fields'
    counts (axial, lag, flap and twist; its strain bases' counts are the scene's)."""
    if not is_spatial(counts):
        return ",".join(map(str, counts))
    names = [NAMED_COUNTS[i] for i in (0, 1, 4, 5)]  # the displacement fields'
    return ",".join(f"{k}={c}" for k, c in zip(names, field_counts(counts), strict=True) if c)


def table(v: Validation) -> str:
    """The markdown table of a validation: one row per method."""
    ref = v.reference
    spatial = ref.u3 is not None
    rows = []
    for m, r in v.runs.items():
        d = r.deviation
        rows.append((LABELS.get(m, m), short_counts(d.counts),
                     _pct(d.rel_u2), _pct(d.spin_up_rel_u2), _pct(d.rel_u1),
                     *([_pct(d.rel_u3)] if spatial else []), sig(d.peak_u2, 5), f"{r.cpu_s:.3f}",
                     "yes" if d.completed else f"no: stopped at t = {d.t_last:.2f} s"))
    if spatial:
        rec = ref.record
        about = (f"peak |u2| = {sig(ref.peak_u2, 6)} m and peak |u3| = {sig(ref.peak_u3, 6)} m, estimated errors "
                 f"{sig(rec.get('est_error_rel_u2', math.nan), 2)} and {sig(rec.get('est_error_rel_u3', math.nan), 2)}"
                 " of them. Bars: max over the rows a run has, as shares of the peak |u2| (Δu3: of the peak |u3|).")
    else:
        about = (f"peak |u2| = {sig(ref.peak_u2, 6)} m, estimated error {sig(ref.error_rel, 2)} of it. Bars: max "
                 "over the rows a run has, as shares of the peak |u2|.")
    lines = [f"Reference: {ref.name} ({v.source}), {about}", "",
             *markdown_table(["method", "counts", "max \\|Δu2\\|", "max \\|Δu2\\|, spin-up", "max \\|Δu1\\|",
                              *(["max \\|Δu3\\|"] if spatial else []), "peak \\|u2\\| (m)", "CPU (s)",
                              "completed"], rows)]
    notes = [f"- {LABELS.get(m, m)}: {r.deviation.message}" for m, r in v.runs.items() if r.deviation.message]
    return "\n".join(lines + ([""] + notes if notes else [])) + "\n"


def _motion_title(scene) -> str:
    """The start of a validation figure's title: the scene and its spin."""
    m = scene.motion
    return f"{scene.name}: {m.profile} to {m.Omega_s:g} rad/s" + (f" in {m.T_s:g} s" if m.profile == "spin-up" else "")


def _spin_up_end(ax, motion) -> list:
    """A dashed line where a spin-up ends (none for other profiles): the lines drawn."""
    if motion.profile != "spin-up":
        return []
    return [ax.axvline(motion.T_s, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)), zorder=0)]


def figure(v: Validation, path: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """u2 of the reference and of every method against t, and |Δu2| / peak on a log panel below; the methods in
    the demo's styles (generator/studies/demo.py STYLES: apart in greyscale too). A method that leaves the linear
    panel's range is clipped there, and a label inside the axes says when (to 0.01 s)."""
    import numpy as np

    from .demo import REFERENCE_STYLE, STYLES, TIME_FORMAT, _marks
    from .figures import curve_points, place_label

    plt = pyplot()
    ref = v.reference
    fig, (ax, axe) = plt.subplots(2, 1, figsize=(7.5, 6.6), sharex=True, gridspec_kw=dict(height_ratios=[3, 1.6]))
    curves = ax.plot(ref.t, ref.u2, label="reference (Exudyn ANCF)", **REFERENCE_STYLE)
    lo, hi = float(np.min(ref.u2)), float(np.max(ref.u2))
    span = hi - lo or 1.0
    lo, hi = lo - 0.3 * span, hi + 0.3 * span
    leaves = []
    for m, r in v.runs.items():
        res = r.result
        k = min(len(res.t), len(ref.t))
        inside = (res.u2 >= lo) & (res.u2 <= hi)
        style = dict(STYLES.get(m, dict(color=COLOURS.get(m), linestyle="-", linewidth=1.0)), markevery=_marks(m, res.t))
        curves += ax.plot(res.t, np.where(inside, res.u2, np.nan), label=LABELS.get(m, m), **style)
        out = np.nonzero(~inside)[0]
        if len(out):
            colour = style["color"]
            back = np.nonzero(inside[out[0]:])[0]  # where it comes back into the range, if it does
            edge = lo if not np.isfinite(res.u2[out[0]]) or res.u2[out[0]] < lo else hi
            leaves.append((m, float(res.t[out[0]]), float(res.t[out[0] + back[0]]) if len(back) else None, colour,
                           edge))
            ax.plot([res.t[out[0]]], [edge], marker="v" if edge == lo else "^", color=colour, ms=8, clip_on=False,
                    linestyle="none", zorder=6)
        err = np.abs(res.u2[:k] - ref.u2[:k]) / ref.peak_u2
        # thinner on the log panel, where the error curves dip and overlap
        axe.semilogy(res.t[:k], np.maximum(err, 1e-12), **dict(style, markevery=_marks(m, res.t[:k]),
                                                               linewidth=min(style.get("linewidth", 1.0), 1.2)))
        if not r.deviation.completed and k:
            axe.plot([res.t[k - 1]], [max(err[-1], 1e-12)], marker="x", color=style["color"], ms=7, linestyle="none")
    ax.set_ylim(lo, hi)
    ax.set_xlim(0.0, float(ref.t[-1]))
    where = "tip" if v.scene.supports == "cantilever" else "midpoint"
    ax.set_ylabel(f"u2 (m) at the {where}, x = {v.scene.output_x:g} m\ntransverse deflection in the rotating frame A")
    m = v.scene.motion
    counts = sorted({",".join(map(str, r.deviation.counts)) for r in v.runs.values()})
    ax.set_title(_motion_title(v.scene) + (f", modes {counts[0]}" if len(counts) == 1 else "") + ", against the reference",
                 fontsize=10, pad=40)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8.5, frameon=False,
              handlelength=3.6, columnspacing=1.6, borderaxespad=0.3)
    axe.set_ylabel("|Δu2| / peak |u2| of the\nreference, frame A, log scale")
    axe.set_xlabel("t (s)")
    axe.set_ylim(1e-8, 10.0)
    marks = []
    for a in (ax, axe):
        a.grid(True, linewidth=0.4, alpha=0.5)
        marks += _spin_up_end(a, m)
    fig.tight_layout()
    if leaves:  # one label inside the axes, in the free spot nearest the first exit
        def when(t: float) -> str:
            return f"t = {TIME_FORMAT.format(t)} s"

        text = "\n".join(f"{LABELS.get(name, name).split(' (')[0]} " + (f"leaves the axes at {when(t)}" if back is None
                                                                         else f"off the axes from {when(t)} to {when(back)}")
                         for name, t, back, _, _ in leaves)
        label = ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="left", va="bottom", fontsize=8.5,
                        color=leaves[0][3] if len(leaves) == 1 else "0.2", zorder=7,
                        bbox=dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.5))
        first = min(leaves, key=lambda x: x[1])
        below = first[4] == lo
        near = ax.transData.transform((first[1], first[4]))  # beside the first exit, on its side of the axes
        place_label(ax, label, curve_points(curves), near=(near[0] + 30.0, near[1] + (30.0 if below else -30.0)),
                    anchor=(0.0, 0.0 if below else 1.0), crossable=curve_points(marks[:1]))
    return save(fig, path, formats=formats)


def figure_3d(v: Validation, path: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """A 3-D scene against its reference: lag u2 and flap u3 (frame B) of the reference and of every method
    against t, and |Δu2| / peak |u2|, |Δu3| / peak |u3| on a log panel below (solid and dashed)."""
    import numpy as np

    from .demo import REFERENCE_STYLE, STYLES, _marks

    plt = pyplot()
    ref = v.reference
    fig, (a2, a3, axe) = plt.subplots(3, 1, figsize=(7.5, 8.4), sharex=True,
                                      gridspec_kw=dict(height_ratios=[2.2, 2.2, 1.6]))
    a2.plot(ref.t, ref.u2, label="reference (Exudyn 3-D ANCF cable)", **REFERENCE_STYLE)
    a3.plot(ref.t, ref.u3, **REFERENCE_STYLE)
    for m, r in v.runs.items():
        res = r.result
        k = min(len(res.t), len(ref.t))
        style = dict(STYLES.get(m, dict(color=COLOURS.get(m), linestyle="-", linewidth=1.0)), markevery=_marks(m, res.t))
        a2.plot(res.t, res.u2, label=LABELS.get(m, m), **style)
        a3.plot(res.t, res["u3"], **style)
        thin = dict(color=style["color"], linewidth=1.0)
        axe.semilogy(res.t[:k], np.maximum(np.abs(res.u2[:k] - ref.u2[:k]) / ref.peak_u2, 1e-12), **thin)
        axe.semilogy(res.t[:k], np.maximum(np.abs(res["u3"][:k] - ref.u3[:k]) / ref.peak_u3, 1e-12),
                     linestyle=(0, (4, 2)), **thin)
    m = v.scene.motion
    a2.set_ylabel("u2 (m), lag, at the tip\n(b2, in the plane of rotation)")
    a3.set_ylabel("u3 (m), flap, at the tip\n(b3, toward the spin axis)")
    axe.set_ylabel("|Δu2| / peak |u2| (solid)\n|Δu3| / peak |u3| (dashed)")
    axe.set_xlabel("t (s)")
    axe.set_ylim(1e-7, 1.0)
    precone = v.scene.blade.precone if v.scene.blade is not None else 0.0
    a2.set_title(_motion_title(v.scene) + f", gravity {m.base.acceleration_z:g} m/s² along the spin axis,\nprecone {precone:g}°, modes "
                 f"{short_counts(v.scene.counts.as_tuple())}", fontsize=9, pad=36)
    a2.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8.5, frameon=False, handlelength=3.6,
              borderaxespad=0.2)
    for a in (a2, a3, axe):
        a.grid(True, linewidth=0.4, alpha=0.5)
        _spin_up_end(a, m)
    a2.set_xlim(0.0, float(ref.t[-1]))
    fig.tight_layout()
    return save(fig, path, formats=formats)


def write_report(v: Validation, out: Path, formats=DEFAULT_FORMATS) -> tuple[str, list[Path]]:
    """``<scene>.md`` (the table) and the figure into ``out``; (markdown, files)."""
    out.mkdir(parents=True, exist_ok=True)
    from ..validation.reference import describe

    text = f"# {v.scene.name} against the geometrically exact reference\n\n{describe(v.reference)}\n\n" + table(v)
    figures = (figure_3d if v.reference.u3 is not None else figure)(v, out / f"{v.scene.name}.png", formats)
    text += f"\n![{v.scene.name}]({figures[0].name})\n"
    write_atomic(out / f"{v.scene.name}.md", text)
    return text, [out / f"{v.scene.name}.md", *figures]


# ------------------------------------------------------------------------------------------------ docs study
def convergence(scene, reference, ns=CONVERGENCE_N, method: str = "exact", log=lambda m: None) -> list[dict]:
    """``method``'s deviation from the reference at counts counts_for(n) for each n of ``ns``."""
    rows = []
    for n in ns:
        counts = counts_for(scene, n)
        log(f"{scene.name}: {method} at {counts}")
        r = run_method(scene, method, reference, counts)
        d = r.deviation
        rows.append(dict(n=n, counts=counts, rel_u2=d.rel_u2, spin_up_rel_u2=d.spin_up_rel_u2, rel_u1=d.rel_u1,
                         completed=d.completed, t_last=d.t_last, cpu_s=r.cpu_s))
    return rows


def convergence_table(name: str, rows: list[dict]) -> str:
    cells = [(",".join(map(str, r["counts"])), _pct(r["rel_u2"]), _pct(r["spin_up_rel_u2"]), _pct(r["rel_u1"]),
              f"{r['cpu_s']:.3f}", "yes" if r["completed"] else f"no (t = {r['t_last']:.2f} s)") for r in rows]
    header = [f"{name}: counts", "max \\|Δu2\\|", "spin-up", "max \\|Δu1\\|", "CPU (s)", "completed"]
    return "\n".join(markdown_table(header, cells)) + "\n"
