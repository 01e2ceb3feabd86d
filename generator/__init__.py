"""beamgen: a symbolic-to-numeric code generator for flexible beams undergoing large overall motion.

Implements Kim, Hyun & Yoo's mixed-variable mode approximation method and the three methods it is compared
with (naive nonlinear Cartesian, hybrid deformation variables, conventional linear).

The public API (``generator.api``; the README has a worked example)::

    load_scene(name_or_path)          a built-in or TOML scene
    derive(method, counts)            the symbolic equations of motion (features=: terms beyond the paper's)
    generate(system, scene=None)      C and numpy source plus metadata
    load(code, backend="c")           a callable kernel; kernel.bind(scene) gives its rhs(t, y), jac(t, y)
    simulate(scene, method=..., ...)  a run: t, u1, u2, states, stats, ok, message
    write_csv(result, path_or_stream) the run as the CSV that ``simulate`` writes
    frequencies(scene, omega=...)     natural frequencies about the steady state
    bench(quick=True)                 the work-precision study
    reporting(quiet=False, bars=None) a context: build notices (on by default) and progress bars

The names load lazily: ``import generator`` imports neither numpy nor SymPy.
"""
from .version import __version__

__all__ = ["load_scene", "derive", "generate", "load", "simulate", "write_csv", "frequencies", "bench", "kernel",
           "reporting", "InputError", "BeamgenWarning", "__version__"]


def __getattr__(name: str):
    if name in ("InputError", "BeamgenWarning"):
        from . import errors

        return getattr(errors, name)
    if name == "reporting":
        from .progress import reporting

        return reporting
    if name in __all__:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'generator' has no attribute {name!r}")
