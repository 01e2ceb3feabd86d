"""The one way the studies make and save a figure (matplotlib with the Agg backend, imported on first use).

Every figure can be written as PNG, PDF or SVG (:data:`FORMATS`), one file per format with the same name and the
format's suffix. The vector files are reproducible: no creation date in them, and fonts embedded as TrueType in
PDF (journals refuse Type 3 fonts).
"""
from __future__ import annotations

import io
from pathlib import Path

from ..errors import InputError
from ..files import write_atomic

FORMATS: tuple[str, ...] = ("png", "pdf", "svg")
DEFAULT_FORMATS: tuple[str, ...] = ("png",)


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (figures are files, never windows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def check_formats(formats, field: str = "formats") -> tuple[str, ...]:
    """``formats`` as a tuple of known names, in order and without repeats (an InputError names ``field``)."""
    if isinstance(formats, str):
        formats = (formats,)
    out: list[str] = []
    for f in formats:
        name = str(f).strip().lower().lstrip(".")
        if name not in FORMATS:
            raise InputError(f"{field}: unknown figure format {str(f)!r} (known: {', '.join(FORMATS)})")
        if name not in out:
            out.append(name)
    if not out:
        raise InputError(f"{field}: no figure format given (known: {', '.join(FORMATS)})")
    return tuple(out)


def save(fig, path: Path, dpi: int = 120, formats=DEFAULT_FORMATS) -> list[Path]:
    """Lay ``fig`` out, write it once per format of ``formats`` ("png", "pdf", "svg") to ``path`` with its suffix
    replaced by the format's, and close it; the files written, in the order of ``formats``. Each is rendered to
    bytes first and written atomically (files.write_atomic)."""
    import matplotlib

    plt = pyplot()
    formats = check_formats(formats)
    path = Path(path)
    written = []
    try:
        fig.tight_layout()
        for fmt in formats:
            target = path.with_suffix("." + fmt)
            metadata = {"png": None, "pdf": {"CreationDate": None}, "svg": {"Date": None}}[fmt]
            data = io.BytesIO()
            with matplotlib.rc_context({"pdf.fonttype": 42, "svg.hashsalt": "beamgen"}):
                fig.savefig(data, dpi=dpi, format=fmt, metadata=metadata)
            write_atomic(target, data.getvalue())
            written.append(target)
    finally:
        plt.close(fig)
    return written


# ------------------------------------------------------------------------------------------------ placement
def curve_points(lines, step: float = 1.5):
    """Display-coordinate points along the drawn parts of ``lines`` (matplotlib Line2D), no two consecutive ones
    farther apart than ``step`` pixels: what a label must not cover and an arrow must not cross. Call it after
    the axes' limits are final."""
    import numpy as np

    chunks = [np.empty((0, 2))]
    for line in lines:
        xy = np.column_stack([np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)])
        if len(xy) == 0:
            continue
        with np.errstate(invalid="ignore", divide="ignore"):
            d = line.get_transform().transform(xy)
        a, b = d[:-1], d[1:]
        ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
        a, b = a[ok], b[ok]
        n = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / step)).astype(int)
        s = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
        chunks.append(np.repeat(a, n, axis=0) + s[:, None] * np.repeat(b - a, n, axis=0))
        single = d[np.all(np.isfinite(d), axis=1)]
        chunks.append(single)
    return np.concatenate(chunks)


def _segment_clear(p0, p1, points, clearance: float, spare: float) -> bool:
    """No point of ``points`` within ``clearance`` px of the segment p0-p1, except within ``spare`` px of p1."""
    import numpy as np

    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    lo, hi = np.minimum(p0, p1) - clearance, np.maximum(p0, p1) + clearance
    points = points[np.all((points >= lo) & (points <= hi), axis=1)]
    v = p1 - p0
    length2 = float(v @ v) or 1.0
    s = np.clip(((points - p0) @ v) / length2, 0.0, 1.0)
    dist = np.hypot(*(points - (p0 + s[:, None] * v)).T)
    near_end = np.hypot(*(points - p1).T) <= spare
    return not np.any((dist < clearance) & ~near_end)


def place_label(ax, text, avoid, taken=(), near=None, target=None, anchor=(0.5, 0.5), pad: float = 6.0,
                frame: float = 8.0, crossable=None):
    """Move the Text ``text`` (an ``ax.text`` in axes-fraction coordinates, ha "left", va "bottom") to the free
    spot where the point ``anchor`` of its box (fractions of its width and height) comes closest to ``near``
    (display px; default: ``target``, or the axes' centre).

    Free: the label's box, grown by ``pad`` px, lies inside the axes at least ``frame`` px from the frame, holds
    no point of ``avoid`` (display px, from :func:`curve_points`) and overlaps no box of ``taken``; with a
    ``target`` (display px), the straight arrow from the box's nearest corner or edge to it passes ``pad`` px clear
    of ``avoid`` too; the points of ``crossable`` (reference lines) the box avoids, the arrow may cross. Where no
    spot is free, the label takes the spot inside the axes that covers the fewest points. Returns (box, arrow start
    in display px or None, whether the spot is free)."""
    import numpy as np
    from matplotlib.transforms import Bbox

    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    box = text.get_window_extent(renderer)
    w, h = box.width, box.height
    frame_box = ax.get_window_extent(renderer)
    x_lo, x_hi = frame_box.x0 + frame, frame_box.x1 - frame - w
    y_lo, y_hi = frame_box.y0 + frame, frame_box.y1 - frame - h
    x_hi, y_hi = max(x_hi, x_lo), max(y_hi, y_lo)  # a label larger than the axes: at their lower left
    if near is None:
        near = target if target is not None else ((frame_box.x0 + frame_box.x1) / 2, (frame_box.y0 + frame_box.y1) / 2)
    xs, ys = np.linspace(x_lo, x_hi, 60), np.linspace(y_lo, y_hi, 40)
    gx, gy = np.meshgrid(xs, ys)
    cand = np.column_stack([gx.ravel(), gy.ravel()])
    point = cand + [anchor[0] * w, anchor[1] * h]
    order = np.argsort(np.hypot(*(point - np.asarray(near, float)).T), kind="stable")
    avoid = np.asarray(avoid, float).reshape(-1, 2)
    boxed = avoid if crossable is None else np.concatenate([avoid, np.asarray(crossable, float).reshape(-1, 2)])
    # points per rectangle from an integral image of the points over the axes (1 px cells)
    ox, oy = frame_box.x0, frame_box.y0
    nx, ny = int(np.ceil(frame_box.width)) + 2, int(np.ceil(frame_box.height)) + 2
    ix, iy = np.floor(boxed[:, 0] - ox).astype(int), np.floor(boxed[:, 1] - oy).astype(int)
    keep = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    grid = np.zeros((ny + 1, nx + 1))
    np.add.at(grid, (iy[keep] + 1, ix[keep] + 1), 1.0)
    integral = grid.cumsum(0).cumsum(1)

    def count(x0, y0, x1, y1):
        cx0 = np.clip(np.floor(x0 - ox).astype(int), 0, nx)
        cx1 = np.clip(np.floor(x1 - ox).astype(int) + 1, 0, nx)
        cy0 = np.clip(np.floor(y0 - oy).astype(int), 0, ny)
        cy1 = np.clip(np.floor(y1 - oy).astype(int) + 1, 0, ny)
        return integral[cy1, cx1] - integral[cy0, cx1] - integral[cy1, cx0] + integral[cy0, cx0]

    gx0, gy0 = cand[:, 0] - pad, cand[:, 1] - pad
    gx1, gy1 = cand[:, 0] + w + pad, cand[:, 1] + h + pad
    cost = count(gx0, gy0, gx1, gy1)
    for b in taken:
        cost += 1000.0 * ~((gx1 < b.x0) | (gx0 > b.x1) | (gy1 < b.y0) | (gy0 > b.y1))
    best, free = None, False
    for k in order:  # nearest first: the first free spot, else the least covered one
        if cost[k] > 0 and best is not None:
            continue
        x0, y0 = cand[k]
        start = None
        if target is not None:
            tx, ty = target
            start = (float(np.clip(tx, x0, x0 + w)), float(np.clip(ty, y0, y0 + h)))
        clear = target is None or _segment_clear(start, target, avoid, pad, 3 * pad)
        if cost[k] == 0 and clear:
            best, free = (x0, y0, start), True
            break
        if best is None:
            best = (x0, y0, start)
    if not free:  # no free spot: the least covered one (an arrow crossing counts as 100 points)
        k = int(np.argmin(cost[order])) if target is None else None
        if k is not None:
            x0, y0 = cand[order[k]]
            best = (x0, y0, None)
        else:
            penalty = np.array([cost[j] + (0 if _segment_clear(
                (float(np.clip(target[0], cand[j, 0], cand[j, 0] + w)), float(np.clip(target[1], cand[j, 1], cand[j, 1] + h))),
                target, avoid, pad, 3 * pad) else 100) for j in order[:400]])
            j = order[int(np.argmin(penalty))]
            x0, y0 = cand[j]
            best = (x0, y0, (float(np.clip(target[0], x0, x0 + w)), float(np.clip(target[1], y0, y0 + h))))
    x0, y0, start = best
    text.set_position(tuple(ax.transAxes.inverted().transform((x0, y0))))
    return Bbox.from_extents(x0, y0, x0 + w, y0 + h), start, free
