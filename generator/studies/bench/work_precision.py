"""Work-precision study: run time against error (``python -m generator bench``).

For each scene and mode count the study integrates the paper's 0-30 s run along every path (backend x
integrator) over a sweep of tolerances, and measures

* wall time: the median of ``--repeats`` runs (more for runs of milliseconds) of the integration alone, with the
  kernel already loaded (generation, compilation and loading are reported separately, under ``setup``);
* error: max |u2 - u2_ref| over the output grid (dt_out = 0.01 s), where u2_ref is the same model solved by the
  native Radau at rtol 1e-12; its change from rtol 1e-11 is reported to show that it has converged, and its
  distance from the compiled Rodas5P at rtol 1e-10 checks it with another method (with ``--explicit``, scipy's
  DOP853 gives a third).

The baselines (``baselines``) run in the same process, side by side. ``kernels`` measures the cost of one call
instead, and ``startup`` the start-up of the run path; ``report`` renders the JSON as tables and figures.
Only the standard library is imported at module top.
"""
from __future__ import annotations

import math
import statistics
import time
from itertools import pairwise
from pathlib import Path

from ...files import write_json
from ...progress import task
from ...timing import DeadlineExceeded, with_deadline

#: rtol sweeps; atol = ATOL_FACTOR * rtol. States are modal amplitudes of O(0.01-1) m, so this is relative
#: control down to amplitudes of 1e-3 of the largest; it keeps the sweep one-parameter.
#: Every one-step implicit path, the baseline's and the project's, Radau (native or scipy) or Rodas5P, runs the
#: same grid: every decade from 1e-4 to 1e-8, and 5e-4, 2e-4, 5e-5 and 2e-5 about the 1e-6 m target, so that
#: each path's curve brackets it (a grid finer for one path than for another would credit that path with the
#: grid). The compiled paths add 1e-9. BDF and LSODA crawl on this lightly damped system (10-20 s per run, or
#: the time cap): every other decade.
RADAU_TOLERANCES = (5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5, 1e-6, 1e-7, 1e-8)
TOLERANCES = (1e-4, 1e-6, 1e-8)
NATIVE_TOLERANCES = RADAU_TOLERANCES + (1e-9,)
ATOL_FACTOR = 1e-3
#: Explicit methods: the axial modes make the system stiff, so the step is set by stability, not accuracy: DOP853
#: at rtol 1e-6 already takes ~6e5 right-hand sides (~90 s) and is accurate to ~1e-11 m. With ``--explicit`` it
#: runs once per scene at the default counts, an independent check of the reference; RK45 is skipped.
EXPLICIT_TOLERANCES = (1e-6,)
REF_RTOL, REF_ATOL = 1e-12, 1e-15
REF_RODAS_RTOL = 1e-10  # the independent check of the reference, by another method of order 5
ERROR_TARGET = 1e-6  # m, the error at which speedups are compared
#: the time loops compiled into the kernel (simulate.NATIVE): Radau IIA and Rodas5P
COMPILED = ("native", "rodas")
PROJECT_PATHS = (("c", "native"), ("c", "rodas"), ("c", "radau"), ("c", "bdf"), ("c", "lsoda"),
                 ("numpy", "radau"), ("numpy", "bdf"), ("numpy", "lsoda"))
BASELINE_INTEGRATORS = ("radau", "bdf", "lsoda")
STUDY = {"cantilever": ((5, 5, 5, 5), (10, 10, 10, 10)), "simply-supported": ((5, 5, 6, 5), (10, 10, 11, 10))}
#: Default counts first: a long run that is stopped early has the headline cases.
ORDER = (("cantilever", 0), ("simply-supported", 0), ("cantilever", 1), ("simply-supported", 1))
#: A run longer than this is not repeated; a path whose run exceeds CAP_S stops its sweep (tighter costs more).
SINGLE_RUN_S = 3.0
MIN_TIMED_S, MAX_RUNS = 0.3, 51
#: The headline ratios re-time the rows they compare side by side (``side_by_side``): rounds of one run of each
#: slower row and up to SIDE_FAST_MAX runs of each faster one.
#: Every row that meets the error target within SIDE_WITHIN of its side's best sweep time takes part.
SIDE_ROUNDS, SIDE_FAST_MAX, SIDE_WITHIN = 7, 15, 1.5
CAP_S = 15.0
#: A scipy run is abandoned after this much CPU time (BDF and LSODA crawl on this lightly damped system).
TIMEOUT_S = 20.0
#: The lambdify baseline (~2.6 ms per call at n = 5) gets longer; a run cut off still shows how far it got.
LAMBDIFY_TIMEOUT_S = 120.0


# ------------------------------------------------------------------------------------------- one case
class Case:
    """A scene at one set of counts: its kernels (loaded once), parameter array, output grid and reference."""

    def __init__(self, scene_name: str, counts, log=lambda message: None):
        import numpy as np

        from ...pipeline import kernel
        from ...model.scene import Counts, builtin, with_counts
        from ...runtime.params import parameter_values
        from ...runtime.simulate import output_times

        self.scene = with_counts(builtin(scene_name), Counts(*counts))
        self.name, self.counts = scene_name, tuple(counts)
        self.setup: dict[str, float] = {}
        self.kernels = {}
        for backend in ("c", "numpy"):  # specialised to the scene: what `simulate` runs by default
            start = time.perf_counter()
            self.kernels[backend] = kernel("mixed", self.counts, scene=self.scene, specialize=True, backend=backend)
            self.setup[f"{backend}_kernel_load_s"] = time.perf_counter() - start
        self.par = parameter_values(self.kernels["c"].meta, self.scene)
        self.t_out = output_times(self.scene.t_end, 0.01)
        self._np = np
        self._log = log
        self.reference = self._reference()

    def u2(self, rows):
        out, k, par, inputs = self._np.empty(2), self.kernels["c"], self.par, self.scene.motion.inputs
        return self._np.array([k.out(y, inputs(t), par, out)[1] for t, y in zip(self.t_out, rows, strict=True)])

    def error(self, ok: bool, rows) -> float | None:
        if not ok or len(rows) != len(self.t_out):
            return None
        return float(self._np.max(self._np.abs(self.u2(rows) - self.u2_ref)))

    def project(self, backend: str, integrator: str, rtol: float, atol: float):
        import dataclasses

        from ...runtime.simulate import integrate

        kernel = self.kernels[backend]
        if integrator not in COMPILED:  # the scipy paths get a CPU-time cap (checked in each rhs call)
            kernel = dataclasses.replace(kernel, rhs=with_deadline(kernel.rhs, TIMEOUT_S))
        try:
            res = integrate(kernel, self.scene, self.par, self.t_out, integrator, rtol, atol)
        except DeadlineExceeded as exc:
            return False, str(exc), self._np.empty((0, kernel.states)), {}
        return res.ok, res.message, res.rows, res.stats

    def _reference(self) -> dict:
        """u2_ref from the native Radau at rtol 1e-12; its change from rtol 1e-11 (self-convergence), and its
        distance from the compiled Rodas5P at rtol 1e-10, a different method (independent check).

        scipy's Radau is no practical second reference here: it took 141 s at rtol 1e-10 (5 modes); a further
        independent check is DOP853 at rtol 1e-6 in the full study (rows ``project:c dop853``).
        """
        self._log(f"reference {self.name} {self.counts}: native Radau at rtol {REF_RTOL:g} and {10 * REF_RTOL:g}, "
             f"Rodas5P at {REF_RODAS_RTOL:g}")
        start = time.perf_counter()
        ok, msg, rows, stats = self.project("c", "native", REF_RTOL, REF_ATOL)
        wall_native = time.perf_counter() - start
        if not ok:
            raise RuntimeError(f"reference run failed: {msg}")
        self.u2_ref = self.u2(rows)
        ok2, _, rows2, _ = self.project("c", "native", REF_RTOL * 10, REF_ATOL * 10)
        ok3, _, rows3, stats3 = self.project("c", "rodas", REF_RODAS_RTOL, REF_RODAS_RTOL * REF_ATOL / REF_RTOL)
        np = self._np
        deviation = lambda ok_, rows_: float(np.max(np.abs(self.u2(rows_) - self.u2_ref))) if ok_ else None
        return {
            "rtol": REF_RTOL, "atol": REF_ATOL, "native_wall_s": wall_native, "native_steps": stats.get("n_accepted"),
            "peak_u2": float(self.u2_ref[np.argmax(np.abs(self.u2_ref))]),
            "native_vs_native_rtol_1e-11": deviation(ok2, rows2),
            "rodas_rtol": REF_RODAS_RTOL, "rodas_vs_reference": deviation(ok3, rows3),
            "rodas_steps": stats3.get("n_accepted"),
        }


def _timed(run, repeats: int):
    """(median wall time, median CPU time, last result, runs): one run only when a run exceeds SINGLE_RUN_S; runs
    of milliseconds repeat until they add up to MIN_TIMED_S (at most MAX_RUNS), as a median of 3 of them carries
    the machine's noise.

    The CPU time (this process) is reported beside the wall time: on a shared machine it excludes the time the
    process waited for a core, which the wall time includes.
    """
    walls, cpus, result = [], [], None
    while len(walls) < repeats or (sum(walls) < MIN_TIMED_S and len(walls) < MAX_RUNS):
        start, cpu = time.perf_counter(), time.process_time()
        result = run()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
        if walls[-1] > SINGLE_RUN_S:
            break
    return statistics.median(walls), statistics.median(cpus), result, len(walls)


def _sweep(case: Case, path: str, method: str, integrator: str, run, tolerances, repeats: int,
           log=lambda message: None, tick=lambda: None) -> list[dict]:
    """The rows of one path and integrator over ``tolerances`` (stopping at a failure or past CAP_S);
    ``tick()`` once at the end (the study's progress bar counts sweeps)."""
    rows = []
    for rtol in tolerances:
        atol = ATOL_FACTOR * rtol
        wall, cpu, (ok, message, states, stats), runs = _timed(lambda rtol=rtol, atol=atol: run(integrator, rtol, atol), repeats)
        err = case.error(ok, states)
        row = {"scene": case.name, "method": method, "modes": list(case.counts), "path": path,
               "integrator": integrator, "rtol": rtol, "atol": atol, "wall_s": wall, "cpu_s": cpu, "runs": runs,
               "err_max_u2": err, "ok": ok, "message": message,
               "nfev": int(stats.get("nfev", 0)), "njev": int(stats.get("njev", 0)), "nlu": int(stats.get("nlu", 0))}
        if "n_accepted" in stats:
            row["steps"] = int(stats["n_accepted"])
        rows.append(row)
        log(f"  {path:22s} {integrator:7s} rtol {rtol:7.0e}  {wall:9.4f} s  err {err if err is None else f'{err:.2e}'}")
        if wall > CAP_S or not ok:
            break
    tick()
    return rows


def _tolerances(integrator: str) -> tuple[float, ...]:
    """The rtol grid of an integrator's sweep: the same for every path that uses the integrator."""
    return {"native": NATIVE_TOLERANCES, "rodas": NATIVE_TOLERANCES, "radau": RADAU_TOLERANCES,
            "dop853": EXPLICIT_TOLERANCES}.get(integrator, TOLERANCES)


def run_case(case: Case, quick: bool, repeats: int, lambdify: bool, explicit: bool = False,
             log=lambda message: None, tick=lambda: None) -> tuple[list[dict], dict, dict]:
    from .baselines import HandBaseline, LambdifyBaseline

    rows: list[dict] = []
    notes: dict[str, str] = {}
    runners = {f"project:{b}": (lambda i, r, a, b=b: case.project(b, i, r, a)) for b in ("c", "numpy")}
    paths = list(PROJECT_PATHS)
    if explicit and case.counts == STUDY[case.name][0]:
        paths.append(("c", "dop853"))
    for backend, integrator in paths:
        rows += _sweep(case, f"project:{backend}", "mixed", integrator, runners[f"project:{backend}"],
                       _tolerances(integrator), repeats, log, tick)
    notes["explicit"] = ("rk45 skipped; dop853 only with --explicit, at rtol 1e-6 and the default counts: the stiff "
                         "axial modes limit its step by stability (~6e5 rhs calls, ~90 s per run)")
    hand = HandBaseline(case.scene, case.counts)
    case.setup["hand_setup_s"] = hand.setup_s
    runners["baseline:hand-numpy"] = lambda i, r, a: hand.integrate(case.t_out, i, r, a, TIMEOUT_S)
    for integrator in BASELINE_INTEGRATORS:
        rows += _sweep(case, "baseline:hand-numpy", "mixed", integrator, runners["baseline:hand-numpy"],
                       _tolerances(integrator), repeats, log, tick)
    if quick:
        notes["lambdify"] = "skipped in --quick (~10 s setup and ~2.6 ms per call: the full study runs it)"
    elif lambdify and max(case.counts) <= 6:
        from ...pipeline import kernel

        meta = kernel("mixed", case.counts, backend="numpy").meta  # the general kernel: its parameters name every symbol
        log("  lambdify baseline: derive, substitute, lambdify (no CSE)")
        lam = LambdifyBaseline(case.scene, case.counts, meta)
        runners["baseline:sympy-lambdify"] = lambda i, r, a: lam.integrate(case.t_out, i, r, a, LAMBDIFY_TIMEOUT_S)
        case.setup["lambdify_setup_s"] = lam.setup_s
        notes["lambdify_expression_chars"] = str(lam.chars)
        # ~2.6 ms per call at n = 5: one repeat, at the grid's two points around the error target
        rows += _sweep(case, "baseline:sympy-lambdify", "mixed", "radau", runners["baseline:sympy-lambdify"],
                       (1e-4, 5e-5), 1, log)
    elif lambdify:
        notes["lambdify"] = ("skipped above n = 6: the substituted f without CSE grows ~n^4 in size; at n = 5 one "
                             "call already costs ~2.6 ms, and one solve takes minutes beyond that")
    return rows, notes, runners


def side_by_side(runs: dict, rounds: int) -> dict:
    """Median wall and CPU times of runs timed alternately: ``runs`` maps a name to (callable, runs per round).
    In round r the callables take turns, one run each per pass, starting from the r-th (so no row always
    follows the same one), until each has had its count. The machine's drift (up to 2x within minutes on a
    shared machine) then reaches all of them alike, where the sweeps time one path after another."""
    names = list(runs)
    times = {name: ([], []) for name in names}
    for r in range(rounds):
        order = names[r % len(names):] + names[:r % len(names)]
        for k in range(max(count for _, count in runs.values())):
            for name in order:
                run, count = runs[name]
                if k >= count:
                    continue
                start, cpu = time.perf_counter(), time.process_time()
                run()
                times[name][0].append(time.perf_counter() - start)
                times[name][1].append(time.process_time() - cpu)
    return {name: {"wall_s": statistics.median(w), "cpu_s": statistics.median(c), "runs": len(w)}
            for name, (w, c) in times.items()}


def _candidates(rows, prefix: str, integrators=None, target: float = ERROR_TARGET) -> list[dict]:
    """The rows that meet ``target`` and whose sweep time is within SIDE_WITHIN of the best such row: the sweep
    ranks them with its noise, so the headline re-times them all."""
    fits = _fits(rows, prefix, target, integrators)
    best = min((r["wall_s"] for r in fits), default=None)
    return [r for r in fits if r["wall_s"] <= SIDE_WITHIN * best]


def _side_by_side_rows(runners: dict, slow_rows: list[dict], fast_rows: list[dict],
                       log=lambda message: None) -> dict | None:
    """The fastest of ``slow_rows`` against the fastest of ``fast_rows``, all re-timed side by side (each row
    re-run at its rtol and atol): per round one run of each slow row and, of each fast row, as many as fit
    in the time of a slow run (at most SIDE_FAST_MAX)."""
    slow_rows = [r for r in slow_rows if r["path"] in runners]
    fast_rows = [r for r in fast_rows if r["path"] in runners]
    if not slow_rows or not fast_rows:
        return None
    label = lambda r: f"{r['path']}+{r['integrator']}@{r['rtol']:g}"
    run = lambda r: (lambda: runners[r["path"]](r["integrator"], r["rtol"], r["atol"]))
    slow_wall = min(r["wall_s"] for r in slow_rows)
    per_round = lambda r: max(1, min(SIDE_FAST_MAX, int(slow_wall / max(r["wall_s"], 1e-9))))
    rounds = SIDE_ROUNDS if slow_wall <= SINGLE_RUN_S else 3
    runs = {label(r): (run(r), 1) for r in slow_rows}
    runs.update({label(r): (run(r), per_round(r)) for r in fast_rows})
    log(f"  side by side, {rounds} rounds: {', '.join(runs)}")
    times = side_by_side(runs, rounds)
    slow = min(slow_rows, key=lambda r: times[label(r)]["wall_s"])
    fast = min(fast_rows, key=lambda r: times[label(r)]["wall_s"])
    ts, tf = times[label(slow)], times[label(fast)]
    keys = ("path", "integrator", "rtol", "err_max_u2")
    return {"slow": {k: slow[k] for k in keys}, "fast": {k: fast[k] for k in keys},
            "slow_wall_s": ts["wall_s"], "fast_wall_s": tf["wall_s"], "slow_cpu_s": ts["cpu_s"],
            "fast_cpu_s": tf["cpu_s"], "slow_runs": ts["runs"], "fast_runs": tf["runs"],
            "ratio": ts["wall_s"] / tf["wall_s"], "ratio_cpu": _ratio(ts, tf, "cpu_s"), "rounds": rounds, "times": times}


def _fits(rows, prefix: str, target: float = ERROR_TARGET, integrators=None) -> list[dict]:
    """The rows of the paths starting with ``prefix`` (and of ``integrators``) with err <= ``target``."""
    return [r for r in rows if r["path"].startswith(prefix) and r["err_max_u2"] is not None
            and r["err_max_u2"] <= target and (integrators is None or r["integrator"] in integrators)]


def _best(rows, prefix: str, target: float = ERROR_TARGET, integrators=None, key: str = "wall_s") -> dict | None:
    fits = _fits(rows, prefix, target, integrators)
    return min(fits, key=lambda r: r[key]) if fits else None


def _ratio(slow: dict | None, fast: dict | None, key: str = "wall_s") -> float | None:
    return slow[key] / fast[key] if slow and fast and fast[key] > 0 else None


def wall_at_error(rows, target: float = ERROR_TARGET, key: str = "wall_s") -> float | None:
    """A path's cost at error ``target``, by log-log interpolation between the sweep's two points that bracket it
    (the sweep is a decade or two apart; the threshold rule would charge a path for its next point below)."""
    pts = sorted((r["err_max_u2"], r[key]) for r in rows if r["err_max_u2"] is not None and r["err_max_u2"] > 0)
    for (e_lo, w_lo), (e_hi, w_hi) in pairwise(pts):
        if e_lo <= target <= e_hi:
            s = (math.log(target) - math.log(e_lo)) / (math.log(e_hi) - math.log(e_lo))
            return math.exp(math.log(w_lo) + s * (math.log(w_hi) - math.log(w_lo)))
    return None


def interpolated(rows, target: float = ERROR_TARGET, key: str = "wall_s") -> dict:
    """Per path (path+integrator): cost at ``target``; and best baseline / best project at ``target``."""
    groups: dict[str, list] = {}
    for r in rows:
        groups.setdefault(f"{r['path']}+{r['integrator']}", []).append(r)
    costs = {k: wall_at_error(v, target, key) for k, v in groups.items()}
    best = lambda prefix: min((c for k, c in costs.items() if k.startswith(prefix) and c is not None), default=None)
    base, proj = best("baseline:"), best("project:")
    compiled = min((costs[f"project:c+{i}"] for i in COMPILED if costs.get(f"project:c+{i}")), default=None)
    scipy_c = min((c for k, c in costs.items()
                   if k.startswith("project:c+") and k.split("+")[1] not in COMPILED and c), default=None)
    return {"cost_at_target": costs, "speedup": base / proj if base and proj else None,
            "compiled_vs_scipy_c": scipy_c / compiled if scipy_c and compiled else None}


def _cpu() -> dict:
    """The CPU's model, core count and widest vector extension (Linux): the ratios depend on them, because the
    interpreted baseline and the compiled loops do not slow down alike from one CPU to another
    (docs/benchmarks.md compares two machines)."""
    try:
        text = Path("/proc/cpuinfo").read_text(errors="replace")
    except OSError:
        return {}
    fields = [line.split(":", 1) for line in text.splitlines() if ":" in line]
    values = lambda key: [value.strip() for name, value in fields if name.strip() == key]
    model, flags = values("model name")[:1], set(" ".join(values("flags")[:1]).split())
    simd = next((s for s in ("avx512f", "avx2", "sse2") if s in flags), "")
    return {"cpu": model[0] if model else "", "cores": len(values("processor")), "simd": simd}


def machine() -> dict:
    """Python, platform and CPU of this run (every benchmark JSON records them)."""
    import platform

    return {"python": platform.python_version(), "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(), **_cpu()}


def study(quick: bool = False, repeats: int = 3, lambdify: bool = True, explicit: bool = False, partial=None,
          cases=None, log=None) -> dict:
    """The work-precision rows of the cases (default: the study's four, or the first with ``quick``) and the
    headline ratios, re-timed side by side; ``partial`` keeps what is measured as it goes; ``log(message)``
    reports progress."""
    log = log or (lambda message: None)

    order = [(scene, STUDY[scene][w]) for scene, w in (ORDER[:1] if quick else ORDER)] if cases is None else cases
    result = {"rows": [], "speedup_at_1e-6": {}, "summary": {}, "cases": [],
              "settings": {"tolerances": list(TOLERANCES), "radau_tolerances": list(RADAU_TOLERANCES),
                           "native_tolerances": list(NATIVE_TOLERANCES),
                           "atol_factor": ATOL_FACTOR, "repeats": repeats, "error_target_m": ERROR_TARGET,
                           "dt_out": 0.01, "quick": quick, "cap_s": CAP_S, "single_run_s": SINGLE_RUN_S,
                           "min_timed_s": MIN_TIMED_S, "max_runs": MAX_RUNS,
                           "timeout_s": TIMEOUT_S, "lambdify_timeout_s": LAMBDIFY_TIMEOUT_S},
              "machine": machine()}
    bar = task("bench", len(order) * (len(PROJECT_PATHS) + len(BASELINE_INTEGRATORS)), "sweeps")
    swept = [0]

    def tick() -> None:
        swept[0] += 1
        bar.update(swept[0])

    for scene_name, counts in order:
        counts = tuple(counts)
        which = 0 if counts == STUDY.get(scene_name, ((),))[0] else 1
        log(f"{scene_name} {counts}")
        case = Case(scene_name, counts, log)
        bar.update(swept[0])
        rows, notes, runners = run_case(case, quick, repeats, lambdify, explicit, log, tick)
        result["rows"] += rows
        key = f"{scene_name}@{','.join(map(str, counts))}"
        best_base, best_proj = _best(rows, "baseline:"), _best(rows, "project:")
        best_compiled = _best(rows, "project:c", integrators=COMPILED)
        best_scipy_c = _best(rows, "project:c", integrators=("radau", "bdf", "lsoda"))
        pick = lambda r, keys=("path", "integrator", "rtol", "wall_s", "cpu_s", "err_max_u2"): r and {k: r[k] for k in keys}
        summary = {
            "best_baseline": pick(best_base), "best_project": pick(best_proj), "best_scipy_c": pick(best_scipy_c),
            "best_compiled": pick(best_compiled),
            # the same ratios from the sweeps' own timings (one path after another)
            "speedup_at_1e-6_sweep": _ratio(best_base, best_proj),
            "compiled_vs_scipy_c_at_1e-6_sweep": _ratio(best_scipy_c, best_compiled),
            "side_by_side": {},
        }
        pairs = (("speedup_at_1e-6", _candidates(rows, "baseline:"), _candidates(rows, "project:")),
                 ("compiled_vs_scipy_c_at_1e-6", _candidates(rows, "project:c", ("radau", "bdf", "lsoda")),
                  _candidates(rows, "project:c", COMPILED)))
        for name, slow, fast in pairs:
            sbs = _side_by_side_rows(runners, slow, fast, log)
            summary["side_by_side"][name] = sbs
            summary[name] = sbs and sbs["ratio"]
            summary[f"{name}_cpu"] = sbs and sbs["ratio_cpu"]
        summary["interpolated_at_1e-6"] = interpolated(rows)
        summary["interpolated_at_1e-6_cpu"] = interpolated(rows, key="cpu_s")
        result["summary"][key] = summary
        if which == 0:
            result["speedup_at_1e-6"][scene_name] = summary["speedup_at_1e-6"]
        result["cases"].append({"scene": scene_name, "modes": list(counts), "setup": case.setup,
                                "reference": case.reference, "notes": notes, "summary": summary})
        if partial is not None:  # a long run keeps what it has measured; --from-json renders it
            write_json(partial, result, sort_keys=True)
    bar.close()
    return result
