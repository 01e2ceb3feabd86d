"""A sweep file (``python -m generator sweep SWEEP.toml``): a base scene, the axes, how they are sampled, and the
run options. docs/sweeps.md states the format; this module reads and validates it, and turns it into points and
their scenes, before anything runs.

A sweep file is data: only ``tomllib`` reads it. Every problem is an InputError of one line that names the field
(``axes."motion.T_s".num must be ...``, or ``point 17 (motion.T_s = -1.0): motion.T_s must be > 0``).
"""
from __future__ import annotations

import copy
import math
import random
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ...checks import MAX_AXIS_VALUES, MAX_POINTS, choice, finite, integer, printable, read_toml, show
from ...errors import InputError
from ...model.scene import Scene, builtin, builtin_names, scene_from_dict, scene_to_toml, vary
from ...names import METHODS

KINDS = ("grid", "list", "lhs")
RUN_KEYS = ("rtol", "atol", "integrator", "dt_out", "t_end")
TOP_KEYS = ("scene", "method", "axes", "sample", "run", "estimate_error")
#: Axes that are not scene fields
METHOD_AXIS = "method"


@dataclass
class SweepSpec:
    """A validated sweep: the base scene's TOML data, its folder (for its table files), the axes (name -> values,
    or (start, stop) for a Latin hypercube), the sampling, the method and the run options."""

    base: dict
    base_dir: Path | None
    base_name: str
    method: str
    axes: dict[str, list]
    kind: str = "grid"
    n: int = 0
    seed: int = 0
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    run: dict = field(default_factory=dict)
    #: the sweep file as messages name it ("" for a sweep made in Python)
    source: str = ""
    #: each row adds the point's error estimate (``estimate_error = true``: the err_ columns, docs/sweeps.md)
    estimate_error: bool = False

    @property
    def axis_names(self) -> list[str]:
        return list(self.ranges if self.kind == "lhs" else self.axes)


def _axis(name: str) -> str:
    """An axis as a message names it: ``axes."motion.T_s"`` (a name that would break the line as its repr)."""
    return f'axes."{name}"' if name.isprintable() else f"axes.{name!r}"


def _require(label: str, table: dict, keys: tuple[str, ...]) -> None:
    """An axis's range table has each of ``keys``: one missing is named, with what the table holds."""
    for key in keys:
        if key not in table:
            raise InputError(f"{label}.{key} is missing: a range is a table {{{', '.join(keys)}}}")


def _axis_values(name: str, spec) -> list:
    """The values of one axis: a list, or {start, stop, num} evenly spaced with both ends included."""
    label = _axis(name)
    if isinstance(spec, list):
        if not spec:
            raise InputError(f"{label} must list at least one value")
        return list(spec)
    if isinstance(spec, dict):
        unknown = set(spec) - {"start", "stop", "num"}
        if unknown:
            raise InputError(f"{label}: unknown key {show(sorted(unknown)[0])} (known: start, stop, num)")
        _require(label, spec, ("start", "stop", "num"))
        start, stop = finite(f"{label}.start", spec.get("start")), finite(f"{label}.stop", spec.get("stop"))
        num = integer(f"{label}.num", spec.get("num"), 1, MAX_AXIS_VALUES)
        return [start] if num == 1 else [start + (stop - start) * k / (num - 1) for k in range(num)]
    raise InputError(f"{label} must be a list of values or a table {{start, stop, num}}, got {show(spec)}")


def _base_scene(value, sweep_dir: Path | None) -> tuple[dict, Path | None, str]:
    if not isinstance(value, str) or not value:
        raise InputError(f"scene must name a built-in scene ({', '.join(builtin_names())}) or a TOML scene file, "
                         f"got {show(value)}")
    if value in builtin_names():
        return tomllib.loads(scene_to_toml(builtin(value))), None, value
    path = Path(value)
    if not path.is_absolute() and sweep_dir is not None:
        path = sweep_dir / path
    data = read_toml(path, f"scene {printable(value)}", "scene file",
                     f"no such scene file, and not a built-in scene (built-ins: {', '.join(builtin_names())})")
    return data, path.parent, printable(str(data.get("name", path.stem)))


def read_sweep(path: str | Path) -> SweepSpec:
    """Read and validate the sweep file at ``path`` (InputError on any problem, naming the field)."""
    path = Path(path)
    label = printable(path)
    data = read_toml(path, label, "sweep file")
    try:
        spec = sweep_from_dict(data, path.parent)
    except InputError as exc:
        raise InputError(f"{label}: {exc}") from None
    spec.source = label
    return spec


def sweep_from_dict(data: dict, sweep_dir: Path | None = None) -> SweepSpec:
    for key in data:
        if key not in TOP_KEYS:
            raise InputError(f"unknown key {show(key)} (known: {', '.join(TOP_KEYS)})")
    base, base_dir, base_name = _base_scene(data.get("scene"), sweep_dir)
    method = choice("method", data.get("method", "mixed"), METHODS)
    axes_t = data.get("axes")
    if not isinstance(axes_t, dict) or not axes_t:
        raise InputError("axes must be a table with at least one axis ([axes] \"motion.Omega_s\" = [...])")
    sample = data.get("sample", {})
    if not isinstance(sample, dict):
        raise InputError(f"sample must be a table, got {show(sample)}")
    for key in sample:
        if key not in ("kind", "n", "seed"):
            raise InputError(f"unknown key {show('sample.' + key)} (known: sample.kind, sample.n, sample.seed)")
    kind = choice("sample.kind", sample.get("kind", "grid"), KINDS)
    spec = SweepSpec(base=base, base_dir=base_dir, base_name=base_name, method=method, axes={}, kind=kind)
    if kind == "lhs":
        n = integer("sample.n", sample.get("n"), 1, MAX_POINTS, " (points of the Latin hypercube)")
        seed = sample.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise InputError(f"sample.seed must be an integer, got {show(seed)}")
        spec.n, spec.seed = n, seed
        for name, axis in axes_t.items():
            if not isinstance(axis, dict) or "num" in axis:
                raise InputError(f'{_axis(name)} must be a range {{start, stop}} with sample.kind = "lhs"')
            _require(_axis(name), axis, ("start", "stop"))
            spec.ranges[name] = (finite(f"{_axis(name)}.start", axis.get("start")),
                                 finite(f"{_axis(name)}.stop", axis.get("stop")))
    else:
        if "n" in sample or "seed" in sample:
            raise InputError(f"sample.n and sample.seed are for sample.kind = \"lhs\", not {kind!r}")
        spec.axes = {name: _axis_values(name, axis) for name, axis in axes_t.items()}
        if kind == "list":
            sizes = {name: len(v) for name, v in spec.axes.items()}
            if len(set(sizes.values())) > 1:
                raise InputError(f"sample.kind = \"list\" zips the axes, which need the same length; got {sizes}")
    count = point_count(spec)
    if count > MAX_POINTS:
        raise InputError(f"axes: the sweep has {count} points, more than {MAX_POINTS}")
    run = data.get("run", {})
    if not isinstance(run, dict):
        raise InputError(f"run must be a table, got {show(run)}")
    for key in run:
        if key not in RUN_KEYS:
            raise InputError(f"unknown key {show('run.' + key)} (known: {', '.join('run.' + k for k in RUN_KEYS)})")
    spec.run = dict(run)
    _check_run(spec)
    estimate = data.get("estimate_error", False)
    if not isinstance(estimate, bool):
        raise InputError(f"estimate_error must be true or false, got {show(estimate)}")
    spec.estimate_error = estimate
    return spec


def point_count(spec: SweepSpec) -> int:
    """The number of points of a sweep, without building one: ``n`` of a Latin hypercube, the common length of
    zipped axes, or the product of a grid's axis lengths."""
    if spec.kind == "lhs":
        return spec.n
    sizes = [len(values) for values in spec.axes.values()]
    return sizes[0] if spec.kind == "list" else math.prod(sizes)


def _check_run(spec: SweepSpec) -> None:
    """The run options against the base scene, once before any point (runtime.simulate.check_run; a point that
    sets its own run.t_end is checked again when it runs)."""
    from ...runtime.simulate import API_FIELDS, check_run

    try:
        base = scene_from_dict(copy.deepcopy(spec.base), spec.base_dir)
    except InputError as exc:
        raise InputError(f"scene {spec.base_name}: {exc}") from None
    check_run(base, **spec.run, fields={key: f"run.{key}" for key in API_FIELDS})


def points(spec: SweepSpec) -> list[dict]:
    """The points of a sweep, in order: {axis: value} each. A grid is the product of the axes (the last axis
    varies fastest); a list zips them; a Latin hypercube draws ``n`` points, one per stratum of every axis, with
    Python's seeded ``random`` (the same seed gives the same points everywhere)."""
    if spec.kind == "lhs":
        rng = random.Random(spec.seed)
        columns = {}
        for name, (lo, hi) in spec.ranges.items():
            strata = list(range(spec.n))
            rng.shuffle(strata)
            columns[name] = [lo + (hi - lo) * (s + rng.random()) / spec.n for s in strata]
        return [{name: columns[name][k] for name in spec.ranges} for k in range(spec.n)]
    names = list(spec.axes)
    if spec.kind == "list":
        return [dict(zip(names, values, strict=True)) for values in zip(*(spec.axes[n] for n in names), strict=True)]
    out: list[dict] = [{}]
    for name in names:
        out = [dict(p, **{name: v}) for p in out for v in spec.axes[name]]
    return out


def point_scene(spec: SweepSpec, point: dict, index: int) -> tuple[Scene, str]:
    """The scene and method of one point (every axis but ``method`` is a scene field, dotted as in the scene
    file, and set as :meth:`Scene.replace` sets it: ``model.scene.vary``); an InputError names the point and the
    field."""
    try:
        method = choice("method", point[METHOD_AXIS], METHODS) if METHOD_AXIS in point else spec.method
        scene = vary(spec.base, {k: v for k, v in point.items() if k != METHOD_AXIS}, spec.base_dir)
    except InputError as exc:
        shown = ", ".join(f"{printable(k)} = {show(v)}" for k, v in point.items())
        raise InputError(f"{spec.source + ': ' if spec.source else ''}point {index} ({shown}): {exc}") from None
    return scene, method
