"""Per-call kernel costs against n (``python -m generator bench --kernels``): C from C, C from Python, generated
numpy and the hand form; generation and compile time; the compiled loops' run time; and the start-up of a run.
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

from ...files import write_json
from .startup import startup_study
from .work_precision import COMPILED


def c_from_c(source: str, prefix: str, y, u, par, repeats: int = 7) -> dict[str, float]:
    """ns per call of rhs and jac, called from a C loop (the kernel in its own translation unit, same flags)."""
    import subprocess
    import tempfile

    import numpy as np

    from ...paths import runtime_headers
    from ...runtime import build

    cc = build.find_compiler()
    flags = [f for f in build.effective_cflags() if f not in ("-shared", "-fPIC")]
    harness = Path(__file__).with_name("harness.c")
    with tempfile.TemporaryDirectory(prefix="beamgen-harness-") as tmp:
        tmp = Path(tmp)
        (tmp / "kernel.c").write_text(source)
        np.concatenate([y, u, par]).astype(np.float64).tofile(tmp / "data.bin")
        exe = tmp / "harness"
        subprocess.run([cc, *flags, f"-DKERNEL_RHS={prefix}_rhs", f"-DKERNEL_JAC={prefix}_jac", f"-I{runtime_headers()}",
                        "-o", str(exe), str(harness), str(tmp / "kernel.c"), "-lm"],
                       check=True, capture_output=True, text=True)
        res = subprocess.run([str(exe), str(tmp / "data.bin"), str(len(y)), str(len(par)), str(repeats), str(len(u))],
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


def _python_calls(kc, kn, hand, y, u, par) -> dict[str, float]:
    """ns per call from Python: the C kernel's rhs and jac, the numpy kernel's, and the hand form's rhs."""
    import numpy as np

    rhs_out, jac_out = np.empty(kc.states), np.empty(kc.states ** 2)
    return {"c_from_python_rhs_ns": _per_call_python(lambda: kc.rhs(y, u, par, rhs_out)),
            "c_from_python_jac_ns": _per_call_python(lambda: kc.jac(y, u, par, jac_out)),
            "numpy_rhs_ns": _per_call_python(lambda: kn.rhs(y, u, par, rhs_out)),
            "numpy_jac_ns": _per_call_python(lambda: kn.jac(y, u, par, jac_out)),
            "hand_rhs_ns": _per_call_python(lambda: hand.rhs(y, u))}


def _state(n_states: int, seed: int = 1):
    import numpy as np

    return 0.01 * np.random.default_rng(seed).standard_normal(n_states)


def kernel_study(sizes, repeats: int = 3, partial=None, forms=("unrolled", "tables"), unrolled_max: int = 10,
                 log=lambda message: None) -> dict:
    """Generation + compile time, per-call costs and the compiled loops' wall time against n (counts n,n,n,n).

    Each kernel form is measured side by side at each n (the unrolled form only up to ``unrolled_max``).
    """
    import numpy as np

    from ...pipeline import kernel as load_kernel
    from ...codegen.emit import generate
    from ...contract import with_hashes
    from ...model.hand_numpy import HandModel
    from ...model.scene import Counts, builtin, with_counts
    from ...runtime import build, cache
    from ...runtime.params import parameter_values
    from ...runtime.simulate import integrate, output_times
    from ..common import fresh_cache

    generation, per_call, scaling = [], [], []
    with fresh_cache():  # generation and compilation measured on an empty cache
        for n in sizes:
            counts = (n, n, n, n)
            scene = with_counts(builtin("cantilever"), Counts(*counts))
            hand = HandModel(scene, "mixed", counts) if n in (3, 5, 10, 20) else None
            for form in forms:
                if form == "unrolled" and n > unrolled_max:
                    continue
                log(f"n = {n} ({form}): generate")
                start = time.perf_counter()
                kernel = generate("mixed", counts, form=form)
                gen_s = time.perf_counter() - start
                files = with_hashes(kernel.files)
                cache.store(kernel.name, files)
                start = time.perf_counter()
                build.build_library(files[f"{kernel.name}.c"], kernel.name)
                compile_s = time.perf_counter() - start
                generation.append({"n": n, "form": form, "states": 4 * n, "generate_s": gen_s, "compile_s": compile_s,
                                   "ops": kernel.meta["ops"], "c_bytes": len(files[f"{kernel.name}.c"])})
                log(f"  generate {gen_s:.2f} s, compile {compile_s:.2f} s, ops {kernel.meta['ops']}")

                kc = load_kernel("mixed", counts, backend="c", form=form)
                par = parameter_values(kc.meta, scene)
                y, u = _state(kc.states), scene.motion.inputs(7.0)
                source = files[f"{kernel.name}.c"]
                cost = {"n": n, "form": form, "states": kc.states,
                        **{f"c_from_c_{k}": v for k, v in c_from_c(source, kc.prefix, y, u, par).items()}}
                if hand is not None:
                    kn = load_kernel("mixed", counts, backend="numpy", form=form)
                    cost.update(_python_calls(kc, kn, hand, y, u, par))
                    # the hand form has no Jacobian: forward differences cost 1 + 2n right-hand sides (scipy's num_jac)
                    cost["hand_fd_jac_ns"] = (1 + kc.states) * cost["hand_rhs_ns"]
                    cost["hand_vs_c_rhs_maxdiff"] = float(np.max(np.abs(hand.rhs(y, u) - kc.rhs(y, u, par))))
                per_call.append(cost)
                log("  per call: " + ", ".join(f"{k} {v:.4g}" for k, v in cost.items() if k.endswith("_ns")))

                t_out = output_times(scene.t_end, 0.01)
                for integrator in COMPILED:
                    walls, cpus, res = [], [], None
                    for _ in range(max(repeats, 3)):
                        start, cpu = time.perf_counter(), time.thread_time()
                        res = integrate(kc, scene, par, t_out, integrator, 1e-6, 1e-9)
                        walls.append(time.perf_counter() - start)
                        cpus.append(time.thread_time() - cpu)
                    stats = res.stats
                    wall = statistics.median(walls)
                    cpu = statistics.median(cpus)
                    row = {"n": n, "form": form, "integrator": integrator, "states": kc.states, "wall_s": wall,
                           "cpu_s": cpu, "ok": res.ok,
                           "peak_u2": float(min(kc.out(yk, scene.motion.inputs(tk), par)[1]
                                                for tk, yk in zip(t_out, res.rows, strict=True))),
                           **{k: stats[k] for k in ("n_accepted", "n_rejected", "nfev", "njev", "nlu")}}
                    row["rhs_share"] = stats["nfev"] * cost["c_from_c_rhs_ns"] * 1e-9 / cpu  # both CPU times
                    row["jac_share"] = stats["njev"] * cost["c_from_c_jac_ns"] * 1e-9 / cpu
                    scaling.append(row)
                    log(f"  {integrator} rtol 1e-6: {wall:.4f} s, {stats}")
                if partial is not None:  # keep what is measured
                    write_json(partial, {"per_call": per_call, "generation": generation, "scaling": scaling})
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
                                ("per_step_cpu_s", [r["cpu_s"] / max(a, 1) for r, a in zip(rows, attempts, strict=True)]),
                                ("steps", attempts)):
                fit[f"{tag}:{key}"] = slope([r["n"] for r in rows], values)
    return {"per_call": per_call, "generation": generation, "scaling": scaling, "exponents": fit,
            "startup": startup_study(), "sizes": list(sizes), "forms": list(forms)}
