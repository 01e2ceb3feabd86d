"""Hypothesis strategies of the fuzzer: scene files, table files, sweep files and command lines, valid and broken.

A value of a field is drawn from one of three kinds:

* ``tame``: valid and cheap to run (physical numbers near the paper's, t_end of a few hundredths of a second, the
  counts of the kernels in generated/), so that a case that passes validation costs milliseconds;
* ``broken``: outside the field's documented range (docs/cli.md, Limits) or of the wrong type, so that validation
  must stop the case;
* ``wild``: anything TOML can hold (huge and tiny numbers, NaN and inf, strings that look like numbers, dates,
  arrays, nested tables), valid or not. Files that are only read, never run, take wild values.

The TOML writer below is the fuzzer's own (the standard library reads TOML but does not write it).
"""
from __future__ import annotations

import datetime
import functools
import json
import math

from hypothesis import strategies as st

from generator.checks import MAX_ATOL, MAX_T_END

# ------------------------------------------------------------------------------------------------ TOML
def toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes, but for characters beyond the BMP (TOML takes them as they are, not as
    surrogate pairs) and DEL (which TOML wants escaped)."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(value) -> str:
    """``value`` as an inline TOML value (a dict as an inline table)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return value.isoformat()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{toml_string(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def toml_document(data: dict) -> str:
    """A TOML document: plain values first, then one [table] per dict value."""
    lines = [f"{toml_string(k)} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for key, table in data.items():
        if isinstance(table, dict):
            lines += ["", f"[{toml_string(key)}]"] + [f"{toml_string(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------- values
def one_in(k: int) -> st.SearchStrategy[bool]:
    """True one time in ``k`` (hypothesis favours small integers, so ``integers(0, k - 1) == 0`` would be more)."""
    return st.sampled_from([False] * (k - 1) + [True])


SPECIAL_FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, 1e-300, 1e-15, 1e15, 1.0000001e15, 1e16, 1e300,
                  -1e300, 1.7976931348623157e308]
HUGE_INTS = [2**63 - 1, -(2**63), 10**30, -(10**30), 10**400]
NUMBERISH = ["nan", "inf", "-inf", "1e10", "5", "0x10", "1_000", " 1", "", "1e", "\u0665", "+5", "1e400"]

wild_scalar = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(SPECIAL_FLOATS),
    st.integers(min_value=-(2**64), max_value=2**64),
    st.sampled_from(HUGE_INTS),
    st.booleans(),
    st.sampled_from(NUMBERISH),
    st.text(max_size=20),
    st.datetimes(timezones=st.just(datetime.timezone.utc)),
    st.dates(),
)
wild = st.recursive(wild_scalar, lambda inner: st.one_of(st.lists(inner, max_size=5),
                                                         st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                    max_leaves=8)
"""Anything a TOML file can hold."""


def broken_number(low: float = 0.0, high: float = 1e15, inclusive_low: bool = False):
    """A value outside [low, high] (``low`` itself too unless ``inclusive_low``) or not a number at all."""
    return st.one_of(
        st.sampled_from([math.nan, math.inf, -math.inf, high * 10, -high * 10] + ([] if inclusive_low else [low])),
        st.floats(max_value=low, exclude_max=inclusive_low, allow_nan=False, allow_infinity=False),
        st.sampled_from(NUMBERISH + [True, False, [], [1.0], {}]),
        st.sampled_from(HUGE_INTS).map(lambda n: abs(n) * 10 ** 20),
    )


# ---------------------------------------------------------------------------------------- scene files
#: The tame value of each field of a scene file (valid, and cheap to run at the counts of generated/)
TAME: dict[str, dict[str, st.SearchStrategy]] = {
    "beam": {"rho": st.floats(0.5, 10.0), "E": st.floats(1e9, 2e11), "A": st.floats(1e-4, 1e-2),
             "I": st.floats(1e-8, 1e-6), "L": st.floats(2.0, 20.0), "hub_radius": st.floats(0.0, 2.0)},
    "supports": {"kind": st.sampled_from(["cantilever", "simply-supported"])},
    "motion": {"profile": st.sampled_from(["spin-up", "constant", "spin-down"]), "Omega_s": st.floats(0.0, 8.0),
               "T_s": st.floats(1.0, 30.0)},
    "modes": {"counts": st.sampled_from([[5, 5, 5, 5], [5, 5, 6, 5]])},
    "output": {"x": st.floats(0.0, 2.0)},
    "run": {"t_end": st.floats(0.01, 0.04)},
    "tip": {"mass": st.floats(0.0, 1.0), "inertia": st.just(0.0)},
}
"""Every other key (base, harmonic and table motion, sections, mode families) is read-only fuzz: see SCENE_KEYS."""

#: Valid, and as far from the paper's numbers as the limits allow (docs/cli.md, Limits)
EXTREME = st.sampled_from([5e-324, 1e-300, 1e-30, 1e-15, 1e-9, 1e9, 1e15, 999999999999999.9])

#: The numeric fields that take EXTREME values
EXTREME_FIELDS = [("beam", k) for k in ("rho", "E", "A", "I", "L", "hub_radius")] + [
    ("motion", k) for k in ("Omega_s", "T_s", "Omega_0", "amplitude", "frequency")] + [
    ("tip", "mass"), ("base", "frequency"), ("run", "t_end")]

#: Every key of a scene file (generator/model/scene.py, SCHEMA), with the values worth trying besides wild ones
SCENE_KEYS: dict[str, dict[str, st.SearchStrategy]] = {
    "beam": {k: st.one_of(v, EXTREME) for k, v in TAME["beam"].items()},
    "supports": {"kind": st.sampled_from(["cantilever", "simply-supported", "free-free", "Cantilever"])},
    "motion": {"profile": st.sampled_from(["spin-up", "constant", "spin-down", "harmonic", "table", "ramp"]),
               "Omega_s": st.one_of(st.floats(0.0, 8.0), EXTREME), "T_s": st.one_of(st.floats(1.0, 30.0), EXTREME),
               "Omega_0": st.one_of(st.floats(-5.0, 5.0), EXTREME),
               "amplitude": st.one_of(st.floats(-2.0, 2.0), EXTREME), "frequency": st.one_of(st.floats(0.1, 5.0),
                                                                                             EXTREME),
               "file": st.sampled_from(["table.csv", "missing.csv", "", "sub/", "a" * 300])},
    "base": {"acceleration": st.lists(st.floats(-20, 20), min_size=2, max_size=2),
             "profile": st.sampled_from(["harmonic", "table", "none"]),
             "amplitude": st.lists(st.one_of(st.floats(-0.5, 0.5), EXTREME), min_size=2, max_size=2),
             "frequency": st.one_of(st.floats(0.1, 5.0), EXTREME),
             "file": st.sampled_from(["table.csv", "missing.csv"])},
    "modes": {"counts": st.one_of(st.sampled_from([[5, 5, 5, 5], [5, 5, 6, 5], [1, 1, 1, 1], [40, 40, 40, 40]]),
                                  st.lists(st.integers(-2, 45), min_size=0, max_size=6)),
              "strain_basis1": st.sampled_from(["legendre", "monomial", "axial-derivative:fixed-free-rod",
                                                "constant+axial-derivative:fixed-fixed-rod",
                                                "bending-curvature:clamped-free", "nonsense"]),
              "strain_basis2": st.sampled_from(["legendre", "monomial", "bending-curvature:pinned-pinned",
                                                "bending-curvature:clamped-mass", "axial-derivative:fixed-free-rod"]),
              "axial": st.sampled_from(["fixed-free-rod", "fixed-fixed-rod", "fixed-mass-rod", "clamped-free"]),
              "bending": st.sampled_from(["clamped-free", "pinned-pinned", "clamped-mass", "fixed-free-rod"])},
    "output": {"x": st.floats(0.0, 25.0)},
    "run": {"t_end": st.floats(0.01, 2e6)},
    "tip": {"mass": st.one_of(st.floats(0.0, 5.0), EXTREME), "inertia": st.floats(0.0, 5.0),
            "x": st.floats(0.0, 25.0)},
    "section": {"rho": st.lists(st.one_of(st.floats(-3.0, 3.0), EXTREME), min_size=0, max_size=10),
                "EA": st.lists(st.floats(-1e8, 1e8), min_size=0, max_size=10),
                "EI": st.lists(st.floats(-1e5, 1e5), min_size=0, max_size=10),
                "file": st.sampled_from(["table.csv", "missing.csv"])},
}
NAMES = st.one_of(st.sampled_from(["beam", "my-beam", "a.b_c", "", ".hidden", "-x", "x" * 65, "x*/ /*", "a\nb",
                                   "../up", "na\u00efve"]), st.text(max_size=70))


@st.composite
def scene_data(draw, values: str = "wild") -> dict:
    """The data of a scene file. ``values="wild"``: any key (unknown ones too) with a listed or a wild value, tables
    replaced by scalars and scalars by tables; ``"tame"``: only the TAME keys, each left out or tame."""
    data: dict = {}
    if values == "tame":
        if draw(st.booleans()):
            data["name"] = draw(st.sampled_from(["beam", "fuzz-1", "a.b_c"]))
        for table, keys in TAME.items():
            chosen = {k: draw(s) for k, s in keys.items() if draw(one_in(4))}
            if chosen:
                data[table] = chosen
        data.setdefault("run", {})["t_end"] = draw(TAME["run"]["t_end"])
        return data
    if draw(one_in(3)):  # a tame scene with a few numbers as far out as the limits allow
        data = draw(scene_data("tame"))
        for table, key in draw(st.lists(st.sampled_from(EXTREME_FIELDS), min_size=1, max_size=3, unique=True)):
            data.setdefault(table, {})[key] = draw(EXTREME)
            if table == "motion" and key in ("Omega_0", "amplitude", "frequency"):
                data["motion"]["profile"] = "harmonic"
                data["motion"].setdefault("frequency", 1.0)
            if table == "base" and key == "frequency":
                data["base"].update(profile="harmonic", amplitude=[draw(EXTREME), 0.0])
        return data
    if draw(st.booleans()):  # a tame scene with a few fields changed to listed or wild values
        data = draw(scene_data("tame"))
        for _ in range(draw(st.integers(0, 3))):
            table = draw(st.sampled_from(sorted(SCENE_KEYS)))
            key = draw(st.sampled_from(sorted(SCENE_KEYS[table])))
            value = draw(st.one_of(SCENE_KEYS[table][key], SCENE_KEYS[table][key], wild))
            if not isinstance(data.get(table), dict):
                data[table] = {}
            data[table][key] = value
        return data
    if draw(one_in(4)):
        data["name"] = draw(st.one_of(NAMES, wild))
    for table in draw(st.lists(st.sampled_from(sorted(SCENE_KEYS)), max_size=5, unique=True)):
        kind = draw(st.integers(0, 9))
        if kind == 0:  # a scalar (or an array) where a table belongs
            data[table] = draw(wild_scalar)
            continue
        keys = SCENE_KEYS[table]
        chosen = {}
        for key in draw(st.lists(st.sampled_from(sorted(keys)), max_size=len(keys), unique=True)):
            chosen[key] = draw(st.one_of(keys[key], keys[key], wild))
        if kind == 1:
            chosen[draw(st.text(min_size=1, max_size=10))] = draw(wild)  # an unknown key
        data[table] = chosen
    if draw(one_in(10)):
        data[draw(st.text(min_size=1, max_size=10))] = draw(wild)  # an unknown top-level key
    return data


@st.composite
def scene_bytes(draw) -> bytes:
    """A scene file's bytes: mostly the TOML of scene_data, sometimes cut, corrupted, padded beyond the size cap,
    or random bytes."""
    kind = draw(st.sampled_from(["toml"] * 15 + ["binary", "insert", "cut", "crlf", "padded"]))
    if kind == "binary":
        return draw(st.binary(max_size=200))
    text = toml_document(draw(scene_data())).encode()
    if kind == "insert":
        cut = draw(st.integers(0, len(text)))
        return text[:cut] + draw(st.binary(min_size=1, max_size=8)) + text[cut:]
    if kind == "cut":
        return text[:draw(st.integers(0, len(text)))]
    if kind == "crlf":
        return b"\xef\xbb\xbf" + text.replace(b"\n", b"\r\n")
    if kind == "padded":
        return text + b"# " + b"x" * 1_000_000 + b"\n"
    return text


# ---------------------------------------------------------------------------------------------- tables
#: The first column's end in a section table: the default beam's length (a section must span x = 0 to L)
L_DEFAULT = 10.0


@st.composite
def table_bytes(draw, columns: int) -> bytes:
    """A table file of ``columns`` columns: sound rows (t from 0, increasing; positive values), or with one defect:
    a ragged row, a non-numeric or non-finite cell, t not increasing, fewer than 2 rows, a stray line, 10^6 rows,
    just too many rows, or binary bytes; a header, CRLF and a BOM sometimes."""
    defect = draw(st.sampled_from(["none"] * 8 + ["ragged", "cell", "order", "few", "line", "binary", "million",
                                                  "limit"]))
    if defect == "binary":
        return draw(st.binary(max_size=300))
    if defect in ("million", "limit"):  # 10^6 increasing rows (far beyond the size cap), or just over the row limit
        return _increasing_rows(10**6 if defect == "million" else 100_001, columns)
    count = draw(st.integers(0, 1)) if defect == "few" else draw(st.integers(2, 12))
    t = sorted(draw(st.lists(st.floats(0.0, L_DEFAULT), min_size=count, max_size=count, unique=True)))
    if count >= 2 and draw(st.booleans()):
        t[0], t[-1] = 0.0, L_DEFAULT
    if defect == "order" and count >= 2:
        t = draw(st.permutations(t)) if draw(st.booleans()) else t[:-1] + [t[-2]]
    rows = [[repr(tk)] + [repr(draw(st.floats(0.5, 2.0))) for _ in range(columns - 1)] for tk in t]
    cell = st.one_of(st.sampled_from(["nan", "inf", "x", "", "1e400", " 3 ", "0x1", "1_0", "-1", "0"]),
                     st.floats(allow_nan=True).map(repr), st.floats(-5.0, 5.0).map(repr))
    if rows and defect in ("ragged", "cell"):
        k = draw(st.integers(0, len(rows) - 1))
        if defect == "ragged":
            rows[k] = rows[k][:draw(st.integers(0, columns - 1))] + (["1"] * draw(st.integers(1, 2)) if
                                                                     draw(st.booleans()) else [])
        else:
            rows[k][draw(st.integers(0, columns - 1))] = draw(cell)
    lines = [",".join(r) for r in rows]
    if draw(st.booleans()):
        lines.insert(0, ",".join(["t", "a", "b", "c"][:columns]))
    if defect == "line":
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(["", "# comment", "   ", "\x00", "t,x",
                                                                             "1;2", "\x1c"])))
    text = "\n".join(lines) + ("\n" if draw(st.booleans()) else "")
    if draw(one_in(10)):
        text = "\ufeff" + text.replace("\n", "\r\n")
    return text.encode()


@functools.lru_cache(maxsize=8)
def _increasing_rows(rows: int, columns: int) -> bytes:
    return "".join(f"{k}{',1' * (columns - 1)}\n" for k in range(rows)).encode()


# --------------------------------------------------------------------------------------------- sweeps
AXIS_NAMES = st.one_of(*[st.sampled_from(["motion.Omega_s", "motion.T_s", "beam.L", "beam.E", "beam.hub_radius",
                                        "tip.mass", "tip.x", "output.x", "run.t_end", "method", "modes.counts",
                                        "section.EI", "base.frequency", "motion.profile"])] * 8,
                       st.sampled_from(["beam.colour", "beam", "motion.Omega_s.x", "", "a\nb", "name", "x" * 200]),
                       st.text(max_size=15))


@st.composite
def axis_values(draw):
    kind = draw(st.integers(0, 9))
    if kind == 0:
        return draw(wild)
    if kind < 4:
        span = {"start": draw(st.one_of(st.floats(0.5, 10.0), wild)), "stop": draw(st.one_of(st.floats(0.5, 10.0),
                                                                                              wild))}
        if draw(st.booleans()):
            span["num"] = draw(st.one_of(st.integers(-2, 6), st.sampled_from([100_000, 100_001, 10**9]), wild))
        return span
    if kind < 8:
        return draw(st.lists(st.floats(0.5, 10.0), min_size=1, max_size=4))
    return draw(st.lists(st.one_of(st.floats(0.5, 10.0), st.integers(1, 40),
                                   st.sampled_from(["mixed", "nnc", "exact", "fast", [5, 5, 5, 5], [5, 5]]), wild),
                         min_size=0, max_size=5))


@st.composite
def sweep_data(draw, scene_file: str | None = None) -> dict:
    """The data of a sweep file: a base scene (a built-in, ``scene_file``, or anything), axes, sampling, run; each
    part mostly plausible, sometimes wild."""
    choices = ["cantilever", "simply-supported"] + ([scene_file] if scene_file else [])
    rare = one_in(10)
    if draw(one_in(3)):  # a sweep that runs, with an axis or a run option changed to a listed or a wild value
        data = draw(tame_sweep_data())
        data["scene"] = draw(st.sampled_from(choices))
        for _ in range(draw(st.integers(0, 2))):
            if draw(st.booleans()):
                data["axes"][draw(AXIS_NAMES)] = draw(axis_values())
            else:
                data["run"][draw(st.sampled_from(["rtol", "atol", "integrator", "dt_out", "t_end"]))] = draw(wild)
        return data
    data: dict = {}
    if not draw(rare):
        data["scene"] = draw(st.one_of(wild, st.just("nowhere.toml"))) if draw(rare) else draw(st.sampled_from(choices))
    if draw(one_in(4)):
        data["method"] = draw(wild) if draw(rare) else draw(st.sampled_from(["mixed", "exact", "nnc", "fem"]))
    if not draw(rare):
        data["axes"] = draw(wild) if draw(rare) else draw(st.dictionaries(AXIS_NAMES, axis_values(), min_size=1,
                                                                          max_size=3))
    if draw(one_in(3)):
        sample = {"kind": draw(st.one_of(st.sampled_from(["grid", "list", "lhs", "sobol"]), wild)) if draw(rare)
                  else draw(st.sampled_from(["grid", "list", "lhs"]))}
        if draw(st.booleans()):
            sample["n"] = draw(st.one_of(st.integers(-1, 8), st.sampled_from([10**6, 10**6 + 1, 2**63 - 1]), wild))
        if draw(st.booleans()):
            sample["seed"] = draw(st.one_of(st.integers(), wild))
        data["sample"] = sample
    if draw(one_in(3)):
        keys = {"rtol": st.floats(1e-8, 1e-3), "atol": st.floats(1e-12, 1e-6), "integrator": st.just("rodas"),
                "dt_out": st.just(0.01), "t_end": st.floats(0.01, 0.05), "speed": wild}
        data["run"] = {k: draw(st.one_of(keys[k], wild) if draw(rare) else keys[k])
                       for k in draw(st.lists(st.sampled_from(sorted(keys)), max_size=3, unique=True))}
    if draw(rare) and draw(rare):
        data[draw(st.text(min_size=1, max_size=8))] = draw(wild)
    return data


@st.composite
def tame_sweep_data(draw) -> dict:
    """A sweep that runs in milliseconds: the cantilever, one or two short axes of cheap numbers, a short run."""
    axes = {"motion.Omega_s": draw(st.lists(st.floats(0.0, 8.0), min_size=1, max_size=3))}
    if draw(st.booleans()):
        axes["motion.T_s"] = {"start": draw(st.floats(1.0, 10.0)), "stop": draw(st.floats(1.0, 10.0)),
                              "num": draw(st.integers(1, 2))}
    return {"scene": "cantilever", "axes": axes, "run": {"t_end": draw(st.floats(0.01, 0.03)), "integrator": "rodas"}}


# ------------------------------------------------------------------------------------------- options
#: Each run option of simulate: (tame values, broken values), as the command line types them
def _typed(values) -> st.SearchStrategy:
    return values.map(lambda v: v if isinstance(v, str) else repr(v))


BROKEN_TEXT = st.sampled_from(["nan", "inf", "-inf", "", "x", "1e400", "-0", "1,2", "--", "\x7f", "1e-400"])
OPTIONS: dict[str, tuple[st.SearchStrategy, st.SearchStrategy]] = {
    "--t-end": (_typed(st.floats(0.01, 0.04)),
                st.one_of(_typed(broken_number(0.0, MAX_T_END)), BROKEN_TEXT)),
    "--dt-out": (_typed(st.sampled_from([0.01, 0.005, 0.02])),
                 st.one_of(_typed(broken_number(0.0, 1e15)), BROKEN_TEXT, st.just("1e-12"))),
    "--rtol": (_typed(st.floats(1e-8, 1e-3)), st.one_of(_typed(broken_number(0.0, 0.99)), BROKEN_TEXT,
                                                        st.just("1"))),
    "--atol": (_typed(st.floats(1e-12, 1e-5)), st.one_of(_typed(broken_number(0.0, MAX_ATOL)), BROKEN_TEXT)),
    "--max-deflection": (_typed(st.floats(0.5, 20.0)), st.one_of(_typed(broken_number(0.0, 1e300)), BROKEN_TEXT)),
    "--modes": (st.just("5,5,5,5"), st.one_of(
        st.lists(st.integers(-3, 99), min_size=0, max_size=6).map(lambda c: ",".join(map(str, c))),
        st.sampled_from(["a,b,c,d", "5,5,5,5;rm", "5,5,5,5.5", "", ",,,", "5,5,5,\u0665", "5, 5, 5, 1e3"]))
        .filter(lambda t: t.replace(" ", "") != "5,5,5,5")),
    "--method": (st.sampled_from(["mixed", "nnc", "hdv", "cl", "exact"]),
                 st.sampled_from(["fem", "", "MIXED", "x" * 80])),
    "--integrator": (st.sampled_from(["native", "rodas", "radau", "bdf", "lsoda", "rk45", "dop853"]),
                     st.sampled_from(["euler", "", "Native"])),
    "--backend": (st.sampled_from(["c", "numpy"]), st.sampled_from(["fortran", "", "C"])),
    "--form": (st.sampled_from(["auto", "unrolled", "tables", "quadrature"]), st.sampled_from(["fast", "", "Auto"])),
}
