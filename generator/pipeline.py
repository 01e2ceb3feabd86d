"""Kernels on demand, and the runs built on them: the layer that joins code generation and the runtime.

A kernel is looked up by the runtime first (generated/, then the source cache); code generation runs only on a
miss, and its files are cached. So a run whose kernel is ready never imports SymPy or jinja2 (codegen is
imported inside :func:`kernel_sources`, on the miss path alone). ``generator.api`` re-exports these functions as
the public API; the studies use them from here.
"""
from __future__ import annotations

import json
import warnings
from typing import Callable

from .contract import (as_features, build_seconds, check_fits, driven_name, general_cannot_run, is_spatial, kernel_name, resolve_form,
                       scene_features, scene_tag, with_hashes)
from .errors import BeamgenWarning, InputError
from .names import DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_RTOL, check_choice
from .progress import about, build_notice, notice

#: Kernels generated in this process, kept when the cache cannot be written (the numpy fallback must not
#: generate the same kernel again).
_FRESH: dict[str, dict[str, str]] = {}

#: The time of a run on the scene's specialised kernel over its time on the general kernel: the cantilever's
#: 30 s spin-up at 5,5,5,5 and the default tolerances, CPU seconds, median of 61 interleaved pairs
#: (docs/benchmarks.md, "The first run of an own scene"). What the notice of a run on the general kernel says
#: the specialised one gains.
SPECIALISED_RUN_RATIO = 0.79

#: The specialised kernels whose absence a notice has named in this process (one notice each, not one a run).
_NOTIFIED: set[str] = set()


def _counts(method: str, counts, field: str = "counts") -> tuple[int, int, int, int]:
    """Validated (mu1, mu2, nu1, nu2). The methods other than the mixed ones have no strain counts: their
    (mu1, mu2) stand, and nu1, nu2 follow them (a kernel of theirs records zeros there)."""
    from .contract import STRAIN_COUNT_METHODS
    from .model.scene import counts_from

    if method not in STRAIN_COUNT_METHODS and isinstance(counts, (list, tuple)) and len(counts) in (2, 4):
        counts = (counts[0], counts[1], counts[0], counts[1])
    if method not in STRAIN_COUNT_METHODS and isinstance(counts, (list, tuple)) and len(counts) == 7:
        counts = (counts[0], counts[1], counts[0], counts[1], counts[4], counts[5], counts[4])
    return counts_from(counts, field).as_tuple()


def mode_counts(method: str, modes, counts) -> tuple[tuple[int, int, int, int] | None, str]:
    """(the validated mode counts or None, the keyword they came as) of a call given ``modes=``, the documented
    name (the command line's ``--modes``), or ``counts=``, its alias; an error names the keyword used. Both given
    must be the same counts."""
    given = [(_counts(method, value, field), field) for field, value in (("modes", modes), ("counts", counts))
             if value is not None]
    if len(given) == 2 and given[0][0] != given[1][0]:
        raise InputError(f"modes: given as modes={given[0][0]} and as counts={given[1][0]} (counts is another "
                         "name for modes): give one")
    return given[0] if given else (None, "modes")


def _scene(scene):
    """A Scene, or the scene a built-in name or TOML path names."""
    from .model.scene import Scene, load_scene

    return scene if isinstance(scene, Scene) else load_scene(scene)


def kernel_sources(method: str = "mixed", modes=None, *, counts=None, scene=None, specialize: bool = False,
                   form: str = "auto", features=(), on_generate: Callable[[str], None] | None = None,
                   on_c_source: Callable[[str, str], None] | None = None
                   ) -> tuple[dict, dict[str, str], str]:
    """(meta, {"c": text, "py": text}, where) of a kernel at ``modes`` (``counts`` is another name for it):
    ``where`` is "generated" or "cache" for a valid copy found by the runtime, or "fresh" when it was generated
    now (``on_generate(name)`` is called first) and stored in the source cache. On that path
    ``on_c_source(name, c)`` is called as soon as the C source exists (``codegen.emit.generate_system``). The
    kernel is derived with ``features`` (names of contract.FEATURES) and those the ``scene`` needs
    (``contract.scene_features``)."""
    from .runtime import cache

    check_choice("method", method)
    check_choice("form", form)
    counts, _ = mode_counts(method, modes, counts)
    if counts is None:
        if scene is None:
            raise InputError("modes: give the mode counts, or a scene to take them from")
        counts = _counts(method, scene.counts)
    if specialize and scene is None:
        raise InputError("scene: a specialised kernel needs the scene it is specialised to")
    form = resolve_form(method, counts, form)
    features = as_features(features) | (scene_features(scene) if scene is not None else frozenset())
    name = kernel_name(method, counts, scene_tag(scene) if specialize else None, form, features)
    found = cache.find_sources(name)
    if found is not None:
        return found
    if name not in _FRESH:
        if on_generate is not None:
            on_generate(name)
        generate_s, compile_s = build_seconds(form, counts)
        steps = "derive, generate and compile" if on_c_source is not None else "derive and generate"
        build_notice(f"building kernel {name} (first use: {steps}",
                     generate_s + (compile_s if on_c_source is not None else 0.0))
        from .codegen.emit import generate as _generate

        if form == "unrolled" and resolve_form(method, counts) != "unrolled":
            faster = ("the tables form builds in seconds" if is_spatial(counts) else
                      "the quadrature form builds in seconds and runs faster")
            warnings.warn(f"generating the unrolled form of {name}; above this many coordinates it takes minutes "
                          f"({faster})", BeamgenWarning, stacklevel=2)
        _FRESH[name] = with_hashes(_generate(method, counts, scene=scene if specialize else None, form=form,
                                             on_c_source=on_c_source, features=features).files)
    files = _FRESH[name]
    try:
        cache.store(name, files)
    except OSError as exc:
        warnings.warn(f"cannot write the kernel source cache {cache.source_cache_dir()}: {exc.strerror}",
                      BeamgenWarning, stacklevel=2)
    return (*_from_files(name, files), "fresh")


def _from_files(name: str, files: dict[str, str]) -> tuple[dict, dict[str, str]]:
    """(meta, {"c": text, "py": text}) of a kernel's generated files."""
    return json.loads(files[f"{name}.json"]), {"c": files[f"{name}.c"], "py": files[f"{name}.py"]}


def ready_sources(name: str, needed_by: str) -> tuple[dict, dict[str, str]]:
    """(meta, sources) of the kernel ``name`` that already exists: in generated/, the source cache, or made in this
    process; else InputError naming what needs it."""
    from .runtime import cache

    found = cache.find_sources(name)
    if found is not None:
        return found[0], found[1]
    if name in _FRESH:
        return _from_files(name, _FRESH[name])
    raise InputError(f"kernel {name}: its sources are not in generated/ or the source cache, which {needed_by} needs")


def driven_sources(base_meta: dict, base_sources: dict[str, str]) -> tuple[dict, dict[str, str], str]:
    """(meta, sources, where) of the driven hub's kernel over a base kernel (``kernel_sources``'s result), found
    as any kernel is or generated now (the hub row's derivation, generator/codegen/emit_driven.py) and cached."""
    from .runtime import cache

    name = driven_name(base_meta["kernel"])
    found = cache.find_sources(name)
    if found is not None and found[0].get("driven", {}).get("base", {}).get("sha256") == base_meta.get("sha256"):
        return found
    if name not in _FRESH:
        build_notice(f"building kernel {name} (first use: derive the hub row and compile", 5.0)
        from .codegen.emit_driven import generate_driven

        _FRESH[name] = with_hashes(generate_driven(base_meta, base_sources["c"]))
    files = _FRESH[name]
    try:
        cache.store(name, files)
    except OSError as exc:
        warnings.warn(f"cannot write the kernel source cache {cache.source_cache_dir()}: {exc.strerror}",
                      BeamgenWarning, stacklevel=2)
    return (*_from_files(name, files), "fresh")


def driven_kernel(method: str = "mixed", modes=None, *, counts=None, scene=None, specialize: bool = False,
                  backend: str = "c", form: str = "auto", features=()):
    """The driven hub's kernel over the kernel :func:`kernel` gives for the same arguments (docs/physics.md §12)."""
    from .runtime.kernel import load as _load

    check_choice("backend", backend)
    base_meta, base_sources, _ = kernel_sources(method, modes, counts=counts, scene=scene, specialize=specialize,
                                                form=form, features=features)
    meta, sources, _ = driven_sources(base_meta, base_sources)
    return _load(meta, sources, backend)


def hub_kernel_for(run_kernel):
    """The driven kernel whose hub terms give the root loads of a run of ``run_kernel``: itself when driven, else
    the driven kernel over it (derived and compiled on first use, then cached)."""
    from .runtime.kernel import load as _load

    if "driven" in run_kernel.meta:
        return run_kernel
    meta, sources, _ = driven_sources(*ready_sources(run_kernel.name, "the root loads"))
    return _load(meta, sources, run_kernel.backend)


def _prescribed_only(scene, what: str) -> None:
    if scene.driven:
        raise InputError(f"{what}: the scene {scene.name} drives its hub ([hub], [drive]); its natural frequencies "
                         "with the hub are the poles of its linear model (linearize SCENE, docs/control.md)")


def base_kernel_of(hub_kernel):
    """The prescribed-motion kernel a driven kernel holds (its sources found as any kernel's are), loaded on the
    same backend."""
    from .runtime.kernel import load as _load

    meta, sources = ready_sources(hub_kernel.meta["driven"]["base"]["kernel"], f"the driven kernel {hub_kernel.name}")
    return _load(meta, sources, hub_kernel.backend)


def linearize(scene, *, about: str = "rest", omega: float | None = None, inputs=None, outputs=None,
              method: str = "mixed", modes=None, counts=None, backend: str = "c", specialize: bool | str = "auto",
              form: str = "auto"):
    """A, B, C, D of ``scene`` about the rest state or the steady spin (``about="steady"`` at ``omega`` rad/s, by
    default a constant profile's Omega_s): ``generator.analysis.linearize.LinearModel``, whose
    ``state_space()`` is a ``scipy.signal.StateSpace`` and ``control()`` a named ``control.StateSpace``. Inputs and
    outputs by name (analysis/linearize.py; default: all outputs, and the torque or omega_dot with the base's
    acceleration). The Jacobians are the generated kernels' (docs/control.md)."""
    from .analysis.frequencies import kernel_dynamics, steady_state
    from .analysis.linearize import ABOUT, linear_model
    from .checks import finite
    from .model.scene import counts_from, with_counts
    from .runtime.params import kernel_parameters

    scene = _scene(scene)
    method = check_choice("method", method)
    if about not in ABOUT:
        raise InputError(f"about: {about!r} is not one of {', '.join(ABOUT)}")
    counts, _ = mode_counts(method, modes, counts)
    if counts is not None:
        scene = with_counts(scene, counts_from(counts))
    if about == "steady":
        if omega is None:
            if scene.motion.profile != "constant" or scene.driven:
                raise InputError("omega: --about steady needs the spin rate (--omega W), or a scene whose [motion] "
                                 "profile is constant")
            omega = scene.motion.Omega_s
        omega = finite("omega", omega)
    elif omega is not None:
        raise InputError("omega: the rest state has no spin rate; use --about steady with --omega")
    run_kernel = kernel_for_run(scene, method, backend=backend, specialize=specialize, form=form)
    if scene.driven:
        hub, base = run_kernel, None
        prescribed = base_kernel_of(hub) if about == "steady" else None
        par_base = None
    else:
        hub, base = hub_kernel_for(run_kernel), run_kernel
        prescribed = base
        par_base = kernel_parameters(base.meta, scene)
    par_hub = kernel_parameters(hub.meta, scene)
    steady_q = None
    if about == "steady":
        from dataclasses import replace

        plain = replace(scene, drive=None)  # the steady state of the beam at the spin rate, a prescribed motion's
        state = steady_state(kernel_dynamics(prescribed, plain), omega, scene.beam.L)
        steady_q = state.q
    return linear_model(hub, scene, par_hub, base=base, par_base=par_base, about=about, omega=omega,
                        steady_q=steady_q, inputs=inputs, outputs=outputs)


def kernel(method: str = "mixed", modes=None, *, counts=None, scene=None, specialize: bool = False,
           backend: str = "c", form: str = "auto", features=(), on_generate: Callable[[str], None] | None = None):
    """The kernel of ``method`` at ``modes`` (mu1, mu2, nu1, nu2; default: the scene's; ``counts`` is another name
    for it), specialised to ``scene`` if asked, with ``features`` and those the scene needs: from generated/ or the
    source cache when a valid copy exists, else generated now and cached (:func:`kernel_sources`).
    ``backend="c"`` raises ``generator.runtime.build.BuildError`` without a compiler."""
    from .runtime.kernel import load as _load

    check_choice("backend", backend)
    compiling = _EarlyBuild() if backend == "c" else None
    try:
        meta, sources, _ = kernel_sources(method, modes, counts=counts, scene=scene, specialize=specialize,
                                          form=form, features=features, on_generate=on_generate,
                                          on_c_source=compiling)
    finally:
        if compiling is not None:
            compiling.join()
    return _load(meta, sources, backend)


class _EarlyBuild:
    """Compiles a fresh kernel's C source in a thread while code generation prints its numpy source (the
    compiler is a subprocess, so the two share the cores). The build lands in the library cache, where the
    load that follows finds it; a failed build is left for that load to report."""

    def __init__(self) -> None:
        self._thread = None

    def __call__(self, name: str, c_source: str) -> None:
        import threading

        from .runtime.build import build_library

        def build() -> None:
            try:
                build_library(c_source, name)  # no expected_s: the build notice covered the compile
            except Exception:  # noqa: BLE001 -- the load compiles again and raises with the compiler's message
                pass

        self._thread = threading.Thread(target=build, name=f"beamgen-build-{name}", daemon=True)
        self._thread.start()

    def join(self) -> None:
        if self._thread is not None:
            self._thread.join()


def specialised_ready(scene, method: str = "mixed", counts=None, form: str = "auto") -> bool:
    """Whether the sources of ``scene``'s specialised kernel exist (generated/, the source cache, or made in this
    process): then it costs a run no more than the general kernel, whose sources are as ready at best."""
    from .runtime import cache

    counts = _counts(method, scene.counts if counts is None else counts)
    name = kernel_name(method, counts, scene_tag(scene), resolve_form(method, counts, form), scene_features(scene))
    return name in _FRESH or cache.find_sources(name) is not None


def choose_specialize(scene, method: str = "mixed", counts=None, form: str = "auto",
                      specialize: bool | str = "auto") -> bool:
    """Whether a run of ``scene`` uses the kernel specialised to it (True) or the general kernel (False).
    ``specialize`` True or False decides; ``"auto"`` is the policy of a first result in seconds:

    1. the specialised kernel when its sources are ready (:func:`specialised_ready`);
    2. else the general kernel, where it can run the scene (``contract.general_cannot_run``): built once for each
       (method, counts, features) and cached, and for the paper's method at its default counts committed in
       generated/, so a new scene compiles at most, and derives nothing. One notice line (once per process and
       scene) says so, how to build the specialised kernel, and what that gains (:data:`SPECIALISED_RUN_RATIO`);
    3. else the specialised kernel, built as on a miss.

    Generating the general kernel costs less than the specialised one even where neither is ready (4.1 against
    4.9 s of CPU at 5,5,5,5, 9.5 against 14.0 s at 8,8,8,8, a scene with a tip mass), so step 2 does not ask
    whether the general kernel is ready."""
    if specialize in (True, False):
        return bool(specialize)
    if specialize != "auto":
        raise InputError(f"specialize: True, False or 'auto', got {specialize!r}")
    counts = _counts(method, scene.counts if counts is None else counts)
    resolved = resolve_form(method, counts, form)
    if specialised_ready(scene, method, counts, form) or general_cannot_run(resolved, scene) is not None:
        return True
    features = scene_features(scene)
    special = kernel_name(method, counts, scene_tag(scene), resolved, features)
    if special not in _NOTIFIED:
        _NOTIFIED.add(special)
        general = kernel_name(method, counts, None, resolved, features)
        generate_s, compile_s = build_seconds(resolved, counts)
        notice(f"running on the general kernel {general}; the one specialised to {scene.name} is not built yet: "
               f"--kernel specialised (specialize=True) builds it once, {about(generate_s + compile_s)}, for runs in "
               f"{SPECIALISED_RUN_RATIO:.2f}x the time (the cantilever's at 5,5,5,5)")
    return False


def kernel_for_run(scene, method: str = "mixed", modes=None, *, counts=None, backend: str = "c",
                   specialize: bool | str = True, form: str = "auto", on_generate: Callable[[str], None] | None = None):
    """The kernel a run of ``scene`` uses (at ``modes``, or ``counts``: default the scene's), specialised to it or
    general as ``specialize`` says (True, False, or "auto": :func:`choose_specialize`); the C backend falls back to
    numpy with a warning where no compiler works (or the kernel does not compile)."""
    from .runtime.build import BuildError

    check_choice("backend", backend)
    specialize = choose_specialize(scene, method, mode_counts(method, modes, counts)[0], form, specialize)

    def get(backend: str):
        if scene.driven:  # the hub angle a coordinate: the driven kernel over the same one
            return driven_kernel(method, modes, counts=counts, scene=scene, specialize=specialize, backend=backend,
                                 form=form)
        return kernel(method, modes, counts=counts, scene=scene, specialize=specialize, backend=backend, form=form,
                      on_generate=on_generate)

    if backend == "c":
        try:
            return get("c")
        except BuildError as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            warnings.warn(f"C backend unavailable ({first}); falling back to numpy", BeamgenWarning, stacklevel=2)
    return get("numpy")


def kernels_for_runs(jobs, *, backend: str = "c") -> list[tuple[object, float]]:
    """(kernel, seconds it took to get) of each (scene, method) of ``jobs`` (:func:`kernel_for_run`, specialised), in
    their order, built on a pool of one thread per core (os.cpu_count()): the compilers are subprocesses, so the
    threads share the cores (the demo's ten kernels: docs/benchmarks.md, "Build times").

    The first job of each state count runs before the pool, alone and in order: it builds the time loops its state
    count shares (the longest compile) with its notice, and the jobs of the pool then link them. The pool's notices
    are held per job and printed in the order of the jobs, as each finishes after those before it, so the output
    is the same however the threads ran."""
    import os
    import time
    from concurrent.futures import ThreadPoolExecutor

    from .progress import held_notices

    def timed(scene, method) -> tuple[object, float]:
        start = time.perf_counter()
        got = kernel_for_run(scene, method, backend=backend)
        return got, time.perf_counter() - start

    def held(scene, method) -> tuple[tuple[object, float], list[str]]:
        with held_notices() as lines:
            return timed(scene, method), lines

    out: dict[int, tuple[object, float]] = {}
    first: dict[int, int] = {}  # state count -> the job that builds its loops
    for k, (scene, method) in enumerate(jobs):
        first.setdefault(2 * sum(_counts(method, scene.counts)[:2]), k)
    for k in first.values():
        out[k] = timed(*jobs[k])
    rest = [k for k in range(len(jobs)) if k not in out]
    with ThreadPoolExecutor(max_workers=max(1, min(len(rest), os.cpu_count() or 1))) as pool:
        futures = {k: pool.submit(held, *jobs[k]) for k in rest}
        for k in rest:  # in job order: each job's notices once those before it are out
            out[k], lines = futures[k].result()
            for line in lines:
                notice(line)
    return [out[k] for k in range(len(jobs))]


def simulate(scene, *, method: str | None = None, modes=None, counts=None, backend: str = "c",
             integrator: str | None = None, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
             dt_out: float = DEFAULT_DT_OUT, t_end: float | None = None, energy: bool = False,
             specialize: bool | str = "auto", form: str = "auto", max_deflection: float | None = None, kernel=None,
             progress: Callable[[float], bool | None] | None = None,
             on_generate: Callable[[str], None] | None = None, loads: bool = False, estimate_error: bool = False,
             accuracy: float | None = None):
    """Integrate ``scene`` (a Scene, a built-in name or a TOML path) from rest and sample the output point every
    ``dt_out`` seconds with ``method`` (default mixed) at ``modes`` (mu1, mu2, nu1, nu2; default: the scene's;
    ``counts`` is another name for it), or with a ``kernel`` of the caller's (then its method and counts).
    Returns ``generator.runtime.simulate.SimResult``: ``t``, the columns by name (``result.u1``, ``result.u2``,
    ``result["h"]`` with ``energy``), ``states``, ``stats``, ``ok`` and ``message`` (``result.summary()``: the
    peaks and the cost). ``stats["kernel"]`` names the kernel that ran, ``stats["kernel_kind"]`` says
    "specialised" (to the scene) or "general".

    ``specialize`` picks the kernel: True, the one specialised to the scene (its numbers folded in; built on first
    use); False, the general one; "auto" (default), the specialised one where it is ready, else the general one
    where it can run the scene, with one notice line (:func:`choose_specialize`). The two agree to the integration
    tolerance, not bit for bit.
    A failed or diverged run returns ``ok=False`` with the rows up to ``t_failed``; it does not raise.

    ``progress(t)``, where given, is called with the time reached as the run goes: by the compiled integrators
    (native, rodas) after every 256th accepted step (a few milliseconds apart at the default counts), by scipy's at
    every right-hand side. With a compiled integrator, a true return or Ctrl-C stops the run there: it returns
    ``ok=False``, message ``interrupted``, ``t_failed`` the time reached and the rows so far. The results are the
    same bits with or without a callback.

    ``loads`` adds the root loads (runtime/loads.py): ``torque``, the torque about the spin axis that the drive
    supplies (for a prescribed motion: must supply), and the root's axial force, shear and moment.

    ``estimate_error`` adds the run's estimated error (:func:`error_estimate`) as ``stats["error_estimate"]`` (a
    dict: per output u1, u2 [u3, phi] the ``total`` and its ``modal``, ``integration`` and ``model`` parts as
    shares of the peak) and a line of ``result.summary()``; it costs three or four more runs. ``accuracy`` (a
    share of the peak, 0 < accuracy < 1) picks the counts and tolerances instead (:func:`simulate_to_accuracy`;
    it conflicts with ``modes``, ``counts``, ``kernel``, ``energy``, ``form``, ``specialize`` and ``loads``, and overrides
    rtol, atol): the run it picked, with ``stats["accuracy"]`` (the pick, ``reached``, the candidates tried) and its ``stats["error_estimate"]``."""
    from .model.scene import counts_from, with_counts
    from .runtime.simulate import check_run, run

    scene = _scene(scene)
    check_choice("backend", backend)
    check_choice("form", form)
    if accuracy is not None:
        for name, given in (("modes", modes is not None), ("counts", counts is not None),
                            ("kernel", kernel is not None), ("energy", energy), ("form", form != "auto"),
                            ("specialize", specialize != "auto"), ("loads", loads)):
            if given:  # the search picks these, or its runs ignore them
                raise InputError(f"accuracy: it picks the mode counts, tolerances and kernel; give it or {name}, "
                                 "not both")
        return simulate_to_accuracy(scene, accuracy, method="mixed" if method is None else method, backend=backend,
                                    integrator=integrator, dt_out=dt_out, t_end=t_end,
                                    max_deflection=max_deflection).result
    if kernel is not None:  # a kernel of the caller's: the scene runs at its counts, with its method
        method = kernel.meta["method"] if method is None else method
        if method != kernel.meta["method"]:
            raise InputError(f"method: {method!r}, but the kernel {kernel.name} is of the "
                             f"{kernel.meta['method']} method")
    method = check_choice("method", "mixed" if method is None else method)
    counts, field = mode_counts(method, modes, counts)
    if kernel is not None:
        kernel_counts = _counts(method, kernel.meta["counts"])
        if counts is not None and counts != kernel_counts:
            raise InputError(f"{field}: {counts}, but the kernel {kernel.name} has {kernel_counts}")
        counts = kernel_counts
    if counts is not None:
        scene = with_counts(scene, counts_from(counts))
    t_end = check_run(scene, t_end, dt_out, rtol, atol, integrator, max_deflection)
    if kernel is None:
        kernel = kernel_for_run(scene, method, backend=backend, specialize=specialize, form=form,
                                on_generate=on_generate)
    check_fits(kernel.meta, scene)  # specialised to this scene (if at all), and derived with what it needs
    result = run(kernel, scene, integrator=integrator, rtol=rtol, atol=atol, dt_out=dt_out, t_end=t_end,
                 energy=energy, progress=progress, max_deflection=max_deflection)
    if loads:
        with_loads(result, kernel, scene)
    if estimate_error:
        result.stats["error_estimate"] = error_estimate(result, scene, method, rtol=rtol, atol=atol,
                                                        backend=backend, integrator=integrator, dt_out=dt_out,
                                                        max_deflection=max_deflection).as_dict()
    return result


def with_loads(result, kernel, scene) -> None:
    """Add the root loads' columns (runtime/loads.py: tau and the root's force and moment) to a run's result."""
    from .runtime.loads import root_loads
    from .runtime.params import kernel_parameters

    hub = hub_kernel_for(kernel)
    par_run = kernel_parameters(kernel.meta, scene)
    par_hub = par_run if hub is kernel else kernel_parameters(hub.meta, scene)
    columns = root_loads(kernel, hub, scene, result.t, result.states, par_run, par_hub)
    result.add_columns(columns)


def error_estimate(result, scene, method: str, *, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
                   backend: str = "c", integrator: str | None = None, dt_out: float = DEFAULT_DT_OUT,
                   max_deflection: float | None = None, specialize: bool | str = "auto"):
    """The estimated error of ``result``, a run of ``scene`` (at its counts) with ``method`` and these options
    (``analysis.error_estimate.ErrorEstimate``): its extra runs go through :func:`simulate`, to the time the run
    reached, each on the kernel ``specialize`` picks (generated and cached on a miss)."""
    from .analysis.error_estimate import estimate

    scene = _scene(scene)

    def extra(run_method: str, counts, run_rtol: float, run_atol: float, t_end: float):
        return simulate(scene, method=run_method, modes=counts, backend=backend, integrator=integrator,
                        rtol=run_rtol, atol=run_atol, dt_out=dt_out, t_end=max(t_end, dt_out),
                        max_deflection=max_deflection, specialize=specialize)

    return estimate(result, method, scene.counts.as_tuple(), rtol, atol, extra)


def simulate_to_accuracy(scene, accuracy: float, *, method: str = "mixed", backend: str = "c",
                         integrator: str | None = None, dt_out: float = DEFAULT_DT_OUT, t_end: float | None = None,
                         max_deflection: float | None = None):
    """The cheapest run of ``scene`` with ``method`` whose estimated error (:func:`error_estimate`, every output)
    is at most ``accuracy``, a share of the peak (``analysis.accuracy.choose``: up the ladder of counts, in the
    scene's counts' shape, then down the tolerances): the ``analysis.accuracy.Choice`` (``counts``, ``rtol``,
    ``atol``, ``estimate``, ``reached``, ``result``). Where no rung reaches it, ``reached`` is False and the run
    is the one with the smallest estimate."""
    from .analysis.accuracy import check_accuracy, choose
    from .runtime.simulate import check_run

    scene = _scene(scene)
    target = check_accuracy(accuracy)
    method = check_choice("method", method)
    t_end = check_run(scene, t_end, dt_out, DEFAULT_RTOL, DEFAULT_ATOL, integrator, max_deflection)

    def one(run_method: str, counts, rtol: float, atol: float, end: float):
        return simulate(scene, method=run_method, modes=counts, backend=backend, integrator=integrator, rtol=rtol,
                        atol=atol, dt_out=dt_out, t_end=max(end, dt_out), max_deflection=max_deflection)

    choice = choose(method, scene.counts.as_tuple(), target, one, t_end)
    choice.result.stats["error_estimate"] = choice.estimate.as_dict()
    choice.result.stats["accuracy"] = {k: v for k, v in choice.as_dict().items() if k != "estimate"}
    return choice


def frequencies(scene, *, omega, method: str = "mixed", modes=None, counts=None, count: int | None = None,
                backend: str = "c") -> dict:
    """Natural frequencies about the steady state at each constant spin rate in ``omega`` (rad/s), at ``modes``
    (default: the scene's; ``counts`` is another name for it): the dict
    of ``python -m generator frequencies --json`` (omega, gamma, frequencies, lambda, ...)."""
    from .analysis.frequencies import kernel_dynamics, results_dict, spectra
    from .checks import positive_integer, spin_rates
    from .model.scene import counts_from, with_counts

    scene = _scene(scene)
    _prescribed_only(scene, "frequencies")
    check_choice("method", method)
    counts, _ = mode_counts(method, modes, counts)
    if counts is not None:
        scene = with_counts(scene, counts_from(counts))
    if count is not None:
        positive_integer("count", count)
    omegas = spin_rates("omega", omega)
    dyn = kernel_dynamics(kernel_for_run(scene, method, backend=backend, specialize=False), scene)
    return results_dict(scene, method, scene.counts.as_tuple(), spectra(dyn, omegas, scene.beam.L), count, dyn)
