"""Tabulated 3-D section columns (``[section] file`` with EI_flap, EI_lag, GJ, flap_inertia, edge_inertia, twist;
generator/model/blade.py): the table gives the modal weights that the polynomial keys give, to the accuracy of
its linear interpolation, its columns are checked as the keys are, and it still needs a specialised kernel where
the general quadrature kernel cannot follow its rows."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import generator
from generator.contract import general_cannot_run
from generator.errors import InputError
from generator.model.scene import load_scene, scene_from_dict

BEAM = load_scene("cantilever").beam
EI = BEAM.E * BEAM.I
#: A pitched, pre-twisted blade, EI_lag != EI_flap, every out-of-plane property quadratic in x/L
POLY = {"EI_flap": [EI, -0.5 * EI, 0.2 * EI], "EI_lag": [4 * EI, -2.0 * EI, 0.5 * EI],
        "GJ": [0.6 * EI, -0.3 * EI, 0.1 * EI], "flap_inertia": [1e-3, -6e-4, 2e-4],
        "edge_inertia": [4e-3, -2e-3, 5e-4], "twist": [12.0, -20.0, 6.0]}
COMMON = {"name": "blade", "beam": {"pitch": 25.0}, "motion": {"profile": "constant", "Omega_s": 0.0},
          "modes": {"counts": "axial=6,lag=6,flap=6,twist=3"}}


def _value(c, xi):
    return sum(ck * xi**k for k, ck in enumerate(c))


def write_table(path: Path, rows: int, columns=tuple(POLY), header: bool = True) -> None:
    """The section sampled at rows + 1 equally spaced x: the beam's rho, EA, EI, then the ``columns``."""
    lines = ["x, rho, EA, EI" + "".join(f", {c}" for c in columns)] if header else []
    for xi in np.linspace(0.0, 1.0, rows + 1):
        values = [xi * BEAM.L, BEAM.rho, BEAM.E * BEAM.A, EI] + [_value(POLY[c], xi) for c in columns]
        lines.append(", ".join(repr(float(v)) for v in values))
    path.write_text("\n".join(lines) + "\n")


def test_the_table_columns_are_the_blades_weights(tmp_path):
    """At the rows the tabulated weights (EI22 ... Jdc2) are the polynomial blade's, to rounding; between rows
    within the linear interpolant's error; a file without a header takes the columns in the keys' order."""
    write_table(tmp_path / "s.csv", 8)
    write_table(tmp_path / "bare.csv", 8, header=False)
    table = scene_from_dict({**COMMON, "section": {"file": "s.csv"}}, tmp_path).blade
    bare = scene_from_dict({**COMMON, "section": {"file": "bare.csv"}}, tmp_path).blade
    poly = scene_from_dict({**COMMON, "section": POLY}).blade
    assert table.columns == tuple(POLY) and bare.key() == table.key() and table.varies() and table.has_twist_inertia
    rows = np.linspace(0.0, 1.0, 9)
    for weight in ("EI22", "EI33", "EI23", "GJ", "Ip", "Jq", "Jds2", "Jdc2"):
        scale = np.max(np.abs(poly.weight(weight, rows, np.full(9, EI)))) + 1e-300
        np.testing.assert_allclose(table.weight(weight, rows, np.full(9, EI)), poly.weight(weight, rows, EI),
                                   rtol=1e-13, atol=1e-13 * scale)


@pytest.mark.slow
def test_a_tabulated_blade_has_the_polynomial_blades_frequencies(tmp_path):
    """The first four frequencies of the pitched (25 deg), pre-twisted (12 - 20 x/L + 6 (x/L)^2 deg) blade with
    EI_lag = 4 EI_flap at the root, at gamma = 0 and 3 (HDV, 6 modes per bending field, 3 twist modes), from the
    polynomial keys and from tables of 10 and 20 rows of the same section. The linear interpolant is off by
    h^2/8 max|f''|, so the frequencies differ by O(h^2): measured 2.0e-4 at 10 rows and 5.0e-5 at 20, a ratio of
    4.0 (h^2); the bound sums each column's relative error h^2/8 max|f''|/min|f| and the twist's rotation of the
    stiffness, (EI_lag - EI_flap)/EI_flap times its error in rad."""
    scale = np.sqrt(BEAM.rho * BEAM.L**4 / EI)
    omega = [0.0, 3.0 / scale]
    poly = scene_from_dict({**COMMON, "section": POLY})
    reference = np.array(generator.frequencies(poly, omega=omega, method="hdv", count=4)["frequencies"])
    xi = np.linspace(0.0, 1.0, 2001)
    curvature = {k: abs(2 * c[2]) for k, c in POLY.items()}
    relative = sum(curvature[k] / np.min(_value(POLY[k], xi)) for k in POLY if k != "twist")
    spread = np.max(_value(POLY["EI_lag"], xi) - _value(POLY["EI_flap"], xi)) / np.min(_value(POLY["EI_flap"], xi))
    relative += spread * np.radians(curvature["twist"])
    errors = []
    for rows in (10, 20):
        write_table(tmp_path / f"s{rows}.csv", rows)
        scene = scene_from_dict({**COMMON, "section": {"file": f"s{rows}.csv"}}, tmp_path)
        got = np.array(generator.frequencies(scene, omega=omega, method="hdv", count=4)["frequencies"])
        errors.append(np.max(np.abs(got / reference - 1)))
        assert errors[-1] <= relative / (8 * rows**2), (rows, errors[-1])
    assert 3.5 <= errors[0] / errors[1] <= 4.5  # second order in the row spacing


def test_a_tabulated_3d_section_still_needs_a_specialised_quadrature_kernel(tmp_path):
    write_table(tmp_path / "s.csv", 4)
    scene = scene_from_dict({**COMMON, "section": {"file": "s.csv"}}, tmp_path)
    assert scene.spatial
    assert "specialised" in general_cannot_run("quadrature", scene)
    assert general_cannot_run("unrolled", scene) is None


@pytest.mark.parametrize("header, change, message", [
    ("x, rho, EA, EI, EI_flap", {"EI_flap": -1.0}, "section.file row 2: EI_flap must be > 0"),
    ("x, rho, EA, EI, GJ", {"GJ": 0.0}, "section.file row 2: GJ must be > 0"),
    ("x, rho, EA, EI, edge_inertia", {"edge_inertia": -1e-3}, "section.file row 2: edge_inertia must be >= 0"),
    ("x, rho, EA, EI, chord", {}, "column 5 'chord' must be one of EI_flap, EI_lag"),
    ("x, rho, EA, EI, GJ, GJ", {}, "column 6 'GJ' must be one of"),
    ("x, rho, EA, EI, GJ, twist", {"width": 5}, "the header names 6 columns, the rows hold 5"),
])
def test_a_bad_section_column_is_a_one_line_input_error(tmp_path, header, change, message):
    names = header.split(", ")[4:]
    extra = [change.get(n, 1.0) for n in names][:change.get("width", 4 + len(names)) - 4]
    rows = [f"{x}, 1.2, 2.8e7, 1.4e4" + "".join(f", {v!r}" for v in values)
            for x, values in ((0, [1.0] * len(extra)), (10, extra))]
    (tmp_path / "s.csv").write_text("\n".join([header, *rows]) + "\n")
    with pytest.raises(InputError, match=message) as info:
        scene_from_dict({**COMMON, "section": {"file": "s.csv"}}, tmp_path)
    assert "\n" not in str(info.value)


def test_a_property_as_coefficients_and_as_a_column_is_refused(tmp_path):
    write_table(tmp_path / "s.csv", 4, columns=("GJ",))
    with pytest.raises(InputError, match="section.GJ: give it as coefficients or as a column of section.file"):
        scene_from_dict({**COMMON, "section": {"file": "s.csv", "GJ": [0.5 * EI]}}, tmp_path)
    scene = scene_from_dict({**COMMON, "section": {"file": "s.csv", "twist": [5.0]}}, tmp_path)  # another key
    assert scene.blade.columns == ("GJ",) and scene.blade.twist == (5.0,)
