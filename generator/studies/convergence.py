"""Studies behind docs/convergence.md: ``python -m generator demo --study convergence|strain-basis|all [--docs]``.

* **Mode convergence** (mixed method, both paper scenes): counts n = 1..N_MAX with mu1 = mu2 = nu2 = n and
  nu1 = n (cantilever) or n + 1 (simply-supported: its default psi1 = constant + axial derivatives). Per n:
  the peak u2 and its time, and max_t |u2_n(t) - u2_N(t)| against the finest run, over the spin-up
  (0..T_s) and over the whole run (0..30 s; the simply-supported late time is sensitive, docs/physics.md §8).
* **Strain basis** (docs/physics.md §4, simply-supported): psi1 = axial derivatives of the fixed-fixed rod modes
  alone (nu1 = n) against constant + derivatives (nu1 = n + 1), for n in STRAIN_NS, each compared with NNC at
  the same mu: u2 at t = 5 s and the peak over the spin-up (0..STRAIN_T_END), as ratios to NNC.

Each writes a figure (``convergence_u2.png``, ``strain_basis_u2.png``; ``.pdf``, ``.svg`` with ``--format``) and a
Markdown table into the output directory; ``--docs`` copies the figures into docs/figures/. New kernel counts are generated and compiled on
first use (seconds each, cached in BEAMGEN_CACHE_DIR).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

from ..files import write_atomic
from ..formatting import sig
from .common import markdown_table
from .figures import DEFAULT_FORMATS, pyplot, save

N_MAX = 10
STRAIN_NS: tuple[int, ...] = (3, 5)
PURE_DERIVATIVE = "axial-derivative:fixed-fixed-rod"
WITH_CONSTANT = "constant+axial-derivative:fixed-fixed-rod"
RTOL, ATOL = 1e-8, 1e-10
STRAIN_T_END = 15.0
"""The strain-basis runs stop at the end of the spin-up: without the constant, psi1 cannot hold the membrane
strain, the beam loses its stabilisation and the deflection grows without bound (metres to 1e4 m), which then
only costs integration steps."""


def _run(scene, method: str, counts, backend: str, t_end: float | None = None):
    from ..pipeline import simulate

    return simulate(scene, method=method, counts=counts, backend=backend, rtol=RTOL, atol=ATOL, t_end=t_end)


def convergence_counts(supports: str, n: int):
    """(mu1, mu2, nu1, nu2) for n modes: nu1 = n + 1 for the simply-supported default basis (with the constant)."""
    from ..model.scene import Counts

    return Counts(n, n, n + 1 if supports == "simply-supported" else n, n)


def convergence(scene_name: str, n_max: int = N_MAX, backend: str = "c", say=print) -> dict:
    """Runs of the mixed method for n = 1..n_max; rows with the peak and the differences from n = n_max."""
    import numpy as np

    from ..model.scene import builtin, with_counts
    from .curves import peak

    base = builtin(scene_name)
    curves = {}
    for n in range(1, n_max + 1):
        counts = convergence_counts(base.supports, n)
        say(f"  {scene_name} mixed {counts} ...")
        r = _run(with_counts(base, counts), "mixed", counts.as_tuple(), backend)
        curves[n] = (counts, r)
    t_ref, u_ref = curves[n_max][1].t, curves[n_max][1].table[:, 2]
    spin = t_ref <= base.motion.T_s + 1e-9
    rows = []
    for n, (counts, r) in curves.items():
        u2 = r.table[:, 2]
        p, tp = peak(r.t, u2)
        m = min(len(u2), len(u_ref))
        d = np.abs(u2[:m] - u_ref[:m])
        rows.append(dict(n=n, counts=str(counts), peak=p, t_peak=tp, ok=r.ok,
                         diff_spin=float(np.max(d[spin[:m]])), diff_all=float(np.max(d)), wall_s=r.wall_s))
    return dict(scene=base, curves=curves, rows=rows)


def strain_basis(ns=STRAIN_NS, backend: str = "c", say=print) -> dict:
    """Simply-supported: psi1 with and without the constant, against NNC at the same mu1 = mu2 = n."""
    from ..model.scene import Counts, builtin, with_counts
    from .curves import peak, value_at

    base = builtin("simply-supported")
    runs, rows = {}, []
    for n in ns:
        nnc_counts = Counts(n, n, n, n)
        say(f"  simply-supported nnc {nnc_counts} ...")
        ref = _run(with_counts(base, nnc_counts), "nnc", nnc_counts.as_tuple(), backend, STRAIN_T_END)
        ref_5, (ref_peak, ref_tp) = value_at(ref.t, ref.table[:, 2], 5.0), peak(ref.t, ref.table[:, 2])
        runs[(n, "nnc")] = ref
        rows.append(dict(n=n, case="NNC (reference)", counts=str(nnc_counts), u2_5=ref_5, ratio_5=1.0,
                         peak=ref_peak, t_peak=ref_tp, ratio_peak=1.0, ok=ref.ok, t_failed=ref.t_failed,
                         message=ref.message))
        for basis, nu1, case in ((PURE_DERIVATIVE, n, "mixed, psi1 = derivatives only"),
                                 (WITH_CONSTANT, n + 1, "mixed, psi1 = constant + derivatives")):
            counts = Counts(n, n, nu1, n)
            scene = dataclasses.replace(with_counts(base, counts), strain_basis1=basis)
            say(f"  simply-supported mixed {counts} {basis} ...")
            r = _run(scene, "mixed", counts.as_tuple(), backend, STRAIN_T_END)
            runs[(n, basis)] = r
            u5 = value_at(r.t, r.table[:, 2], 5.0)
            p, tp = peak(r.t, r.table[:, 2])
            rows.append(dict(n=n, case=case, counts=str(counts), u2_5=u5, ratio_5=u5 / ref_5, peak=p, t_peak=tp,
                             ratio_peak=abs(p / ref_peak), ok=r.ok, t_failed=r.t_failed, message=r.message))
    return dict(scene=base, runs=runs, rows=rows, ns=tuple(ns))


# ------------------------------------------------------------------------------------------------ output
def convergence_table(study: dict) -> str:
    base = study["scene"]
    n_max = max(r["n"] for r in study["rows"])
    header = ["n", "counts (mu1,mu2,nu1,nu2)", "peak u2 (m)", "at t (s)",
              f"max\\|u2_n - u2_{n_max}\\| over 0..{base.motion.T_s:g} s (m)", f"over 0..{base.t_end:g} s (m)"]
    rows = [(r["n"], r["counts"], f"{r['peak']:.5f}", f"{r['t_peak']:.2f}", sig(r["diff_spin"], 3),
             sig(r["diff_all"], 3)) for r in study["rows"]]
    lines = [f"**{base.name}** (mixed; output x = {base.output_x:g} m)", "", *markdown_table(header, rows)]
    return "\n".join(lines) + "\n"


def strain_table(study: dict) -> str:
    header = ["n", "case", "counts", "u2(5 s) (m)", "ratio to NNC at 5 s", f"peak u2 over 0..{STRAIN_T_END:g} s (m)",
              "at t (s)", "\\|peak\\| ratio to NNC", "run"]
    rows = [(r["n"], r["case"], r["counts"], sig(r["u2_5"]), sig(r["ratio_5"]), sig(r["peak"]), f"{r['t_peak']:.2f}",
             sig(r["ratio_peak"]), "ok" if r["ok"] else f"stopped at t = {r['t_failed']:.4g} s ({r['message']})")
            for r in study["rows"]]
    return "\n".join(markdown_table(header, rows)) + "\n"


def _spin_up_line(ax, T_s: float) -> None:
    """The end of the spin-up: a dashed grey line, named in the legend."""
    ax.axvline(T_s, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)), zorder=0,
               label=f"end of spin-up, t = {T_s:.2f} s")


def plot_convergence(studies: list[dict], path: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """Top: u2(t) for a few n; bottom: the difference from the finest n against n (log); the files written."""
    plt = pyplot()

    fig, axes = plt.subplots(2, len(studies), figsize=(6.2 * len(studies), 7.6), squeeze=False,
                             gridspec_kw=dict(height_ratios=[1.25, 1]))
    for j, st in enumerate(studies):
        base, curves, rows = st["scene"], st["curves"], st["rows"]
        n_max = max(curves)
        where = "tip" if base.supports == "cantilever" else "midpoint"
        ax = axes[0, j]
        shown = [n for n in (1, 2, 3, 5, n_max) if n in curves]
        cmap = plt.get_cmap("viridis")
        dashes = [(0, (6, 2)), (0, (3, 1.5)), (0, (8, 2, 2, 2)), (0, (1.5, 1.5))]
        for k, n in enumerate(shown):
            r = curves[n][1]
            ref = n == n_max
            ax.plot(r.t, r.table[:, 2], color="k" if ref else cmap(0.85 * k / max(len(shown) - 1, 1)),
                    linewidth=1.3 if ref else 1.1, linestyle="-" if ref else dashes[k % len(dashes)],
                    zorder=3 if ref else 2, label=f"n = {n}, counts {curves[n][0]}")
        _spin_up_line(ax, base.motion.T_s)
        ax.set_title(f"{base.name} ({where}, x = {base.output_x:g} m), mixed method", fontsize=10)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("u2 (m), in the rotating frame A")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        # below the axes: the curves fill them
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False,
                  handlelength=3.0)
        ax = axes[1, j]
        ns = [r["n"] for r in rows if r["n"] != n_max]
        ax.semilogy(ns, [r["diff_spin"] for r in rows if r["n"] != n_max], "o-", ms=7, color="#0072B2",
                    label=f"over 0 <= t <= {base.motion.T_s:g} s (spin-up)", zorder=3)
        ax.semilogy(ns, [r["diff_all"] for r in rows if r["n"] != n_max], "s--", ms=9, mfc="none", mew=1.4,
                    color="#D55E00", label=f"over 0 <= t <= {base.t_end:g} s (whole run)", zorder=2)
        nu1 = "nu1 = n + 1" if base.supports == "simply-supported" else "nu1 = n"
        ax.set_xlabel(f"n (modes: mu1 = mu2 = nu2 = n, {nu1}; reference n = {n_max})")
        ax.set_ylabel(f"max_t |u2_n(t) - u2_{n_max}(t)| (m)")
        ax.set_xticks(ns)
        ax.grid(True, which="both", linewidth=0.4, alpha=0.5)
        ax.legend(fontsize=8, loc="upper right")
    return save(fig, path, dpi=110, formats=formats)


def plot_strain_basis(st: dict, path: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """u2 at the midpoint for each n: NNC, mixed with and without the constant in psi1; the files written.

    The linear panel is clipped to 1.5 times the derivatives-only deflection at t = 5 s (which shows the tenfold
    error there); the log panel below shows the later growth of the derivatives-only runs."""
    plt = pyplot()
    import numpy as np

    from .curves import value_at

    ns = st["ns"]
    fig, axes = plt.subplots(2, len(ns), figsize=(6.2 * len(ns), 6.4), squeeze=False, sharex=True,
                             gridspec_kw=dict(height_ratios=[3, 1.4]))
    styles = {"nnc": dict(color="#0072B2", linestyle=(0, (7, 2.5)), linewidth=1.5, label="NNC", zorder=3),
              WITH_CONSTANT: dict(color="k", linestyle="-", linewidth=2.4, label="mixed, psi1 = constant + derivatives",
                                  zorder=2),
              PURE_DERIVATIVE: dict(color="#D55E00", linestyle=(0, (8, 2, 1.5, 2)), linewidth=1.5,
                                    label="mixed, psi1 = derivatives only", zorder=3)}
    for j, n in enumerate(ns):
        ax, axlog = axes[0, j], axes[1, j]
        pure = st["runs"][(n, PURE_DERIVATIVE)]
        lim = 1.5 * abs(value_at(pure.t, pure.table[:, 2], 5.0))
        for key in (PURE_DERIVATIVE, WITH_CONSTANT, "nnc"):
            r = st["runs"][(n, key)]
            u2 = r.table[:, 2]
            ax.plot(r.t, np.where(np.abs(u2) <= lim, u2, np.nan), **styles[key])
            axlog.semilogy(r.t, np.abs(u2), **{k: v for k, v in styles[key].items() if k != "label"})
        for a in (ax, axlog):
            a.axvline(5.0, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)), zorder=0,
                      label="t = 5.00 s (the table's ratios)" if a is ax else None)
            a.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_ylim(-lim, 0.3 * lim)
        ax.set_title(f"simply-supported, midpoint x = {st['scene'].output_x:g} m: mu1 = mu2 = nu2 = {n}", fontsize=10)
        ax.legend(fontsize=8, loc="lower right")
        ax.set_ylabel("u2 (m), in the rotating frame A")
        axlog.set_ylabel("|u2| (m), frame A, log scale")
        axlog.set_ylim(1e-4, None)
        axlog.set_xlabel("t (s)")
    return save(fig, path, dpi=110, formats=formats)


def study(which: str, out: Path, backend: str = "c", say=print, formats=DEFAULT_FORMATS) -> list[Path]:
    """Run ``which`` ("convergence", "strain-basis" or "all"); write figures (one file per format of ``formats``)
    and tables into ``out``; the figures."""
    from .figures import check_formats

    formats = check_formats(formats)
    figures: list[Path] = []
    out = Path(out)
    if which in ("convergence", "all"):
        studies = [convergence(name, N_MAX, backend, say) for name in ("cantilever", "simply-supported")]
        figures += plot_convergence(studies, out / "convergence_u2.png", formats)
        text = "\n".join(convergence_table(s) for s in studies)
        write_atomic(out / "convergence.md", text)
        say(text)
    if which in ("strain-basis", "all"):
        st = strain_basis(STRAIN_NS, backend, say)
        figures += plot_strain_basis(st, out / "strain_basis_u2.png", formats)
        text = strain_table(st)
        write_atomic(out / "strain_basis.md", text)
        say(text)
    return figures
