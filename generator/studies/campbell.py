"""Reports of the frequency analysis (generator/analysis/frequencies.py): the table of ``frequencies``, the
critical-speed check, and the Campbell diagrams of both paper scenes (docs/frequencies.md)."""
from __future__ import annotations

from pathlib import Path

from .figures import DEFAULT_FORMATS, pyplot, save


def format_table(res: dict) -> str:
    """A readable table: one row per Omega, frequencies in rad/s (kind a/b) and as lambda."""
    lines = [f"# {res['scene']}  method {res['method']}  modes {','.join(map(str, res['counts']))}  "
             f"(lambda = omega_n * {res['scale_sqrt_rhoL4_EI']:.6g} s)"]
    lines.append(f"{'Omega':>8} {'gamma':>9} {'state':>17}  frequencies rad/s (a axial, b bending) | lambda")
    for i, w in enumerate(res["omega"]):
        f = " ".join(f"{x:11.6f}{k[0]}" for x, k in zip(res["frequencies"][i], res["kinds"][i], strict=True))
        lam = " ".join(f"{x:11.5f}" for x in res["lambda"][i])
        extra = "" if not res["unstable"][i] else "  unstable: growth " + ", ".join(f"{g:.5g}" for g in res["unstable"][i]) + " 1/s"
        lines.append(f"{w:8.4f} {res['gamma'][i]:9.4f} {res['state'][i]:>17}  {f} | {lam}{extra}")
    return "\n".join(lines)


def critical_report(dyn, scene) -> str:
    """The critical speed of the straight state, checked by constant-spin runs at 0.95 and 1.05 times it."""
    from ..analysis.frequencies import (constant_spin_run, critical_speed, scale_factor, steady_state,
                                        straight_state, unstable_directions)

    crit = critical_speed(dyn)
    if crit is None:
        return "critical speed: the straight state is stable up to 20 rad/s"
    lines = [f"critical speed (straight state loses stability): Omega_crit = {crit:.8f} rad/s "
             f"(gamma = {crit * scale_factor(scene):.6f})"]
    if dyn.out is None:
        return lines[0]
    for factor in (0.95, 1.05):
        w = factor * crit
        run = constant_spin_run(dyn, w)
        state = steady_state(dyn, w, scene.beam.L)
        sigma = unstable_directions(dyn, straight_state(dyn, w), w)
        u_star = dyn.out(dyn.full_state(state.q), dyn.inputs(w))[1]
        g = "none" if run.growth_rate is None else f"{run.growth_rate:.5f} 1/s"
        s = "none" if not sigma else f"{sigma[0][0]:.5f} 1/s"
        lines.append(f"  Omega = {w:.5f} ({factor:g} x): run from |u2| = {run.u2_initial:.3g} m for {run.t[-1]:g} s: "
                     f"max |u2| = {run.u2_max:.4g} m, fitted growth {g} | straight-state eigenvalue {s}; "
                     f"steady state {state.kind}, u2* = {u_star:.5g} m, max/|u2*| = "
                     + (f"{run.u2_max / abs(u_star):.4f}" if u_star else "-"))
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------- Campbell
CAMPBELL = {
    "cantilever": ("mixed", "hdv", "cl"),
    "simply-supported": ("mixed", "nnc", "hdv"),
}
MARK_EVERY = 10
"""A marker every this many spin rates of the sweep (the demo's markers: the methods apart in greyscale)."""


def _slot(values: list[float], i: int) -> float:
    return values[i] if 0 <= i < len(values) else float("nan")


def campbell(out_dir: Path, omega_max: float = 10.0, points: int = 101, n_bending: int = 3, backend: str = "c",
             formats=DEFAULT_FORMATS) -> list[Path]:
    """Campbell diagrams of both paper scenes: bending frequencies against Omega, the Omega = omega line and the
    speed range where the straight state is unstable (shaded); saved as campbell_<scene>.png (and .pdf, .svg
    with ``formats``); the files written."""
    plt = pyplot()
    import numpy as np

    from ..analysis.frequencies import bending, critical_speed, kernel_dynamics, spectra
    from ..pipeline import kernel_for_run
    from ..model.scene import builtin
    from .demo import LABELS, STYLES
    from .figures import curve_points, place_label

    omegas = np.linspace(0.0, omega_max, points)
    paths = []
    for name, methods in CAMPBELL.items():
        scene = builtin(name)
        fig, ax = plt.subplots(figsize=(7.0, 5.4))
        top, notes, lines, marks = 0.0, [], [], []
        for k, method in enumerate(methods):
            dyn = kernel_dynamics(kernel_for_run(scene, method, backend=backend, specialize=False), scene)
            sps = spectra(dyn, omegas, scene.beam.L)
            style = dict(STYLES[method])
            if "marker" in style:
                style["markevery"] = (3 * k % MARK_EVERY, MARK_EVERY)
            for i in range(n_bending):
                # an unstable straight state has lost its lowest bending pair(s): leave those slots empty
                y = np.array([_slot(bending(sp), i - len(sp.unstable)) for sp in sps])
                lines += ax.plot(omegas, y, label=LABELS[method] if i == 0 else None, **style)
                top = max(top, np.nanmax(y))
            crit = critical_speed(dyn, 0.0, omega_max)
            if crit is not None:
                deflected = any(sp.state.kind == "deflected" for sp in sps)
                marks.append(ax.axvline(crit, color=style["color"], ls=style["linestyle"], lw=0.9, zorder=1))
                notes.append((crit, style["color"], f"{LABELS[method].split(' (')[0]}: straight state unstable "
                              f"for $\\Omega$ > {crit:.3f} rad/s\n"
                              + ("frequencies about the deflected state" if deflected else "no steady state")))
        if notes:  # one light band from the lowest critical speed on; each method's own line marks its start
            ax.axvspan(min(c for c, _, _ in notes), omega_max, color="0.5", alpha=0.10, lw=0, zorder=0)
        lines += ax.plot(omegas, omegas, color="0.4", lw=0.8, label=r"$\omega_n = \Omega$")
        ax.set_xlim(0, omega_max)
        ax.set_ylim(0, 1.08 * top)
        ax.set_xlabel(r"spin rate $\Omega$ (rad/s)")
        ax.set_ylabel(r"natural frequency $\omega_n$ (rad/s), about the steady state")
        ax.set_title(f"{name} (modes {scene.counts}): lowest {n_bending} bending frequencies", fontsize=10)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=len(methods) + 1, fontsize=8.5,
                  frameon=False, handlelength=3.2)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        avoid, taken = curve_points(lines), []
        for crit, colour, text in sorted(notes):
            label = ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="left", va="bottom", color=colour,
                            fontsize=8, bbox=dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.5))
            at = ax.transData.transform((crit, 1.08 * top))
            box, _, _ = place_label(ax, label, avoid, taken, near=(at[0] + 6.0, at[1]), anchor=(0.0, 1.0),
                                    crossable=curve_points(marks))
            taken.append(box)
        paths += save(fig, out_dir / f"campbell_{name.replace('-', '_')}.png", dpi=120, formats=formats)
    return paths
