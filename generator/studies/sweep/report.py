"""The figure of a sweep: the peak lag over its axes (a heat map over two, one panel per value of the other axes; lines
over one; a scatter for a Latin hypercube)."""
from __future__ import annotations

from pathlib import Path

from ..figures import DEFAULT_FORMATS, pyplot, save

AXIS_LABELS: dict[str, str] = {
    # a scene field's name and unit in words (the units of docs/scenes.md); other fields are shown by their key
    "motion.Omega_s": "final spin rate Ω_s (rad/s)",
    "motion.T_s": "spin-up time T_s (s)",
    "beam.L": "beam length L (m)",
    "beam.E": "Young's modulus E (Pa)",
    "beam.A": "cross-section area A (m²)",
    "beam.I": "second moment of area I (m⁴)",
    "beam.rho": "mass per length ρ (kg/m)",
    "beam.hub_radius": "hub radius r (m)",
    "tip.mass": "tip mass (kg)",
    "tip.inertia": "tip rotary inertia (kg m²)",
    "tip.x": "tip body at x (m)",
    "output.x": "output point x (m)",
}
PEAK_LABEL = "peak |u2| (m): transverse deflection\nin the rotating frame A, at the output point"
"""What every sweep figure plots: ``peak_abs_u2`` of the table (generator/studies/sweep/run.py)."""
MAX_PANELS = 12
"""The most panels a map draws, one per value of the axes beyond its two (more would be too small to read)."""
MAX_TICKS = 12
"""The most values an axis of a map labels (every k-th value beyond that)."""


def axis_label(name: str) -> str:
    """A sweep axis as a figure labels it: its name and unit in words, then its key (``motion.T_s``)."""
    words = AXIS_LABELS.get(name)
    return f"{words}, {name}" if words else name


def _numeric(rows, name) -> bool:
    return all(isinstance(r.get(name), float) for r in rows)


def _values(rows: list[dict], key: str) -> str | None:
    """The values of column ``key`` (the method, the counts) over the rows, in words; None where no row has one."""
    values = sorted({str(r.get(key)) for r in rows if r.get(key) not in (None, "")})
    return "; ".join(values) if values else None


def _mark_failed(ax, bad: list[dict], xa: str, ya: str) -> None:
    """A 2-D map's failed or diverged points as red crosses (with their legend below the axes), and its labels."""
    if bad:
        ax.scatter([r[xa] for r in bad], [r[ya] for r in bad], marker="x", color="red", label="diverged or failed")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=8, frameon=False)
    ax.set_xlabel(axis_label(xa))
    ax.set_ylabel(axis_label(ya))


def _shown(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def map_panels(rows: list[dict], axes: list[str]) -> tuple[str, str, dict[tuple, list[dict]]]:
    """A grid's map: its x and y axes (the last two numeric axes) and its panels, one per combination of the
    other axes' values that the rows hold ((axis, value) pairs, in the order of the rows, to the rows)."""
    numeric = [a for a in axes if _numeric(rows, a)]
    xa, ya = numeric[-1], numeric[-2]
    extra = [a for a in axes if a not in (xa, ya) and len({str(r.get(a)) for r in rows}) > 1]
    panels: dict[tuple, list[dict]] = {}
    for r in rows:
        panels.setdefault(tuple((a, r.get(a)) for a in extra), []).append(r)
    return xa, ya, panels


def why_no_figure(rows: list[dict], axes: list[str], kind: str) -> str | None:
    """Why a sweep's rows get no figure (None: they get one): a map that would need more than MAX_PANELS panels,
    or two points in one cell, would mislead."""
    if kind != "grid" or len([a for a in axes if _numeric(rows, a)]) < 2:
        return None
    xa, ya, panels = map_panels(rows, axes)
    if len(panels) > MAX_PANELS:
        extra = ", ".join(a for a, _ in next(iter(panels)))
        return (f"the map of {ya} and {xa} would need {len(panels)} panels, one per value of {extra} (at most "
                f"{MAX_PANELS}); sweep.csv holds every point")
    for key, rs in panels.items():
        cells = [(r[ya], r[xa]) for r in rs]
        if len(set(cells)) < len(cells):
            where = "".join(f", {a} = {_shown(v)}" for a, v in key)
            return f"two points share a cell of the map of {ya} and {xa}{where} (an axis repeats a value)"
    return None


def _ticks(ax, values: list, which: str) -> None:
    """A map axis's ticks: one per cell, at its index, labelled with the cell's value (every k-th beyond
    MAX_TICKS) to the fewest significant digits, from 3, that tell the values apart."""
    step = -(-len(values) // MAX_TICKS)
    at = list(range(0, len(values), step))
    for digits in range(3, 18):
        labels = [f"{values[k]:.{digits}g}" for k in at]
        if len(set(labels)) == len(labels):
            break
    getattr(ax, f"set_{which}ticks")(at, labels)


def _map(fig, rows: list[dict], axes: list[str]) -> list:
    """The panels of a grid's map in ``fig``: equal cells, one per axis value, each at the tick of its value (the
    values need not be evenly spaced, and no cell reaches past the swept range), one colour scale for all. The
    panels' axes, the first holding the colour bar."""
    import numpy as np

    xa, ya, panels = map_panels(rows, axes)
    xs, ys = sorted({r[xa] for r in rows}), sorted({r[ya] for r in rows})
    peaks = [r["peak_abs_u2"] for r in rows if r.get("status") == "ok"]
    vmin, vmax = (min(peaks), max(peaks)) if peaks else (None, None)
    ncols = min(len(panels), 3)
    nrows = -(-len(panels) // ncols)
    if len(panels) > 1:
        fig.set_size_inches(4.6 * ncols + 1.4, 3.9 * nrows + 1.2)
    # the colour bar in a column of the layout's own, so that tight_layout places it with the panels
    layout = fig.add_gridspec(nrows, ncols + 1, width_ratios=[1.0] * ncols + [0.05])
    used = []
    for k, (key, rs) in enumerate(panels.items()):
        ax = fig.add_subplot(layout[k // ncols, k % ncols])
        grid = np.full((len(ys), len(xs)), np.nan)
        for r in rs:
            if r.get("status") == "ok":
                grid[ys.index(r[ya]), xs.index(r[xa])] = r["peak_abs_u2"]
        mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, grid, cmap="viridis",
                             vmin=vmin, vmax=vmax)
        _ticks(ax, xs, "x")
        _ticks(ax, ys, "y")
        bad = [{xa: xs.index(r[xa]), ya: ys.index(r[ya])} for r in rs if r.get("status") != "ok"]
        _mark_failed(ax, bad, xa, ya)
        if key:
            ax.set_title(", ".join(f"{a} = {_shown(v)}" for a, v in key), fontsize=9)
        used.append(ax)
    fig.colorbar(mesh, cax=fig.add_subplot(layout[:, -1]), label=PEAK_LABEL)
    return used


def figure(rows: list[dict], axes: list[str], kind: str, path: Path, title: str, formats=DEFAULT_FORMATS) -> list[Path]:
    """peak |u2| over the sweep's numeric axes; failed or diverged points are marked, not drawn as values. The
    title is ``title`` and, below it, the method, the counts and the number of points (of them, how many failed).
    Nothing is drawn where :func:`why_no_figure` gives a reason: then no file is written, and [] returned."""
    if why_no_figure(rows, axes, kind) is not None:
        return []
    plt = pyplot()
    numeric = [a for a in axes if _numeric(rows, a)]
    ok = [r for r in rows if r.get("status") == "ok"]
    bad = [r for r in rows if r.get("status") != "ok"]
    fig = plt.figure(figsize=(7.0, 5.2))
    is_map = kind == "grid" and len(numeric) >= 2
    panels = _map(fig, rows, axes) if is_map else [fig.subplots()]
    ax = panels[0]
    if kind == "lhs" and len(numeric) >= 2:
        xa, ya = numeric[0], numeric[1]
        sc = ax.scatter([r[xa] for r in ok], [r[ya] for r in ok], c=[r["peak_abs_u2"] for r in ok], cmap="viridis")
        fig.colorbar(sc, ax=ax, label=PEAK_LABEL)
        _mark_failed(ax, bad, xa, ya)
    elif numeric and not is_map:
        xa = numeric[0]
        groups: dict = {}
        for r in ok:
            key = tuple((a, r[a]) for a in axes if a != xa)
            groups.setdefault(key, []).append(r)
        markers, dashes = "osD^vP*X", ["-", (0, (6, 2)), (0, (8, 2, 1.5, 2)), (0, (3, 1.5))]
        for k, (key, rs) in enumerate(sorted(groups.items(), key=lambda kv: str(kv[0]))):
            rs = sorted(rs, key=lambda r: r[xa])
            label = ", ".join(f"{a} = {v:g}" if isinstance(v, float) else f"{a} = {v}" for a, v in key) or None
            ax.plot([r[xa] for r in rs], [r["peak_abs_u2"] for r in rs], marker=markers[k % len(markers)],
                    linestyle=dashes[k % len(dashes)], mfc="white", label=label)
        if len(groups) > 1:  # below the axes: the curves fill them
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=7.5, ncol=2, frameon=False,
                      handlelength=3.0)
        ax.set_xlabel(axis_label(xa))
        ax.set_ylabel(PEAK_LABEL)
    facts = [f"{name} {value}" for name, value in (("method", _values(rows, "method")),
                                                    ("modes", _values(rows, "counts"))) if value]
    facts.append(f"{len(rows)} points" + (f", {len(bad)} diverged or failed" if bad else ""))
    if len(panels) > 1:
        fig.suptitle(f"{title}\n{'; '.join(facts)}", fontsize=10)
    else:
        ax.set_title(f"{title}\n{'; '.join(facts)}", fontsize=10)
    return save(fig, path, formats=formats)
