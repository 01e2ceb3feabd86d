"""``demo --study blade``: the 3-D beam's two gravity scenes against the 3-D reference (docs/validation.md, "The
3-D references"): the paper's beam spun up to 6 rad/s in 15 s with gravity along the spin axis, released straight
at t = 0, without and with 5 degrees of precone. Each method runs at :data:`COUNTS`; the report gives its
lag u2 and flap u3 against the reference's, a table and a figure per scene, and a summary table."""
from __future__ import annotations

from pathlib import Path

from ..files import write_atomic
from .common import markdown_table
from .figures import DEFAULT_FORMATS, check_formats

#: The scenes (docs/validation/scenes/*.toml) and the methods drawn (nnc and cl: ``validate`` runs them)
SCENES = ("blade-gravity", "blade-gravity-precone")
METHODS = ("exact", "mixed", "hdv")
#: 10 modes per field: the counts at which issue 27 sets the exact method's bar (0.3 % of the peaks)
COUNTS = "axial=10,lag=10,flap=10"


def study(out: Path, backend: str = "c", say=print, formats=DEFAULT_FORMATS, methods=METHODS) -> list[Path]:
    """Validate ``methods`` on both gravity scenes; write ``<scene>.md``, its figure and ``blade.md`` (one row
    per scene and method) into ``out``; the figures."""
    from .validation import LABELS, _pct, scene_by_name, short_counts, validate, write_report

    formats = check_formats(formats)
    out = Path(out)
    figures: list[Path] = []
    rows = []
    for name in SCENES:
        scene = scene_by_name(name).replace({"modes.counts": COUNTS})
        v = validate(scene, methods=methods, source="committed", backend=backend, log=say)
        _, files = write_report(v, out, formats)
        figures += [f for f in files if f.suffix != ".md"]
        for m, r in v.runs.items():
            d = r.deviation
            rows.append((name, LABELS.get(m, m), short_counts(d.counts), _pct(d.rel_u2), _pct(d.rel_u3),
                         f"{r.cpu_s:.3f}", "yes" if d.completed else f"no (t = {d.t_last:.2f} s)"))
    text = ("The 3-D beam against the Exudyn 3-D ANCF cable: max |Δu2| over 0..30 s as a share of the reference's "
            "peak |u2|, max |Δu3| of its peak |u3|.\n\n"
            + "\n".join(markdown_table(["scene", "method", "counts", "max \\|Δu2\\|", "max \\|Δu3\\|", "CPU (s)",
                                        "completed"], rows)) + "\n")
    write_atomic(out / "blade.md", text)
    say(text)
    return figures
