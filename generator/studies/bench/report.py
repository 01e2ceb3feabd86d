"""The bench's JSON as Markdown tables and work-precision figures (``bench``, ``bench --kernels``, ``--from-json``)."""
from __future__ import annotations

import math
from pathlib import Path

from ...formatting import fmt
from ..common import markdown_table
from ..figures import DEFAULT_FORMATS, curve_points, place_label, pyplot, save
from .work_precision import ERROR_TARGET


def _either(d: dict, *keys):
    """The first of ``keys`` present in ``d`` (JSON of earlier runs names some figures differently)."""
    return next((d[k] for k in keys if k in d), None)


def tables(result: dict) -> str:
    settings = result["settings"]
    timing = f"median of {settings['repeats']} runs (s)"
    if "min_timed_s" in settings:
        timing += f", or of more for short runs, at least {settings['min_timed_s']:g} s in all (column runs)"
    lines = ["# Work-precision study", "",
             f"Error: max |u2 - u2_ref| (m) over 0-30 s at dt_out = 0.01 s; wall: {timing}; "
             f"atol = {settings['atol_factor']:g} * rtol.", ""]
    machine = result.get("machine", {})
    if machine.get("cpu"):
        lines += [f"Machine: {machine['cpu']}, {machine.get('cores', '?')} cores, {machine.get('simd') or 'no'} "
                  f"vector extension; Python {machine.get('python', '?')}.", ""]
    for case in result["cases"]:
        key = f"{case['scene']}@{','.join(map(str, case['modes']))}"
        ref, s = case["reference"], case["summary"]
        reference = (f"Reference: native Radau at rtol {ref['rtol']:g} ({ref['native_wall_s']:.3g} s); peak u2 "
                     f"{ref['peak_u2']:.4f} m; |rtol 1e-12 - rtol 1e-11|: {fmt(ref['native_vs_native_rtol_1e-11'], '.2e')} m")
        if "rodas_vs_reference" in ref:
            reference += (f"; Rodas5P (another method) at rtol {ref['rodas_rtol']:g}: "
                          f"{fmt(ref['rodas_vs_reference'], '.2e')} m")
        lines += [f"## {case['scene']}, counts {', '.join(map(str, case['modes']))}", "", reference + ".", "",
                  "Setup (one-time, s): " + ", ".join(f"{k} {v:.3g}" for k, v in case["setup"].items()), ""]
        sbs = (s.get("side_by_side") or {}).get("speedup_at_1e-6")
        how = (f"the rows near each side's best re-timed side by side ({len(sbs.get('times', {}))} rows, "
               f"alternately): {sbs['slow']['integrator']} at rtol {sbs['slow']['rtol']:g}, {sbs['slow_wall_s']:.4g} s "
               f"({sbs['slow_runs']} runs), against {sbs['fast']['integrator']} at rtol {sbs['fast']['rtol']:g}, "
               f"{sbs['fast_wall_s']:.4g} s ({sbs['fast_runs']} runs)" if sbs else "from the sweeps")
        compiled = _either(s, "compiled_vs_scipy_c_at_1e-6", "native_vs_scipy_c_at_1e-6")
        compiled_cpu = _either(s, "compiled_vs_scipy_c_at_1e-6_cpu", "native_vs_scipy_c_at_1e-6_cpu")
        text = (f"Speedup at err <= 1e-6 m (best baseline / best project; {how}): "
                f"**{fmt(s['speedup_at_1e-6'], '.0f')}x**; the best compiled time loop vs the project's scipy "
                f"path with the C rhs: **{fmt(compiled, '.1f')}x** (by CPU time: "
                f"{fmt(s['speedup_at_1e-6_cpu'], '.0f')}x and {fmt(compiled_cpu, '.1f')}x).")
        if sbs:
            text += (f" From the sweeps' own timings: {fmt(s.get('speedup_at_1e-6_sweep'), '.0f')}x and "
                     f"{fmt(_either(s, 'compiled_vs_scipy_c_at_1e-6_sweep', 'native_vs_scipy_c_at_1e-6_sweep'), '.1f')}x.")
        ip, ipc = s.get("interpolated_at_1e-6") or {}, s.get("interpolated_at_1e-6_cpu") or {}
        lines += [text, "",
                  f"Interpolated to err = 1e-6 m on each path's curve (log-log between bracketing points): speedup "
                  f"**{fmt(ip.get('speedup'), '.0f')}x** (CPU {fmt(ipc.get('speedup'), '.0f')}x); compiled vs scipy+C "
                  f"**{fmt(_either(ip, 'compiled_vs_scipy_c', 'native_vs_scipy_c'), '.1f')}x** "
                  f"(CPU {fmt(_either(ipc, 'compiled_vs_scipy_c', 'native_vs_scipy_c'), '.1f')}x).", ""]
        for k, v in case["notes"].items():
            lines.append(f"- {k}: {v}")
        rows = [(r["path"], r["integrator"], f"{r['rtol']:.0e}", f"{r['wall_s']:.4g}", f"{r['cpu_s']:.4g}",
                 fmt(r["err_max_u2"], ".2e") if r["ok"] else f"failed: {r['message']}", r["nfev"], r["njev"],
                 r["nlu"], r["runs"])
                for r in result["rows"] if f"{r['scene']}@{','.join(map(str, r['modes']))}" == key]
        lines += ["", *markdown_table(["path", "integrator", "rtol", "wall (s)", "CPU (s)", "err u2 (m)", "nfev",
                                       "njev", "nlu", "runs"], rows), ""]
    return "\n".join(lines)


_PATH_NAMES = {"project:c": "project, C kernel", "project:numpy": "project, numpy kernel",
               "baseline:hand-numpy": "baseline: hand NumPy", "baseline:sympy-lambdify": "baseline: SymPy lambdify"}
_INTEGRATOR_NAMES = {"native": "compiled Radau IIA", "rodas": "compiled Rodas5P", "radau": "scipy Radau",
                     "bdf": "scipy BDF", "lsoda": "scipy LSODA", "rk45": "scipy RK45", "dop853": "scipy DOP853"}
_MARKERS = "osD^vP*X<>hp"


def curve_label(path: str, integrator: str) -> str:
    """A work-precision curve's name in words: "project, C kernel + compiled Rodas5P"."""
    return f"{_PATH_NAMES.get(path, path)} + {_INTEGRATOR_NAMES.get(integrator, integrator)}"


def plot(result: dict, out: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """One log-log figure of error against wall time per case, one curve per path and integrator; the files
    written (one per format of ``formats``)."""
    plt = pyplot()

    paths = []
    for case in result["cases"]:
        key = (case["scene"], case["modes"])
        fig, ax = plt.subplots(figsize=(7.5, 5.6))
        curves: dict[tuple[str, str], list] = {}
        for r in result["rows"]:
            if (r["scene"], r["modes"]) == key and r["err_max_u2"] is not None:
                curves.setdefault((r["path"], r["integrator"]), []).append(r)
        lines = []
        for k, ((path, integrator), rs) in enumerate(curves.items()):
            project = path.startswith("project")
            lines += ax.loglog([r["wall_s"] for r in rs], [max(r["err_max_u2"], 1e-16) for r in rs],
                      linestyle="-" if project else (0, (6, 2.5)), marker=_MARKERS[k % len(_MARKERS)], ms=4.5,
                      mfc="white" if not project else None, lw=1.3, label=curve_label(path, integrator))
        target = ax.axhline(ERROR_TARGET, color="0.45", lw=0.9, ls=(0, (2, 2)), zorder=0)
        ax.set_xlabel("wall time of a 0-30 s run (s), median of repeated runs")
        ax.set_ylabel("max over 0-30 s of |u2 - u2_ref| (m), frame A")
        ax.set_title(f"{case['scene']}, mixed method, modes {','.join(map(str, case['modes']))}: "
                     "error against cost", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8, frameon=False,
                  handlelength=3.0)
        fig.tight_layout()
        # the target's name just above its line, where no curve is
        exponent = math.log10(ERROR_TARGET)
        value = f"$10^{{{exponent:.0f}}}$" if exponent == round(exponent) else f"{ERROR_TARGET:g}"
        label = ax.text(0.5, 0.5, f"target error {value} m", transform=ax.transAxes, ha="left", va="bottom",
                        fontsize=8, color="0.35")
        at = ax.transData.transform((1.0, ERROR_TARGET))
        place_label(ax, label, curve_points(lines), near=(ax.get_window_extent().x1, at[1] + 3.0), anchor=(1.0, 0.0),
                    pad=5.0, crossable=curve_points([target]))
        name = f"work_precision_{case['scene'].replace('-', '_')}_{'_'.join(map(str, case['modes']))}.png"
        paths += save(fig, out / name, dpi=110, formats=formats)
    return paths


def kernel_tables(result: dict) -> str:
    per_call = []
    for c in result["per_call"]:
        ratio = c["hand_rhs_ns"] / c["c_from_c_rhs_ns"] if "hand_rhs_ns" in c else None
        per_call.append((c["n"], c.get("form", "unrolled"), c["states"],
                         *(fmt(c.get(k), ".4g") for k in ("c_from_c_rhs_ns", "c_from_c_jac_ns", "c_from_python_rhs_ns",
                                                           "c_from_python_jac_ns", "numpy_rhs_ns", "numpy_jac_ns",
                                                           "hand_rhs_ns", "hand_fd_jac_ns")), fmt(ratio, ".0f")))
    generation = [(g["n"], g.get("form", "unrolled"), g["states"], f"{g['generate_s']:.3g}", f"{g['compile_s']:.3g}",
                   g["ops"]["rhs"], g["ops"]["jac"], f"{g['c_bytes'] / 1e3:.0f}") for g in result["generation"]]
    scaling = [(r["n"], r.get("form", "unrolled"), r.get("integrator", "native"), r["states"], f"{r['wall_s']:.4g}",
                f"{r['cpu_s']:.4g}", r["n_accepted"], r["n_rejected"], r["nfev"], r["njev"], r["nlu"],
                f"{r['rhs_share']:.0%}", f"{r['jac_share']:.0%}", fmt(r.get("peak_u2"), ".6f"))
               for r in result["scaling"]]
    lines = ["# Kernel costs", "", "## Per call (CPU ns), mixed counts n,n,n,n, cantilever parameters", "",
             *markdown_table(["n", "form", "states", "C from C rhs", "C from C jac", "C from Python rhs",
                              "C from Python jac", "numpy rhs", "numpy jac", "hand rhs", "hand FD jac",
                              "hand / C-from-C (rhs)"], per_call),
             "", "## Generation and compilation (fresh cache)", "",
             *markdown_table(["n", "form", "states", "generate (s)", "compile (s)", "ops rhs", "ops jac",
                              "C source (kB)"], generation),
             "", "## The compiled loops (native: Radau IIA; rodas: Rodas5P), 0-30 s cantilever, rtol 1e-6, atol 1e-9",
             "", *markdown_table(["n", "form", "loop", "states", "wall (s)", "CPU (s)", "steps", "rejected", "nfev",
                                  "njev", "nlu", "rhs share", "jac share", "peak u2 (m)"], scaling)]
    lines += ["", "Fitted exponents p (quantity ~ n^p): " +
              ", ".join(f"{k} {v:.2f}" for k, v in result["exponents"].items()), "", "## Start-up", ""]
    s = result["startup"]
    lines += [f"- `python -m generator simulate cantilever --out /dev/null` (ready kernel): {s['simulate_s']:.3f} s",
              f"- `python -c \"import generator.simulate\"`: {s['import_simulate_s']:.3f} s; "
              f"`import numpy`: {s['import_numpy_s']:.3f} s; bare interpreter: {s['python_bare_s']:.3f} s",
              "- heavy packages loaded by a simulate run: " + ", ".join(s["heavy_loaded"]),
              "- top-level imports (cumulative s): " + ", ".join(f"{k} {v:.3f}" for k, v in s["top_level_imports_s"].items()), ""]
    return "\n".join(lines)
