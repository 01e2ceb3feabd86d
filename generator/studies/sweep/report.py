"""The figure of a sweep: the peak lag over its axes (a heat map over two, lines over one, a scatter for a Latin
hypercube)."""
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


def figure(rows: list[dict], axes: list[str], kind: str, path: Path, title: str, formats=DEFAULT_FORMATS) -> list[Path]:
    """peak |u2| over the sweep's numeric axes; failed or diverged points are marked, not drawn as values. The
    title is ``title`` and, below it, the method, the counts and the number of points (of them, how many failed)."""
    import numpy as np

    plt = pyplot()
    numeric = [a for a in axes if _numeric(rows, a)]
    ok = [r for r in rows if r.get("status") == "ok"]
    bad = [r for r in rows if r.get("status") != "ok"]
    fig, ax = plt.subplots(figsize=(7.0, 5.2))
    if kind == "grid" and len(numeric) >= 2:
        xa, ya = numeric[-1], numeric[-2]
        xs, ys = sorted({r[xa] for r in rows}), sorted({r[ya] for r in rows})
        grid = np.full((len(ys), len(xs)), np.nan)
        for r in ok:
            grid[ys.index(r[ya]), xs.index(r[xa])] = r["peak_abs_u2"]
        mesh = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=PEAK_LABEL)
        _mark_failed(ax, bad, xa, ya)
    elif kind == "lhs" and len(numeric) >= 2:
        xa, ya = numeric[0], numeric[1]
        sc = ax.scatter([r[xa] for r in ok], [r[ya] for r in ok], c=[r["peak_abs_u2"] for r in ok], cmap="viridis")
        fig.colorbar(sc, ax=ax, label=PEAK_LABEL)
        _mark_failed(ax, bad, xa, ya)
    elif numeric:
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
    ax.set_title(f"{title}\n{'; '.join(facts)}", fontsize=10)
    return save(fig, path, formats=formats)
