"""The public Python API: the pipeline's stages as functions, and the runs built on them.

A session chains the four stages, as with PyDy or SymForce::

    import beamgen as bg                                # the package generator, by its documented name
    scene = bg.load_scene("cantilever")                 # model: a validated Scene
    system = bg.derive("mixed", modes=(5, 5, 5, 5))     # symbolic: M qdd = f (Eqs. 19-28)
    code = bg.generate(system, scene)                   # codegen: C and numpy source plus metadata
    kernel = bg.load(code)                              # runtime: compiled, cached, callable
    result = bg.simulate(scene, kernel=kernel)          # t, u1, u2, states, stats, ok, message

or calls :func:`simulate` alone, which finds a ready kernel (generated/ or the cache) and generates one only on
a miss (``generator.pipeline``): it asks the runtime first and calls code generation only when no valid copy
exists, so a ready run never imports SymPy or jinja2. Options are keyword-only, input
errors raise :class:`generator.errors.InputError` (one line naming the field), and notes go through
``warnings`` (:class:`generator.errors.BeamgenWarning`); nothing here prints.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, TextIO

from .errors import InputError
from .names import check_choice
from .pipeline import (_counts, error_estimate, frequencies, kernel, kernel_for_run, kernel_sources, linearize,
                       mode_counts, simulate, simulate_to_accuracy)

__all__ = ["load_scene", "derive", "generate", "load", "simulate", "write_csv", "frequencies", "linearize", "bench",
           "kernel", "kernel_sources", "kernel_for_run", "export_fmu", "error_estimate", "simulate_to_accuracy"]


#: The mode counts (mu1, mu2, nu1, nu2) of :func:`derive` when none are given: the paper's.
DEFAULT_MODES = (5, 5, 5, 5)


# ------------------------------------------------------------------------------------------------ stages
def load_scene(name_or_path: str | Path):
    """A built-in scene (``"cantilever"``, ``"simply-supported"``) or the TOML scene file at a path."""
    from .model.scene import load_scene as _load

    return _load(name_or_path)


def derive(method: str = "mixed", modes=None, *, features=(), counts=None):
    """The symbolic equations of motion M qdd = f of ``method`` at mode counts ``modes`` = (mu1, mu2, nu1, nu2),
    default (5, 5, 5, 5) (``generator.symbolic.derive.DerivedSystem``); nu1, nu2 matter for the mixed method only.
    ``counts`` is another name for ``modes``.

    ``features`` are the derivation features beyond the paper's equations, by name (``generator.contract.
    FEATURES``: ``"tip_inertia"``, a tip body's rotary inertia); ``generator.contract.scene_features(scene)``
    gives those a scene needs. :func:`generate` emits them in every form, and :func:`simulate` refuses a kernel
    without a feature its scene needs."""
    from .contract import as_features
    from .symbolic.derive import derive as _derive

    check_choice("method", method)
    counts, _ = mode_counts(method, modes, counts)
    return _derive(method, counts or _counts(method, DEFAULT_MODES), features=as_features(features))


def generate(system, scene=None, *, form: str = "auto"):
    """C and numpy source of a derived system, with its metadata (``generator.codegen.emit.GeneratedKernel``:
    ``name``, ``meta``, ``files``, ``sources``). With a ``scene`` the kernel is specialised to it: its numbers
    folded in, the inputs it lacks dropped (docs/architecture.md)."""
    from .codegen.emit import generate_system

    check_choice("form", form)
    return generate_system(system, scene, form)


def load(code, *, backend: str = "c"):
    """A callable kernel (``generator.runtime.kernel.RuntimeKernel``) from generated code (the result of
    :func:`generate`, or ``(meta, sources)``); ``backend="c"`` compiles it (cached by content)."""
    from .runtime.kernel import load as _load

    check_choice("backend", backend)
    meta, sources = (code.meta, code.sources) if hasattr(code, "sources") else code
    return _load(meta, sources, backend)


def write_csv(result, target: str | Path | TextIO) -> None:
    """A run's result (:func:`simulate`) as the CSV that ``simulate --out`` writes (docs/cli.md): one header row
    (t,u1,u2[,T,V,h]), then one row per output time, to the file at a path or to an open text stream."""
    from .runtime.simulate import write_csv as _write

    if isinstance(target, (str, Path)) and not Path(target).resolve().parent.is_dir():
        raise InputError(f"target: directory {str(Path(target).parent)!r} does not exist")
    _write(result, target)


def bench(*, quick: bool = True, repeats: int = 3, log: Callable[[str], None] | None = None) -> dict:
    """The work-precision study (``python -m generator bench``): the rows and ``speedup_at_1e-6``.
    ``quick`` runs the cantilever at its default counts only (minutes); the whole study takes about 25 min."""
    from .studies.bench.work_precision import study

    return study(quick=quick, repeats=repeats, log=log)


def export_fmu(scene, out: str | Path, *, fmi: int = 2, method: str = "mixed", modes=None, counts=None,
               kernel: str = "auto", form: str = "auto", portable: bool = False, fields: dict | None = None) -> Path:
    """Write ``scene``'s beam as an FMU to ``out`` (``NAME.fmu``; NAME is its model identifier) for FMI ``fmi``
    (2 or 3), with model exchange and co-simulation in one file, and return its path. ``kernel`` is "auto"
    (simulate's choice, but the general kernel for a constant spin), "specialised" or "general"; ``method``,
    ``modes`` and ``form`` as in :func:`simulate`. The binary is built for this machine's CPU, as the kernels are,
    or with ``portable`` for any x86-64 CPU (both ISA builds, picked at run time). A scene the FMU cannot carry
    raises InputError (one line).
    docs/fmu.md: the inputs, outputs, parameters, frame and units."""
    from .fmu.export import export_fmu as _export

    return _export(scene, out, fmi=fmi, method=method, modes=modes, counts=counts, kernel=kernel, form=form,
                   portable=portable, fields=fields)
