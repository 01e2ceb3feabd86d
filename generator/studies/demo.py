"""``python -m generator demo``: the paper's two examples (Figs. 3 and 5) with all four methods, and the
exact-geometry method beside them, against the geometrically exact reference.

For each scene (cantilever: tip deflection; simply-supported: midpoint deflection) the demo integrates the
spin-up of Eq. 42 (0 -> 6 rad/s over 15 s, then constant) over 0..30 s with the proposed mixed method, the
three methods the paper compares it with (NNC, HDV, CL) and the exact-geometry method (docs/physics.md §10),
draws the committed reference curve of the scene (Exudyn ANCF, docs/validation.md) under them, and writes into
``--out``:

* ``fig3_cantilever.png``, ``fig5_simply_supported.png`` (or ``.pdf``, ``.svg``: ``--format``): u2 at the output
  point against t, one curve per method (proposed wide solid black, NNC long dashes with circles, HDV thin solid
  with squares, CL dash-dot with triangles: apart in greyscale too, see STYLES). The linear axis is clipped to
  the range of the three bounded methods; where CL leaves it is marked and labelled inside the axes, and a log
  panel below shows |u2| of every method, so CL's exponential growth is visible without swamping the others;
* ``cantilever.csv``, ``simply-supported.csv``: every curve (t, then u1 and u2 per method; a method whose run
  failed has empty cells after its failure time);
* ``summary.md``: per scene and method the peak u2 and its time, u2 at 15 s and 30 s, the error against the
  reference (max |Δu2| over 0..30 s as a share of its peak |u2|), the run times, and whether the method diverged.

``--docs`` also copies the two figures into ``docs/figures/`` of the source tree (for the README).
``--study convergence|strain-basis|all`` runs the studies of :mod:`generator.studies.convergence` instead (see
docs/convergence.md). Only the standard library is imported at module top.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..files import write_atomic
from ..formatting import sig
from ..names import METHODS
from ..paths import REPO_DOCS
from .common import markdown_table
from .curves import diverged_beyond, peak, value_at
from .figures import DEFAULT_FORMATS, pyplot, save
LABELS = {"mixed": "proposed (mixed)", "nnc": "NNC", "hdv": "HDV", "cl": "CL (conventional linear)",
          "exact": "exact geometry"}
REFERENCE_LABEL = "reference (Exudyn ANCF)"
REFERENCE_STYLE = dict(color="0.62", linewidth=6.0, alpha=0.55, solid_capstyle="butt", zorder=1)
STYLES = {
    # The paper's Figs. 3/5 draw the proposed method solid, NNC dashed and HDV dotted. A dotted line breaks into
    # specks where a curve oscillates fast, so HDV is a thin solid line with square markers instead: it lies on
    # the proposed (wide, black) curve in the cantilever and shows inside it. NNC has long dashes and circles, CL
    # dash-dot and triangles. Colour (Okabe-Ito, safe for colour-blind readers), width, dashes and markers all
    # differ, so the four stay apart in greyscale too.
    "mixed": dict(color="black", linestyle="-", linewidth=2.4, zorder=2),
    "nnc": dict(color="#0072B2", linestyle=(0, (7, 2.5)), linewidth=1.5, marker="o", markersize=4.5,
                markerfacecolor="white", zorder=3),
    "hdv": dict(color="#D55E00", linestyle="-", linewidth=1.0, marker="s", markersize=4.0, zorder=4),
    "cl": dict(color="#009E73", linestyle=(0, (8, 2, 1.5, 2)), linewidth=1.5, marker="^", markersize=5, zorder=3),
    # the exact method: reddish purple, short dashes and diamonds, over the wide grey reference it follows
    "exact": dict(color="#CC79A7", linestyle=(0, (3, 1.5)), linewidth=1.6, marker="D", markersize=4.0,
                  markerfacecolor="white", zorder=5),
}
SCENES: dict[str, tuple[str, str]] = {
    # scene -> (figure file, paper figure)
    "cantilever": ("fig3_cantilever.png", "Fig. 3"),
    "simply-supported": ("fig5_simply_supported.png", "Fig. 5"),
}
DIVERGENCE_FACTOR = 10.0
"""A run "diverged" if it failed, or its peak |u2| exceeds this many times the smallest peak of the others."""
DEFAULT_RTOL, DEFAULT_ATOL = 1e-8, 1e-10
DOCS_FIGURES = REPO_DOCS / "figures"


@dataclass
class MethodRun:
    """One integration: the SimResult plus the kernel-load and total times (s)."""

    method: str
    result: object  # simulate.SimResult
    load_s: float
    total_s: float

    @property
    def t(self):
        return self.result.t

    @property
    def u1(self):
        return self.result.table[:, 1]

    @property
    def u2(self):
        return self.result.table[:, 2]


# ------------------------------------------------------------------------------------------------ runs
def run_scene(scene, backend: str = "c", rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
              dt_out: float = 0.01, methods=METHODS, t_end: float | None = None,
              kernels: dict | None = None) -> dict[str, MethodRun]:
    """Run ``scene`` with each method at the scene's counts; the kernel load is timed apart from the integration.
    ``kernels`` ({method: (kernel, seconds to load it)}, from ``pipeline.kernels_for_runs``) are used where given."""
    from ..pipeline import kernel_for_run, simulate

    runs: dict[str, MethodRun] = {}
    for method in methods:
        start = time.perf_counter()
        kernel, load = (kernel_for_run(scene, method, backend=backend), None) if kernels is None else kernels[method]
        load = time.perf_counter() - start if load is None else load
        begin = time.perf_counter()
        result = simulate(scene, method=method, rtol=rtol, atol=atol, dt_out=dt_out, t_end=t_end, kernel=kernel)
        runs[method] = MethodRun(method, result, load, load + time.perf_counter() - begin)
    return runs


def diverged(runs: dict[str, MethodRun]) -> dict[str, bool]:
    """Which runs failed or grew past DIVERGENCE_FACTOR times the smallest peak |u2| of the other runs."""
    return diverged_beyond({m: (r.result.ok, r.t, r.u2) for m, r in runs.items()}, DIVERGENCE_FACTOR)


# ------------------------------------------------------------------------------------------------ files
def write_csv(runs: dict[str, MethodRun], path: Path) -> None:
    """One row per output time: t, then u1_<method>, u2_<method> (empty after a method's failure)."""
    longest = max(runs.values(), key=lambda r: len(r.t))
    header = ["t"] + [f"{c}_{m}" for m in runs for c in ("u1", "u2")]
    lines = [",".join(header)]
    for k, tk in enumerate(longest.t):
        cells = [f"{tk:.6g}"]
        for r in runs.values():
            cells += [f"{r.u1[k]:.12g}", f"{r.u2[k]:.12g}"] if k < len(r.t) else ["", ""]
        lines.append(",".join(cells))
    write_atomic(path, "\n".join(lines) + "\n")


def reference_of(scene):
    """The committed reference curve of the scene's physics (docs/validation/references), or None."""
    from ..validation.reference import find_committed

    return find_committed(scene)


def summary_rows(scene, runs: dict[str, MethodRun], reference=None) -> list[dict]:
    """Per method: peak u2 and its time, u2 at T_s and t_end, the error against ``reference`` (max |Δu2| over
    the rows the run has, as a share of the reference's peak |u2|), times, and divergence."""
    from ..validation.compare import deviation

    div = diverged(runs)
    rows = []
    for m, r in runs.items():
        p, tp = peak(r.t, r.u2)
        error = None
        if reference is not None and len(r.t):
            error = deviation(m, scene.counts.as_tuple(), r.t, r.u1, r.u2, reference).rel_u2
        rows.append(dict(method=m, peak_u2=p, t_peak=tp, u2_15=value_at(r.t, r.u2, 15.0),
                         u2_30=value_at(r.t, r.u2, 30.0), error=error, wall_s=r.result.wall_s, load_s=r.load_s,
                         total_s=r.total_s, ok=r.result.ok, t_failed=r.result.t_failed, diverged=div[m],
                         backend=r.result.backend, integrator=r.result.integrator))
    return rows


def _share(x) -> str:
    return "-" if x is None else f"{100 * x:.3g} %"


def summary_markdown(results: dict[str, tuple], rtol: float, atol: float, figure_format: str = "png") -> str:
    """summary.md: per scene (``results[name] = (scene, runs, reference or None)``) the table of every method."""
    lines = ["# Demo: the paper's Figs. 3 and 5", "",
             f"Spin-up of Eq. 42 (0 -> 6 rad/s over 15 s, then constant), 0 <= t <= 30 s; rtol = {rtol:g}, "
             f"atol = {atol:g}. u2 in m at the output point, in the rotating frame. `error`: max |Δu2| over "
             "0..30 s against the geometrically exact reference (Exudyn ANCF, docs/validation.md), as a share of "
             "its peak |u2|. Times in s: `integration` is the time loop only, `total` includes loading (or "
             "generating and compiling) the kernel.", ""]
    for name, (scene, runs, reference) in results.items():
        fig, paper = SCENES[name]
        where = "tip x = L" if scene.supports == "cantilever" else "midpoint x = L/2"
        lines += [f"## {name} ({paper}; {where} = {scene.output_x:g} m; counts {scene.counts})", "",
                  f"![{name}]({Path(fig).with_suffix('.' + figure_format)})", ""]
        notes, rows = [], []
        if reference is not None:
            notes.append(f"- reference `{reference.name}`: peak |u2| = {sig(reference.peak_u2)} m, estimated error "
                         f"{sig(reference.error_rel, 2)} of it.")
        for row in summary_rows(scene, runs, reference):
            flag = "yes" if row["diverged"] else "no"
            if not row["ok"]:
                flag += f" (run stopped at t = {row['t_failed']:.4g} s)"
                notes.append(f"- {row['method']}: the integration failed at t = {row['t_failed']:.4g} s; the curve "
                             "is shown up to there.")
            rows.append((LABELS[row["method"]], sig(row["peak_u2"]), sig(row["t_peak"]), sig(row["u2_15"]),
                         sig(row["u2_30"]), _share(row["error"]), f"{row['wall_s']:.3f}", f"{row['total_s']:.2f}", flag))
        lines += markdown_table(["method", "peak u2 (m)", "at t (s)", "u2(15 s) (m)", "u2(30 s) (m)", "error",
                                 "integration (s)", "total (s)", "diverged"], rows)
        backends = {(r.result.backend, r.result.integrator) for r in runs.values()}
        lines += [""] + notes + [f"Backend / integrator: {', '.join(f'{b} / {i}' for b, i in sorted(backends))}.", ""]
    lines += [f'"Diverged" means the run failed, or its peak |u2| exceeds {DIVERGENCE_FACTOR:g} times the smallest '
              "peak of the other methods.", ""]
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------ figure
TIME_FORMAT = "{:.2f}"
"""Every time a figure prints, in s: to 0.01 s (the output step)."""
MARK_EVERY_S = 2.0
"""Markers on the NNC, HDV and CL curves every this many seconds, offset per method so that they never coincide."""
MARK_OFFSET_S = {"nnc": 0.5, "hdv": 1.17, "cl": 1.83, "exact": 0.83}
LABEL_BOX = dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.5)


def _marks(m: str, t):
    """Indices of the samples that carry a marker of method ``m`` (None: no markers)."""
    import numpy as np

    if m not in MARK_OFFSET_S or len(t) == 0:
        return None
    times = np.arange(t[0] + MARK_OFFSET_S[m], t[-1], MARK_EVERY_S)
    return sorted(set(np.minimum(np.searchsorted(t, times), len(t) - 1).tolist()))


def _seconds(t: float) -> str:
    return f"t = {TIME_FORMAT.format(t)} s"


def scene_figure(scene, runs: dict[str, MethodRun], reference=None):
    """The Fig. 3 / Fig. 5 figure (a matplotlib Figure, not yet saved): u2 against t on a linear panel clipped to
    the bounded methods, with where a diverging method leaves it marked and labelled, and |u2| on a log panel;
    the reference curve, where given, wide and grey under the others."""
    plt = pyplot()
    import numpy as np

    from .figures import curve_points, place_label

    div = diverged(runs)
    bounded = [r for m, r in runs.items() if not div[m] and len(r.t)] or [r for r in runs.values() if len(r.t)]
    lo = min(float(np.nanmin(r.u2)) for r in bounded)
    hi = max(float(np.nanmax(r.u2)) for r in bounded)
    span = hi - lo or 1.0
    # which way each diverging run leaves the bounded range: room for its label on that side, under the curves
    side = {}
    for m, r in runs.items():
        if div[m] and len(r.t):
            out = np.nonzero((r.u2 < lo) | (r.u2 > hi) | ~np.isfinite(r.u2))[0]
            if len(out):
                k = int(out[0])
                side[m] = "lo" if not np.isfinite(r.u2[k]) or r.u2[k] < lo else "hi"
    lo -= (0.30 if "lo" in side.values() else 0.12) * span
    hi += (0.30 if "hi" in side.values() else 0.12) * span
    fig, (ax, axlog) = plt.subplots(2, 1, figsize=(7.5, 6.6), sharex=True, gridspec_kw=dict(height_ratios=[3, 1.3]))
    _, paper = SCENES.get(scene.name, ("", ""))
    where = "tip" if scene.supports == "cantilever" else "midpoint"
    t_max = float(max((r.t[-1] for r in runs.values() if len(r.t)), default=scene.t_end))
    curves, exits = [], {}
    if reference is not None:
        curves += ax.plot(reference.t, reference.u2, label=REFERENCE_LABEL, **REFERENCE_STYLE)
        axlog.semilogy(reference.t, np.abs(reference.u2), **REFERENCE_STYLE)
    for m, r in runs.items():
        style = dict(STYLES[m], markevery=_marks(m, r.t))
        u2 = np.where((r.u2 >= lo) & (r.u2 <= hi), r.u2, np.nan) if div[m] else r.u2
        curves += ax.plot(r.t, u2, label=LABELS[m], **style)
        axlog.semilogy(r.t, np.abs(r.u2), **style)
        if not r.result.ok and len(r.t):
            axlog.plot([r.t[-1]], [abs(r.u2[-1])], marker="x", color=STYLES[m]["color"], ms=7, mew=1.6,
                       linestyle="none", zorder=6)
        if m in side:
            out = np.nonzero((r.u2 < lo) | (r.u2 > hi) | ~np.isfinite(r.u2))[0]
            if len(out):
                exits[m] = int(out[0])
    Ts = scene.motion.T_s
    for a in (ax, axlog):
        spin_line = a.axvline(Ts, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)), zorder=0)
        a.grid(True, linewidth=0.4, alpha=0.5)
        if a is ax:
            curves.append(spin_line)
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.set_ylim(lo, hi)
    ax.set_xlim(0.0, t_max)
    ax.set_ylabel(f"u2 (m) at the {where}, x = {scene.output_x:g} m\ntransverse deflection in the rotating frame A")
    ax.set_title(f"{scene.name}: spin-up to {scene.motion.Omega_s:g} rad/s in {scene.motion.T_s:g} s, "
                 f"modes {scene.counts}" + (f" (cf. the paper's {paper})" if paper else ""), fontsize=10, pad=40)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8.5, frameon=False,
              handlelength=3.6, columnspacing=1.6, borderaxespad=0.3)
    axlog.set_ylabel("|u2| (m) in frame A\nlog scale")
    axlog.set_xlabel("t (s)")
    axlog.set_ylim(1e-4, None)
    fig.tight_layout()
    # labels last, on the final layout: each in the free spot nearest to what it marks
    avoid = curve_points(curves)
    reference = curve_points([spin_line])  # a label keeps off the T_s line; an arrow may cross it
    taken = []
    for m, k in exits.items():
        r = runs[m]
        edge = lo if side[m] == "lo" else hi
        colour = STYLES[m]["color"]
        ax.plot([r.t[k]], [edge], marker="v" if edge == lo else "^", color=colour, ms=9, clip_on=False, zorder=6,
                linestyle="none")
        finite = np.nonzero(np.isfinite(r.u2))[0]
        last = int(finite[-1]) if len(finite) else None
        lines = [f"{m.upper()} leaves the axes at {_seconds(r.t[k])}"]
        if last is not None:
            lines.append(f"|u2| = {abs(r.u2[last]):.3g} m at {_seconds(r.t[last])}")
        if not r.result.ok and r.result.t_failed is not None:
            lines.append(f"run stopped at {_seconds(r.result.t_failed)}")
        label = ax.text(0.5, 0.5, "\n".join(lines), transform=ax.transAxes, ha="left", va="bottom", color=colour,
                        fontsize=8.5, zorder=7, bbox=LABEL_BOX)
        target = tuple(ax.transData.transform((r.t[k], edge)))
        below = edge == lo
        near = (target[0] + 30.0, target[1] + (30.0 if below else -30.0))
        box, start, _ = place_label(ax, label, avoid, taken, near=near, target=target,
                                    anchor=(0.0, 0.0 if below else 1.0), crossable=reference)
        taken.append(box)
        ax.annotate("", xy=(r.t[k], edge), xytext=tuple(ax.transData.inverted().transform(start)),
                    arrowprops=dict(arrowstyle="->", color=colour, lw=1.0, shrinkA=0, shrinkB=4), zorder=7)
    spin = ax.text(0.5, 0.5, f"end of spin-up\n{_seconds(Ts)}", transform=ax.transAxes, ha="left", va="bottom",
                   fontsize=8, color="0.35", zorder=7, bbox=LABEL_BOX)
    top_at_line = tuple(ax.transData.transform((Ts, hi)))
    place_label(ax, spin, avoid, taken, near=(top_at_line[0] + 6.0, top_at_line[1]), anchor=(0.0, 1.0),
                crossable=reference)
    return fig


def plot_scene(scene, runs: dict[str, MethodRun], path: Path, formats=DEFAULT_FORMATS, reference=None) -> list[Path]:
    """:func:`scene_figure`, saved to ``path`` once per format; the files."""
    return save(scene_figure(scene, runs, reference), path, dpi=120, formats=formats)


def copy_to_docs(files: list[Path]) -> list[Path]:
    """Copy figures into docs/figures/ of the source tree (only where that tree exists: not in an installed
    wheel); the copies."""
    if not DOCS_FIGURES.parent.is_dir():
        raise InputError(f"--docs: no docs/ directory next to the package ({DOCS_FIGURES.parent})")
    DOCS_FIGURES.mkdir(exist_ok=True)
    copies = []
    for f in files:
        write_atomic(DOCS_FIGURES / f.name, f.read_bytes())
        copies.append(DOCS_FIGURES / f.name)
    return copies


def demo(out: Path, backend: str = "c", rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
         log=lambda message: None, formats=DEFAULT_FORMATS) -> tuple[str, list[Path]]:
    """Both paper scenes with all five methods and the reference: CSVs, figures (one file per format of ``formats``: png, pdf,
    svg) and summary.md into ``out``; (summary, figures)."""
    from .figures import check_formats

    from ..model.scene import builtin

    from ..pipeline import kernels_for_runs

    formats = check_formats(formats)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    figures = []
    jobs = [(builtin(name), method) for name in SCENES for method in METHODS]
    built = iter(kernels_for_runs(jobs, backend=backend))  # the ten kernels at once, on all cores
    kernels = {name: {method: next(built) for method in METHODS} for name in SCENES}
    for name, (fig_name, _) in SCENES.items():
        scene = builtin(name)
        log(f"{name}: running {', '.join(METHODS)} ...")
        runs = run_scene(scene, backend, rtol, atol, kernels=kernels[name])
        for r in runs.values():
            log(f"  {r.method:5s} ok={r.result.ok} integration {r.result.wall_s:.3f} s, total {r.total_s:.2f} s")
        reference = reference_of(scene)
        results[name] = (scene, runs, reference)
        write_csv(runs, out / f"{name}.csv")
        figures += plot_scene(scene, runs, out / fig_name, formats=formats, reference=reference)
    text = summary_markdown(results, rtol, atol, figure_format=formats[0])
    write_atomic(out / "summary.md", text)
    return text, figures
