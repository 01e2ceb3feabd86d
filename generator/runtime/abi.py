"""The one calling convention between Python and the compiled kernels and time loops (ctypes, numpy only).

Every array crosses as a plain address (``ctypes.c_void_p``), and :func:`address` is the one way to take it: it
checks that the array is what the C side will read, a C-contiguous, aligned float64 ndarray of the shape the
kernel's metadata gives (``contract.array_sizes``), writable where C writes it, and raises InputError naming the
argument and that shape otherwise. Nothing is converted: a copy would be a hidden cost on every call of a
scipy run, and a copy of an output would hide the results from the caller.

The address is read from the array's own struct (``PyArrayObject_fields.data``, numpy's C ABI, right after the
object header) instead of ``ndarray.ctypes.data``, which builds a helper object per call: measured, four of
those were most of the 7 µs a call of the (5,5,5,5) rhs cost from Python, whose C part is 0.7 µs. A probe
at import compares the two and falls back to ``ctypes.data`` where they differ.
"""
from __future__ import annotations

import ctypes
from typing import Sequence

import numpy as np

from ..errors import InputError

ADDRESS = ctypes.c_void_p
_F64 = np.dtype(np.float64)


def _struct_data(a: np.ndarray) -> int:
    return ctypes.c_void_p.from_address(id(a) + object.__basicsize__).value or 0


def _probe() -> bool:
    probe = np.arange(4.0)[1:]  # a view: its data pointer is not its allocation's
    try:
        return _struct_data(probe) == probe.ctypes.data
    except (ValueError, OverflowError):
        return False


#: the data pointer of an ndarray (exactly ``np.ndarray``: a subclass may lay out its struct otherwise)
data_pointer = _struct_data if _probe() else (lambda a: a.ctypes.data)


def c_function(lib: ctypes.CDLL, name: str, argtypes: Sequence, restype=None):
    """The function ``name`` of ``lib`` with ``argtypes`` (ADDRESS for arrays) and ``restype`` (None = void)."""
    try:
        func = getattr(lib, name)
    except AttributeError:
        raise AttributeError(f"function {name!r} not found in {lib._name!r}") from None
    func.argtypes = list(argtypes)
    func.restype = restype
    return func


def address(a, name: str, shape: tuple, owner: str, writable: bool = False) -> int:
    """The address of ``a`` if it is a C-contiguous, aligned float64 ndarray of ``shape`` (e.g. ``(n,)``; a
    None entry takes any length), writable where ``writable``; else InputError naming ``name``, what ``owner``
    takes and what ``a`` is. Keep ``a`` alive while the address is used."""
    if type(a) is np.ndarray and a.dtype is _F64 and a.shape == shape:  # the common case, in a few attribute reads
        flags = a.flags
        if flags.c_contiguous and flags.aligned and (flags.writeable or not writable):
            return data_pointer(a)
    return data_pointer(_plain(a, name, shape, owner, writable))


def check(a, name: str, shape: tuple, owner: str, writable: bool = False) -> None:
    """:func:`address`'s check alone, for a backend that reads ``a`` itself (numpy): the same InputError."""
    if type(a) is np.ndarray and a.dtype is _F64 and a.shape == shape:
        flags = a.flags
        if flags.c_contiguous and flags.aligned and (flags.writeable or not writable):
            return
    _plain(a, name, shape, owner, writable)


def _plain(a, name: str, shape: tuple, owner: str, writable: bool) -> np.ndarray:
    """``a`` as a plain ndarray where it is what :func:`address` takes in a less common form (a subclass, an
    equal dtype of another identity, a shape with any length), else InputError."""
    if isinstance(a, np.ndarray):
        plain = a.view(np.ndarray)  # the base class's own attributes: a subclass cannot redefine what C reads
        flags = plain.flags
        if plain.dtype == _F64 and plain.dtype.isnative and len(plain.shape) == len(shape) \
                and all(s is None or s == g for s, g in zip(shape, plain.shape, strict=True)) \
                and flags.c_contiguous and flags.aligned and (flags.writeable or not writable):
            return plain
    raise InputError(problem(a, name, shape, owner, writable))


def problem(a, name: str, shape: tuple, owner: str, writable: bool = False) -> str:
    """The one-line reason ``a`` is not the array ``owner`` takes (:func:`address`)."""
    size = " x ".join("any number of" if s is None else str(s) for s in shape)
    wanted = f"{name}: {owner} takes a C-contiguous float64 array of {size} entries"
    if not isinstance(a, np.ndarray):
        return f"{wanted}, got {type(a).__name__} (np.asarray(x, dtype=np.float64) makes one)"
    a = a.view(np.ndarray)
    if a.ndim != len(shape):
        return f"{wanted}, got shape {a.shape}"
    if any(s is not None and s != g for s, g in zip(shape, a.shape, strict=True)):
        return f"{wanted}, got {' x '.join(map(str, a.shape))} entries"
    if a.dtype != _F64 or not a.dtype.isnative:
        return f"{wanted}, got dtype {a.dtype}"
    if not a.flags.c_contiguous:
        return f"{wanted}, got a non-contiguous view (strides {a.strides}; np.ascontiguousarray makes one)"
    if not a.flags.aligned:
        return f"{wanted}, got a misaligned array"
    return f"{wanted} to write into, got a read-only array"
