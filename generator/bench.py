"""Work-precision study: run time against error (``python -m generator bench``), and per-call kernel costs.

For each scene and mode count the study integrates the paper's 0-30 s run along every path (backend x
integrator) over a sweep of tolerances, and measures

* wall time: the median of ``--repeats`` runs (more for runs of milliseconds) of the integration alone, with the
  kernel already loaded (generation, compilation and loading are reported separately, under ``setup``);
* error: max |u2 - u2_ref| over the output grid (dt_out = 0.01 s), where u2_ref is the same model solved by the
  native Radau at rtol 1e-12; its change from rtol 1e-11 is reported to show that it has converged, and its
  distance from the compiled Rodas5P at rtol 1e-10 checks it with another method (with ``--explicit``, scipy's
  DOP853 gives a third).

The baselines (``baselines``) run in the same process, side by side. ``--kernels`` measures instead the cost of
one call of rhs and jac (C from C, C from Python, generated numpy, the hand form), the generation and compile
time against n, the native path's wall time against n, and the start-up time of the run path.
Only the standard library is imported at module top: the command line imports this module on every command.
"""
from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path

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


class WallTimeExceeded(Exception):
    """Raised from a right-hand side once a run has exceeded its wall-time cap."""

    def __init__(self):
        super().__init__(f"CPU-time cap {TIMEOUT_S:g} s exceeded")


def with_deadline(fun, seconds: float):
    """``fun`` that raises WallTimeExceeded when called more than ``seconds`` after the wrapper was made."""
    deadline = time.process_time() + seconds  # CPU time: on a shared machine, waiting for a core is not work

    def call(*args):
        if time.process_time() > deadline:
            raise WallTimeExceeded()
        return fun(*args)

    return call



def add_arguments(parser) -> None:
    parser.add_argument("--quick", action="store_true", help="only the cantilever at its default counts (minutes)")
    parser.add_argument("--json", default=None, help="write the rows as JSON to FILE (default: OUT/bench.json)")
    parser.add_argument("--out", default="bench-output", help="directory for the table, JSON and figures")
    parser.add_argument("--repeats", type=int, default=3, help="runs per point; the median is reported (>= 1)")
    parser.add_argument("--no-lambdify", action="store_true", help="skip the sympy.lambdify baseline")
    parser.add_argument("--explicit", action="store_true", help="add scipy DOP853 at rtol 1e-6 (~90 s per scene)")
    parser.add_argument("--kernels", action="store_true",
                        help="instead: per-call costs, generation/compile time and wall time against n, start-up")
    parser.add_argument("--timeout", type=float, default=None, help=f"CPU-time cap per scipy run in s (default {TIMEOUT_S:g})")
    parser.add_argument("--sizes", default="2,3,5,8,10,20", help="with --kernels: the n of counts n,n,n,n")
    parser.add_argument("--forms", default="unrolled,tables",
                        help="with --kernels: kernel forms to measure (unrolled runs only up to --unrolled-max)")
    parser.add_argument("--unrolled-max", type=int, default=10,
                        help="with --kernels: largest n for the unrolled form (n = 20 takes ~4 min to build)")
    parser.add_argument("--from-json", nargs="+", default=None, metavar="FILE",
                        help="re-render the table and figures of earlier runs' JSON (merged) without running anything")
    parser.add_argument("--cases", default=None, metavar="SCENE:MU1,MU2,NU1,NU2;...",
                        help="run only these cases, e.g. 'cantilever:10,10,10,10' (default: the study's four)")


def main(args) -> int:
    from .errors import InputError

    if args.repeats < 1:
        raise InputError(f"--repeats: must be at least 1, got {args.repeats}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.kernels:
        try:
            sizes = sorted({int(s) for s in args.sizes.split(",")})
        except ValueError:
            raise InputError(f"--sizes: expected integers like 2,3,5, got {args.sizes!r}") from None
        forms = [f.strip() for f in args.forms.split(",") if f.strip()]
        bad = [f for f in forms if f not in ("unrolled", "tables")]
        if bad or not forms:
            raise InputError(f"--forms: expected unrolled and/or tables, got {args.forms!r}")
        result = kernel_study(sizes, args.repeats, partial=out / "kernels.partial.json", forms=forms,
                              unrolled_max=args.unrolled_max)
        _write(out, args.json or out / "kernels.json", result, kernel_tables(result))
        return 0
    if args.from_json:
        parts = [json.loads(Path(f).read_text()) for f in args.from_json]
        result = parts[0]
        for extra in parts[1:]:
            for k in ("rows", "cases"):
                result[k] += extra.get(k, [])
            result.get("speedup_at_1e-6", {}).update({k: v for k, v in extra.get("speedup_at_1e-6", {}).items()
                                                      if k not in result.get("speedup_at_1e-6", {})})
        if "per_call" in result:
            (out / "kernels.md").write_text(kernel_tables(result))
        else:
            for case in result["cases"]:  # recompute the derived figures (older JSON may lack some)
                rows = [r for r in result["rows"] if r["scene"] == case["scene"] and r["modes"] == case["modes"]]
                case["summary"]["interpolated_at_1e-6"] = interpolated(rows)
                case["summary"]["interpolated_at_1e-6_cpu"] = interpolated(rows, key="cpu_s")
                result["summary"][f"{case['scene']}@{','.join(map(str, case['modes']))}"] = case["summary"]
            if args.json:
                Path(args.json).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
            (out / "bench.md").write_text(tables(result))
            plot(result, out)
        return 0
    if args.timeout is not None:
        global TIMEOUT_S
        TIMEOUT_S = float(args.timeout)
    cases = None
    if args.cases:
        from .scene import parse_counts

        try:
            cases = [(c.split(":")[0].strip(), parse_counts(c.split(":")[1]).as_tuple()) for c in args.cases.split(";")]
        except IndexError:
            raise InputError(f"--cases: expected SCENE:MU1,MU2,NU1,NU2, got {args.cases!r}") from None
    result = study(quick=args.quick, repeats=args.repeats, lambdify=not args.no_lambdify, explicit=args.explicit,
                   partial=out / "bench.partial.json", cases=cases)
    _write(out, args.json or out / "bench.json", result, tables(result))
    plot(result, out)
    return 0


def _write(out: Path, json_path, result: dict, markdown: str) -> None:
    Path(json_path).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    (out / ("kernels.md" if "per_call" in result else "bench.md")).write_text(markdown)
    print(markdown)
    print(f"wrote {json_path} and {out}", file=sys.stderr)


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------------- one case
class Case:
    """A scene at one set of counts: its kernels (loaded once), parameter array, output grid and reference."""

    def __init__(self, scene_name: str, counts):
        import numpy as np

        from .kernel import load_kernel
        from .params import parameter_values
        from .scene import Counts, builtin, with_counts
        from .simulate import output_times

        self.scene = with_counts(builtin(scene_name), Counts(*counts))
        self.name, self.counts = scene_name, tuple(counts)
        self.setup: dict[str, float] = {}
        self.kernels = {}
        for backend in ("c", "numpy"):  # specialised to the scene: what `simulate` runs by default
            start = time.perf_counter()
            self.kernels[backend] = load_kernel("mixed", self.counts, backend, self.scene, specialize=True)
            self.setup[f"{backend}_kernel_load_s"] = time.perf_counter() - start
        self.par = parameter_values(self.kernels["c"].meta, self.scene)
        self.t_out = output_times(self.scene.t_end, 0.01)
        self._np = np
        self.reference = self._reference()

    def u2(self, rows):
        out, k, par, inputs = self._np.empty(2), self.kernels["c"], self.par, self.scene.motion.inputs
        return self._np.array([k.out(y, inputs(t), par, out)[1] for t, y in zip(self.t_out, rows)])

    def error(self, ok: bool, rows) -> float | None:
        if not ok or len(rows) != len(self.t_out):
            return None
        return float(self._np.max(self._np.abs(self.u2(rows) - self.u2_ref)))

    def project(self, backend: str, integrator: str, rtol: float, atol: float):
        import dataclasses

        from .simulate import integrate

        kernel = self.kernels[backend]
        if integrator not in COMPILED:  # the scipy paths get a wall-time cap (checked in each rhs call)
            kernel = dataclasses.replace(kernel, rhs=with_deadline(kernel.rhs, TIMEOUT_S))
        try:
            ok, message, _, rows, stats = integrate(kernel, self.scene, self.par, self.t_out, integrator, rtol, atol)
        except WallTimeExceeded as exc:
            return False, str(exc), self._np.empty((0, kernel.states)), {}
        return ok, message, rows, stats

    def _reference(self) -> dict:
        """u2_ref from the native Radau at rtol 1e-12; its change from rtol 1e-11 (self-convergence), and its
        distance from the compiled Rodas5P at rtol 1e-10, a different method (independent check).

        scipy's Radau is no practical second reference here: it took 141 s at rtol 1e-10 (5 modes); a further
        independent check is DOP853 at rtol 1e-6 in the full study (rows ``project:c dop853``).
        """
        _log(f"reference {self.name} {self.counts}: native Radau at rtol {REF_RTOL:g} and {10 * REF_RTOL:g}, "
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


def _sweep(case: Case, path: str, method: str, integrator: str, run, tolerances, repeats: int) -> list[dict]:
    rows = []
    for rtol in tolerances:
        atol = ATOL_FACTOR * rtol
        wall, cpu, (ok, message, states, stats), runs = _timed(lambda: run(integrator, rtol, atol), repeats)
        err = case.error(ok, states)
        row = {"scene": case.name, "method": method, "modes": list(case.counts), "path": path,
               "integrator": integrator, "rtol": rtol, "atol": atol, "wall_s": wall, "cpu_s": cpu, "runs": runs,
               "err_max_u2": err, "ok": ok, "message": message,
               "nfev": int(stats.get("nfev", 0)), "njev": int(stats.get("njev", 0)), "nlu": int(stats.get("nlu", 0))}
        if "n_accepted" in stats:
            row["steps"] = int(stats["n_accepted"])
        rows.append(row)
        _log(f"  {path:22s} {integrator:7s} rtol {rtol:7.0e}  {wall:9.4f} s  err {err if err is None else f'{err:.2e}'}")
        if wall > CAP_S or not ok:
            break
    return rows


def _tolerances(integrator: str) -> tuple[float, ...]:
    """The rtol grid of an integrator's sweep: the same for every path that uses the integrator."""
    return {"native": NATIVE_TOLERANCES, "rodas": NATIVE_TOLERANCES, "radau": RADAU_TOLERANCES,
            "dop853": EXPLICIT_TOLERANCES}.get(integrator, TOLERANCES)


def run_case(case: Case, quick: bool, repeats: int, lambdify: bool, explicit: bool = False) -> tuple[list[dict], dict]:
    from .baselines import HandBaseline, LambdifyBaseline

    rows: list[dict] = []
    notes: dict[str, str] = {}
    runners = {f"project:{b}": (lambda i, r, a, b=b: case.project(b, i, r, a)) for b in ("c", "numpy")}
    paths = list(PROJECT_PATHS)
    if explicit and case.counts == STUDY[case.name][0]:
        paths.append(("c", "dop853"))
    for backend, integrator in paths:
        rows += _sweep(case, f"project:{backend}", "mixed", integrator, runners[f"project:{backend}"],
                       _tolerances(integrator), repeats)
    notes["explicit"] = ("rk45 skipped; dop853 only with --explicit, at rtol 1e-6 and the default counts: the stiff "
                         "axial modes limit its step by stability (~6e5 rhs calls, ~90 s per run)")
    hand = HandBaseline(case.scene, case.counts)
    case.setup["hand_setup_s"] = hand.setup_s
    runners["baseline:hand-numpy"] = lambda i, r, a: hand.integrate(case.t_out, i, r, a, TIMEOUT_S)
    for integrator in BASELINE_INTEGRATORS:
        rows += _sweep(case, "baseline:hand-numpy", "mixed", integrator, runners["baseline:hand-numpy"],
                       _tolerances(integrator), repeats)
    if quick:
        notes["lambdify"] = "skipped in --quick (~10 s setup and ~2.6 ms per call: the full study runs it)"
    elif lambdify and max(case.counts) <= 6:
        from .kernel import kernel_sources

        meta = kernel_sources("mixed", case.counts)[0]  # the general kernel: its parameter list names every symbol
        _log("  lambdify baseline: derive, substitute, lambdify (no CSE)")
        lam = LambdifyBaseline(case.scene, case.counts, meta)
        runners["baseline:sympy-lambdify"] = lambda i, r, a: lam.integrate(case.t_out, i, r, a, LAMBDIFY_TIMEOUT_S)
        case.setup["lambdify_setup_s"] = lam.setup_s
        notes["lambdify_expression_chars"] = str(lam.chars)
        # ~2.6 ms per call at n = 5: one repeat, at the grid's two points around the error target
        rows += _sweep(case, "baseline:sympy-lambdify", "mixed", "radau", runners["baseline:sympy-lambdify"],
                       (1e-4, 5e-5), 1)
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


def _side_by_side_rows(runners: dict, slow_rows: list[dict], fast_rows: list[dict]) -> dict | None:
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
    _log(f"  side by side, {rounds} rounds: {', '.join(runs)}")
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
    for (e_lo, w_lo), (e_hi, w_hi) in zip(pts, pts[1:]):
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


def study(quick: bool = False, repeats: int = 3, lambdify: bool = True, explicit: bool = False, partial=None,
          cases=None) -> dict:
    import platform

    order = [(scene, STUDY[scene][w]) for scene, w in (ORDER[:1] if quick else ORDER)] if cases is None else cases
    result = {"rows": [], "speedup_at_1e-6": {}, "summary": {}, "cases": [],
              "settings": {"tolerances": list(TOLERANCES), "radau_tolerances": list(RADAU_TOLERANCES),
                           "native_tolerances": list(NATIVE_TOLERANCES),
                           "atol_factor": ATOL_FACTOR, "repeats": repeats, "error_target_m": ERROR_TARGET,
                           "dt_out": 0.01, "quick": quick, "cap_s": CAP_S, "single_run_s": SINGLE_RUN_S,
                           "min_timed_s": MIN_TIMED_S, "max_runs": MAX_RUNS,
                           "timeout_s": TIMEOUT_S, "lambdify_timeout_s": LAMBDIFY_TIMEOUT_S},
              "machine": {"python": platform.python_version(), "platform": platform.platform(),
                          "processor": platform.processor() or platform.machine(), **_cpu()}}
    for scene_name, counts in order:
        counts = tuple(counts)
        which = 0 if counts == STUDY.get(scene_name, ((),))[0] else 1
        _log(f"{scene_name} {counts}")
        case = Case(scene_name, counts)
        rows, notes, runners = run_case(case, quick, repeats, lambdify, explicit)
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
            sbs = _side_by_side_rows(runners, slow, fast)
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
            Path(partial).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    return result


# ------------------------------------------------------------------------------------------- reporting
def _fmt(x, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def _either(d: dict, *keys):
    """The first of ``keys`` present in ``d`` (JSON of earlier runs names some figures differently)."""
    return next((d[k] for k in keys if k in d), None)


def tables(result: dict) -> str:
    settings = result["settings"]
    timing = f"median of {settings['repeats']} runs (s)"
    if "min_timed_s" in settings:
        timing += f", or of more for short runs, at least {settings['min_timed_s']:g} s in all (column runs)"
    lines = ["# Work-precision study", "",
             f"Error: max |u2 - u2_ref| (m) over 0-30 s at dt_out = 0.01 s; wall: {timing}; "
             f"atol = {settings['atol_factor']:g} * rtol.", ""]
    machine = result.get("machine", {})
    if machine.get("cpu"):
        lines += [f"Machine: {machine['cpu']}, {machine.get('cores', '?')} cores, {machine.get('simd') or 'no'} "
                  f"vector extension; Python {machine.get('python', '?')}.", ""]
    for case in result["cases"]:
        key = f"{case['scene']}@{','.join(map(str, case['modes']))}"
        ref, s = case["reference"], case["summary"]
        reference = (f"Reference: native Radau at rtol {ref['rtol']:g} ({ref['native_wall_s']:.3g} s); peak u2 "
                     f"{ref['peak_u2']:.4f} m; |rtol 1e-12 - rtol 1e-11|: {_fmt(ref['native_vs_native_rtol_1e-11'], '.2e')} m")
        if "rodas_vs_reference" in ref:
            reference += (f"; Rodas5P (another method) at rtol {ref['rodas_rtol']:g}: "
                          f"{_fmt(ref['rodas_vs_reference'], '.2e')} m")
        lines += [f"## {case['scene']}, counts {', '.join(map(str, case['modes']))}", "", reference + ".", "",
                  "Setup (one-time, s): " + ", ".join(f"{k} {v:.3g}" for k, v in case["setup"].items()), ""]
        sbs = (s.get("side_by_side") or {}).get("speedup_at_1e-6")
        how = (f"the rows near each side's best re-timed side by side ({len(sbs.get('times', {}))} rows, "
               f"alternately): {sbs['slow']['integrator']} at rtol {sbs['slow']['rtol']:g}, {sbs['slow_wall_s']:.4g} s "
               f"({sbs['slow_runs']} runs), against {sbs['fast']['integrator']} at rtol {sbs['fast']['rtol']:g}, "
               f"{sbs['fast_wall_s']:.4g} s ({sbs['fast_runs']} runs)" if sbs else "from the sweeps")
        compiled = _either(s, "compiled_vs_scipy_c_at_1e-6", "native_vs_scipy_c_at_1e-6")
        compiled_cpu = _either(s, "compiled_vs_scipy_c_at_1e-6_cpu", "native_vs_scipy_c_at_1e-6_cpu")
        text = (f"Speedup at err <= 1e-6 m (best baseline / best project; {how}): "
                f"**{_fmt(s['speedup_at_1e-6'], '.0f')}x**; the best compiled time loop vs the project's scipy "
                f"path with the C rhs: **{_fmt(compiled, '.1f')}x** (by CPU time: "
                f"{_fmt(s['speedup_at_1e-6_cpu'], '.0f')}x and {_fmt(compiled_cpu, '.1f')}x).")
        if sbs:
            text += (f" From the sweeps' own timings: {_fmt(s.get('speedup_at_1e-6_sweep'), '.0f')}x and "
                     f"{_fmt(_either(s, 'compiled_vs_scipy_c_at_1e-6_sweep', 'native_vs_scipy_c_at_1e-6_sweep'), '.1f')}x.")
        ip, ipc = s.get("interpolated_at_1e-6") or {}, s.get("interpolated_at_1e-6_cpu") or {}
        lines += [text, "",
                  f"Interpolated to err = 1e-6 m on each path's curve (log-log between bracketing points): speedup "
                  f"**{_fmt(ip.get('speedup'), '.0f')}x** (CPU {_fmt(ipc.get('speedup'), '.0f')}x); compiled vs scipy+C "
                  f"**{_fmt(_either(ip, 'compiled_vs_scipy_c', 'native_vs_scipy_c'), '.1f')}x** "
                  f"(CPU {_fmt(_either(ipc, 'compiled_vs_scipy_c', 'native_vs_scipy_c'), '.1f')}x).", ""]
        for k, v in case["notes"].items():
            lines.append(f"- {k}: {v}")
        lines += ["", "| path | integrator | rtol | wall (s) | CPU (s) | err u2 (m) | nfev | njev | nlu | runs |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in result["rows"]:
            if f"{r['scene']}@{','.join(map(str, r['modes']))}" != key:
                continue
            err = _fmt(r["err_max_u2"], ".2e") if r["ok"] else f"failed: {r['message']}"
            lines.append(f"| {r['path']} | {r['integrator']} | {r['rtol']:.0e} | {r['wall_s']:.4g} | {r['cpu_s']:.4g} | {err} | "
                         f"{r['nfev']} | {r['njev']} | {r['nlu']} | {r['runs']} |")
        lines.append("")
    return "\n".join(lines)


def plot(result: dict, out: Path) -> list[Path]:
    """One log-log figure of error against wall time per case, one curve per path and integrator."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for case in result["cases"]:
        key = (case["scene"], case["modes"])
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        curves: dict[str, list] = {}
        for r in result["rows"]:
            if (r["scene"], r["modes"]) == key and r["err_max_u2"] is not None:
                curves.setdefault(f"{r['path'].split(':')[1]}+{r['integrator']}", []).append(r)
        for label, rs in curves.items():
            style = "-o" if "project" in rs[0]["path"] else "--s"
            ax.loglog([r["wall_s"] for r in rs], [max(r["err_max_u2"], 1e-16) for r in rs], style, ms=4, label=label)
        ax.axhline(ERROR_TARGET, color="grey", lw=0.8, ls=":")
        ax.set_xlabel("wall time (s), median of repeated runs")
        ax.set_ylabel("max |u2 - u2_ref| (m)")
        ax.set_title(f"{case['scene']}, mixed, counts {','.join(map(str, case['modes']))}: 0-30 s")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        path = out / f"work_precision_{case['scene'].replace('-', '_')}_{'_'.join(map(str, case['modes']))}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


# ------------------------------------------------------------------------------------------- --kernels
HARNESS_C = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
void PREFIX_rhs(const double *y, const double *u, const double *par, double *out);
void PREFIX_jac(const double *y, const double *u, const double *par, double *out);
/* thread CPU time: on a shared machine, time spent waiting for a core is not the kernel's cost */
static double now(void) { struct timespec ts; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); return ts.tv_sec + 1e-9 * ts.tv_nsec; }
static int cmp(const void *a, const void *b) { double x = *(const double *)a, y = *(const double *)b; return (x > y) - (x < y); }
/* usage: harness FILE NSTATES NPAR REPEATS: FILE holds y (NSTATES), u (6), par (NPAR) as doubles */
int main(int argc, char **argv) {
    int n = atoi(argv[2]), np = atoi(argv[3]), reps = atoi(argv[4]);
    double *buf = malloc(sizeof(double) * (n + 6 + np)), *out = malloc(sizeof(double) * n * n), sink = 0.0, t[64];
    FILE *fh = fopen(argv[1], "rb");
    if (!fh || fread(buf, sizeof(double), n + 6 + np, fh) != (size_t)(n + 6 + np)) return 1;
    fclose(fh);
    for (int which = 0; which < 2; which++) {
        long iters = 1;
        for (;;) { /* calibrate: about 20 ms per repeat */
            double t0 = now();
            for (long k = 0; k < iters; k++) { buf[0] += 1e-300; if (which) PREFIX_jac(buf, buf + n, buf + n + 6, out); else PREFIX_rhs(buf, buf + n, buf + n + 6, out); sink += out[0]; }
            if (now() - t0 > 0.02) break;
            iters *= 2;
        }
        for (int r = 0; r < reps && r < 64; r++) {
            double t0 = now();
            for (long k = 0; k < iters; k++) { buf[0] += 1e-300; if (which) PREFIX_jac(buf, buf + n, buf + n + 6, out); else PREFIX_rhs(buf, buf + n, buf + n + 6, out); sink += out[0]; }
            t[r] = (now() - t0) / iters;
        }
        qsort(t, reps, sizeof(double), cmp);
        printf("%s %.6g\n", which ? "jac_ns" : "rhs_ns", 1e9 * t[reps / 2]);
    }
    fprintf(stderr, "sink %g\n", sink);
    return 0;
}
"""


def c_from_c(source: str, prefix: str, y, u, par, repeats: int = 7) -> dict[str, float]:
    """ns per call of rhs and jac, called from a C loop (the kernel in its own translation unit, same flags)."""
    import subprocess
    import tempfile

    import numpy as np

    from . import build

    cc = build.find_compiler()
    flags = [f for f in build.effective_cflags() if f not in ("-shared", "-fPIC")]
    with tempfile.TemporaryDirectory(prefix="beamgen-harness-") as tmp:
        tmp = Path(tmp)
        (tmp / "kernel.c").write_text(source)
        (tmp / "harness.c").write_text(HARNESS_C.replace("PREFIX", prefix))
        np.concatenate([y, u, par]).astype(np.float64).tofile(tmp / "data.bin")
        exe = tmp / "harness"
        subprocess.run([cc, *flags, "-o", str(exe), str(tmp / "harness.c"), str(tmp / "kernel.c"), "-lm"],
                       check=True, capture_output=True, text=True)
        res = subprocess.run([str(exe), str(tmp / "data.bin"), str(len(y)), str(len(par)), str(repeats)],
                             check=True, capture_output=True, text=True)
    return {k: float(v) for k, v in (line.split() for line in res.stdout.split("\n") if line)}


def _per_call_python(fn, repeats: int = 7, min_s: float = 0.02) -> float:
    """CPU ns per call of ``fn()`` (thread time, as the C harness): median over repeats of a calibrated loop."""
    clock = time.thread_time
    iters = 1
    while True:
        start = clock()
        for _ in range(iters):
            fn()
        if clock() - start > min_s:
            break
        iters *= 2
    times = []
    for _ in range(repeats):
        start = clock()
        for _ in range(iters):
            fn()
        times.append((clock() - start) / iters)
    return 1e9 * statistics.median(times)


def _state(n_states: int, seed: int = 1):
    import numpy as np

    return 0.01 * np.random.default_rng(seed).standard_normal(n_states)


def kernel_study(sizes, repeats: int = 3, partial=None, forms=("unrolled", "tables"), unrolled_max: int = 10) -> dict:
    """Generation + compile time, per-call costs and the compiled loops' wall time against n (counts n,n,n,n).

    Each kernel form is measured side by side at each n (the unrolled form only up to ``unrolled_max``).
    """
    import os
    import tempfile

    import numpy as np

    from . import build
    from .hand import HandModel
    from .kernel import load_kernel, with_hashes, write_to_source_cache
    from .params import parameter_values
    from .scene import Counts, builtin, with_counts
    from .simulate import integrate, output_times

    user_cache = os.environ.get("BEAMGEN_CACHE_DIR")
    fresh = tempfile.mkdtemp(prefix="beamgen-bench-cache-")
    os.environ["BEAMGEN_CACHE_DIR"] = fresh  # generation and compilation measured on an empty cache
    generation, per_call, scaling = [], [], []
    try:
        from .emit import generate

        for n in sizes:
            counts = (n, n, n, n)
            scene = with_counts(builtin("cantilever"), Counts(*counts))
            hand = HandModel(scene, "mixed", counts) if n in (3, 5, 10, 20) else None
            for form in forms:
                if form == "unrolled" and n > unrolled_max:
                    continue
                _log(f"n = {n} ({form}): generate")
                start = time.perf_counter()
                kernel, files = generate("mixed", counts, form=form)
                gen_s = time.perf_counter() - start
                files = with_hashes(files)
                write_to_source_cache(kernel.name, files)
                start = time.perf_counter()
                build.build_library(files[f"{kernel.name}.c"], kernel.name)
                compile_s = time.perf_counter() - start
                generation.append({"n": n, "form": form, "states": 4 * n, "generate_s": gen_s, "compile_s": compile_s,
                                   "ops": kernel.meta["ops"], "c_bytes": len(files[f"{kernel.name}.c"])})
                _log(f"  generate {gen_s:.2f} s, compile {compile_s:.2f} s, ops {kernel.meta['ops']}")

                kc = load_kernel("mixed", counts, "c", form=form)
                par = parameter_values(kc.meta, scene)
                y, u = _state(kc.states), scene.motion.inputs(7.0)
                source = files[f"{kernel.name}.c"]
                cost = {"n": n, "form": form, "states": kc.states,
                        **{f"c_from_c_{k}": v for k, v in c_from_c(source, kc.prefix, y, u, par).items()}}
                if hand is not None:
                    kn = load_kernel("mixed", counts, "numpy", form=form)
                    rhs_out, jac_out = np.empty(kc.states), np.empty(kc.states ** 2)
                    cost["c_from_python_rhs_ns"] = _per_call_python(lambda: kc.rhs(y, u, par, rhs_out))
                    cost["c_from_python_jac_ns"] = _per_call_python(lambda: kc.jac(y, u, par, jac_out))
                    cost["numpy_rhs_ns"] = _per_call_python(lambda: kn.rhs(y, u, par, rhs_out))
                    cost["numpy_jac_ns"] = _per_call_python(lambda: kn.jac(y, u, par, jac_out))
                    cost["hand_rhs_ns"] = _per_call_python(lambda: hand.rhs(y, u))
                    # the hand form has no Jacobian: forward differences cost 1 + 2n right-hand sides (scipy's num_jac)
                    cost["hand_fd_jac_ns"] = (1 + kc.states) * cost["hand_rhs_ns"]
                    cost["hand_vs_c_rhs_maxdiff"] = float(np.max(np.abs(hand.rhs(y, u) - kc.rhs(y, u, par))))
                per_call.append(cost)
                _log("  per call: " + ", ".join(f"{k} {v:.4g}" for k, v in cost.items() if k.endswith("_ns")))

                t_out = output_times(scene.t_end, 0.01)
                for integrator in COMPILED:
                    walls, cpus, res = [], [], None
                    for _ in range(max(repeats, 3)):
                        start, cpu = time.perf_counter(), time.thread_time()
                        res = integrate(kc, scene, par, t_out, integrator, 1e-6, 1e-9)
                        walls.append(time.perf_counter() - start)
                        cpus.append(time.thread_time() - cpu)
                    stats = res[4]
                    wall = statistics.median(walls)
                    cpu = statistics.median(cpus)
                    row = {"n": n, "form": form, "integrator": integrator, "states": kc.states, "wall_s": wall,
                           "cpu_s": cpu, "ok": res[0],
                           "peak_u2": float(min(kc.out(yk, scene.motion.inputs(tk), par)[1]
                                                for tk, yk in zip(t_out, res[3]))),
                           **{k: stats[k] for k in ("n_accepted", "n_rejected", "nfev", "njev", "nlu")}}
                    row["rhs_share"] = stats["nfev"] * cost["c_from_c_rhs_ns"] * 1e-9 / cpu  # both CPU times
                    row["jac_share"] = stats["njev"] * cost["c_from_c_jac_ns"] * 1e-9 / cpu
                    scaling.append(row)
                    _log(f"  {integrator} rtol 1e-6: {wall:.4f} s, {stats}")
                if partial is not None:  # keep what is measured
                    Path(partial).write_text(json.dumps({"per_call": per_call, "generation": generation,
                                                         "scaling": scaling}, indent=1) + "\n")
    finally:
        if user_cache is None:
            os.environ.pop("BEAMGEN_CACHE_DIR", None)
        else:
            os.environ["BEAMGEN_CACHE_DIR"] = user_cache
    fit = {}
    slope = lambda ns, values: float(np.polyfit(np.log(np.array(ns, dtype=float)),
                                                np.log(np.array(values, dtype=float)), 1)[0])
    for form in forms:
        gens = [g for g in generation if g["form"] == form]
        costs = [c for c in per_call if c["form"] == form]
        if len(costs) < 2:
            continue
        ns = [c["n"] for c in costs]
        for key, values in (("generate_s", [g["generate_s"] for g in gens]), ("compile_s", [g["compile_s"] for g in gens]),
                            ("c_rhs_ns", [c["c_from_c_rhs_ns"] for c in costs]),
                            ("c_jac_ns", [c["c_from_c_jac_ns"] for c in costs])):
            fit[f"{form}:{key}"] = slope(ns, values)
        for integrator in COMPILED:  # keys without the integrator are the Radau loop's (as before Rodas5P)
            rows = [r for r in scaling if r["form"] == form and r.get("integrator", "native") == integrator]
            tag = form if integrator == "native" else f"{form}+{integrator}"
            attempts = [r["n_accepted"] + r["n_rejected"] for r in rows]
            for key, values in (("wall_s", [r["wall_s"] for r in rows]), ("cpu_s", [r["cpu_s"] for r in rows]),
                                ("per_step_cpu_s", [r["cpu_s"] / max(a, 1) for r, a in zip(rows, attempts)]),
                                ("steps", attempts)):
                fit[f"{tag}:{key}"] = slope([r["n"] for r in rows], values)
    return {"per_call": per_call, "generation": generation, "scaling": scaling, "exponents": fit,
            "startup": startup_study(), "sizes": list(sizes), "forms": list(forms)}


def startup_study(runs: int = 5) -> dict:
    """Whole-process time of the run path with a ready kernel, and the heavy modules it imports."""
    import subprocess

    exe = sys.executable
    commands = {"simulate": [exe, "-m", "generator", "simulate", "cantilever", "--out", "/dev/null", "--quiet"],
                "import_simulate": [exe, "-c", "import generator.simulate"],
                "python_bare": [exe, "-c", "pass"],
                "import_numpy": [exe, "-c", "import numpy"]}
    out: dict = {}
    for name, cmd in commands.items():
        subprocess.run(cmd, check=True, capture_output=True)  # warm-up (and a ready kernel for simulate)
        walls = []
        for _ in range(runs):
            start = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            walls.append(time.perf_counter() - start)
        out[f"{name}_s"] = statistics.median(walls)
    res = subprocess.run([exe, "-X", "importtime", *commands["simulate"][1:]], capture_output=True, text=True)
    top = []
    for line in res.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[0].startswith("import time:") and not parts[2].startswith("  "):
            try:
                top.append((parts[2].strip(), int(parts[1]) / 1e6))
            except ValueError:
                continue
    top.sort(key=lambda x: -x[1])
    out["top_level_imports_s"] = dict(top[:12])
    probe = ("import sys; from generator.cli import main; main(['simulate', 'cantilever', '--out', '/dev/null', "
             "'--quiet']); print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = subprocess.run([exe, "-c", probe], capture_output=True, text=True, check=True).stdout.split()
    out["heavy_loaded"] = [m for m in ("numpy", "scipy", "sympy", "jinja2", "matplotlib", "mpmath") if m in loaded]
    return out


def kernel_tables(result: dict) -> str:
    lines = ["# Kernel costs", "", "## Per call (CPU ns), mixed counts n,n,n,n, cantilever parameters", "",
             "| n | form | states | C from C rhs | C from C jac | C from Python rhs | C from Python jac | numpy rhs | "
             "numpy jac | hand rhs | hand FD jac | hand / C-from-C (rhs) |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in result["per_call"]:
        g = lambda k: _fmt(c.get(k), ".4g")
        ratio = c["hand_rhs_ns"] / c["c_from_c_rhs_ns"] if "hand_rhs_ns" in c else None
        lines.append(f"| {c['n']} | {c.get('form', 'unrolled')} | {c['states']} | {g('c_from_c_rhs_ns')} | {g('c_from_c_jac_ns')} | "
                     f"{g('c_from_python_rhs_ns')} | {g('c_from_python_jac_ns')} | {g('numpy_rhs_ns')} | "
                     f"{g('numpy_jac_ns')} | {g('hand_rhs_ns')} | {g('hand_fd_jac_ns')} | {_fmt(ratio, '.0f')} |")
    lines += ["", "## Generation and compilation (fresh cache)", "",
              "| n | form | states | generate (s) | compile (s) | ops rhs | ops jac | C source (kB) |",
              "|---|---|---|---|---|---|---|---|"]
    for g in result["generation"]:
        lines.append(f"| {g['n']} | {g.get('form', 'unrolled')} | {g['states']} | {g['generate_s']:.3g} | {g['compile_s']:.3g} | {g['ops']['rhs']} | "
                     f"{g['ops']['jac']} | {g['c_bytes'] / 1e3:.0f} |")
    lines += ["", "## The compiled loops (native: Radau IIA; rodas: Rodas5P), 0-30 s cantilever, rtol 1e-6, atol 1e-9", "",
              "| n | form | loop | states | wall (s) | CPU (s) | steps | rejected | nfev | njev | nlu | rhs share | jac share | peak u2 (m) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["scaling"]:
        lines.append(f"| {r['n']} | {r.get('form', 'unrolled')} | {r.get('integrator', 'native')} | {r['states']} | "
                     f"{r['wall_s']:.4g} | {r['cpu_s']:.4g} | {r['n_accepted']} | {r['n_rejected']} | "
                     f"{r['nfev']} | {r['njev']} | {r['nlu']} | {r['rhs_share']:.0%} | {r['jac_share']:.0%} | "
                     f"{_fmt(r.get('peak_u2'), '.6f')} |")
    lines += ["", "Fitted exponents p (quantity ~ n^p): " +
              ", ".join(f"{k} {v:.2f}" for k, v in result["exponents"].items()), "", "## Start-up", ""]
    s = result["startup"]
    lines += [f"- `python -m generator simulate cantilever --out /dev/null` (ready kernel): {s['simulate_s']:.3f} s",
              f"- `python -c \"import generator.simulate\"`: {s['import_simulate_s']:.3f} s; "
              f"`import numpy`: {s['import_numpy_s']:.3f} s; bare interpreter: {s['python_bare_s']:.3f} s",
              "- heavy packages loaded by a simulate run: " + ", ".join(s["heavy_loaded"]),
              "- top-level imports (cumulative s): " + ", ".join(f"{k} {v:.3f}" for k, v in s["top_level_imports_s"].items()), ""]
    return "\n".join(lines)
