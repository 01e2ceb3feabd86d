"""The figures the studies write (generator/studies/figures.py, demo.py): the file formats, the demo's --format
option, and the demo figure's labels (inside the axes, times to 0.01 s, arrows clear of the other curves).

The demo figure is drawn from synthetic runs (no integration): three bounded curves, one of them oscillating fast
after the spin-up, and a CL curve that grows exponentially and whose run stops at 9.17 s.
"""
from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest

from generator.cli import main as cli_main
from generator.cli.demo import figure_formats
from generator.errors import InputError
from generator.model.scene import builtin
from generator.studies import demo
from generator.studies.figures import pyplot, save

HEADERS = {"png": (b"\x89PNG\r\n\x1a\n",), "pdf": (b"%PDF",), "svg": (b"<svg", b"<?xml")}


def _small_figure():
    fig, ax = pyplot().subplots(figsize=(2, 1.5))
    ax.plot([0, 1, 2], [0, 1, 0])
    ax.set_xlabel("t (s)")
    return fig


def test_save_writes_each_requested_format_with_its_header(tmp_path):
    written = save(_small_figure(), tmp_path / "fig.png", formats=("png", "pdf", "svg"))
    assert written == [tmp_path / "fig.png", tmp_path / "fig.pdf", tmp_path / "fig.svg"]
    for path in written:
        head = path.read_bytes()[:64]
        assert head.startswith(HEADERS[path.suffix[1:]]), (path, head)
    # the default is PNG alone, under the name given
    assert save(_small_figure(), tmp_path / "only.png") == [tmp_path / "only.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.pdf", "fig.png", "fig.svg", "only.png"]
    # the vector files carry no creation date: saving twice gives the same bytes
    a = save(_small_figure(), tmp_path / "a.pdf", formats=("pdf", "svg"))
    b = save(_small_figure(), tmp_path / "b.pdf", formats=("pdf", "svg"))
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    with pytest.raises(InputError, match="formats"):
        save(_small_figure(), tmp_path / "bad.png", formats=("jpeg",))


def test_format_option_takes_repeats_and_lists_and_rejects_a_bad_value(tmp_path, capsys):
    assert figure_formats(None) == ("png",)
    assert figure_formats(["pdf,svg", "png", "PDF"]) == ("pdf", "svg", "png")
    out = tmp_path / "out"
    assert cli_main(["demo", "--out", str(out), "--format", "png,jpeg"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "--format" in err and "'jpeg'" in err
    assert not out.exists()  # rejected before anything ran or was written


# ------------------------------------------------------------------------------------------------ demo figure
def _run(method, t, u2, ok=True, t_failed=None):
    table = np.column_stack([t, np.zeros_like(t), u2])
    result = SimpleNamespace(t=t, table=table, ok=ok, t_failed=t_failed, wall_s=0.1, backend="c",
                             integrator="native", message="")
    return demo.MethodRun(method, result, 0.0, 0.1)


@pytest.fixture(scope="module")
def figure():
    scene = builtin("cantilever")
    t = np.round(np.arange(0.0, 30.0 + 1e-9, 0.01), 2)
    bump = -0.58 * np.sin(np.pi * np.clip(t, 0, 14.5) / 14.5) ** 2
    after = np.where(t > 14.5, 0.006 * np.sin(9.0 * (t - 14.5)), 0.0)
    t_cl = t[t <= 9.165]
    runs = {"mixed": _run("mixed", t, bump + after),
            "nnc": _run("nnc", t, 0.52 * bump + 1.5 * after),
            "hdv": _run("hdv", t, 1.003 * bump + after + 0.002 * np.sin(40.0 * t) * (t > 14.5)),
            "cl": _run("cl", t_cl, -0.02 * np.expm1(0.65 * t_cl) - 0.3 * np.sin(np.pi * t_cl / 29) ** 2, ok=False,
                       t_failed=9.17)}
    fig = demo.scene_figure(scene, runs)
    fig.canvas.draw()
    yield fig, runs
    pyplot().close(fig)


def _texts(ax):
    return [t for t in ax.texts if t.get_text().strip()]


def test_demo_labels_print_times_to_two_decimals_and_lie_inside_the_axes(figure):
    fig, _ = figure
    ax = fig.axes[0]
    texts = _texts(ax)
    words = [t.get_text() for t in texts]
    assert any("CL leaves the axes" in w for w in words), words
    assert any("end of spin-up" in w for w in words), words
    times = [m for w in words for m in re.findall(r"t = (\S+) s", w)]
    assert len(times) >= 4, words  # leaves, |u2| at, run stopped at, end of spin-up
    assert all(re.fullmatch(r"\d+\.\d\d", x) for x in times), times
    assert any(x == "9.17" for x in times)  # the stop time, not "9 s"
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    for text in texts:
        box = text.get_window_extent(renderer)
        clearance = min(box.x0 - frame.x0, frame.x1 - box.x1, box.y0 - frame.y0, frame.y1 - box.y1)
        assert clearance >= 4.0, (text.get_text(), clearance)


def _crosses(p, q, a, b) -> np.ndarray:
    """Whether segment p-q crosses each segment a[i]-b[i] (display px; proper crossings)."""
    def orient(u, v, w):
        return np.sign((v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0]))
    return (orient(p, q, a) * orient(p, q, b) < 0) & (orient(a, b, p) * orient(a, b, q) < 0)


def test_demo_arrow_to_where_cl_leaves_crosses_no_curve(figure):
    fig, runs = figure
    ax = fig.axes[0]
    arrows = [t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]
    assert len(arrows) == 1
    arrow = arrows[0]
    tip = ax.transData.transform(arrow.xy)
    tail = ax.transData.transform(arrow.xyann)
    assert abs(arrow.xy[1] - ax.get_ylim()[0]) < 1e-12  # it points at the bottom edge, where CL leaves
    crossed = []
    for line in ax.lines:
        x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        if len(x) < 3:
            continue  # markers, reference lines
        d = line.get_transform().transform(np.column_stack([x, y]))
        a, b = d[:-1], d[1:]
        ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
        if np.any(_crosses(tail, tip, a[ok], b[ok])):
            crossed.append(line.get_label())
    assert crossed == [], crossed


def test_demo_curves_stay_apart_in_greyscale_and_none_is_dotted(figure):
    fig, _ = figure
    lines = {line.get_label(): line for line in fig.axes[0].lines if line.get_label() in demo.LABELS.values()}
    assert len(lines) == 4
    looks = set()
    for label, line in lines.items():
        offset, dashes = line._unscaled_dash_pattern  # in line widths
        if dashes:  # no dotted line (":" is 1, 1.65): its longest dash at least three line widths
            assert max(dashes[::2]) >= 3.0, (label, dashes)
        looks.add((tuple(dashes or ()), line.get_marker(), round(line.get_linewidth(), 1)))
    assert len(looks) == 4, looks  # dash pattern, marker and width differ: no colour needed
    ax, axlog = fig.axes[0], fig.axes[1]
    assert "(m)" in ax.get_ylabel() and "rotating frame A" in ax.get_ylabel()
    assert "(m)" in axlog.get_ylabel() and "frame A" in axlog.get_ylabel()
    assert axlog.get_xlabel() == "t (s)"
    assert "modes 5,5,5,5" in ax.get_title() and "spin-up to 6 rad/s in 15 s" in ax.get_title()


# ------------------------------------------------------------------------------------------------ every command
FIGURE_COMMANDS = (["demo"], ["bench"], ["frequencies", "cantilever"], ["validate", "cantilever"],
                   ["sweep", "s.toml"])


@pytest.mark.parametrize("command", FIGURE_COMMANDS, ids=lambda c: c[0])
def test_every_figure_writing_command_takes_the_shared_format_option(command):
    from generator.cli import build_parser
    from generator.cli.options import figure_formats as shared

    args = build_parser().parse_args(command + ["--format", "pdf,svg", "--format", "png"])
    assert shared(args.formats) == ("pdf", "svg", "png")
    assert shared(build_parser().parse_args(command).formats) == ("png",)
    assert figure_formats is shared  # the demo's name is the shared definition, not a copy


def test_bench_replots_committed_json_in_each_format(tmp_path):
    """bench --from-json on the committed quick study writes the work-precision figure once per format."""
    from generator.paths import REPO_DOCS

    out = tmp_path / "out"
    out.mkdir()
    assert cli_main(["bench", "--from-json", str(REPO_DOCS / "bench-quick.json"), "--out", str(out),
                     "--format", "png,pdf,svg"]) == 0
    for fmt in ("png", "pdf", "svg"):
        path = out / f"work_precision_cantilever_5_5_5_5.{fmt}"
        assert path.read_bytes()[:64].lstrip().startswith(HEADERS[fmt]), path
    svg = (out / "work_precision_cantilever_5_5_5_5.svg").read_text()
    assert "<svg" in svg[:2000] and "frame A" in svg  # the axis label names the frame


# ------------------------------------------------------------------------------------------------ validation figure
def _keep(kept: dict):
    """A stand-in for figures.save that keeps the figure (laid out, not closed) in ``kept`` and writes nothing."""
    def save(fig, path, dpi=120, formats=("png",)):
        fig.tight_layout()
        kept["fig"] = fig
        return []

    return save


def _validation(tmp_path):
    """A synthetic Validation of the simply-supported scene: the reference, a method on it, one that leaves the
    axes and comes back (HDV), and one that leaves for good and stops (CL)."""
    from generator.studies import validation

    scene = builtin("simply-supported")
    t = np.round(np.arange(0.0, 30.0 + 1e-9, 0.01), 2)
    u2 = -0.12 * np.sin(np.pi * np.clip(t, 0, 15) / 30) - 0.01 * np.sin(8 * t) * (t > 2)
    ref = SimpleNamespace(t=t, u1=np.zeros_like(t), u2=u2, peak_u2=float(np.max(np.abs(u2))))
    hdv = u2 - 0.9 * np.exp(-((t - 6.0) / 2.5) ** 2)
    t_cl = t[t <= 7.99]

    def run(m, tt, y, completed=True):
        dev = SimpleNamespace(counts=(5, 5, 6, 5), completed=completed, message="")
        return SimpleNamespace(result=SimpleNamespace(t=tt, u2=y), deviation=dev, cpu_s=0.1)

    runs = {"mixed": run("mixed", t, u2 * 1.001), "hdv": run("hdv", t, hdv),
            "cl": run("cl", t_cl, u2[: len(t_cl)] - 0.02 * np.expm1(0.9 * t_cl), completed=False)}
    return validation.Validation(scene, ref, "committed", runs)


def test_validation_figure_names_the_frame_labels_exits_to_0_01_s_inside_the_axes(tmp_path, monkeypatch):
    from generator.studies import validation

    v = _validation(tmp_path)
    kept = {}
    monkeypatch.setattr(validation, "save", _keep(kept))
    validation.figure(v, tmp_path / "v.png")
    fig = kept["fig"]
    fig.canvas.draw()
    ax, axe = fig.axes[0], fig.axes[1]
    assert "(m)" in ax.get_ylabel() and "rotating frame A" in ax.get_ylabel()
    assert "frame A" in axe.get_ylabel() and axe.get_xlabel() == "t (s)"
    assert "modes 5,5,6,5" in ax.get_title()
    texts = _texts(ax)
    assert len(texts) == 1
    words = texts[0].get_text()
    assert "CL leaves the axes at t = " in words and "HDV off the axes from t = " in words, words
    times = re.findall(r"t = (\S+) s", words)
    assert len(times) == 3 and all(re.fullmatch(r"\d+\.\d\d", x) for x in times), times
    renderer = fig.canvas.get_renderer()
    frame, box = ax.get_window_extent(renderer), texts[0].get_window_extent(renderer)
    assert min(box.x0 - frame.x0, frame.x1 - box.x1, box.y0 - frame.y0, frame.y1 - box.y1) >= 4.0
    # no method is a dotted line, and the methods differ in dashes, marker or width (not only in colour)
    looks = set()
    for line in ax.lines:
        if line.get_label() in validation.LABELS.values():
            _, dashes = line._unscaled_dash_pattern
            assert not dashes or max(dashes[::2]) >= 3.0, (line.get_label(), dashes)
            looks.add((tuple(dashes or ()), line.get_marker(), round(line.get_linewidth(), 1)))
    assert len(looks) == 3, looks
    pyplot().close(fig)


def test_validation_figure_writes_each_format(tmp_path):
    from generator.studies import validation

    written = validation.figure(_validation(tmp_path), tmp_path / "v.png", formats=("png", "pdf", "svg"))
    assert [p.suffix for p in written] == [".png", ".pdf", ".svg"]
    for path in written:
        assert path.read_bytes()[:64].lstrip().startswith(HEADERS[path.suffix[1:]]), path


# ------------------------------------------------------------------------------------------------ sweep figure
def _sweep_rows():
    rows = []
    for om in (2.0, 4.0, 6.0):
        for ts in (5.0, 10.0):
            ok = not (om == 6.0 and ts == 5.0)
            rows.append({"motion.Omega_s": om, "motion.T_s": ts, "peak_abs_u2": 0.1 * om / ts if ok else None,
                         "status": "ok" if ok else "diverged", "method": "exact", "counts": "5,5,5,5"})
    return rows


def test_sweep_figure_labels_axes_in_words_with_units_and_the_frame(tmp_path, monkeypatch):
    from generator.studies.sweep import report

    kept = {}
    monkeypatch.setattr(report, "save", _keep(kept))
    report.figure(_sweep_rows(), ["motion.Omega_s", "motion.T_s"], "grid", tmp_path / "s.png", "sweep of cantilever")
    fig = kept["fig"]
    ax, bar = fig.axes[0], fig.axes[1]
    assert ax.get_xlabel() == "spin-up time T_s (s), motion.T_s"
    assert ax.get_ylabel() == "final spin rate Ω_s (rad/s), motion.Omega_s"
    assert "(m)" in bar.get_ylabel() and "rotating frame A" in bar.get_ylabel()
    title = ax.get_title()
    assert "method exact" in title and "modes 5,5,5,5" in title and "6 points, 1 diverged or failed" in title
    # one axis: lines, the same labels
    kept.clear()
    report.figure([r for r in _sweep_rows() if r["motion.T_s"] == 10.0], ["motion.Omega_s"], "grid",
                  tmp_path / "l.png", "sweep")
    ax = kept["fig"].axes[0]
    assert ax.get_xlabel().startswith("final spin rate Ω_s (rad/s)") and "rotating frame A" in ax.get_ylabel()
    pyplot().close("all")


def test_sweep_figure_writes_each_format(tmp_path):
    from generator.studies.sweep import report

    written = report.figure(_sweep_rows(), ["motion.Omega_s", "motion.T_s"], "grid", tmp_path / "s.png", "sweep",
                            formats=("svg", "pdf", "png"))
    assert [p.name for p in written] == ["s.svg", "s.pdf", "s.png"]
    for path in written:
        assert path.read_bytes()[:64].lstrip().startswith(HEADERS[path.suffix[1:]]), path


# ------------------------------------------------------------------------------------------------ convergence figure
def test_convergence_figure_names_the_frame_and_writes_each_format(tmp_path):
    """The mode-convergence figure from synthetic runs (the study itself takes minutes): the frame named, the
    spin-up's end to 0.01 s, every format written."""
    from generator.studies import convergence

    t = np.round(np.arange(0.0, 30.0 + 1e-9, 0.05), 2)
    studies = []
    for name in ("cantilever", "simply-supported"):
        curves = {n: ("%d,%d,%d,%d" % (n, n, n, n), SimpleNamespace(t=t, table=np.column_stack(
            [t, 0 * t, -0.5 * (1 + 0.1 / n) * np.sin(np.pi * np.clip(t, 0, 15) / 15) ** 2]))) for n in (1, 2, 3, 5, 10)}
        rows = [dict(n=n, diff_spin=1e-2 / n ** 2, diff_all=2e-2 / n ** 2) for n in (1, 2, 3, 5, 10)]
        studies.append(dict(scene=builtin(name), curves=curves, rows=rows))
    written = convergence.plot_convergence(studies, tmp_path / "c.png", formats=("png", "svg"))
    assert [p.suffix for p in written] == [".png", ".svg"]
    for path in written:
        assert path.read_bytes()[:64].lstrip().startswith(HEADERS[path.suffix[1:]]), path
    svg = written[1].read_text()
    assert "rotating frame A" in svg and "end of spin-up, t = 15.00 s" in svg
