"""Bind a kernel's parameter array for a scene (numpy only: this is on the run path of ready kernels).

A kernel lists its parameters as JSON-able specs (written by ``generator.codegen.emit``):

* ``["integral", weight, xpow, factors]`` a modal integral (``generator.model.modal``), e.g. m11, A122, KS;
* ``["point", field, deriv, index]``      a shape function (or HDV's H_jk) at the output point;
* ``["inverse", "GS" | "GB", i, j]``      an entry of (K^S)^-1 or (K^B)^-1: Eqs. 23-24 solved numerically;
* ``["minv", i, j]``                      an entry of M^-1 (M is constant and block-diagonal);

a kernel's ``mass`` entries are integral specs, or ``["sum", spec, ...]`` where a tip body's rotary inertia adds
to the bending block;

and a quadrature kernel's data blocks after them (``meta["blocks"]``: node weights, section data and mode values at
the nodes, (K^S)^-1, M^-1; generator/model/nodes.py).
"""
from __future__ import annotations

import hashlib
import io
import json
import warnings

import numpy as np

from ..contract import array_sizes, general_cannot_run, scene_tag
from ..errors import InputError
from ..model.modal import INVERSES, ModalEvaluator, gram_key, stable_inverse
from ..model.nodes import block_values


def _key(spec) -> tuple:
    _, weight, xpow, factors = spec
    return (weight, int(xpow), tuple((f, int(d), tuple(i) if isinstance(i, list) else int(i)) for f, d, i in factors))


class Binder:
    """Computes parameter values for one scene; integrals and inverses are computed once each."""

    def __init__(self, scene, counts):
        self.scene = scene
        self.mu1, self.mu2, self.nu1, self.nu2 = counts[:4]
        self.nu3 = counts[6] if len(counts) == 7 else 0
        self.modal = ModalEvaluator(scene)
        self._integrals: dict[tuple, float] = {}
        self._inverses: dict[str, np.ndarray] = {}
        self.conditions: dict[str, float] = {}

    def integral(self, key: tuple) -> float:
        if key not in self._integrals:
            self._integrals[key] = self.modal.integral(key)
        return self._integrals[key]

    def inverse(self, name: str) -> np.ndarray:
        if name not in self._inverses:
            field, weight, label = INVERSES[name]
            size = {"psi1": self.nu1, "psi2": self.nu2, "psi3": self.nu3}[field]
            K = np.array([[self.integral(gram_key(field, i, j, weight)) for j in range(1, size + 1)]
                          for i in range(1, size + 1)])
            self._inverses[name], self.conditions[name] = stable_inverse(K, label)
        return self._inverses[name]

    def mass_inverse(self, mass_specs) -> np.ndarray:
        if "M" not in self._inverses:
            n = len(mass_specs)
            M = np.zeros((n, n))
            for i, row in enumerate(mass_specs):
                for j, spec in enumerate(row):
                    if spec is not None:
                        M[i, j] = self.mass_entry(spec)
            self._inverses["M"] = np.linalg.inv(M) if n < 2 else stable_inverse(M, "M")[0]
            self.conditions["M"] = float(np.linalg.cond(M))
        return self._inverses["M"]

    def mass_entry(self, spec) -> float:
        """A mass matrix entry: an integral, or a ``["sum", ...]`` of them (a tip body's rotary inertia)."""
        if spec[0] == "sum":
            return float(sum(self.integral(_key(s)) for s in spec[1:]))
        return self.integral(_key(spec))

    def value(self, spec, mass_specs) -> float:
        kind = spec[0]
        if kind == "integral":
            return self.integral(_key(spec))
        if kind == "point":
            _, field, deriv, index = spec
            index = tuple(index) if isinstance(index, list) else int(index)
            return self.modal.point(field, int(deriv), index, self.scene.output_x)
        if kind == "inverse":
            _, name, i, j = spec
            return float(self.inverse(name)[i - 1, j - 1])
        if kind == "minv":
            _, i, j = spec
            return float(self.mass_inverse(mass_specs)[i - 1, j - 1])
        raise ValueError(f"unknown parameter kind {kind!r}")


def hub_values(meta: dict, scene) -> np.ndarray:
    """A driven hub's kernel's hub-term coefficients and M^-1 (generator/runtime/c/beamgen_driven.h) for ``scene``."""
    driven = meta["driven"]
    binder = Binder(scene, meta["counts"])
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            hub = np.array([binder.value(spec, driven["mass"]) for _, spec in driven["hub_parameters"]],
                           dtype=np.float64)
            minv = binder.mass_inverse(driven["mass"]).ravel()
    except (OverflowError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        raise InputError(f"beam: {_numbers(scene)} are beyond double precision's reach: {exc}") from None
    return np.concatenate([hub, minv])


def drive_values(scene) -> np.ndarray:
    """The drive's scalars (contract.DRIVE_SCALARS); a scene without a drive (a prescribed run's root loads) has a
    free hub of no inertia."""
    if scene.drive is not None:
        return scene.drive.scalars(scene.hub_radius)
    return np.array([0.0, 0.0, scene.hub_radius, 0.0, 0.0, 0.0, 0.0])


def parameter_values(meta: dict, scene) -> np.ndarray:
    """The parameter array of a kernel (its ``meta`` as written by ``emit``) for ``scene``: its scalar
    parameters, then (quadrature kernels) its data blocks (generator/model/nodes.py); a driven hub's kernel's:
    its base kernel's, the hub terms', M^-1 and the drive's."""
    if "driven" in meta:
        return np.concatenate([parameter_values(meta["driven"]["base"], scene), hub_values(meta, scene),
                               drive_values(scene)])
    cannot = general_cannot_run(meta.get("form", "unrolled"), scene) if meta.get("scene") is None else None
    if cannot is not None:
        raise InputError(cannot)
    binder = Binder(scene, meta["counts"])
    # a beam whose numbers are valid one by one can still overflow the modes or the integrals (L = 1e-300 m, or a
    # subnormal E; found by tests/fuzz): that is bad input, not a traceback or a kernel fed NaN
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            values = [np.array([binder.value(spec, meta["mass"]) for _, spec in meta["parameters"]], dtype=np.float64)]
            rule = meta.get("quadrature", {}).get("rule")
            for block in meta.get("blocks", []):
                spec = block["spec"]
                if spec[0] == "mass_inverse":
                    values.append(binder.mass_inverse(meta["mass"]).ravel())
                else:
                    values.append(block_values(spec, scene, rule))
        out = np.concatenate(values) if len(values) > 1 else values[0]
    except (OverflowError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        raise InputError(f"beam: {_numbers(scene)} are beyond double precision's reach: {exc}") from None
    if not np.all(np.isfinite(out)):
        raise InputError(f"beam: {_numbers(scene)} are beyond double precision's reach: the modal integrals overflow")
    return out


#: The folder of the kernel cache that holds the parameter arrays of general kernels (:func:`kernel_parameters`)
PARAMS_DIR = "params"


def kernel_parameters(meta: dict, scene) -> np.ndarray:
    """:func:`parameter_values`, kept on disk for a general kernel: a run of a new scene on the general kernel
    computes the mode shapes and modal integrals that a specialised kernel folds in (0.5 s of CPU at 5,5,5,5 with
    scipy's import), so its repeat runs read them instead. The key is what the values depend on: the code that
    computes them (``cache.generator_fingerprint``), the kernel (its name and its sources' hashes) and what of the
    scene a specialised kernel folds in (``contract.scene_tag``). A damaged entry is computed again; values whose
    computation warned (a nearly dependent strain basis) are not kept, so that the warning comes on every run."""
    if "driven" in meta:  # the base's and the hub terms' kept as a general kernel's are, the drive's as they stand
        return np.concatenate([kernel_parameters(meta["driven"]["base"], scene),
                               _kept(dict(meta, kernel=meta["kernel"] + "-hub"), scene, lambda: hub_values(meta, scene),
                                     len(meta["driven"]["hub_parameters"]) + (meta["n"] - 1) ** 2),
                               drive_values(scene)])
    if meta.get("scene") is not None:  # a specialised kernel folds the values in: its parameters are few
        return parameter_values(meta, scene)
    return _kept(meta, scene, lambda: parameter_values(meta, scene), array_sizes(meta).parameters)


def _kept(meta: dict, scene, compute, size: int) -> np.ndarray:
    """``compute()``, kept on disk under the kernel's name and sources and the scene's tag (:func:`kernel_parameters`)."""
    from .build import cache_dir
    from .cache import generator_fingerprint
    from ..files import write_atomic

    key = json.dumps([generator_fingerprint(), meta["kernel"], meta.get("sha256"), scene_tag(scene)])
    path = cache_dir() / PARAMS_DIR / f"{meta['kernel']}-{hashlib.sha256(key.encode()).hexdigest()[:32]}.npy"
    try:
        kept = np.load(path, allow_pickle=False)
        if kept.dtype == np.float64 and kept.shape == (size,) and np.all(np.isfinite(kept)):
            return np.ascontiguousarray(kept)
    except (OSError, ValueError, EOFError):
        pass  # none yet, or damaged: computed again below
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        values = compute()
    for warning in caught:
        warnings.warn_explicit(warning.message, warning.category, warning.filename, warning.lineno)
    if not caught:
        buffer = io.BytesIO()
        np.save(buffer, values, allow_pickle=False)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, buffer.getvalue())
        except OSError:
            pass  # a cache that cannot be written costs the next run the computation, nothing else
    return values


def _numbers(scene) -> str:
    b = scene.beam
    return f"rho, E, A, I, L = {b.rho:g}, {b.E:g}, {b.A:g}, {b.I:g}, {b.L:g}"
