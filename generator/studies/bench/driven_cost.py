"""A driven hub's cost against the prescribed motion's, and the inverse-forward round trip (issue 28's bars: a
driven spin-up costs at most 1.5x the prescribed one at the same counts; the round trip agrees to 1e-6 m at rtol
1e-8; a linear model of a (10,10,10,10) scene takes under 50 ms once the kernel is built).

The prescribed run is the paper's cantilever spin-up (Eq. 42) with a hub of inertia J_h moved as it prescribes
(``[hub]`` alone); ``--loads`` gives the torque that motion takes. The driven run drives the same hub with that
torque as a table (``[drive] profile = "table"``): the same motion, found by the hub row instead of imposed (the
cost study's table every 0.1 s, :data:`COST_TABLE_STEP`; the round trip's every 2 ms). Both
run interleaved through ``pipeline.simulate`` with their kernels loaded first (the general kernels of the counts:
a table drive is not folded into a kernel), and the study reports median CPU times, their ratio, the steps, and
how far the driven run's hub angle and tip are from the prescribed ones.
``python -m generator.studies.bench.driven_cost`` prints the table.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from functools import partial

from .interleaved import median_runs

#: the hub's inertia (kg m^2): the beam's own about the axis is rho A L^3 / 3 = 400 kg m^2
HUB_INERTIA = 50.0
COUNTS = ((5, 5, 5, 5), (10, 10, 10, 10))


def scenes(rtol: float = 1e-8, dt_table: float = 0.002, counts=(5, 5, 5, 5)):
    """(prescribed, driven, the prescribed run with loads): the driven scene's torque table from the prescribed
    run's ``torque`` column, sampled every ``dt_table`` s."""
    from ...model.drive import Drive
    from ...model.scene import builtin, counts_from, with_counts
    from ...pipeline import simulate

    base = with_counts(builtin("cantilever"), counts_from(counts))
    prescribed = dataclasses.replace(base, drive=Drive(hub_inertia=HUB_INERTIA, controller="prescribed"))
    run = simulate(prescribed, loads=True, rtol=rtol, atol=rtol * 1e-2, dt_out=dt_table)
    table = tuple((float(t), float(tau)) for t, tau in zip(run.t, run["torque"], strict=True))
    driven = dataclasses.replace(base, drive=Drive(hub_inertia=HUB_INERTIA, controller="torque", torque="table",
                                                   table=table, file="(the prescribed run's torque)"))
    return prescribed, driven, run


def round_trip(rtol: float = 1e-8, dt_table: float = 0.002, counts=(5, 5, 5, 5)) -> dict:
    """How far the driven run is from the prescribed one: {tip_m (|u2|), u1_m, theta_rad, omega_rad_s} maxima."""
    import numpy as np

    from ...pipeline import simulate

    prescribed, driven, run = scenes(rtol, dt_table, counts)
    back = simulate(driven, rtol=rtol, atol=rtol * 1e-2, dt_out=dt_table)
    ev = prescribed.motion._evaluator
    theta = np.array([ev.channel(0, float(t))[0] for t in back.t])
    omega = np.array([prescribed.motion.inputs(float(t))[0] for t in back.t])
    return {"tip_m": float(np.max(np.abs(back.u2 - run.u2))), "u1_m": float(np.max(np.abs(back.u1 - run.u1))),
            "theta_rad": float(np.max(np.abs(back["theta"] - theta))),
            "omega_rad_s": float(np.max(np.abs(back["omega"] - omega))), "ok": bool(back.ok)}


#: the torque table's step in the cost study: 0.1 s follows the spin-up's torque (the driven tip within 2e-5 m of the
#: prescribed one) and is smooth on the integrator's scale; the round trip's 2 ms table starts a new cubic piece
#: every 2 ms, whose third derivative jumps, which costs the driven run 3-4 % more steps and the loop a 15 000-piece
#: program to check (its ratio is reported beside)
COST_TABLE_STEP = 0.1


def study(repeats: int = 7, rtol: float = 1e-6, dt_table: float = COST_TABLE_STEP) -> list[dict]:
    """Rows {counts, prescribed_cpu_s, driven_cpu_s, ratio, steps, tip_m}: median CPU seconds of whole 30 s runs, and
    how far the driven run's tip is from the prescribed one."""
    import numpy as np

    from ...pipeline import kernel_for_run, simulate

    rows = []
    for counts in COUNTS:
        prescribed, driven, _ = scenes(counts=counts, dt_table=dt_table)
        kernels = {"prescribed": kernel_for_run(prescribed, specialize=False),
                   "driven": kernel_for_run(driven, specialize=False)}
        med, last = median_runs({k: partial(simulate, scene, kernel=kernels[k], rtol=rtol, atol=rtol * 1e-3)
                                 for k, scene in (("prescribed", prescribed), ("driven", driven))}, repeats)
        rows.append({"counts": ",".join(map(str, counts)), "prescribed_cpu_s": med["prescribed"],
                     "driven_cpu_s": med["driven"], "ratio": med["driven"] / med["prescribed"],
                     "prescribed_steps": int(last["prescribed"].stats["n_accepted"]),
                     "driven_steps": int(last["driven"].stats["n_accepted"]), "repeats": repeats,
                     "tip_m": float(np.max(np.abs(last["driven"].u2 - last["prescribed"].u2))), "dt_table": dt_table})
    return rows


def linearize_time(counts=(10, 10, 10, 10), repeats: int = 7) -> float:
    """Median wall seconds of ``linearize`` of the driven cantilever once its kernels are built and its
    parameters bound (the second call on)."""
    import statistics

    from ...pipeline import linearize

    _, driven, _ = scenes(counts=counts)
    linearize(driven)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        linearize(driven)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def table(rows: list[dict]) -> str:
    from ...formatting import fmt
    from ..common import markdown_table

    return "\n".join(markdown_table(
        ["counts", "torque table step (s)", "prescribed (ms CPU)", "driven (ms CPU)", "driven / prescribed",
         "steps prescribed, driven", "tip apart (m)"],
        [(r["counts"], f"{r['dt_table']:g}", fmt(1e3 * r["prescribed_cpu_s"]), fmt(1e3 * r["driven_cpu_s"]),
          f"{r['ratio']:.2f}", f"{r['prescribed_steps']}, {r['driven_steps']}", f"{r['tip_m']:.1e}") for r in rows]))


if __name__ == "__main__":
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    print(table(study(repeats) + study(repeats, dt_table=0.002)))
    trip = round_trip()
    print(f"round trip at rtol 1e-8 (torque table every 2 ms): tip {trip['tip_m']:.2e} m, u1 {trip['u1_m']:.2e} m, "
          f"theta {trip['theta_rad']:.2e} rad, omega {trip['omega_rad_s']:.2e} rad/s")
    print(f"linearize of the driven cantilever at 10,10,10,10: {1e3 * linearize_time():.1f} ms (median)")
