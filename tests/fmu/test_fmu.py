"""The beam as an FMU (issue 29), checked with a real client, FMPy: its validation, both interfaces against
``simulate``, an input signal against the same profile in a scene file, two instances, reset and free, bad calls."""
from __future__ import annotations

import math
import re
import zipfile
from ctypes import byref

import numpy as np
import pytest

import generator as bg

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2OK, fmi2Error  # noqa: E402
from fmpy.fmi2 import defaultCallbacks  # noqa: E402
from fmpy.model_description import read_model_description  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

SPIN_UP_SCENE = """name = "spin-up-file"
[motion]
profile = "spin-up"
Omega_s = 6.0
T_s = 15.0
"""


@pytest.mark.parametrize("which", ["cantilever_fmu2", "cantilever_fmu3", "general_fmu"])
def test_fmpy_validation_reports_no_problem(which, request):
    assert validate_fmu(str(request.getfixturevalue(which))) == []


def test_the_archive_holds_the_binary_the_sources_and_the_headers_licence(cantilever_fmu2, cantilever_fmu3):
    for path, platform in ((cantilever_fmu2, "linux64"), (cantilever_fmu3, "x86_64-linux")):
        names = set(zipfile.ZipFile(path).namelist())
        stem = path.stem
        assert {"modelDescription.xml", f"binaries/{platform}/{stem}.so", f"sources/{stem}.c",
                "sources/beamfmu_model.h", "sources/beamgen_radau5.h", "sources/LICENSE-FMI-headers.txt"} <= names
    md = read_model_description(str(cantilever_fmu2))
    states = [v for v in md.modelVariables if v.derivative is not None]
    assert len(states) == len(md.derivatives) == 22  # (q, qdot) of 5 + 5 modes, the hub's angle and rate
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["hub.omega_dot"]
    assert [v.name for v in md.modelVariables if v.causality == "output"] == ["u1", "u2", "hub.angle", "hub.rate"]
    params = {v.name: v.variability for v in md.modelVariables if v.causality == "parameter"}
    assert params == {"motion.Omega_s": "fixed", "motion.T_s": "fixed", "solver.atol": "fixed"}


def test_the_general_kernels_fmu_has_the_base_inputs_and_the_fields_parameters(general_fmu):
    md = read_model_description(str(general_fmu))
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["hub.omega_dot", "base.ax", "base.ay"]
    params = {v.name: v.variability for v in md.modelVariables if v.causality == "parameter"}
    assert params == {"motion.Omega_s": "fixed", "motion.T_s": "fixed", "base.gx": "tunable", "base.gy": "tunable",
                      "hub.radius": "fixed", "solver.atol": "fixed"}
    assert len(md.derivatives) == 24  # and the root's velocity (Vx, Vy)


def test_the_same_scene_gives_the_same_fmu_bytes(cantilever_fmu2, tmp_path):
    again = bg.export_fmu("cantilever", tmp_path / "beam.fmu")
    assert again.read_bytes() == cantilever_fmu2.read_bytes()


def _run(path, kind, t_end, **kw):
    return fmpy.simulate_fmu(str(path), fmi_type=kind, stop_time=t_end, output_interval=0.01,
                             output=["u1", "u2", "hub.angle", "hub.rate"], **kw)


def _loop_counts(messages) -> dict:
    """The FMU's statistics line (logged at terminate with debug logging on): steps, rhs calls, LU factorisations,
    rollbacks of its Radau IIA loop over the run"""
    lines = [m for m in messages if "the Radau IIA loop:" in m]
    assert len(lines) == 1, messages
    numbers = re.findall(r"(\d+) (steps|rhs calls|LU factorisations|rollbacks)", lines[0])
    return {what: int(n) for n, what in numbers}


@pytest.mark.parametrize("which, t_end", [("cantilever_fmu2", 30.0), ("cantilever_fmu3", 8.0)])
def test_co_simulation_reproduces_simulate_on_the_cantilever(which, t_end, request):
    """The Radau IIA loop of simulate, going on across every 10 ms communication point: with the input held, its
    steps pass the points (look-ahead, beamfmu_model.h's bfm_do_step), so it takes simulate's steps, within 1% in
    number (the same here), and not at least one per point (3000 in 30 s, where simulate takes 1799); the rows come
    from the same collocation polynomials: within 1e-6 m of simulate."""
    res = bg.simulate("cantilever", t_end=t_end)
    messages: list = []
    r = _run(request.getfixturevalue(which), "CoSimulation", t_end, debug_logging=True,
             logger=lambda *args: messages.append(args[-1].decode()))
    assert np.array_equal(r["time"], res.t)
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-6 and np.max(np.abs(r["u1"] - res.u1)) < 1e-6
    counts = _loop_counts(messages)
    assert counts["rollbacks"] == 0
    for ours, theirs in (("steps", "n_accepted"), ("rhs calls", "nfev"), ("LU factorisations", "nlu")):
        assert abs(counts[ours] - res.stats[theirs]) <= 0.01 * res.stats[theirs], (ours, counts, res.stats)
    assert res.stats["n_accepted"] < 0.7 * len(res.t)  # fewer steps than points: each step passes some
    assert np.min(r["u2"]) < -0.5  # the peak lag is in the stretch compared (0.576 m at 6.8 s)
    # the hub follows Eq. 42: omega3 = Omega_s/T_s (t - T_s/(2 pi) sin(2 pi t/T_s)) up to T_s = 15 s
    t = r["time"]
    rate = np.where(t < 15.0, 6.0 / 15.0 * (t - 15.0 / (2 * math.pi) * np.sin(2 * math.pi * t / 15.0)), 6.0)
    assert np.max(np.abs(r["hub.rate"] - rate)) < 1e-12


def test_model_exchange_with_cvode_reproduces_simulate(cantilever_fmu2):
    """FMPy's CVode on the FMU's rhs, to the peak lag: within 1e-5 m."""
    res = bg.simulate("cantilever", t_end=7.0)
    r = _run(cantilever_fmu2, "ModelExchange", 7.0, relative_tolerance=1e-6)
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-5
    assert np.min(r["u2"]) < -0.5


def _driven(path, t, column, h):
    """u2 of the FMU at path driven through FMPy's table interpolation (Input.interpolate, linear, with the slope to
    the right of each communication point) with FMI 2's input derivatives: FMPy's co-simulation loop, with the
    derivatives set. (FMPy's simulate_fmu(set_input_derivatives=True) fails on an FMU with other than nine inputs:
    a fixed buffer in fmpy/simulation.py, Input.apply.)"""
    from fmpy.simulation import Input

    messages: list = []
    md, fmu = _slave(path, messages)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vrs["motion.Omega_s"]], [0.0])  # the beam at rest: the input drives it all
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    u2 = [fmu.getReal([vrs["u2"]])[0]]
    for k in range(len(t) - 1):
        value, slope = Input.interpolate(time=t[k], t=t, table=column, after_event=True)
        fmu.setReal([vrs["hub.omega_dot"]], [float(value[0])])
        fmu.setRealInputDerivatives([vrs["hub.omega_dot"]], [1], [float(slope[0])])
        fmu.doStep(t[k], h)
        u2.append(fmu.getReal([vrs["u2"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    assert messages == []
    return np.array(u2)


def test_an_omega_dot_table_through_fmpy_gives_the_scene_files_spin_up(general_fmu, tmp_path):
    """The FMU of a beam at rest (the cantilever's with the parameter motion.Omega_s = 0), driven by Eq. 42's omega3_dot as a table sampled at every communication point,
    against simulate of the same spin-up written in a scene file, on the same (general) kernel.

    With the table's slopes as input derivatives the drive is Eq. 42's linear interpolation, off by O(h^2): the
    response converges to the scene file's at second order (the gap falls by 4 when h halves; measured 4.5e-6 m at
    10 ms, 1.13e-6 m at 5 ms, 2.8e-7 m at 2.5 ms, the same at rtol 1e-9: not the integrator's). Held constant over
    each step (simulate_fmu as it is, without derivatives) the drive lags by half a step, first order, and the
    response is over 100 times further off at 5 ms: the test sees the input's slope arrive."""
    scene_file = tmp_path / "spin-up.toml"
    scene_file.write_text(SPIN_UP_SCENE)
    t_end, W, T = 8.0, 6.0, 15.0
    gaps = {}
    for h in (0.01, 0.005):
        res = bg.simulate(str(scene_file), t_end=t_end, dt_out=h, specialize=False)
        assert np.min(res.u2) < -0.5
        t = np.arange(0.0, t_end + h / 2, h)
        column = np.array([np.where(t < T, W / T * (1 - np.cos(2 * math.pi * t / T)), 0.0)])
        gaps[h] = np.max(np.abs(_driven(general_fmu, t, column, h) - res.u2))
    assert gaps[0.005] < 1.5e-6
    assert 3.5 < gaps[0.01] / gaps[0.005] < 4.5
    table = np.zeros(len(t), dtype=[("time", float), ("hub.omega_dot", float)])
    table["time"], table["hub.omega_dot"] = t, column[0]
    held = fmpy.simulate_fmu(str(general_fmu), fmi_type="CoSimulation", stop_time=t_end, output_interval=0.005,
                             input=table, output=["u2"], start_values={"motion.Omega_s": 0.0})
    assert np.max(np.abs(held["u2"] - res.u2)) > 100 * gaps[0.005]


def _callbacks(messages: list):
    """FMI 2 callbacks whose logger keeps the messages (through FMPy's formatting proxy)."""
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, message: messages.append(message.decode()))
    cb.allocateMemory = defaultCallbacks.allocateMemory
    cb.freeMemory = defaultCallbacks.freeMemory
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(cb))
    return cb


def _slave(path, messages, name="a", logging=False):
    md = read_model_description(str(path))
    unzipped = fmpy.extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    cb = _callbacks(messages)
    fmu.instantiate(callbacks=cb, loggingOn=logging)
    fmu._keep = cb  # the callbacks must outlive the instance
    return md, fmu


def _steps(fmu, vr, n=300, drive=0.0, vr_in=None):
    out = []
    t = 0.0
    for _ in range(n):
        if vr_in is not None:
            fmu.setReal([vr_in], [drive])
        fmu.doStep(t, 0.01)
        t += 0.01
        out.append(fmu.getReal([vr])[0])
    return np.array(out)


def _stepped_drive(path, change: int, n: int, nudge: bool, h: float = 0.01):
    """u2 of the cantilever's FMU at each of n communication points h apart, with hub.omega_dot 0 before point
    `change` and 0.5 rad/s^2 from it on, and the loop's counts. With `nudge` the input before the change alternates
    between 0 and 1e-300 rad/s^2: no force the beam can feel, but a changed input at every point, so every step
    there ends on its point (bfm_do_step: after a change the loop does not look ahead)."""
    messages: list = []
    md, fmu = _slave(path, messages, logging=True)
    vr_in, vr_u2 = (next(v.valueReference for v in md.modelVariables if v.name == name)
                    for name in ("hub.omega_dot", "u2"))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    u2 = []
    for k in range(n):
        fmu.setReal([vr_in], [0.5 if k >= change else 1e-300 * (k % 2) if nudge else 0.0])
        fmu.doStep(k * h, h)
        u2.append(fmu.getReal([vr_u2])[0])
    fmu.terminate()
    fmu.freeInstance()
    return np.array(u2), _loop_counts(messages)


def test_an_input_changed_after_a_look_ahead_rolls_back_to_the_clipped_steps_answer(cantilever_fmu2):
    """Held at 0, the input lets the loop's steps pass the points; at 2.34 s it steps to 0.5 rad/s^2 inside a step
    that already passed that point. The FMU redoes the step from its start to end on 2.34 s under the old input, and
    goes on from there under the new one: the same response, within 1e-7 m (measured 1.6e-10 m), as a run whose
    every step up to the change ended on its point (`nudge`), so that the change found no step to undo. Without the
    rollback the change would act up to one loop step (16.7 ms on average) late: the same change one 10 ms point
    late is 1.5e-2 m away, so the bound sees a rollback off by much less than a step."""
    n, change = 400, 234
    ahead, counts = _stepped_drive(cantilever_fmu2, change, n, nudge=False)
    clipped, clipped_counts = _stepped_drive(cantilever_fmu2, change, n, nudge=True)
    late, _ = _stepped_drive(cantilever_fmu2, change + 1, n, nudge=False)
    assert counts["rollbacks"] == 1  # at the change (the held input looked ahead at every point before)
    assert clipped_counts["steps"] > counts["steps"] + change // 2  # a step per point before the change, at least
    assert np.max(np.abs(ahead - clipped)) < 1e-7
    assert np.max(np.abs(ahead - late)) > 1e-4


def test_two_instances_in_one_process_reset_and_free(cantilever_fmu2):
    """Two instances of one library interleaved, one driven, keep apart; reset gives the first run again."""
    messages: list = []
    md, a = _slave(cantilever_fmu2, messages, "a")
    _, b = _slave(cantilever_fmu2, messages, "b")
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    for fmu in (a, b):
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
    alone = []
    t = 0.0
    for _ in range(200):
        b.setReal([vrs["hub.omega_dot"]], [0.5])
        a.doStep(t, 0.01)
        b.doStep(t, 0.01)
        t += 0.01
        alone.append(a.getReal([vrs["u2"]])[0])
    driven = b.getReal([vrs["hub.rate"]])[0]
    res = bg.simulate("cantilever", t_end=2.0)
    assert np.max(np.abs(np.array(alone) - res.u2[1:])) < 1e-6  # b's drive did not reach a
    assert abs(driven - (float(np.interp(2.0, [0.0, 15.0], [0.0, 0.0])) + 0.5 * 2.0
                         + 6.0 / 15.0 * (2.0 - 15.0 / (2 * math.pi) * math.sin(2 * math.pi * 2.0 / 15.0)))) < 1e-9
    a.reset()
    a.setupExperiment(startTime=0.0)
    a.enterInitializationMode()
    a.exitInitializationMode()
    again = _steps(a, vrs["u2"], 200)
    assert np.array_equal(again, np.array(alone))
    for fmu in (a, b):
        fmu.terminate()
    a.fmi2FreeInstance(a.component)
    b.freeInstance()
    assert messages == []


def test_bad_calls_return_fmi2error_with_a_message(cantilever_fmu2):
    """A wrong value reference, a step before initialisation, a state set while running: fmi2Error and one log
    message each, and the instance still works."""
    messages: list = []
    md, fmu = _slave(cantilever_fmu2, messages)
    lib = fmu.dll
    from ctypes import c_double, c_uint

    def status(fn, *args):
        return getattr(lib, fn)(fmu.component, *args)

    assert status("fmi2DoStep", c_double(0.0), c_double(0.01), 1) == fmi2Error
    assert "fmi2DoStep: not allowed in the instantiated state" in messages[-1]
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr, value = (c_uint * 1)(99999), (c_double * 1)()
    assert status("fmi2GetReal", vr, 1, value) == fmi2Error
    assert "value reference 99999 is not a variable of this FMU" in messages[-1]
    assert status("fmi2SetReal", (c_uint * 1)(0), 1, (c_double * 1)(1.0)) == fmi2Error
    assert "cannot be set after initialisation" in messages[-1]
    assert status("fmi2DoStep", c_double(0.0), c_double(-1.0), 1) == fmi2Error
    assert "communication step must be finite and > 0" in messages[-1]
    assert status("fmi2DoStep", c_double(0.0), c_double(0.01), 1) == fmi2OK  # still works
    assert len(messages) == 4
    fmu.terminate()
    fmu.freeInstance()


def test_directional_derivatives_match_differences_of_the_derivatives(general_fmu):
    """Model exchange's J v (the kernel's analytic Jacobian and the inputs' chain rule) against central differences
    of fmi2GetDerivatives, along a random seed over every state and input, at a moving state."""
    md = read_model_description(str(general_fmu))
    unzipped = fmpy.extract(str(general_fmu))
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    nx = len(md.derivatives)
    rng = np.random.default_rng(29)
    x = np.concatenate([rng.normal(0, 1e-2, nx - 4), [0.3, 2.0, 0.1, -0.2]])
    inputs = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    u = np.array([0.4, 1.0, -2.0])
    states = list(range(nx))
    ders = [d.variable.valueReference for d in md.derivatives]
    outs = [o.variable.valueReference for o in md.outputs]
    seed = rng.normal(size=nx + len(inputs))

    def f(xx, uu):
        fmu.setContinuousStates((fmpy.fmi2.fmi2Real * nx)(*xx), nx)
        fmu.setReal(inputs, list(uu))
        return np.array(fmu.getReal(ders + outs))

    f(x, u)
    jv = np.array(fmu.getDirectionalDerivative(ders + outs, states + inputs, list(seed)))
    eps = 1e-6
    fd = (f(x + eps * seed[:nx], u + eps * seed[nx:]) - f(x - eps * seed[:nx], u - eps * seed[nx:])) / (2 * eps)
    scale = np.maximum(np.abs(fd), 1.0)
    assert np.max(np.abs(jv - fd) / scale) < 1e-5
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("args, api, line", [
    (["--out", "beam.zip"], dict(out="beam.zip"), "out: the FMU's file must end in .fmu, got 'beam.zip'"),
    (["--out", "9beam.fmu"], dict(out="9beam.fmu"), "out: the file's name before .fmu is the FMU's model identifier"),
    (["--out", "b.fmu", "--fmi", "4"], dict(out="b.fmu", fmi=4), "fmi: 2 or 3 (FMI 2.0 or 3.0), got "),
    (["--out", "b.fmu", "--kernel", "specialised"], dict(out="b.fmu", kernel="specialised"),
     "kernel: mixed_5_5_5_5__constant"),
    (["--out", "b.fmu", "--scene-3d"], dict(out="b.fmu", scene_3d=True), "scene: tilted is a 3-D beam; the FMU carries"),
])
def test_the_api_and_the_command_line_make_the_same_one_line_checks(args, api, line, tmp_path, capsys, monkeypatch):
    """The same check and words, the field named as each spells it (out/--out); a constant spin's specialised
    kernel has no omega3_dot, which the FMU's input drives: a scene the FMU cannot carry."""
    from generator import cli

    monkeypatch.chdir(tmp_path)
    scene = tmp_path / "constant.toml"
    scene.write_text('name = "constant"\n[motion]\nprofile = "constant"\nOmega_s = 2.0\n')
    if api.pop("scene_3d", False):  # a preconed blade: a 3-D scene (its kernel is not even looked for)
        args = [a for a in args if a != "--scene-3d"]
        scene = tmp_path / "tilted.toml"
        scene.write_text('name = "tilted"\n[beam]\nprecone = 0.05\n')
    rc = cli.main(["export-fmu", str(scene), *args])
    err = capsys.readouterr().err.strip().splitlines()
    flag = "" if line.startswith("scene:") else "--"  # SCENE is an argument, the others are options
    assert rc == 2 and len(err) == 1 and err[0].startswith("error: " + flag + line), err
    out = api.pop("out")
    with pytest.raises(bg.InputError) as raised:
        bg.export_fmu(str(scene), out, **api)
    assert str(raised.value).startswith(line)
    assert not list(tmp_path.glob("*.fmu"))


def test_a_base_acceleration_input_is_the_opposite_field(general_fmu, tmp_path):
    """The equivalence principle through the base inputs: the spinning cantilever whose root the input base.ay
    accelerates upwards at 9.81 m/s^2 moves as the same cantilever under gravity (0, -9.81) held still
    (beamgen_motion.h: a uniform field acts as the opposite acceleration of the root). The root's velocity grows to
    78 m/s in 8 s and enters u as v1, v2: the equations must keep only the acceleration, and the FMU must rotate the
    inertial input into frame A with the hub angle."""
    scene = tmp_path / "gravity.toml"
    scene.write_text('name = "gravity"\n[base]\nacceleration = [0.0, -9.81]\n')
    res = bg.simulate(str(scene), t_end=8.0, specialize=False)
    fmu = general_fmu
    t = np.array([0.0, 8.0])
    table = np.zeros(2, dtype=[("time", float), ("hub.omega_dot", float), ("base.ax", float), ("base.ay", float)])
    table["time"], table["base.ay"] = t, 9.81
    r = fmpy.simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=8.0, output_interval=0.01, input=table,
                          output=["u1", "u2", "base.vy"])
    assert np.max(np.abs(res.u2 - np.asarray(bg.simulate("cantilever", t_end=8.0).u2))) > 1e-3  # gravity shows
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-6 and np.max(np.abs(r["u1"] - res.u1)) < 1e-6
    assert abs(r["base.vy"][-1] - 9.81 * 8.0) < 1e-9


def test_co_simulation_of_a_moving_base_reproduces_simulate(fmu_dir, tmp_path):
    """A scene's own base motion (harmonic X, Y) and hub radius travel in the FMU's motion program, re-expanded about
    each step's start (beamfmu_model.h, bfm_step_program): the same response as simulate's one run."""
    scene = tmp_path / "shaken.toml"
    scene.write_text('name = "shaken"\n[beam]\nhub_radius = 0.5\n[base]\nprofile = "harmonic"\n'
                     'amplitude = [0.01, 0.02]\nfrequency = 2.0\n')
    res = bg.simulate(str(scene), t_end=8.0)
    fmu = bg.export_fmu(str(scene), fmu_dir / "shaken.fmu")
    names = [v.name for v in read_model_description(str(fmu)).modelVariables]
    assert {"base.ax", "base.ay", "hub.radius"} <= set(names)
    r = _run(fmu, "CoSimulation", 8.0)
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-6 and np.max(np.abs(r["u1"] - res.u1)) < 1e-6


def test_the_spin_profiles_parameters_set_before_initialisation(cantilever_fmu2):
    """motion.Omega_s and motion.T_s rebuild Eq. 42 in the FMU: the cantilever spun up to 4 rad/s over 10 s is
    simulate's (on the general kernel: another specialised kernel would be derived for these numbers)."""
    scene = bg.load_scene("cantilever").replace({"motion.Omega_s": 4.0, "motion.T_s": 10.0})
    res = bg.simulate(scene, t_end=8.0, specialize=False)
    r = fmpy.simulate_fmu(str(cantilever_fmu2), fmi_type="CoSimulation", stop_time=8.0, output_interval=0.01,
                          output=["u2", "hub.rate"], start_values={"motion.Omega_s": 4.0, "motion.T_s": 10.0})
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-6
    assert abs(r["hub.rate"][-1] - 4.0 / 10.0 * (8.0 - 10.0 / (2 * math.pi) * math.sin(2 * math.pi * 0.8))) < 1e-12


def test_fmi3_bad_calls_return_fmi3error_with_a_message_and_the_time_is_its_variable(cantilever_fmu3):
    from ctypes import c_double, c_size_t, c_uint, byref as ref

    from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Error, fmi3Float64, fmi3OK

    md = read_model_description(str(cantilever_fmu3))
    messages: list = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(str(cantilever_fmu3)),
                    modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    lib = fmu.dll
    flags = [fmi3Boolean() for _ in range(3)]
    last = fmi3Float64()
    step = lambda h: lib.fmi3DoStep(fmu.component, c_double(0.0), c_double(h), fmi3Boolean(True),  # noqa: E731
                                    *(ref(f) for f in flags), ref(last))
    assert step(0.01) == fmi3Error and "fmi3DoStep: not allowed in the instantiated state" in messages[-1]
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    vr, value = (c_uint * 1)(123456), (c_double * 1)()
    assert lib.fmi3GetFloat64(fmu.component, vr, c_size_t(1), value, c_size_t(1)) == fmi3Error
    assert "value reference 123456 is not a variable of this FMU" in messages[-1]
    assert step(0.01) == fmi3OK and last.value == 0.01
    time_vr = next(v.valueReference for v in md.modelVariables if v.causality == "independent")
    assert fmu.getFloat64([time_vr]) == [0.01]
    assert len(messages) == 2
    fmu.terminate()
    fmu.freeInstance()


def test_the_exact_methods_quadrature_kernel_travels_too(fmu_dir):
    """Another form (quadrature, the exact method's only one: its out function reads the nodes' data) and method."""
    fmu = bg.export_fmu("cantilever", fmu_dir / "exact.fmu", method="exact")
    assert validate_fmu(str(fmu)) == []
    res = bg.simulate("cantilever", method="exact", t_end=4.0)
    r = _run(fmu, "CoSimulation", 4.0)
    assert np.max(np.abs(r["u2"] - res.u2)) < 1e-6


def test_variable_communication_steps_reproduce_simulate(cantilever_fmu2):
    """Steps of 5, 15, 10, 20, 35 ms in turn (canHandleVariableCommunicationStepSize): the loop goes on across each
    point, so the sizes do not matter to within the tolerance (simulate on a 5 ms grid, which holds every point)."""
    messages: list = []
    md, fmu = _slave(cantilever_fmu2, messages)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    res = bg.simulate("cantilever", t_end=8.0, dt_out=0.005)
    k, got = 0, {}
    sizes = (1, 3, 2, 4, 7)  # in units of 5 ms
    while k < 1600:
        n = min(sizes[len(got) % len(sizes)], 1600 - k)
        fmu.doStep(k * 0.005, n * 0.005)
        k += n
        got[k] = fmu.getReal([vrs["u2"]])[0]
    fmu.terminate()
    fmu.freeInstance()
    assert len(got) > 300 and messages == []
    assert max(abs(u2 - res.u2[j]) for j, u2 in got.items()) < 1e-6
