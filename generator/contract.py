"""The kernel contract shared by code generation and the runtime: names, forms and the inputs' layout.

docs/architecture.md states the whole contract (functions, arguments, parameter array). This module holds what
both sides must agree on to find and call a kernel: its name, which form the counts get, what a kernel
specialised to a scene folds in (its tag), the lengths of the arrays it takes, and the derivation features it
carries (which scenes it can run). Standard library only.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise

from .errors import InputError
from .names import FORMS

#: Prescribed inputs u, in kernel order: omega3 and its rate, the root velocity v1, v2 (Eq. 2) in frame A and
#: their rates; a 3-D kernel adds v3 along the spin axis and its rate (the motion programs give all eight).
INPUT_NAMES: tuple[str, ...] = ("omega3", "omega3_dot", "v1", "v2", "v1_dot", "v2_dot", "v3", "v3_dot")
PLANAR_INPUT_COUNT = 6
#: What a kernel's out function writes: u1, u2 at the output point (components in frame A), or for a 3-D kernel
#: u1, u2, u3 (components in frame B) and the twist phi
OUTPUTS_PLANAR: tuple[str, ...] = ("u1", "u2")
OUTPUTS_3D: tuple[str, ...] = ("u1", "u2", "u3", "phi")


def is_spatial(counts) -> bool:
    """Whether mode counts are a 3-D beam's: (mu1, mu2, nu1, nu2, mu3, mu4, nu3) with flap mu3 and twist mu4."""
    return len(counts) == 7


def field_counts(counts) -> tuple[int, int, int, int]:
    """The displacement fields' mode counts (mu1 axial, mu2 lag, mu3 flap, mu4 twist) of any counts, in the order
    of the coordinates q = (q1, q2, q3, q4); a planar beam's mu3 = mu4 = 0."""
    c = [int(v) for v in counts]
    return (c[0], c[1], c[4], c[5]) if is_spatial(c) else (c[0], c[1], 0, 0)


def output_names(meta: dict) -> tuple[str, ...]:
    """The names of a kernel's out entries (:data:`OUTPUTS_PLANAR` or :data:`OUTPUTS_3D`; a driven hub's kernel adds
    :data:`OUTPUTS_HUB`)."""
    names = OUTPUTS_3D if is_spatial(meta["counts"]) else OUTPUTS_PLANAR
    return names + OUTPUTS_HUB if "driven" in meta else names


#: A driven hub's outputs after the beam's: the hub angle (rad) and rate (rad/s)
OUTPUTS_HUB: tuple[str, ...] = ("theta", "omega")
#: The drive's scalars at the end of a driven kernel's parameters (generator/runtime/c/beamgen_driven.h)
DRIVE_SCALARS: tuple[str, ...] = ("hub_inertia", "damping", "hub_radius", "kp", "kd", "max_torque", "controller")
#: The suffix of a driven hub's kernel, after its base kernel's name (before a scene's tag)
DRIVEN_SUFFIX = "_hub"


def driven_name(base: str) -> str:
    """The driven hub's kernel over the kernel ``base``: mixed_5_5_5_5_hub, mixed_5_5_5_5_hub__cantilever_<tag>."""
    head, sep, tag = base.partition("__")
    return f"{head}{DRIVEN_SUFFIX}{sep}{tag}"

#: The kernel functions and what each computes.
FUNCTIONS: dict[str, str] = {
    "rhs": "ydot = (qd, M^-1 f): the first-order right-hand side (Lagrange equations, Eqs. 19-20)",
    "jac": "d ydot / d y, row-major 2n x 2n: the analytic Jacobian of rhs",
    "out": "u1, u2 at the output point, as components in the rotating frame A",
    "energy": "T (Eq. 7), V (Eq. 8/16), and the Jacobi integral h = T2 - T0 + V",
}


@dataclass(frozen=True)
class ArraySizes:
    """The lengths of the arrays a kernel's functions and compiled loops take (docs/architecture.md, "Kernel
    contract"): y (``states``), u (``inputs``), par (``parameters``) and each function's output."""

    kernel: str
    states: int
    parameters: int
    inputs: int = PLANAR_INPUT_COUNT
    outputs: int = len(OUTPUTS_PLANAR)

    def output(self, function: str) -> int:
        """Entries of ``function``'s output array: ydot, the row-major Jacobian, (u1, u2[, u3, phi]), (T, V, h)."""
        s = self.states
        return {"rhs": s, "jac": s * s, "out": self.outputs, "energy": 3}[function]


def array_sizes(meta: dict) -> ArraySizes:
    """The array lengths of the kernel that ``meta`` describes. Its parameter array is its scalar parameters
    (``meta["parameters"]``), then, in a quadrature kernel, its data blocks (``meta["blocks"]``, each of
    prod(shape) entries, in order): the layout ``codegen.emit_quadrature.layout`` writes and
    ``runtime.params.parameter_values`` fills."""
    blocks = sum(math.prod(int(d) for d in b["shape"]) for b in meta.get("blocks", ()))
    spatial = is_spatial(meta["counts"])
    if "driven" in meta:  # the base's array, the hub terms', M^-1 and the drive's (beamgen_driven.h); 8 inputs
        return ArraySizes(str(meta["kernel"]), int(meta["states"]), int(meta["driven"]["parameter_count"]),
                          len(INPUT_NAMES), len(output_names(meta)))
    return ArraySizes(str(meta["kernel"]), int(meta["states"]), len(meta["parameters"]) + blocks,
                      len(INPUT_NAMES) if spatial else PLANAR_INPUT_COUNT, len(output_names(meta)))


@dataclass(frozen=True)
class Feature:
    """A derivation feature beyond the paper's equations: terms of T or V that only some scenes need."""

    suffix: str  #: what it adds to a kernel's name
    needed_by: str  #: what in a scene needs it, as an error names it


#: The derivation features by name. A kernel lists those it was derived with in ``meta["features"]``; their terms
#: vanish for a scene that lacks what they model, so such a kernel runs any scene, and a scene that needs a
#: feature runs only on a kernel that has it (:func:`scene_features`).
FEATURES: dict[str, Feature] = {
    "tip_inertia": Feature("_J", "a tip body with rotary inertia ([tip] inertia > 0)"),
}

#: A set of derivation features: a frozenset of names of :data:`FEATURES` (:func:`as_features` makes one)
Features = frozenset
NO_FEATURES: Features = frozenset()


def as_features(names=()) -> Features:
    """``names`` (an iterable of feature names, or one name) as :data:`Features`; an unknown name is an
    InputError."""
    names = (names,) if isinstance(names, str) else tuple(names)
    unknown = [n for n in names if n not in FEATURES]
    if unknown:
        raise InputError(f"features: unknown feature {unknown[0]!r} (known: {', '.join(FEATURES)})")
    return frozenset(names)


def scene_features(scene) -> Features:
    """The derivation features a scene needs: the one place that says which scene data need which terms."""
    return frozenset({"tip_inertia"}) if scene.rotary_inertia else NO_FEATURES


def kernel_features(meta: dict) -> Features:
    """The derivation features a kernel was derived with (its ``meta["features"]``)."""
    return frozenset(meta.get("features", ()))


def check_fits(meta: dict, scene) -> None:
    """InputError unless the kernel of ``meta`` can run ``scene``: a specialised kernel runs only the scene it
    folds in, and every kernel only scenes whose features (:func:`scene_features`) it was derived with."""
    if meta.get("scene") not in (None, scene_tag(scene)):
        raise InputError(f"kernel: {meta['kernel']} is specialised to the scene {meta['scene']}, not to "
                         f"{scene_tag(scene)}; generate it for this scene, or use a general kernel")
    if ("driven" in meta) != bool(getattr(scene, "driven", False)):
        raise InputError(f"kernel: {meta['kernel']} is " + ("a driven hub's kernel, and the scene " f"{scene.name} "
                         "prescribes its motion" if "driven" in meta else "a prescribed-motion kernel, and the scene "
                         f"{scene.name} drives its hub ([hub], [drive])"))
    if "counts" in meta and is_spatial(meta["counts"]) != bool(getattr(scene, "spatial", False)):
        kind = "3-D" if is_spatial(meta["counts"]) else "planar"
        raise InputError(f"kernel: {meta['kernel']} is a {kind} kernel, and the scene {scene.name} is "
                         f"{'planar' if kind == '3-D' else '3-D'}; use a kernel at the scene's counts")
    missing = [name for name in FEATURES if name in scene_features(scene) - kernel_features(meta)]
    if missing:
        raise InputError(f"kernel: {meta['kernel']} was derived without {' and '.join(missing)}, which the scene "
                         f"{scene.name} needs ({'; '.join(FEATURES[m].needed_by for m in missing)}); derive it "
                         f"with features={{{', '.join(repr(m) for m in missing)}}}")


def general_cannot_run(form: str, scene) -> str | None:
    """Why the general kernel of ``form`` cannot run ``scene``, which then needs the kernel specialised to it, or
    None: the one place that says which scene data a general kernel cannot take as run-time parameters. A general
    kernel binds every modal integral, point value, section block and input of a scene at run time
    (runtime/params.py), but its quadrature nodes follow the counts alone, not a tabulated section's rows
    (docs/scenes.md, "Non-uniform sections")."""
    section = scene.section
    if form == "quadrature" and section is not None and section.table:
        return (f"section.file {section.file}: a tabulated section needs a kernel specialised to the scene "
                "(the general quadrature kernel's nodes do not follow the table's rows)")
    return None


#: ``auto`` picks the quadrature form above this many coordinates mu1 + mu2, the unrolled form at or below it:
#: the fastest 30 s run of each (docs/benchmarks.md, "Which form auto picks", measures all three forms n = 2 ... 40).
QUADRATURE_ABOVE = 16


#: ``auto`` keeps a 3-D polynomial kernel unrolled up to this many coordinates mu1 + mu2 + mu3 + mu4, the tables
#: form above: at 5, 5, 5 and 3 twist modes (18) the unrolled run costs 2.8x (mixed) and 1.8x (hdv) the planar
#: one at 5, 5, the tables run 7.7x and 4.7x (generator/studies/bench/blade_cost.py, docs/benchmarks.md)
SPATIAL_UNROLLED_MAX = 20


#: Methods whose strain energy is no polynomial: they exist in the quadrature form only
QUADRATURE_ONLY = ("exact",)
#: Methods with strain counts nu1, nu2 (the mixed-variable ones)
STRAIN_COUNT_METHODS = ("mixed", "exact")
FORM_SUFFIX = {"unrolled": "", "tables": "_tables", "quadrature": "_quad"}


def resolve_form(method: str, counts, form: str = "auto") -> str:
    """The form a kernel is emitted in: ``auto`` becomes quadrature for the exact method (planar or 3-D) and where
    mu1 + mu2 > QUADRATURE_ABOVE, else unrolled; a 3-D kernel of another method becomes tables above
    SPATIAL_UNROLLED_MAX coordinates (its mu1 + mu2 + mu3 + mu4), and has no quadrature form (the 3-D pointwise model is the
    exact method's alone, symbolic/pointwise.py). A form the method cannot have is an InputError (an unknown
    form name a ValueError)."""
    if form not in FORMS:
        raise ValueError(f"unknown kernel form {form!r} (known: {', '.join(FORMS)})")
    if method in QUADRATURE_ONLY:
        if form not in ("auto", "quadrature"):
            raise InputError(f"form {form}: the {method} method has a strain energy that is not a polynomial, "
                             "so it has the quadrature form only")
        return "quadrature"
    if is_spatial(counts):
        if form == "quadrature":
            raise InputError(f"form quadrature: the 3-D beam's pointwise model is the exact method's alone; a 3-D "
                             f"{method} kernel has the unrolled and tables forms")
        if form != "auto":
            return form
        return "tables" if sum(field_counts(counts)) > SPATIAL_UNROLLED_MAX else "unrolled"
    if form != "auto":
        return form
    mu1, mu2 = (int(c) for c in list(counts)[:2])
    return "quadrature" if mu1 + mu2 > QUADRATURE_ABOVE else "unrolled"


#: Where the durations of the build notices come from (:func:`build_seconds`): seconds to generate and to compile
#: the kernel a first ``simulate`` at counts n,n,n,n builds, measured on the project's 2-core machine and
#: committed in docs/. The unrolled and quadrature forms: the cantilever's specialised kernels of
#: ``bench --build-times`` (docs/build-times.json, its "rows"); the tables form: the general kernels of
#: ``bench --kernels`` (docs/kernels-forms.json, its "generation"). {form: (file, list of rows)}
BUILD_TIMES: dict[str, tuple[str, str]] = {"unrolled": ("build-times.json", "rows"),
                                           "quadrature": ("build-times.json", "rows"),
                                           "tables": ("kernels-forms.json", "generation")}


@lru_cache(maxsize=None)
def build_times(form: str) -> tuple[tuple[int, tuple[float, float]], ...]:
    """The measured (n, (generate_s, compile_s)) of ``form`` (:data:`BUILD_TIMES`), in increasing n: read once,
    when an estimate of the form is first asked for, not at import."""
    from .paths import measurement

    name, rows = BUILD_TIMES[form]
    table = json.loads(measurement(name).read_text())[rows]
    return tuple(sorted((r["n"], (r["generate_s"], r["compile_s"])) for r in table if r["form"] == form))


def build_seconds(form: str, counts) -> tuple[float, float]:
    """(generate, compile) seconds a kernel of ``form`` at ``counts`` roughly takes: :func:`build_times`
    interpolated log-log at the mean count (and extrapolated along its last segment beyond the largest n)."""
    table = build_times(form if form in BUILD_TIMES else "quadrature")
    counts = [int(c) for c in counts]
    n = max(sum(counts) / len(counts), 1.0)
    if n <= table[0][0]:
        return table[0][1]
    pairs = list(pairwise(table))
    (n0, (g0, c0)), (n1, (g1, c1)) = next(((a, b) for a, b in pairs if n <= b[0]), pairs[-1])

    def interpolate(y0: float, y1: float) -> float:
        slope = math.log(y1 / y0) / math.log(n1 / n0)
        return y0 * (n / n0) ** slope

    return interpolate(g0, g1), interpolate(c0, c1)


@lru_cache(maxsize=None)
def loop_build_times(portable: bool = False) -> tuple[tuple[int, float], ...]:
    """The measured (states, seconds) that the first kernel of a state count adds to its compile for its time loops,
    built for this machine's CPU (or ``portable``, both ISA builds): docs/build-times.json's "loops", in increasing
    states, read once."""
    from .paths import measurement

    table = json.loads(measurement("build-times.json").read_text())["loops"]
    return tuple(sorted((r["states"], r["portable_s" if portable else "native_s"]) for r in table))


def loop_build_seconds(states: int | None, portable: bool = False) -> float:
    """Seconds the loop objects of ``states`` add to a kernel's first compile (:func:`loop_build_times`, linear
    between the measured state counts, the nearest end outside them; None, loops for any count: the smallest)."""
    table = loop_build_times(portable)
    if states is None or states <= table[0][0]:
        return table[0][1]
    if states >= table[-1][0]:
        return table[-1][1]
    (s0, t0), (s1, t1) = next((a, b) for a, b in pairwise(table) if states <= b[0])
    return t0 + (t1 - t0) * (states - s0) / (s1 - s0)


#: The longest kernel name (the runtime's build refuses longer ones: they name files and C symbols)
KERNEL_NAME_MAX = 64


def kernel_name(method: str, counts, scene: str | None = None, form: str = "auto",
                features: Features = NO_FEATURES) -> str:
    """e.g. mixed_5_5_5_5; the strain counts nu1, nu2 exist only for the mixed methods (nnc_5_5). Each derivation
    feature adds its suffix (:data:`FEATURES`): a tip body's rotary inertia ``_J`` (mixed_5_5_5_5_J).

    The form adds a suffix: ``_tables`` (mixed_20_20_20_20_tables) or ``_quad`` (exact_5_5_5_5_quad); a kernel
    specialised to a scene carries its tag (:func:`scene_tag`) after a double underscore, its name shortened
    where the whole would pass :data:`KERNEL_NAME_MAX` characters.
    """
    counts = [int(c) for c in counts]
    strain = method in STRAIN_COUNT_METHODS
    base = f"{method}_" + "_".join(str(c) for c in (counts[:4] if strain else counts[:2]))
    if is_spatial(counts):  # the 3-D beam: _3d_ flap, twist (and the flap curvature basis)
        base += "_3d_" + "_".join(str(c) for c in (counts[4:] if strain else counts[4:6]))
    base += "".join(f.suffix for name, f in FEATURES.items() if name in features)
    base += FORM_SUFFIX[resolve_form(method, counts, form)]
    if scene is None:
        return base
    tag = scene.replace("-", "_").replace(".", "_")
    room = KERNEL_NAME_MAX - len(base) - 2
    if len(tag) > room:  # a long 3-D base: the scene's name gives way, its fingerprint (the last 10) stays
        tag = f"{tag[:-11][:max(room - 11, 0)]}_{tag[-10:]}"
    return f"{base}__{tag}"


def scene_tag(scene) -> str:
    """Name + fingerprint of what a specialised kernel folds in (beam, supports, bases, output point, profile)."""
    b, m = scene.beam, scene.motion
    fields = (b.rho, b.E, b.A, b.I, b.L, scene.supports, scene.strain_basis1, scene.strain_basis2,
              scene.output_x, m.profile, m.uses_translation)
    # What only the features beyond the paper change, appended where used: the paper's scenes keep their tags.
    extra = tuple(sorted(m.nonzero_inputs)) if m.uses_translation else ()
    if scene.tip is not None:
        extra += (("tip", scene.tip.mass, scene.tip.inertia, scene.tip_x),)
    if scene.section is not None:
        extra += (("section",) + scene.section.key(),)
    if scene.axial_modes or scene.bending_modes:
        extra += (("modes", scene.axial_family, scene.bending_family),)
    if getattr(scene, "driven", False):  # the inputs a driven hub keeps (its drive is not folded in)
        extra += (("driven", tuple(sorted(scene.kernel_inputs))),)
    if getattr(scene, "spatial", False):  # the 3-D beam's data (a planar scene keeps its tag)
        blade = scene.blade.key() if scene.blade is not None else ()
        extra += (("3d", m.base.acceleration_z if m.base is not None else 0.0) + blade,)
    data = repr(fields + ((extra,) if extra else ()))
    return f"{scene.name[:24]}-{sha256_text(data)[:10]}"


def sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def with_hashes(files: dict[str, str]) -> dict[str, str]:
    """A kernel's files with the sha256 of its .c and .py sources recorded in its .json (which is written last:
    a set whose .json matches its sources is whole)."""
    name = next(k[:-5] for k in files if k.endswith(".json"))
    meta = json.loads(files[f"{name}.json"])
    meta["sha256"] = {ext: sha256_text(files[f"{name}.{ext}"]) for ext in ("c", "py")}
    out = dict(files)
    out[f"{name}.json"] = json.dumps(meta, sort_keys=True, indent=1) + "\n"
    return out
