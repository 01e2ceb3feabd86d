"""A ready kernel, loaded: its four functions called with numpy arrays (no SymPy or jinja2 on this path).

``load(meta, sources, backend)`` takes the files of one kernel (from ``cache.find_sources`` or freshly generated)
and returns a :class:`RuntimeKernel`: the C source compiled (``build``, cached) and bound with the calling
convention of ``abi``, or the numpy source executed as a module. The kernel contract is in docs/architecture.md.
"""
from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..contract import FUNCTIONS, INPUT_NAMES, PLANAR_INPUT_COUNT, ArraySizes, array_sizes, build_seconds, check_fits
from . import build
from .abi import ADDRESS, address, c_function, check

FUNCTION_NAMES = ("rhs", "jac", "out", "energy")


@dataclass(frozen=True)
class BoundKernel:
    """A kernel's functions with one scene's parameter array and motion inputs u(t) bound
    (:meth:`RuntimeKernel.bind`): each is called as ``f(t, y)`` and returns a new array, as scipy's ``solve_ivp``
    calls them; ``jac`` returns the states x states matrix d ydot / d y."""

    rhs: Callable[[float, np.ndarray], np.ndarray]
    jac: Callable[[float, np.ndarray], np.ndarray]
    out: Callable[[float, np.ndarray], np.ndarray]
    energy: Callable[[float, np.ndarray], np.ndarray]
    #: the parameter array bound (read-only)
    par: np.ndarray = field(repr=False)


@dataclass
class RuntimeKernel:
    """The four kernel functions, with outputs written into caller arrays (see docs/architecture.md).

    Each is called as ``f(y, u, par, out=None)`` and returns ``out`` (a new array when None); every argument is
    checked against the kernel's array lengths (``sizes``) on each call, on either backend (``abi.address``).
    A C kernel also carries its library and name prefix, through which ``integrators`` reaches the compiled time
    loops."""

    meta: dict
    backend: str
    rhs: Callable
    jac: Callable
    out: Callable
    energy: Callable
    library: object = None
    prefix: str = ""
    #: a numpy kernel's module (a driven kernel's hub functions live there: runtime/loads.py)
    module: object = None
    #: the library's other entry points (time loops, sampler), bound once (runtime.simulate)
    bound: dict = field(default_factory=dict, repr=False, compare=False)
    #: the lengths of the arrays its functions and loops take (contract.array_sizes)
    sizes: ArraySizes = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.sizes = array_sizes(self.meta)

    @property
    def states(self) -> int:
        return int(self.meta["states"])

    @property
    def name(self) -> str:
        return str(self.meta["kernel"])

    def bind(self, scene) -> BoundKernel:
        """The kernel's functions as ``f(t, y)`` for ``scene``: its parameter array
        (``params.kernel_parameters``) and its motion's inputs u(t) bound, so nobody builds ``par`` by hand.
        InputError where the kernel cannot run the scene (``contract.check_fits``: specialised to another
        scene, or derived without a feature the scene needs)."""
        from .params import kernel_parameters

        check_fits(self.meta, scene)
        par = kernel_parameters(self.meta, scene)
        par.flags.writeable = False
        inputs, n = scene.run_inputs(), self.states
        rhs, jac, out, energy = self.rhs, self.jac, self.out, self.energy

        def bound_rhs(t: float, y: np.ndarray) -> np.ndarray:
            return rhs(y, inputs(t), par)

        def bound_jac(t: float, y: np.ndarray) -> np.ndarray:
            return jac(y, inputs(t), par).reshape(n, n)

        def bound_out(t: float, y: np.ndarray) -> np.ndarray:
            return out(y, inputs(t), par)

        def bound_energy(t: float, y: np.ndarray) -> np.ndarray:
            return energy(y, inputs(t), par)

        return BoundKernel(bound_rhs, bound_jac, bound_out, bound_energy, par)


def _checked(sizes: ArraySizes, fname: str, f: Callable, c: bool) -> Callable:
    """``f(y, u, par, out)`` with its arrays checked first (``abi.address``); ``c``: ``f`` is the C function,
    called with the addresses. One check for both backends, so a wrong array fails the same way on either."""
    owner = f"{sizes.kernel}.{fname}"
    size = sizes.output(fname)
    ys, us, ps, outs = (sizes.states,), (sizes.inputs,), (sizes.parameters,), (size,)
    planar = sizes.inputs == PLANAR_INPUT_COUNT
    motion_shape = (len(INPUT_NAMES),)

    def planar_u(u):
        # a planar kernel takes the motion's eight inputs as well: it reads the first six (a view, no copy)
        return u[:PLANAR_INPUT_COUNT] if planar and type(u) is np.ndarray and u.shape == motion_shape else u

    if c:
        def call(y, u, par, out=None):
            if out is None:
                out = np.empty(size)
            u = planar_u(u)
            f(address(y, "y", ys, owner), address(u, "u", us, owner), address(par, "par", ps, owner),
              address(out, "out", outs, owner, writable=True))
            return out

        call.raw = f
    else:
        def call(y, u, par, out=None):
            u = planar_u(u)
            check(y, "y", ys, owner)
            check(u, "u", us, owner)
            check(par, "par", ps, owner)
            if out is not None:
                check(out, "out", outs, owner, writable=True)
            return f(y, u, par, out)

    call.__name__ = call.__qualname__ = fname
    call.__doc__ = FUNCTIONS[fname]
    return call


def _load_numpy(meta: dict, source: str) -> RuntimeKernel:
    name = meta["kernel"]
    spec = importlib.util.spec_from_loader(f"beamgen_kernel_{name}", loader=None)
    module = importlib.util.module_from_spec(spec)
    exec(compile(source, f"<beamgen kernel {name}>", "exec"), module.__dict__)  # generated code, hash-checked
    sizes = array_sizes(meta)
    return RuntimeKernel(meta, "numpy", *(_checked(sizes, f, getattr(module, f), False) for f in FUNCTION_NAMES),
                         module=module)


def _load_c(meta: dict, source: str) -> RuntimeKernel:
    expected = build_seconds(meta.get("form", "unrolled"), meta["counts"])[1] if "counts" in meta else None
    return bind_library(meta, build.load_library(build.build_library(source, meta["kernel"], expected_s=expected)))


def load_prebuilt(meta: dict, library_path) -> RuntimeKernel:
    """The C kernel of ``meta`` from a shared library built elsewhere (a sweep's Dask workers load the library
    that the client compiled: they need no compiler, no SymPy and no source)."""
    return bind_library(meta, build.load_library(library_path))


def bind_library(meta: dict, lib) -> RuntimeKernel:
    """The four functions of a loaded kernel library, bound with the calling convention of ``abi``."""
    prefix = "bg_" + meta["kernel"]
    sizes = array_sizes(meta)
    functions = (_checked(sizes, f, c_function(lib, f"{prefix}_{f}", [ADDRESS] * 4), True) for f in FUNCTION_NAMES)
    return RuntimeKernel(meta, "c", *functions, library=lib, prefix=prefix)


def load(meta: dict, sources: dict[str, str], backend: str = "c") -> RuntimeKernel:
    """The kernel of ``sources`` ({"c": text, "py": text}) on ``backend``; 'c' raises build.BuildError (or its
    NoCompilerError) when no compiler works or the source does not compile."""
    if backend == "numpy":
        return _load_numpy(meta, sources["py"])
    if backend == "c":
        return _load_c(meta, sources["c"])
    raise ValueError(f"unknown backend {backend!r}")
