"""beamgen: a symbolic-to-numeric code generator for flexible beams undergoing large overall motion.

Implements Kim, Hyun & Yoo's mixed-variable mode approximation method and the three methods it is compared
with (naive nonlinear Cartesian, hybrid deformation variables, conventional linear).

Import it as ``beamgen`` (``import beamgen as bg``: the same module as ``generator``). The public API
(``generator.api``; the README has a worked example)::

    load_scene(name_or_path)          a built-in or TOML scene
    derive(method, modes)             the symbolic equations of motion (features=: terms beyond the paper's)
    generate(system, scene=None)      C and numpy source plus metadata
    load(code, backend="c")           a callable kernel from generated code
    kernel(method, modes)             the kernel of a method at counts: from generated/, the cache, or built now;
                                      kernel.bind(scene) gives its rhs(t, y), jac(t, y)
    simulate(scene, method=..., ...)  a run: t, u1, u2, states, stats, ok, message; .summary(): peaks and cost
    write_csv(result, path_or_stream) the run as the CSV that ``simulate`` writes
    frequencies(scene, omega=...)     natural frequencies about the steady state
    linearize(scene, about="rest")    A, B, C, D for control (.state_space(), .control(), .write(path))
    bench(quick=True)                 the work-precision study
    export_fmu(scene, "beam.fmu")     the beam as an FMU (FMI 2 or 3, fmi=3; model exchange and co-simulation)
    reporting(quiet=False, bars=None) a context: build notices (on by default) and progress bars
    InputError, BeamgenWarning        bad input (one line naming the field), and the notes given as warnings
    __version__                       the version of the package

The mode counts are ``modes=(mu1, mu2, nu1, nu2)`` everywhere, as ``--modes`` on the command line (``counts=`` is
another name for it). ``scene.replace({"tip.mass": 0.6})`` varies a scene with a sweep's dotted keys.
The names load lazily: ``import generator`` imports neither numpy nor SymPy.
"""
from .version import __version__

__all__ = ["load_scene", "derive", "generate", "load", "kernel", "simulate", "write_csv", "frequencies", "linearize",
           "bench", "export_fmu", "reporting", "InputError", "BeamgenWarning", "__version__"]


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


def __dir__() -> list[str]:
    """The public names (tab completion, ``dir``, ``help``), not the submodules imported so far."""
    return sorted(__all__ + ["__doc__", "__file__", "__name__", "__path__", "__spec__"])
