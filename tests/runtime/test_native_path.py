"""The compiled paths: native Radau and Rodas5P inside the C kernel against scipy's Radau and each other, their
builds, their failure reporting, and the imports of the run path (a ready kernel must not load SymPy or jinja2)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from generator import api
from generator.model.scene import builtin
from generator.names import COMPILED_INTEGRATORS
from generator.runtime import simulate
from generator.runtime.params import parameter_values

ROOT = Path(__file__).resolve().parents[2]
COUNTS = (5, 5, 5, 5)


@pytest.fixture(scope="session")
def cache_env(cache_dir):
    """The environment of this file's subprocesses: the session's kernel cache (tests/conftest.py, shared by the
    run's workers, so these kernels compile once per run), and this checkout on the path."""
    return dict(os.environ, BEAMGEN_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT))


@pytest.fixture(scope="session")
def cantilever(cache_env):
    scene = builtin("cantilever")
    kernel = api.kernel("mixed", COUNTS, backend="c")  # the general kernel of generated/: no generation, one compile
    return scene, kernel, parameter_values(kernel.meta, scene)


def _u2(kernel, scene, par, t, rows):
    out = np.empty(2)
    return np.array([kernel.out(y, scene.motion.inputs(tk), par, out)[1] for tk, y in zip(t, rows, strict=True)])


def test_native_radau_agrees_with_scipy_radau_to_the_tolerance(cantilever):
    """Both integrate the same C right-hand side and Jacobian with Radau IIA (order 5) at rtol 1e-8 over the
    spin-up's first 10 s; each has a global error of a few rtol * |u2|, so they agree to well within
    100 rtol * max|u2| (a wrong Jacobian, step control or dense output would show far above it)."""
    scene, kernel, par = cantilever
    rtol, atol = 1e-8, 1e-11
    t = simulate.output_times(10.0, 0.01)
    res = simulate.integrate(kernel, scene, par, t, "native", rtol, atol)
    ok_n, rows_n, stats = res.ok, res.rows, res.stats
    res = simulate.integrate(kernel, scene, par, t, "radau", rtol, atol)
    ok_s, rows_s = res.ok, res.rows
    assert ok_n and ok_s and rows_n.shape == rows_s.shape == (len(t), kernel.states)
    u2_n, u2_s = _u2(kernel, scene, par, t, rows_n), _u2(kernel, scene, par, t, rows_s)
    scale = np.max(np.abs(u2_s))
    assert scale > 0.05  # the beam has deflected (the spin-up is under way by 10 s), so the comparison is not vacuous
    assert np.max(np.abs(u2_n - u2_s)) < 100 * rtol * scale
    assert stats["njev"] > 0 and stats["nlu"] >= stats["njev"]  # it is the implicit method, with its own Jacobian


def _native_run(sources: dict, meta: dict, scene, extra_flags=(), rtol: float = 1e-6, integrator: str = "native"):
    """(rows, stats, library, prefix) of a 30 s run of a compiled loop (names.COMPILED_INTEGRATORS) of a kernel
    built with extra C flags."""
    from generator.contract import array_sizes
    from generator.runtime import build
    from generator.runtime.integrators import LOOPS

    path = build.build_library(sources["c"], meta["kernel"], list(build.DEFAULT_CFLAGS) + list(extra_flags))
    lib, prefix = build.load_library(path), "bg_" + meta["kernel"]
    t = simulate.output_times(30.0, 0.01)
    code, rows, st = LOOPS[integrator](lib, prefix, array_sizes(meta)).integrate(
        np.zeros(meta["states"]), t, rtol, rtol * 1e-3, scene.motion.program(), parameter_values(meta, scene))
    assert code == 0 and rows.shape == (len(t), meta["states"])
    return rows, st, lib, prefix


@pytest.mark.parametrize("method, counts, flags_a, flags_b, integrator", [
    # the three stages in one vector call against three scalar calls; NNC's rhs is split into parts
    ("mixed", COUNTS, (), ("-DBEAMGEN_NO_STAGES",), "native"),
    ("nnc", (5, 5), (), ("-DBEAMGEN_NO_STAGES",), "native"),
    # the baseline ISA's build against the AVX2 build doing the same operations
    ("mixed", COUNTS, ("-DBEAMGEN_NO_AVX2",), ("-DBEAMGEN_NO_STAGES", "-DRADAU5_NO_VECTOR_SOLVE"), "native"),
    # Rodas5P: f and the two difference points of df/dt in one vector call against scalar calls, and the builds
    ("mixed", COUNTS, ("-DRADAU5_NO_VECTOR_SOLVE",), ("-DBEAMGEN_NO_STAGES", "-DRADAU5_NO_VECTOR_SOLVE"), "rodas"),
    ("mixed", COUNTS, ("-DBEAMGEN_NO_AVX2",), ("-DBEAMGEN_NO_STAGES", "-DRADAU5_NO_VECTOR_SOLVE"), "rodas"),
], ids=["vector-stages", "vector-stages-split", "avx2-build", "rodas-vector-calls", "rodas-avx2-build"])
def test_vectorised_builds_give_bitwise_the_same_results(cache_env, method, counts, flags_a, flags_b, integrator):
    """The vector stage call does the scalar rhs's IEEE operations lane by lane, and the AVX2 builds of the
    step loop and of the rhs and Jacobian it calls (BEAMGEN_HOT) the baseline builds' (target "avx2" enables no
    FMA). So each pair gives bitwise the same rows and the same step statistics over a 30 s run at rtol 1e-6."""
    scene = builtin("cantilever")
    meta, sources, _ = api.kernel_sources(method, counts, scene=scene, specialize=True)
    assert f"bg_{meta['kernel']}_rhs_stages(" in sources["c"]  # the batched path is generated for this kernel
    if method == "nnc":
        assert f"bg_{meta['kernel']}_rhs_stages_part1(" in sources["c"]  # and split into parts
    rows_a, st_a, _, _ = _native_run(sources, meta, scene, flags_a, integrator=integrator)
    rows_b, st_b, _, _ = _native_run(sources, meta, scene, flags_b, integrator=integrator)
    assert np.array_equal(rows_a, rows_b)
    keys = ("n_accepted", "nfev", "njev", "nlu")
    assert {k: st_a[k] for k in keys} == {k: st_b[k] for k in keys}


def test_explicit_inverse_solves_agree_with_lu_solves(cache_env):
    """The AVX2 build solves the reduced Newton systems with explicit inverses (Gauss-Jordan, four-lane
    vectors) unless built with -DRADAU5_NO_VECTOR_SOLVE (LU factors and triangular solves). They differ only in
    rounding, so over 30 s at rtol 1e-6 u2 agrees to rtol * max|u2| (measured: 1.9e-9 m, about the method's
    own error). The Newton fixed point does not depend on the matrix, but its convergence does: a wrong
    inverse would show as more iterations, so rhs calls and steps must agree to 5 %."""
    from generator.runtime.abi import ADDRESS, c_function

    scene = builtin("cantilever")
    meta, sources, _ = api.kernel_sources("mixed", COUNTS, scene=scene, specialize=True)
    t = simulate.output_times(30.0, 0.01)
    par = parameter_values(meta, scene)
    runs = []
    for extra in ((), ("-DRADAU5_NO_VECTOR_SOLVE",)):
        rows, st, lib, prefix = _native_run(sources, meta, scene, extra)
        out_fn = c_function(lib, f"{prefix}_out", [ADDRESS] * 4)
        out = np.empty(2)
        u2 = []
        for tk, y in zip(t, rows, strict=True):
            y, u = np.ascontiguousarray(y), np.asarray(scene.motion.inputs(tk), dtype=float)
            out_fn(y.ctypes.data, u.ctypes.data, par.ctypes.data, out.ctypes.data)
            u2.append(out[1])
        runs.append((np.array(u2), st))
    (u2_v, st_v), (u2_l, st_l) = runs
    scale = np.max(np.abs(u2_l))
    assert scale > 0.5  # the full spin-up: the beam has deflected by about 0.58 m
    assert 0.0 < np.max(np.abs(u2_v - u2_l)) < 1e-6 * scale  # different rounding, the same solution
    for key in ("n_accepted", "nfev"):
        assert abs(st_v[key] - st_l[key]) <= 0.05 * st_l[key], (key, st_v[key], st_l[key])


def test_rodas_and_radau_agree_over_the_whole_spin_up(cantilever):
    """Two different methods, Rodas5P (Rosenbrock: linear solves, no Newton iteration) and Radau IIA, both of
    order 5: at rtol 1e-9 against rtol 1e-11 they agree on u2 over 0-30 s to 1e-9 * max|u2|, and the Rosenbrock
    loop evaluates one Jacobian per step and factors once per attempt."""
    scene, kernel, par = cantilever
    t = simulate.output_times(30.0, 0.01)
    res = simulate.integrate(kernel, scene, par, t, "rodas", 1e-9, 1e-12)
    ok_r, rows_r, st = res.ok, res.rows, res.stats
    res = simulate.integrate(kernel, scene, par, t, "native", 1e-11, 1e-14)
    ok_n, rows_n = res.ok, res.rows
    assert ok_r and ok_n
    u2_r, u2_n = _u2(kernel, scene, par, t, rows_r), _u2(kernel, scene, par, t, rows_n)
    scale = np.max(np.abs(u2_n))
    assert scale > 0.5
    assert np.max(np.abs(u2_r - u2_n)) < 1e-9 * scale
    assert st["njev"] == st["n_accepted"] and st["nlu"] == st["n_accepted"] + st["n_rejected"]


def test_rodas_error_shrinks_with_the_tolerance(cantilever):
    """Against the Radau at rtol 1e-11, the Rodas5P error over 0-10 s drops by at least 100x from rtol 1e-5 to
    1e-8, and is within 10 rtol * max|u2| at each."""
    scene, kernel, par = cantilever
    t = simulate.output_times(10.0, 0.01)
    res = simulate.integrate(kernel, scene, par, t, "native", 1e-11, 1e-14)
    ok, rows = res.ok, res.rows
    ref = _u2(kernel, scene, par, t, rows)
    err = {}
    for rtol in (1e-5, 1e-8):
        res = simulate.integrate(kernel, scene, par, t, "rodas", rtol, rtol * 1e-3)
        ok, rows = res.ok, res.rows
        assert ok
        err[rtol] = np.max(np.abs(_u2(kernel, scene, par, t, rows) - ref))
        assert err[rtol] < 10 * rtol * np.max(np.abs(ref))
    assert err[1e-8] < err[1e-5] / 100


def test_compiled_loops_need_the_c_backend(cache_env):
    scene = builtin("cantilever")
    kernel = api.kernel("mixed", COUNTS, backend="numpy")
    par = parameter_values(kernel.meta, scene)
    for integrator in COMPILED_INTEGRATORS:
        with pytest.raises(simulate.InputError, match=f"integrator: {integrator} is compiled into C kernels"):
            simulate.integrate(kernel, scene, par, simulate.output_times(1.0, 0.1), integrator, 1e-6, 1e-9)


def test_native_radau_error_shrinks_with_the_tolerance(cantilever):
    """Against a rtol 1e-11 reference, the 0-10 s error drops by at least 100x from rtol 1e-5 to 1e-8."""
    scene, kernel, par = cantilever
    t = simulate.output_times(10.0, 0.01)
    u2 = {}
    for rtol in (1e-5, 1e-8, 1e-11):
        res = simulate.integrate(kernel, scene, par, t, "native", rtol, rtol * 1e-3)
        ok, rows = res.ok, res.rows
        assert ok
        u2[rtol] = _u2(kernel, scene, par, t, rows)
    err = {r: np.max(np.abs(u2[r] - u2[1e-11])) for r in (1e-5, 1e-8)}
    assert err[1e-8] < err[1e-5] / 100


@pytest.mark.parametrize("integrator", sorted(COMPILED_INTEGRATORS))
def test_native_step_limit_fails_with_the_time_reached(cantilever, integrator):
    """A step budget far too small: the compiled loop stops with 'too many steps', the time it reached, and only
    the output rows up to that time."""
    scene, kernel, par = cantilever
    t = simulate.output_times(30.0, 0.01)
    res = simulate.integrate(kernel, scene, par, t, integrator, 1e-6, 1e-9, max_steps=50)
    ok, message, t_failed, rows = res.ok, res.message, res.t_failed, res.rows
    assert not ok and message == "too many steps"
    assert 0.0 < t_failed < 30.0
    assert len(rows) == np.searchsorted(t, t_failed, side="right") and len(rows) < len(t)
    assert np.all(np.isfinite(rows))


def test_cli_exits_3_naming_the_time_when_the_conventional_method_diverges(cache_env, tmp_path):
    """The conventional linear method has no stiffening, so it diverges under the spin-up (|u2| grows ~e^4.6t past
    Omega_s; the mixed method peaks at 0.58 m). simulate exits 3 with one line naming the time at which it failed,
    and writes the finite rows up to that time."""
    out = tmp_path / "cl.csv"
    res = subprocess.run([sys.executable, "-m", "generator", "simulate", "cantilever", "--method", "cl",
                          "--no-specialize", "--quiet", "--out", str(out)], capture_output=True, text=True, env=cache_env,
                         cwd=ROOT, timeout=120)
    assert res.returncode == 3, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "failed at t = " in lines[0]
    t_failed = float(lines[0].split("t = ")[1].split()[0].rstrip(":"))
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert 0.0 < t_failed <= 30.0
    assert np.all(np.isfinite(table)) and t_failed - 0.02 < table[-1, 0] <= t_failed + 1e-9
    assert np.max(np.abs(table[:, 2])) > 5.0  # it diverged (10x the physical peak), rather than failing otherwise


def test_run_path_with_a_ready_kernel_imports_no_sympy_or_jinja2(cache_env, tmp_path):
    """After a first run has made the (scene-specialised) kernel ready, a simulate run loads neither SymPy nor
    jinja2: derivation and templating are off the run path."""
    first = subprocess.run([sys.executable, "-m", "generator", "simulate", "cantilever", "--t-end", "1", "--quiet",
                            "--out", str(tmp_path / "a.csv")], capture_output=True, text=True, env=cache_env, cwd=ROOT,
                           timeout=300)
    assert first.returncode == 0, first.stderr
    probe = ("import sys; from generator.cli import main; "
             f"rc = main(['simulate', 'cantilever', '--t-end', '1', '--quiet', '--out', {str(tmp_path / 'b.csv')!r}]); "
             "print(rc, ' '.join(sorted({m.split('.')[0] for m in sys.modules} | {m for m in sys.modules if m.startswith('generator.')})))")
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=cache_env, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    rc, *modules = res.stdout.split()
    assert rc == "0" and "numpy" in modules  # the run did happen
    ours = [m for m in modules if m.startswith("generator.")]
    assert "sympy" not in modules and "jinja2" not in modules, f"loaded by the run path: {ours}"
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


@pytest.mark.parametrize("integrator", COMPILED_INTEGRATORS)
def test_a_progress_callback_changes_no_bit_and_is_called_every_256_steps(cantilever, integrator):
    """The same run with and without a callback (given to api.simulate): the same rows, outputs and counts bit for
    bit; the callback saw one time per 256 accepted steps, increasing, within the run."""
    from generator.runtime.integrators import PROGRESS_EVERY

    scene, kernel, par = cantilever
    seen: list[float] = []
    plain = simulate.run(kernel, scene, integrator=integrator, rtol=1e-8, atol=1e-11, par=par)
    watched = api.simulate(scene, kernel=kernel, integrator=integrator, rtol=1e-8, atol=1e-11, progress=seen.append)
    assert plain.ok and watched.ok and plain.stats == watched.stats
    assert np.array_equal(plain.states, watched.states) and np.array_equal(plain.table, watched.table)
    assert plain.stats["n_accepted"] >= 4 * PROGRESS_EVERY and len(seen) == plain.stats["n_accepted"] // PROGRESS_EVERY
    assert np.all(np.diff(seen) > 0) and 0 < seen[0] and seen[-1] <= scene.t_end


@pytest.mark.parametrize("integrator", COMPILED_INTEGRATORS)
def test_a_callback_that_returns_true_stops_the_run_with_its_rows(cantilever, integrator):
    scene, kernel, par = cantilever
    full = simulate.run(kernel, scene, integrator=integrator, rtol=1e-8, atol=1e-11, par=par)
    seen: list[float] = []
    res = simulate.run(kernel, scene, integrator=integrator, rtol=1e-8, atol=1e-11, par=par,
                       progress=lambda t: seen.append(t) or len(seen) == 2)
    assert not res.ok and res.message == "interrupted" and res.t_failed == seen[1] and len(seen) == 2
    k = len(res.t)
    assert k == np.count_nonzero(full.t <= seen[1]) and 0 < k < len(full.t)
    assert np.array_equal(res.table, full.table[:k]) and res.stats["n_accepted"] == 2 * 256


def test_ctrl_c_during_a_native_run_ends_it_as_interrupted_with_the_rows(cantilever):
    """SIGINT from another thread while the compiled loop runs: no KeyboardInterrupt, the run ends as interrupted
    with the rows so far (a prefix of the whole run's, bit for bit), and Python's handler is back afterwards."""
    import signal
    import threading

    scene, kernel, par = cantilever
    run = dict(integrator="native", rtol=1e-10, atol=1e-13, par=par, t_end=90.0)  # about 1.5 s: room for the signal
    full = simulate.run(kernel, scene, **run)
    first = threading.Event()

    def progress(t):
        first.set()

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # Python's own, whatever the runner set
    try:
        sender = threading.Thread(target=lambda: first.wait(10) and os.kill(os.getpid(), signal.SIGINT))
        sender.start()
        res = simulate.run(kernel, scene, progress=progress, **run)
        sender.join()
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    assert not res.ok and res.message == "interrupted" and 0 < len(res.t) < len(full.t)
    assert np.array_equal(res.table, full.table[:len(res.t)])


def test_an_exception_in_the_callback_stops_the_loop_and_is_raised(cantilever):
    scene, kernel, par = cantilever

    def progress(t):
        raise ValueError(f"stop at {t}")

    with pytest.raises(ValueError, match="stop at"):
        simulate.run(kernel, scene, integrator="rodas", rtol=1e-8, atol=1e-11, par=par, progress=progress)


def _sweep_numbers(res: simulate.SimResult) -> dict:
    """What a sweep's row makes of a run (generator/studies/sweep/point.py run_point)."""
    out = {"ok": res.ok, "message": "" if res.ok else f"{res.message} (at t = {res.t_failed:g} s)", "rows": len(res.t),
           "stats": {k: res.stats[k] for k in ("n_accepted", "n_rejected", "nfev", "njev", "nlu")}}
    if len(res.t):
        k = int(np.argmax(np.abs(res.u2)))
        out.update(peak_abs_u2=float(abs(res.u2[k])), t_peak=float(res.t[k]), u2_end=float(res.u2[-1]),
                   max_abs_u1=float(np.max(np.abs(res.u1))))
    return out


@pytest.mark.parametrize("integrator", COMPILED_INTEGRATORS)
def test_a_batch_gives_each_run_its_numbers_bit_for_bit(cantilever, integrator):
    """Runs of one kernel in one call into the compiled loop (runtime.batch): ok runs of different motions and
    lengths, one that diverges past a small bound, and (a second batch) runs stopped by the step limit; each
    summary is what simulate.run gives for that run, to the bit."""
    import dataclasses

    from generator.runtime.batch import Job, outcome, run_batch

    scene, kernel, par = cantilever
    cases = [(dataclasses.replace(scene, motion=dataclasses.replace(scene.motion, Omega_s=w, T_s=T)), t_end, bound)
             for w, T, t_end, bound in ((6.0, 15.0, 20.0, None), (2.0, 5.0, 7.5, None), (4.0, 10.0, 20.0, 0.2))]
    for max_steps in (10_000_000, 60):
        jobs = [Job(s.motion.program(), par, simulate.output_times(t_end, 0.01), bound or s.beam.L)
                for s, t_end, bound in cases]
        summary = run_batch(kernel, jobs, integrator, 2e-4, 2e-7, max_steps=max_steps).tolist()
        for (s, t_end, bound), job, row in zip(cases, jobs, summary, strict=True):
            res = simulate.run(kernel, s, integrator=integrator, rtol=2e-4, atol=2e-7, t_end=t_end,
                               max_deflection=bound, max_steps=max_steps, par=par)
            got = outcome(kernel, row, job.bound)
            assert {k: got[k] for k in _sweep_numbers(res)} == _sweep_numbers(res)
            assert 0 < got["loop_s"] <= got["point_s"]
        verdicts = [outcome(kernel, row, job.bound)["message"].split(" (")[0] for row, job in zip(summary, jobs, strict=True)]
        if max_steps > 60:
            assert verdicts == ["", "", "diverged: deflection at the output point exceeds 0.2 m"]
        else:  # the third diverges before the step limit with Radau, after it with Rodas5P
            assert verdicts[:2] == ["too many steps"] * 2
