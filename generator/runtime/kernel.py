"""A ready kernel, loaded: its four functions called with numpy arrays (no SymPy or jinja2 on this path).

``load(meta, sources, backend)`` takes the files of one kernel (from ``cache.find_sources`` or freshly generated)
and returns a :class:`RuntimeKernel`: the C source compiled (``build``, cached) and bound with the calling
convention of ``abi``, or the numpy source executed as a module. The kernel contract is in docs/architecture.md.
"""
from __future__ import annotations

import ctypes
import importlib.util
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..contract import build_seconds
from . import build
from .abi import ADDRESS, c_function

#: sizes of the output arrays of the four kernel functions, by the kernel's state count
_OUTPUT_SIZES = {"rhs": lambda s: s, "jac": lambda s: s * s, "out": lambda s: 2, "energy": lambda s: 3}


@dataclass
class RuntimeKernel:
    """The four kernel functions, with outputs written into caller arrays (see docs/architecture.md).

    Each is called as ``f(y, u, par, out=None)`` and returns ``out`` (a new array when None). A C kernel also
    carries its library and name prefix, through which ``integrators`` reaches the compiled time loops."""

    meta: dict
    backend: str
    rhs: Callable
    jac: Callable
    out: Callable
    energy: Callable
    library: object = None
    prefix: str = ""
    #: the library's other entry points (time loops, sampler), bound once (runtime.simulate)
    bound: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def states(self) -> int:
        return int(self.meta["states"])

    @property
    def name(self) -> str:
        return str(self.meta["kernel"])


def _load_numpy(meta: dict, source: str) -> RuntimeKernel:
    name = meta["kernel"]
    spec = importlib.util.spec_from_loader(f"beamgen_kernel_{name}", loader=None)
    module = importlib.util.module_from_spec(spec)
    exec(compile(source, f"<beamgen kernel {name}>", "exec"), module.__dict__)  # generated code, hash-checked
    return RuntimeKernel(meta, "numpy", module.rhs, module.jac, module.out, module.energy)


def _load_c(meta: dict, source: str) -> RuntimeKernel:
    expected = build_seconds(meta.get("form", "unrolled"), meta["counts"])[1] if "counts" in meta else None
    return bind_library(meta, build.load_library(build.build_library(source, meta["kernel"], expected_s=expected)))


def load_prebuilt(meta: dict, library_path) -> RuntimeKernel:
    """The C kernel of ``meta`` from a shared library built elsewhere (a sweep's Dask workers load the library
    that the client compiled: they need no compiler, no SymPy and no source)."""
    return bind_library(meta, build.load_library(library_path))


def bind_library(meta: dict, lib) -> RuntimeKernel:
    """The four functions of a loaded kernel library, bound with the calling convention of ``abi``."""
    name = meta["kernel"]
    prefix = "bg_" + name

    def wrap(fname: str):
        f = c_function(lib, f"{prefix}_{fname}", [ADDRESS] * 4)
        size = _OUTPUT_SIZES[fname](meta["states"])

        def call(y, u, par, out=None):
            # The C side reads raw pointers: insist on contiguous float64 (no copy when already so).
            y = np.ascontiguousarray(y, dtype=np.float64)
            u = np.ascontiguousarray(u, dtype=np.float64)
            if out is None:
                out = np.empty(size)
            f(y.ctypes.data, u.ctypes.data, par.ctypes.data, out.ctypes.data)
            return out

        call.raw = f
        return call

    return RuntimeKernel(meta, "c", *(wrap(f) for f in ("rhs", "jac", "out", "energy")), library=lib, prefix=prefix)


def load(meta: dict, sources: dict[str, str], backend: str = "c") -> RuntimeKernel:
    """The kernel of ``sources`` ({"c": text, "py": text}) on ``backend``; 'c' raises build.BuildError (or its
    NoCompilerError) when no compiler works or the source does not compile."""
    if backend == "numpy":
        return _load_numpy(meta, sources["py"])
    if backend == "c":
        return _load_c(meta, sources["c"])
    raise ValueError(f"unknown backend {backend!r}")


def library_of(kernel: RuntimeKernel) -> ctypes.CDLL:
    """The shared library of a C kernel (ValueError for a numpy kernel)."""
    if kernel.backend != "c" or kernel.library is None:
        raise ValueError(f"kernel {kernel.name} is a {kernel.backend} kernel: it has no compiled time loops")
    return kernel.library
