"""What ``inspect`` shows, computed: the equations a method derives at its counts and the operation counts of the
kernel emitted from them. Printing them in the paper's notation is the command line's (generator/cli/notation.py).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..contract import resolve_form, scene_features
from ..symbolic.derive import DerivedSystem, derive
from ..symbolic.pointwise import PointwiseModel, pointwise_model
from .emit import build_kernel


@dataclass(frozen=True)
class Inspection:
    """The derived system (M qdd = f with its auxiliary definitions, Eqs. 27-28; in the quadrature form the
    inertial part only), the form it is emitted in, the operation counts of each emitted function, and in the
    quadrature form the pointwise strain energy that the kernel integrates at its nodes."""

    system: DerivedSystem
    form: str
    ops: dict[str, int]
    pointwise: PointwiseModel | None


def inspection(scene, method: str, counts, specialize: bool = True, form: str = "auto") -> Inspection:
    """The derivation of ``method`` at ``counts`` and its kernel in ``form`` (``auto``: as ``simulate`` picks),
    specialised to ``scene`` unless ``specialize`` is False."""
    form = resolve_form(method, counts, form)
    system = derive(method, counts, kinetic_only=form == "quadrature", features=scene_features(scene))
    kernel = build_kernel(system, scene if specialize else None, form)
    return Inspection(system, form, dict(kernel.meta["ops"]), pointwise_model(method) if system.kinetic_only else None)
