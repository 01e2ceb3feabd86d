"""A driven kernel's vector stage function (generator/runtime/c/beamgen_driven.h, BG(rhs_stages)): over an unrolled
base, the AVX2 build evaluates the Radau stages (and Rodas5P's vector calls) in one call, the base's stage function
and the hub terms on four-lane vectors. Each lane does the scalar rhs's operations, so a run gives bitwise the
rows and step statistics of the same kernel built with -DBEAMGEN_NO_STAGES (three scalar calls)."""
from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from generator import api, pipeline
from generator.contract import array_sizes
from generator.model.drive import Drive
from generator.model.motion import Base
from generator.model.scene import builtin
from generator.runtime import build, simulate
from generator.runtime.integrators import LOOPS
from generator.runtime.params import parameter_values

COUNTS = (5, 5, 5, 5)
#: the PD drive's gains and its limit (N m): small enough that the spin-up's start saturates it
KP, KD, LIMIT = 4000.0, 800.0, 150.0


@pytest.fixture(scope="module")
def driven():
    """(meta, sources) of the driven kernel over the general unrolled (5,5,5,5) kernel of generated/, and its
    library built with and without the stage function."""
    base_meta, base_sources, _ = api.kernel_sources("mixed", COUNTS, specialize=False)
    meta, sources, _ = pipeline.driven_sources(base_meta, base_sources)
    libs = {flags: build.load_library(build.build_library(sources["c"], meta["kernel"],
                                                          list(build.DEFAULT_CFLAGS) + list(flags)))
            for flags in ((), ("-DBEAMGEN_NO_STAGES",))}
    return meta, sources, base_sources, libs


def _scenes():
    cantilever = builtin("cantilever")
    shaken = dataclasses.replace(cantilever.motion, base=Base(acceleration=(0.0, -9.81), profile="harmonic",
                                                              amplitude=(0.01, 0.02), frequency=2.0))
    return {
        "torque": dataclasses.replace(cantilever, drive=Drive(hub_inertia=50.0, torque="spin-up", value=300.0,
                                                              T_s=15.0)),
        # the PD controller against its limit on a shaken, gravity-loaded base: the per-lane branches
        "pd-limit-base": dataclasses.replace(cantilever, motion=shaken, drive=Drive(
            hub_inertia=50.0, damping=1.0, controller="pd", kp=KP, kd=KD, max_torque=LIMIT)),
    }


def test_the_stage_function_takes_the_bases_workspace(driven):
    meta, sources, base_sources, _ = driven
    assert "bgd_hub_rhs_stages(" in sources["c"]
    work = re.findall(r"^#define BEAMGEN_RHS_STAGES_WORK (\d+)", sources["c"], re.MULTILINE)
    base_work = re.findall(r"^#define BEAMGEN_RHS_STAGES_WORK (\d+)", base_sources["c"], re.MULTILINE)
    assert len(base_work) == 1 and work == base_work * 2  # the base's definition, and the driven kernel's the same


@pytest.mark.parametrize("integrator", ["native", "rodas"])
@pytest.mark.parametrize("name", ["torque", "pd-limit-base"])
def test_vector_stages_give_bitwise_the_scalar_runs(driven, name, integrator):
    """10 s at rtol 1e-6 with the stage function and with three scalar calls: the same rows and statistics."""
    meta, _, _, libs = driven
    scene = _scenes()[name]
    par, program = parameter_values(meta, scene), scene.program()
    t = simulate.output_times(10.0, 0.01)
    runs = []
    for lib in libs.values():
        code, rows, st = LOOPS[integrator](lib, "bg_" + meta["kernel"], array_sizes(meta)).integrate(
            np.zeros(meta["states"]), t, 1e-6, 1e-9, program, par)
        assert code == 0
        runs.append((rows, {k: st[k] for k in ("n_accepted", "nfev", "njev", "nlu")}))
    (rows_a, st_a), (rows_b, st_b) = runs
    assert np.array_equal(rows_a, rows_b) and st_a == st_b
    n = meta["n"] - 1
    assert np.max(np.abs(rows_a[:, n])) > 1e-3  # the hub has turned: the hub row is in play
    if name == "pd-limit-base":  # the controller's unlimited torque passes the limit: both branches ran
        ev = scene.motion._evaluator
        ref = np.array([[ev.channel(0, float(tk))[0], scene.motion.inputs(float(tk))[0]] for tk in t])
        tau = KP * (ref[:, 0] - rows_a[:, n]) + KD * (ref[:, 1] - rows_a[:, 2 * n + 1])
        assert np.max(np.abs(tau)) > LIMIT and np.min(np.abs(tau)) < LIMIT
