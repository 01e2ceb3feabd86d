"""A small co-simulation master for the beam's FMU (docs/fmu.md): FMPy steps the FMU, and the master closes a
speed loop around the hub, whose drive is the FMU's input hub.omega_dot.

    python -m generator export-fmu docs/examples/rest.toml --out beam.fmu
    python docs/examples/fmu_master.py beam.fmu fmu_master.png

The hub is to turn at 2 rad/s from t = 0.5 s. A proportional speed controller (gain 2 1/s) asks for
omega_dot = 2 (omega_ref - omega), within the motor's 0.5 rad/s^2; the second run adds the rate of the tip's lag to
the command (gain 0.5 rad/s^2 per m/s; the rate a difference over one step, low-passed with a 0.1 s time constant
so that the loop leaves the higher modes alone), which takes energy out of the first bending mode. Only FMPy, numpy and matplotlib
are needed: the FMU carries the beam.
"""
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def run(path: str, tip_gain: float, t_end: float = 16.0, h: float = 0.01):
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows, u2_old, rate = [], 0.0, 0.0
    for k in range(int(round(t_end / h))):
        t = k * h
        omega, u2 = fmu.getReal([vr["hub.rate"], vr["u2"]])
        omega_ref = 2.0 if t >= 0.5 else 0.0
        rate += 0.1 * ((u2 - u2_old) / h - rate)
        command = 2.0 * (omega_ref - omega) + tip_gain * rate
        command = min(0.5, max(-0.5, command))
        fmu.setReal([vr["hub.omega_dot"]], [command])
        fmu.doStep(t, h)
        rows.append((t + h, *fmu.getReal([vr["hub.rate"], vr["u2"]]), command))
        u2_old = u2
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows)


def main(path: str, figure: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = {"speed loop": run(path, 0.0), "speed loop + tip rate": run(path, 0.5)}
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.5), sharex=True)
    for label, r in runs.items():
        axes[0].plot(r[:, 0], r[:, 3], label=label)
        axes[1].plot(r[:, 0], r[:, 1], label=label)
        axes[2].plot(r[:, 0], r[:, 2] * 1e3, label=label)
    axes[0].set_ylabel("hub.omega_dot\n(rad/s$^2$)")
    axes[1].set_ylabel("hub.rate\n(rad/s)")
    axes[2].set_ylabel("u2, tip (mm)")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(loc="upper right")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("The beam's FMU in a Python co-simulation master (FMPy, 10 ms steps)")
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    for label, r in runs.items():
        late = r[r[:, 0] > 8.0, 2]
        print(f"{label}: peak |u2| {np.max(np.abs(r[:, 2])) * 1e3:.1f} mm, after 8 s {np.max(np.abs(late)) * 1e3:.1f} mm")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
