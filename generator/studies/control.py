"""The worked control example of docs/control.md: a PD controller for a driven flexible arm, designed on its linear
model (``linearize``) and run on the nonlinear model as a ``[drive] controller``, beside the same spin-up done
open-loop (the hub moved as the profile prescribes).

The arm is the paper's cantilever on a hub of J_h = 50 kg m^2 (an eighth of the beam's own inertia about the axis,
rho A L^3 / 3 = 400 kg m^2, so the hub feels the beam). The reference is Eq. 42's spin-up to 1 rad/s over 4 s.
The design: the linear model about the steady spin at 1 rad/s, with the hub torque as input; the PD law
tau = kp (theta_ref - theta) + kd (omega_ref - omega) closes the loop through theta and omega (collocated), and
the gains are chosen on a grid to maximise the smallest damping ratio of the low closed-loop modes (the tracking
pair and the first bending mode). ``python -m generator.studies.control OUT`` writes the figure and
prints the table.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

HUB_INERTIA = 50.0
OMEGA_S, T_S = 1.0, 4.0
T_END = 20.0


def scenes(kp: float = 1.0, kd: float = 1.0):
    """(open-loop, closed-loop): the hub moved as the spin-up prescribes, and driven by the PD controller."""
    from ..model.drive import Drive
    from ..model.scene import builtin

    base = builtin("cantilever").replace({"motion.Omega_s": OMEGA_S, "motion.T_s": T_S, "run.t_end": T_END})
    open_loop = dataclasses.replace(base, drive=Drive(hub_inertia=HUB_INERTIA, controller="prescribed"))
    closed = dataclasses.replace(base, drive=Drive(hub_inertia=HUB_INERTIA, controller="pd", kp=kp, kd=kd))
    return open_loop, closed


def damping(A):
    """(damping ratio, frequency) of each oscillatory eigenvalue pair of A, by frequency; and the real poles."""
    import numpy as np

    ev = np.linalg.eigvals(A)
    osc = sorted((abs(e.imag), -e.real / abs(e)) for e in ev if e.imag > 1e-9)
    real = sorted(e.real for e in ev if abs(e.imag) <= 1e-9)
    return [(z, w) for w, z in osc], real


def design(counts=(5, 5, 5, 5)) -> dict:
    """The PD gains that maximise the smallest damping ratio of the closed loop's low modes (the tracking pair and
    the first bending mode: the oscillatory poles below three times the open loop's first bending frequency) on
    the linear model (torque in, the hub closed by kp on theta and kd on omega), and those modes (damping ratio,
    rad/s)."""
    import numpy as np

    from ..pipeline import linearize

    from ..model.drive import Drive

    open_loop, _ = scenes()
    plant = dataclasses.replace(open_loop, drive=Drive(hub_inertia=HUB_INERTIA, controller="torque"))
    model = linearize(plant, about="steady", omega=OMEGA_S, inputs="torque", outputs="theta,omega", counts=counts)
    b = model.B[:, 0]
    C = model.C
    open_osc, _ = damping(model.A)
    first = open_osc[0][1]  # the first bending mode of the arm on its free hub
    best = None
    for kd in np.geomspace(10.0, 1e4, 61):
        for kp in np.geomspace(1.0, 1e4, 61):
            osc, real = damping(model.A - np.outer(b, kp * C[0] + kd * C[1]))
            if max(real, default=-1.0) > 1e-9:
                continue
            low = [(z, w) for z, w in osc if w < 3.0 * first]  # the tracking pair and the first bending mode
            if not low:
                continue
            zeta = min(z for z, _ in low)
            if best is None or zeta > best["zeta"]:
                best = {"kp": float(kp), "kd": float(kd), "zeta": float(zeta), "modes": [list(m) for m in low]}
    best["open_frequency"] = float(first)
    return best


def residual(result, after: float) -> float:
    """The largest |u2| after ``after`` seconds: the vibration the spin-up leaves."""
    import numpy as np

    return float(np.max(np.abs(result.u2[result.t >= after])))


def study(counts=(5, 5, 5, 5)) -> dict:
    from ..pipeline import simulate

    gains = design(counts)
    open_loop, closed = scenes(gains["kp"], gains["kd"])
    runs = {"open-loop": simulate(open_loop, counts=counts, loads=True, rtol=1e-8, atol=1e-10),
            "PD": simulate(closed, counts=counts, loads=True, rtol=1e-8, atol=1e-10)}
    after = T_S + 4.0
    return {"gains": gains, "runs": runs, "after": after,
            "residual": {k: residual(r, after) for k, r in runs.items()}}


def figure(result: dict, out: Path, formats=("png",)) -> list[Path]:
    from .figures import pyplot, save

    fig, (ax, bx) = pyplot().subplots(2, 1, figsize=(7.0, 5.4), sharex=True)
    for name, style in (("open-loop", "-"), ("PD", "-")):
        r = result["runs"][name]
        ax.plot(r.t, r.u2, style, lw=1.0, label=f"{name}: residual |u2| {result['residual'][name]:.3g} m")
        bx.plot(r.t, r["torque"], style, lw=1.0, label=name)
    ax.axvline(result["after"], color="0.6", lw=0.8, ls=":")
    ax.set_ylabel("tip u2 (m)")
    ax.legend(loc="upper right", fontsize=8)
    bx.set_ylabel("hub torque (N m)")
    bx.set_xlabel("t (s)")
    bx.legend(loc="upper right", fontsize=8)
    g = result["gains"]
    fig.suptitle(f"spin-up to {OMEGA_S:g} rad/s over {T_S:g} s, hub {HUB_INERTIA:g} kg m^2: open-loop and PD "
                 f"(kp {g['kp']:.3g}, kd {g['kd']:.3g})", fontsize=9)
    return save(fig, out / "control-residual", formats=formats)


def table(result: dict) -> str:
    from .common import markdown_table

    g = result["gains"]
    rows = [(name, f"{result['residual'][name]:.4g}", f"{max(abs(result['runs'][name]['torque'])):.4g}")
            for name in ("open-loop", "PD")]
    modes = ", ".join(f"{w:.4g} rad/s (damping ratio {z:.3f})" for z, w in g["modes"])
    head = (f"PD gains kp = {g['kp']:.4g} N m/rad, kd = {g['kd']:.4g} N m s/rad; the closed loop's low modes on the "
            f"linear model: {modes} (the open loop's first bending mode: {g['open_frequency']:.4g} rad/s, undamped)")
    return head + "\n\n" + "\n".join(markdown_table(
        ["run", f"residual max |u2| after {result['after']:g} s (m)", "peak |torque| (N m)"], rows))


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures")
    out.mkdir(parents=True, exist_ok=True)
    res = study()
    for p in figure(res, out):
        print(f"wrote {p}")
    print(table(res))
