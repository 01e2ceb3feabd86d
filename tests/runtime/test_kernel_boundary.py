"""The kernel boundary is memory-safe: every array that reaches C is checked against the kernel's metadata first.

The C side reads raw pointers: a short ``par`` was read past its end, a short ``out`` written past it. Each case
here hands one wrong array (length, dtype, layout, dimensions) to an entry point and expects an InputError that
names the argument and the length the kernel takes, on both backends (one check serves both). The kernel
functions convert nothing (a copy per call would cost as much as the call, and a copied ``out`` would hide the
results); the compiled loops, called once per run, convert a list or another float type but check the lengths.

The new names (``array_sizes``, ``bind``, ``LOOPS`` with sizes) are imported inside the tests that need them, so
the others run, and fail, on the code before the checks.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from generator import api
from generator.errors import InputError
from generator.model.scene import builtin
from generator.runtime import simulate
from generator.runtime.params import parameter_values

COUNTS = (5, 5, 5, 5)
STATES, PARAMETERS = 20, 273  # the general mixed (5,5,5,5) kernel: 2 n states, its meta's 273 parameters
GENERATED = Path(__file__).resolve().parents[2] / "generated"


@pytest.fixture(scope="module")
def cantilever():
    return builtin("cantilever")


@pytest.fixture(scope="module", params=["c", "numpy"])
def kernel(request, cantilever):
    k = api.kernel("mixed", COUNTS, backend=request.param)
    return k, parameter_values(k.meta, cantilever)


@pytest.fixture(scope="module")
def c_kernel(cantilever):
    k = api.kernel("mixed", COUNTS, backend="c")
    return k, parameter_values(k.meta, cantilever)


def _state(n: int) -> np.ndarray:
    return 0.01 * np.random.default_rng(3).standard_normal(n)


def test_a_short_parameter_array_is_refused_naming_par_and_273(kernel):
    """The issue's case: the C side read 273 parameters from a 3-element buffer and returned numbers."""
    k, _ = kernel
    with pytest.raises(InputError, match=r"^par: .*\b273 entries, got 3 entries$"):
        k.rhs(np.zeros(STATES), np.zeros(6), np.zeros(3))


def _wrong(defect: str, n: int):
    """An array that is not a C-contiguous float64 vector of n entries, in one respect."""
    return {"length": lambda: np.zeros(n - 1), "longer": lambda: np.zeros(n + 1),
            "dtype": lambda: np.zeros(n, dtype=np.float32), "int": lambda: np.zeros(n, dtype=np.int64),
            "non-contiguous": lambda: np.zeros(2 * n)[::2], "ndim": lambda: np.zeros((1, n)),
            "list": lambda: [0.0] * n, "big-endian": lambda: np.zeros(n, dtype=">f8")}[defect]()


@pytest.mark.parametrize("function", ["rhs", "jac", "out", "energy"])
@pytest.mark.parametrize("argument", ["y", "u", "par", "out"])
@pytest.mark.parametrize("defect", ["length", "longer", "dtype", "int", "non-contiguous", "ndim", "list",
                                    "big-endian"])
def test_every_wrong_array_is_an_input_error_naming_it_and_its_length(kernel, function, argument, defect):
    k, par = kernel
    sizes = {"y": STATES, "u": 6, "par": PARAMETERS,
             "out": {"rhs": STATES, "jac": STATES * STATES, "out": 2, "energy": 3}[function]}
    args = {"y": _state(STATES), "u": np.array([3.0, 0.4, 0.0, 0.0, 0.0, 0.0]), "par": par,
            "out": np.empty(sizes["out"])}
    args[argument] = _wrong(defect, sizes[argument])
    with pytest.raises(InputError, match=rf"^{argument}: mixed_5_5_5_5\.{function} takes .* {sizes[argument]} "):
        getattr(k, function)(args["y"], args["u"], args["par"], args["out"])


def test_a_read_only_out_is_refused_and_a_right_call_gives_the_same_numbers_on_both_backends(cantilever):
    kc, kn = (api.kernel("mixed", COUNTS, backend=b) for b in ("c", "numpy"))
    par = parameter_values(kc.meta, cantilever)
    y, u = _state(STATES), np.array([3.0, 0.4, 0.0, 0.0, 0.0, 0.0])
    frozen = np.empty(STATES)
    frozen.flags.writeable = False
    for k in (kc, kn):
        with pytest.raises(InputError, match=r"^out: .* 20 entries to write into, got a read-only array"):
            k.rhs(y, u, par, frozen)
    # a read-only input is fine (C only reads it), and the checked calls compute what they did
    par_ro = par.copy()
    par_ro.flags.writeable = False
    a, b = kc.rhs(y, u, par_ro), kn.rhs(y, u, par_ro)
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b)) and np.any(b[STATES // 2:] != 0)
    out = np.full(STATES * STATES, np.nan)
    assert kc.jac(y, u, par, out) is out and np.all(np.isfinite(out))


def test_the_parameter_length_is_the_one_the_parameter_binding_fills_for_every_committed_kernel():
    """contract.array_sizes (the scalar parameters and a quadrature kernel's data blocks) against what
    params.parameter_values actually builds, for each kernel in generated/ and the scene it serves."""
    from generator.codegen.golden import spatial_scene
    from generator.contract import array_sizes, is_spatial, scene_tag

    scenes = {name: builtin(name) for name in ("cantilever", "simply-supported")}
    tags = {scene_tag(s): s for s in scenes.values()}
    spatial = spatial_scene()
    checked = set()
    for path in sorted(GENERATED.glob("*.json")):
        meta = json.loads(path.read_text())
        serves = [spatial] if is_spatial(meta["counts"]) else [tags[meta["scene"]]] if meta["scene"] else scenes.values()
        for scene in serves:
            assert array_sizes(meta).parameters == len(parameter_values(meta, scene)), meta["kernel"]
        checked.add((meta["form"], is_spatial(meta["counts"])))
    assert checked >= {("unrolled", False), ("quadrature", False), ("unrolled", True), ("quadrature", True)}


# --- the compiled loops and the sampler ---------------------------------------------------------------------
@pytest.mark.parametrize("integrator", ["native", "rodas"])
@pytest.mark.parametrize("argument, value, length", [
    ("y0", np.zeros(STATES // 2), STATES),  # n was taken from y0.size
    ("par", np.zeros(3), PARAMETERS),  # read past its end
    ("par", np.zeros((PARAMETERS, 1)), PARAMETERS),  # two-dimensional
])
def test_a_compiled_loop_refuses_wrong_lengths_before_it_starts(c_kernel, cantilever, integrator, argument, value,
                                                                  length):
    k, par = c_kernel
    t_out = simulate.output_times(1.0, 0.1)
    kw = {"y0": None, "par": par}
    kw[argument] = value
    with pytest.raises(InputError, match=rf"^{argument}: .*integrate takes .* {length} entries"):
        simulate.integrate(k, cantilever, kw["par"], t_out, integrator, 1e-6, 1e-9, y0=kw["y0"])


@pytest.mark.parametrize("integrator", ["native", "rodas"])
def test_a_compiled_loop_converts_a_list_or_a_view_once_and_gives_the_same_rows(c_kernel, cantilever, integrator):
    """The loops' inputs are copied once per run where they are not float64 arrays: the same numbers, bit for
    bit (and checked for length after the copy)."""
    from generator.runtime.integrators import LOOPS

    k, par = c_kernel
    loop = LOOPS[integrator](k.library, k.prefix, k.sizes)
    t_out, mp = simulate.output_times(2.0, 0.1), cantilever.motion.program()
    ref = loop.integrate(np.zeros(STATES), t_out, 1e-6, 1e-9, mp, par)
    strided = np.repeat(par, 2)[::2]
    got = loop.integrate([0.0] * STATES, list(t_out), 1e-6, 1e-9, list(mp), strided)
    assert ref[0] == got[0] == 0 and np.array_equal(ref[1], got[1]) and np.ptp(ref[1]) > 0
    with pytest.raises(InputError, match=r"^t_out: .* takes a C-contiguous float64 array of any number of entries, "
                                         r"got shape \(1, 21\)"):
        loop.integrate(np.zeros(STATES), t_out[None, :], 1e-6, 1e-9, mp, par)
    with pytest.raises(InputError, match=r"^y0: bg_mixed_5_5_5_5_\w*integrate takes .* 20 entries, got 21"):
        loop.integrate(np.zeros(STATES + 1), t_out, 1e-6, 1e-9, mp, par)


def test_the_sampler_refuses_rows_of_another_width_and_a_short_par(c_kernel, cantilever):
    k, par = c_kernel
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(InputError, match=r"^rows: .* any number of x 20 entries, got 5 x 10 entries"):
        simulate.sample(k, cantilever, par, t, np.zeros((5, STATES // 2)))
    with pytest.raises(InputError, match=r"^par: .* 273 entries, got 3"):
        simulate.sample(k, cantilever, np.zeros(3), t, np.zeros((5, STATES)))
    with pytest.raises(InputError, match=r"^t: .* 5 entries, got 4"):
        simulate.sample(k, cantilever, par, t[:4], np.zeros((5, STATES)))


def test_the_motion_entry_refuses_a_malformed_program(c_kernel, cantilever):
    """``<prefix>_motion`` reads the offsets a program holds with no check of its own."""
    from generator.runtime.integrators import NativeRadau

    k, _ = c_kernel
    loop = NativeRadau(k.library, k.prefix, k.sizes)
    mp = cantilever.motion.program()
    assert np.array_equal(loop.motion(2.0, mp), cantilever.motion.inputs(2.0))
    bad = mp.copy()
    bad[int(bad[4])] = 1e6  # a channel that claims a million segments
    with pytest.raises(InputError, match="^motion program: .* well-formed"):
        loop.motion(2.0, bad)


# --- the batch ----------------------------------------------------------------------------------------------
def _batch(k, cantilever, **change):
    from generator.runtime.batch import Job, run_batch

    job = {"program": cantilever.motion.program(), "par": parameter_values(k.meta, cantilever),
           "t_out": simulate.output_times(1.0, 0.1), "bound": cantilever.beam.L}
    job.update(change)
    return run_batch(k, [Job(**{**job, **{}}), Job(**job)], "native", 1e-6, 1e-9)


@pytest.mark.parametrize("argument, value, message", [
    ("par", np.zeros(3), r"^par: .*batch job 0 takes .* 273 entries, got 3 entries"),
    ("par", np.zeros(PARAMETERS, dtype=np.float32), r"^par: .* 273 entries, got dtype float32"),
    ("par", np.zeros(2 * PARAMETERS)[::2], r"^par: .* 273 entries, got a non-contiguous view"),
    ("par", np.zeros((1, PARAMETERS)), r"^par: .* 273 entries, got shape \(1, 273\)"),
    ("t_out", np.arange(11, dtype=np.float32), r"^t_out: .* got dtype float32"),
    ("t_out", np.linspace(0.0, 1.0, 22)[::2], r"^t_out: .* got a non-contiguous view"),
    ("program", np.zeros(30, dtype=np.float32), r"^program: .* got dtype float32"),
    ("program", "truncated", r"^program: .* whose length mp\[1\] is its size"),
])
def test_the_batch_refuses_each_jobs_wrong_arrays(c_kernel, cantilever, argument, value, message):
    k, _ = c_kernel
    if isinstance(value, str):
        value = cantilever.motion.program()[:12]  # states more doubles than it holds
    with pytest.raises(InputError, match=message):
        _batch(k, cantilever, **{argument: value})


def test_the_batch_refuses_a_slope_table_of_another_shape(cantilever):
    """A slope-limited kernel (the exact method) reads nodes x mu2 slopes per run."""
    from generator.runtime.batch import Job, run_batch

    k = api.kernel("exact", COUNTS, backend="c")
    par, D = parameter_values(k.meta, cantilever), simulate.slope_table(k.meta, cantilever)
    assert D is not None and D.shape == (k.meta["quadrature"]["nodes"], COUNTS[1])
    job = dict(program=cantilever.motion.program(), par=par, t_out=simulate.output_times(1.0, 0.1),
               bound=cantilever.beam.L)
    ok = run_batch(k, [Job(**job, slopes=D)], "native", 1e-6, 1e-9)
    assert ok[0, 0] == 0  # verdict ok
    with pytest.raises(InputError, match=rf"^slopes: .*batch job 1 takes .* {D.shape[0]} x 5 entries, got "
                                         rf"{D.shape[0]} x 4 entries"):
        run_batch(k, [Job(**job, slopes=D), Job(**job, slopes=np.ascontiguousarray(D[:, :4]))], "native",
                  1e-6, 1e-9)


# --- kernel.bind ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_bind_gives_the_raw_calls_with_the_scenes_parameters_and_motion(cantilever, backend):
    k = api.kernel("mixed", COUNTS, backend=backend)
    bound = k.bind(cantilever)
    par = parameter_values(k.meta, cantilever)
    y = _state(STATES)
    for t in (0.0, 3.7, 20.0):
        u = cantilever.motion.inputs(t)
        assert np.array_equal(bound.rhs(t, y), k.rhs(y, u, par))
        assert np.array_equal(bound.jac(t, y), k.jac(y, u, par).reshape(STATES, STATES))
        assert np.array_equal(bound.out(t, y), k.out(y, u, par))
        assert np.array_equal(bound.energy(t, y), k.energy(y, u, par))
    assert np.array_equal(bound.par, par) and not bound.par.flags.writeable
    with pytest.raises(InputError, match="^y: "):
        bound.rhs(0.0, np.zeros(3))


def test_solve_ivp_with_a_bound_kernel_reproduces_simulate(cantilever):
    """scipy's Radau on kernel.bind(scene) against pipeline.simulate's compiled Radau loop, 6 s of the spin-up:
    the same trajectory to the tolerances' accuracy."""
    from scipy.integrate import solve_ivp

    k = api.kernel("mixed", COUNTS, backend="c")
    bound = k.bind(cantilever)
    res = api.simulate(cantilever, kernel=k, t_end=6.0, dt_out=0.1, rtol=1e-10, atol=1e-12)
    sol = solve_ivp(bound.rhs, (0.0, 6.0), np.zeros(STATES), method="Radau", jac=bound.jac, t_eval=res.t,
                    rtol=1e-10, atol=1e-12)
    assert res.ok and sol.success
    assert np.max(np.abs(res.u2)) > 0.05  # the beam has deflected: the comparison is not vacuous
    rows = np.ascontiguousarray(sol.y.T)  # the kernel takes contiguous rows (sol.y.T's are strided views)
    for part in (slice(0, STATES // 2), slice(STATES // 2, STATES)):  # q, then qdot (measured: 4e-13, 3e-10)
        assert np.max(np.abs(rows[:, part] - res.states[:, part])) < 1e-8 * np.max(np.abs(res.states[:, part]))
    u2 = np.array([bound.out(t, y)[1] for t, y in zip(sol.t, rows, strict=True)])
    assert np.max(np.abs(u2 - res.u2)) < 1e-8 * np.max(np.abs(res.u2))


def test_bind_refuses_a_scene_the_kernel_does_not_fit(cantilever):
    from generator.model.scene import scene_from_dict

    special = api.kernel("mixed", COUNTS, scene=cantilever, specialize=True, backend="numpy")
    with pytest.raises(InputError, match="^kernel: .* is specialised to the scene"):
        special.bind(builtin("simply-supported"))
    assert special.bind(cantilever).par.size == 0  # its own scene: everything folded in
    tip = scene_from_dict({"name": "tip", "tip": {"mass": 2.4, "inertia": 12.0}})
    with pytest.raises(InputError, match=r"^kernel: mixed_5_5_5_5 was derived without tip_inertia, which the "
                                         r"scene tip needs"):
        api.kernel("mixed", COUNTS, backend="numpy").bind(tip)
