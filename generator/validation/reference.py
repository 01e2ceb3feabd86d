"""Reference solutions of a scene from a geometrically exact model: committed curves, or Exudyn runs now.

A reference is the converged response of Exudyn's ANCF cable model of the scene (``exudyn_model``): the output
point's u1, u2 on the scene's output grid, with the record of the refinement ladder that shows it converged
(elements and step per level, CPU time, the change to the previous level) and the estimated error of the
finest level. Committed references live in docs/validation/references (``<name>.csv`` with t, u1, u2 and
``<name>.json`` with the record); the tests and ``validate`` use them without Exudyn. A reference belongs to a
scene through :func:`physics_key`, the fingerprint of everything the reference model sees, so it matches
whatever the scene is called and whatever mode counts it asks for.
"""
from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..contract import sha256_text
from ..errors import InputError
from ..files import write_files_atomic
from ..formatting import sig
from ..paths import references_dir

#: The dt of every committed reference curve (s); validate compares on this grid.
DT_OUT = 0.01
#: A reference has converged when its last two levels differ by less than this share of the peak |u2|.
CONVERGED_REL = 1e-5


def physics_key(scene) -> str:
    """Fingerprint of what a reference model of ``scene`` depends on: the beam, the supports, the output point,
    the prescribed motion and the end time; not the name, the mode counts or the bases (the project's
    discretisation, not the physics)."""
    b, m = scene.beam, scene.motion
    fields = (b.rho, b.E, b.A, b.I, b.L, scene.supports, float(scene.output_x), m.profile, float(m.Omega_s),
              float(m.T_s), float(scene.t_end))
    extra = m.key()[3:]  # the other profiles' numbers, the base, the hub radius: only where a scene has them
    if scene.tip is not None:
        extra += (("tip", float(scene.tip.mass), float(scene.tip.inertia), scene.tip_x),)
    if scene.section is not None:
        extra += (("section",) + scene.section.key(),)
    if scene.blade is not None:  # precone, pitch and the out-of-plane section (3-D scenes only)
        extra += (("blade",) + scene.blade.key(),)
    data = repr(fields + ((extra,) if extra else ()))
    return sha256_text(data)[:16]


@dataclass(frozen=True)
class Reference:
    """A converged reference curve: ``t``, ``u1``, ``u2`` (m, frame-A components at the output point),
    ``record`` (the JSON: scene, model, ladder, error estimates, CPU times) and, for a 3-D beam, ``u3`` (the
    frame-B flap component; None for a planar reference)."""

    name: str
    t: np.ndarray
    u1: np.ndarray
    u2: np.ndarray
    record: dict = field(default_factory=dict)
    u3: np.ndarray | None = None

    @property
    def peak_u2(self) -> float:
        return float(np.max(np.abs(self.u2)))

    @property
    def peak_u3(self) -> float | None:
        """The peak |u3| of a 3-D reference (None for a planar one)."""
        return None if self.u3 is None else float(np.max(np.abs(self.u3)))

    @property
    def error_rel(self) -> float:
        """The estimated error of the curve as a share of the peak |u2| (record ``est_error_rel``)."""
        return float(self.record.get("est_error_rel", math.nan))

    @property
    def cpu_s(self) -> float:
        """CPU seconds of all the ladder's Exudyn runs."""
        return float(sum(r["cpu_s"] for r in self.record.get("records", [])))


# ----------------------------------------------------------------------------------------------- committed
def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """(t, u1, u2, u3) of a curve file: header t,u1,u2 (planar; u3 None) or t,u1,u2,u3 (3-D)."""
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or rows[0] not in (["t", "u1", "u2"], ["t", "u1", "u2", "u3"]):
        raise ValueError(f"{path.name}: expected the header t,u1,u2 or t,u1,u2,u3")
    data = np.array([[float(v) for v in row] for row in rows[1:]], dtype=np.float64)
    return data[:, 0], data[:, 1], data[:, 2], (data[:, 3] if len(rows[0]) == 4 else None)


def committed(directory: Path | None = None) -> list[Reference]:
    """Every committed reference, by name."""
    root = references_dir() if directory is None else Path(directory)
    out = []
    for meta in sorted(root.glob("*.json")):
        t, u1, u2, u3 = _read_csv(meta.with_suffix(".csv"))
        out.append(Reference(meta.stem, t, u1, u2, json.loads(meta.read_text()), u3))
    return out


def find_committed(scene, directory: Path | None = None) -> Reference | None:
    """The committed reference of ``scene``'s physics (:func:`physics_key`), or None."""
    key = physics_key(scene)
    root = references_dir() if directory is None else Path(directory)
    for meta in sorted(root.glob("*.json")):
        record = json.loads(meta.read_text())
        if record.get("physics_key") == key:
            t, u1, u2, u3 = _read_csv(meta.with_suffix(".csv"))
            return Reference(meta.stem, t, u1, u2, record, u3)
    return None


def reference_files(reference: Reference) -> dict[str, str]:
    """{file name: text} of a reference: the curve (t, u1, u2 and a 3-D reference's u3, with 13 significant
    digits) and its record."""
    text = io.StringIO()
    names, curves = ["u1", "u2"], [reference.u1, reference.u2]
    if reference.u3 is not None:
        names, curves = names + ["u3"], curves + [reference.u3]
    text.write(",".join(["t", *names]) + "\n")
    for t, *u in zip(reference.t, *curves, strict=True):
        text.write(f"{t:.2f}," + ",".join(f"{v:.12e}" for v in u) + "\n")
    record = json.dumps(reference.record, indent=1, sort_keys=True) + "\n"
    return {f"{reference.name}.csv": text.getvalue(), f"{reference.name}.json": record}


def write(reference: Reference, directory: Path) -> list[Path]:
    """Write the reference's two files into ``directory`` (atomically); returns their paths."""
    files = reference_files(reference)
    write_files_atomic(Path(directory), files)
    return [Path(directory) / name for name in files]


# ----------------------------------------------------------------------------------------------- Exudyn
class ProgramAngle:
    """The hub angle of a scene for Exudyn, t -> (theta, omega, omega_dot), read from the scene's motion program
    (``generator.model.motion``: the same profile the kernels' loops evaluate). Picklable."""

    def __init__(self, program: np.ndarray):
        self.program = tuple(float(v) for v in program)
        self._evaluator = None

    def __getstate__(self):
        return {"program": self.program}

    def __setstate__(self, state):
        self.program, self._evaluator = state["program"], None

    def __call__(self, t: float) -> tuple[float, float, float]:
        if self._evaluator is None:
            from ..model.motion import ProgramEvaluator

            self._evaluator = ProgramEvaluator(np.array(self.program))
        theta, omega, omega_dot, _ = self._evaluator.channel(0, float(t))
        return theta, omega, omega_dot


def reference_beam(scene):
    """The Exudyn model (``exudyn_model.ReferenceBeam``) of a scene. A motion with base translation has no
    reference model yet: InputError."""
    from .exudyn_model import ReferenceBeam

    if scene.section is not None:
        raise InputError(f"{scene.name}: the reference model is a uniform beam; this scene has a [section]")
    if scene.tip is not None and scene.tip_x != scene.beam.L:
        raise InputError(f"{scene.name}: the reference model carries a tip body at the free end only")
    if scene.motion.base is not None:
        raise InputError(f"{scene.name}: the reference model drives the root by rotation only; "
                         "this scene moves its base or has a field")
    b = scene.beam
    return ReferenceBeam(b.rho, b.E * b.A, b.E * b.I, b.L, scene.supports, float(scene.output_x),
                         hub_radius=scene.hub_radius, tip_mass=0.0 if scene.tip is None else scene.tip.mass,
                         tip_inertia=0.0 if scene.tip is None else scene.tip.inertia,
                         angle=ProgramAngle(scene.motion.program()))


def exudyn_available() -> bool:
    try:
        import exudyn  # noqa: F401
    except ImportError:
        return False
    return True


def computable(scene):
    """The reference model of ``scene`` (:func:`reference_beam`) once every check of :func:`compute` has passed,
    before any work: Exudyn is installed, the run is a whole number of output steps, and the scene is one the
    model holds (InputError)."""
    if not exudyn_available():
        raise InputError("validate: Exudyn is not installed (pip install -e \".[validate]\"), and no committed "
                         f"reference matches scene {scene.name!r}")
    steps = int(round(scene.t_end / DT_OUT))
    if abs(steps * DT_OUT - scene.t_end) > 1e-9 * scene.t_end:
        raise InputError(f"run.t_end: a reference needs a whole number of {DT_OUT:g} s output steps, "
                         f"got {scene.t_end:g}")
    return reference_beam(scene)


def compute(scene, name: str | None = None, *, levels=None, log: Callable[[str], None] | None = None) -> Reference:
    """A reference of ``scene`` computed now with Exudyn: the refinement ladder ``levels`` ((elements, step)
    pairs, coarse to fine; default ``exudyn_model.DEFAULT_LEVELS``) run until two levels agree to
    CONVERGED_REL of the peak |u2|. Without Exudyn: InputError naming the extra to install."""
    beam = computable(scene)
    from . import exudyn_model as ex

    result = ex.converge(beam, t_end=float(scene.t_end), dt_out=DT_OUT, levels=levels or ex.DEFAULT_LEVELS,
                         tol=CONVERGED_REL, log=log)
    sol = result["solution"]
    import exudyn

    record = {
        "scene": scene.name,
        "physics_key": physics_key(scene),
        "model": f"Exudyn {exudyn.__version__} ObjectANCFCable2D, generalized-alpha (index 3, spectral radius 0.9), "
                 "constant step, modified Newton; generator/validation/exudyn_model.py",
        "t_end": float(scene.t_end),
        "dt_out": DT_OUT,
        "converged": bool(result["converged"]),
        "records": result["records"],
        "est_error_u2": result["est_error_u2"],
        "est_error_u1": result["est_error_u1"],
        "est_error_rel": result["est_error_rel"],
        "richardson_error_u2": result["richardson_error_u2"],
    }
    return Reference(name or scene.name, np.asarray(sol["t"]), np.asarray(sol["u1"]), np.asarray(sol["u2"]),
                     record)


def describe(reference: Reference) -> str:
    """One line: the finest level, its estimated error and the ladder's CPU time."""
    last = reference.record["records"][-1]
    if reference.u3 is not None:
        rec = reference.record
        return (f"{reference.name}: {last['elements']} elements, step {sig(last['step'], 3)} s; estimated errors "
                f"{sig(rec['est_error_rel_u2'], 2)} of peak |u2| ({sig(reference.peak_u2, 6)} m) and "
                f"{sig(rec['est_error_rel_u3'], 2)} of peak |u3| ({sig(reference.peak_u3, 6)} m); ladder CPU "
                f"{reference.cpu_s:.0f} s")
    return (f"{reference.name}: {last['elements']} elements, step {sig(last['step'], 3)} s; estimated error "
            f"{sig(reference.error_rel, 2)} of peak |u2| ({sig(reference.peak_u2, 6)} m); ladder CPU "
            f"{reference.cpu_s:.0f} s")
