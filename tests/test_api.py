"""The public API: the README's example runs as written, and the API makes the command line's checks."""
from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

import generator as bg
from generator.errors import InputError

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_example() -> str:
    text = README.read_text()
    m = re.search(r"<!-- api-example -->\n```python\n(.*?)```", text, re.S)
    assert m, "the README has no API example block"
    return m.group(1)


def test_the_readme_api_example_runs_as_written():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(readme_example(), "README.md (api example)", "exec"), {})
    lines = out.getvalue().splitlines()
    assert lines[0] == "True ok 3001"
    peak, when = re.match(r"peak tip lag (-?[\d.]+) m at t = ([\d.]+) s", lines[1]).groups()
    # three modes already give the paper's Fig. 3 within 1 % (docs/convergence.md: -0.576 m at 6.8 s with five)
    assert float(peak) == pytest.approx(-0.576, rel=0.02) and float(when) == pytest.approx(6.8, abs=0.2)
    assert lines[2].startswith("(3001, 12) ")
    assert np.isfinite(float(lines[3]))


# (id, command-line options, API keywords, the flag the command line names, the keyword the API names, the
# rest of the message). One validation serves both routes (runtime.simulate.check_run, model.scene's counts):
# the message must be the same, word for word, but for the field's name.
BOTH_ROUTES = [
    ("t-end-above-max", ["--t-end", "1e9"], dict(t_end=1e9), "--t-end", "t_end",
     ": must be at most 1e+06 s, got 1e+09"),
    ("t-end-zero", ["--t-end", "0"], dict(t_end=0), "--t-end", "t_end", ": must be a finite positive number, got 0"),
    ("t-end-nan", ["--t-end", "nan"], dict(t_end=float("nan")), "--t-end", "t_end",
     ": must be a finite positive number, got nan"),
    ("dt-out-negative", ["--dt-out", "-1"], dict(dt_out=-1), "--dt-out", "dt_out",
     ": must be a finite positive number, got -1"),
    ("dt-out-beyond-end", ["--dt-out", "100"], dict(dt_out=100), "--dt-out", "dt_out",
     ": 100 s exceeds the end time 30 s"),
    ("row-limit", ["--t-end", "1e5", "--dt-out", "1e-4"], dict(t_end=1e5, dt_out=1e-4), "--t-end", "t_end",
     ": 100000 s at an output step of 0.0001 s gives more than 1e+07 output rows"),
    ("row-limit-default-step", ["--t-end", "1e6"], dict(t_end=1e6), "--t-end", "t_end",
     ": 1e+06 s at an output step of 0.01 s gives more than 1e+07 output rows"),
    ("rtol-one", ["--rtol", "1"], dict(rtol=1), "--rtol", "rtol", ": must be below 1, got 1"),
    ("rtol-inf", ["--rtol", "inf"], dict(rtol=float("inf")), "--rtol", "rtol",
     ": must be a finite positive number, got inf"),
    ("rtol-word", ["--rtol", "tight"], dict(rtol="tight"), "--rtol", "rtol",
     ": must be a finite positive number, got 'tight'"),
    ("atol-zero", ["--atol", "0"], dict(atol=0.0), "--atol", "atol", ": must be a finite positive number, got 0"),
    ("max-deflection-negative", ["--max-deflection", "-2"], dict(max_deflection=-2.0), "--max-deflection",
     "max_deflection", ": must be a finite positive number, got -2"),
    ("counts-three", ["--modes", "5,5,5"], dict(counts=(5, 5, 5)), "--modes", "counts",
     " must be 4 integers mu1, mu2, nu1, nu2, got [5, 5, 5] (3 items)"),
    ("counts-zero", ["--modes", "0,5,5,5"], dict(counts=(0, 5, 5, 5)), "--modes", "counts",
     "[0] (mu1) must be an integer from 1 to 40, got 0"),
    ("counts-fraction", ["--modes", "5,5,5,5.5"], dict(counts=(5, 5, 5, 5.5)), "--modes", "counts",
     "[3] (nu2) must be an integer from 1 to 40, got 5.5"),
    ("counts-above-max", ["--modes", "5,41,5,5"], dict(counts=[5, 41, 5, 5]), "--modes", "counts",
     "[1] (mu2) must be an integer from 1 to 40, got 41"),
    ("method", ["--method", "exactly"], dict(method="exactly"), "--method", "method",
     ": unknown method 'exactly' (known: mixed, nnc, hdv, cl, exact)"),
    ("integrator", ["--integrator", "euler"], dict(integrator="euler"), "--integrator", "integrator",
     ": unknown integrator 'euler' (known: native, rodas, radau, bdf, lsoda, rk45, dop853)"),
]


@pytest.mark.parametrize("case, argv, kwargs, flag, keyword, rest", BOTH_ROUTES, ids=[c[0] for c in BOTH_ROUTES])
def test_the_api_and_the_command_line_give_the_same_message(case, argv, kwargs, flag, keyword, rest, capsys,
                                                             tmp_path, monkeypatch):
    from generator import cli

    monkeypatch.setenv("BEAMGEN_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(InputError) as raised:
        bg.simulate("cantilever", **kwargs)
    assert str(raised.value) == keyword + rest
    rc = cli.main(["simulate", "cantilever", "--quiet", *argv])
    out, err = capsys.readouterr()
    assert (rc, out, err) == (2, "", f"error: {flag}{rest}\n")
    assert not (tmp_path / "cache").exists()  # rejected before any kernel was looked for or built


def test_write_csv_writes_the_command_lines_csv_to_a_path(tmp_path):
    result = bg.simulate("cantilever", t_end=0.05, backend="numpy")
    for target in (tmp_path / "run.csv", str(tmp_path / "run-str.csv")):
        bg.write_csv(result, target)
        lines = Path(target).read_text().splitlines()
        assert lines[0] == "t,u1,u2" and len(lines) == 1 + len(result.t) == 7
        assert [float(v) for v in lines[-1].split(",")] == pytest.approx([0.05, result.u1[-1], result.u2[-1]])
    stream = io.StringIO()
    bg.write_csv(result, stream)
    assert stream.getvalue() == (tmp_path / "run.csv").read_text()
    with pytest.raises(InputError, match="target: directory .* does not exist"):
        bg.write_csv(result, tmp_path / "absent" / "run.csv")


def test_a_kernel_of_another_scene_or_count_is_refused():
    cantilever = bg.load_scene("cantilever")
    kernel = bg.kernel("mixed", (5, 5, 5, 5), scene=cantilever, specialize=True, backend="numpy")
    with pytest.raises(InputError, match="specialised to the scene"):
        bg.simulate("simply-supported", kernel=kernel, counts=(5, 5, 5, 5))
    with pytest.raises(InputError, match="counts: .* but the kernel"):
        bg.simulate(cantilever, kernel=kernel, counts=(3, 3, 3, 3))
    with pytest.raises(InputError, match="method: 'nnc', but the kernel"):
        bg.simulate(cantilever, kernel=kernel, method="nnc")


# --- derivation features travel with the kernel -------------------------------------------------------------
def _needs(feature: str):
    """A scene that needs the derivation feature (each in contract.FEATURES has one here)."""
    from generator.model.scene import scene_from_dict

    return {"tip_inertia": lambda: scene_from_dict({"name": "tip", "tip": {"mass": 2.4, "inertia": 12.0},
                                                    "run": {"t_end": 0.5}})}[feature]()


def test_every_feature_has_a_scene_that_needs_it_here():
    from generator.contract import FEATURES, scene_features

    for name in FEATURES:
        assert scene_features(_needs(name)) == {name}
    assert scene_features(bg.load_scene("cantilever")) == frozenset()


@pytest.mark.parametrize("feature", ["tip_inertia"])
@pytest.mark.slow
def test_a_feature_reaches_the_auto_kernel_above_the_quadrature_threshold(feature):
    """api.derive -> generate -> load -> simulate with form auto at 17 coordinates, where auto picks the quadrature
    form (whose emission derives the kinetic part again): the kernel's rhs is the hand form's (model.hand_numpy,
    an independent route) for the scene that needs the feature, to rounding, and for a scene without it too (its
    terms vanish there); the kernel derived without it misses the hand form by the physics, and simulate refuses
    it in one line."""
    from generator.contract import QUADRATURE_ABOVE
    from generator.model.hand_numpy import HandModel
    from generator.model.scene import Counts, with_counts
    from generator.runtime.params import parameter_values

    counts = (9, 8, 4, 4)
    assert counts[0] + counts[1] > QUADRATURE_ABOVE
    needs, plain_scene = (with_counts(s, Counts(*counts)) for s in (_needs(feature), bg.load_scene("cantilever")))
    code = bg.generate(bg.derive("mixed", counts, features={feature}))
    assert code.meta["form"] == "quadrature" and code.meta["features"] == [feature]
    kernel = bg.load(code)
    without = bg.load(bg.generate(bg.derive("mixed", counts)), backend="numpy")
    assert "features" not in without.meta
    y = 0.01 * np.random.default_rng(5).standard_normal(kernel.states)
    u = np.array([3.0, 0.4, 0.0, 0.0, 0.0, 0.0])

    def miss(k, scene) -> float:
        hand = HandModel(scene, "mixed", counts).rhs(y, u)
        return float(np.max(np.abs(k.rhs(y, u, parameter_values(k.meta, scene)) - hand)) / np.max(np.abs(hand)))

    assert miss(kernel, needs) < 1e-12  # measured 1.6e-15
    assert miss(kernel, plain_scene) < 1e-12  # the feature's terms are zero without what they model
    assert miss(without, needs) > 1e-4  # measured 8e-3: the rotary inertia's terms are missing
    result = bg.simulate(needs, kernel=kernel)
    assert result.ok and len(result.t) == 51 and np.max(np.abs(result.u2)) > 0
    with pytest.raises(InputError, match=rf"^kernel: mixed_9_8_4_4_quad was derived without {feature}, which the "
                                         rf"scene tip needs \(.*\); derive it with features={{'{feature}'}}$"):
        bg.simulate(needs, kernel=without)


def test_features_are_checked_where_they_enter():
    with pytest.raises(InputError, match=r"^features: unknown feature 'twist' \(known: tip_inertia\)$"):
        bg.derive("mixed", (2, 2, 2, 2), features={"twist"})
    tip = _needs("tip_inertia")
    with pytest.raises(InputError, match="^kernel: mixed_2_2_2_2 was derived without tip_inertia"):
        bg.generate(bg.derive("mixed", (2, 2, 2, 2)), tip)  # specialised to a scene it cannot run: refused first
    kernel = bg.kernel("mixed", (2, 2, 2, 2), features="tip_inertia", backend="numpy")
    assert kernel.name == "mixed_2_2_2_2_J" and kernel.meta["features"] == ["tip_inertia"]
