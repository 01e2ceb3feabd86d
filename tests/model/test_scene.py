"""Facts about scenes (built-ins, TOML files, validation) and the prescribed motion of Eq. 42."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from generator.checks import COUNT_RANGE
from generator.errors import InputError
from generator.model.motion import Motion
from generator.model.scene import (
    Beam,
    Counts,
    builtin,
    builtin_names,
    load_scene,
    parse_counts,
    scene_to_toml,
    with_counts,
)


def write(tmp_path: Path, text: str | bytes, name: str = "scene.toml") -> str:
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    return str(path)


# --------------------------------------------------------------------------------------------- built-ins
def test_builtins_have_the_papers_values() -> None:
    """Table 1 data, spin-up Eq. 42 with Omega_s = 6, T_s = 15, 30 s; L = 10 / 20; tip / midpoint output."""
    assert builtin_names() == ["cantilever", "simply-supported"]
    for name in builtin_names():
        s = builtin(name)
        assert (s.beam.rho, s.beam.E, s.beam.A, s.beam.I) == (1.2, 7.0e10, 4.0e-4, 2.0e-7)
        assert s.motion == Motion("spin-up", 6.0, 15.0)
        assert s.t_end == 30.0 and s.supports == name and s.name == name
    c, ss = builtin("cantilever"), builtin("simply-supported")
    assert c.beam.L == 10.0 and c.output_x == 10.0 and c.counts.as_tuple() == (5, 5, 5, 5)
    assert (c.bending_family, c.axial_family) == ("clamped-free", "fixed-free-rod")
    assert (c.strain_basis1, c.strain_basis2) == ("axial-derivative:fixed-free-rod", "bending-curvature:clamped-free")
    assert ss.beam.L == 20.0 and ss.output_x == 10.0 and ss.counts.as_tuple() == (5, 5, 6, 5)
    assert (ss.bending_family, ss.axial_family) == ("pinned-pinned", "fixed-fixed-rod")
    assert ss.strain_basis1 == "constant+axial-derivative:fixed-fixed-rod"
    assert ss.strain_basis2 == "bending-curvature:pinned-pinned"


def test_load_scene_accepts_builtin_names() -> None:
    """A built-in name is not looked up as a file."""
    assert load_scene("simply-supported") == builtin("simply-supported")


def test_counts_helpers() -> None:
    """Counts print as MU1,MU2,NU1,NU2 and n = mu1 + mu2; with_counts changes only the counts."""
    counts = Counts(3, 4, 5, 6)
    assert str(counts) == "3,4,5,6" and counts.n == 7 and counts.as_tuple() == (3, 4, 5, 6)
    s = with_counts(builtin("cantilever"), counts)
    assert s.counts == counts and dataclasses.replace(s, counts=builtin("cantilever").counts) == builtin("cantilever")


# ----------------------------------------------------------------------------------------------- TOML
FULL = """
name = "test_beam-2.v1"
[beam]
rho = 2.5
E = 2.1e11
A = 1.0e-3
I = 3.0e-7
L = 8
[supports]
kind = "simply-supported"
[motion]
profile = "constant"
Omega_s = 0.0
T_s = 4.0
[modes]
counts = [3, 4, 2, 1]
strain_basis1 = "legendre"
strain_basis2 = "monomial"
[output]
x = 2.0
[run]
t_end = 12.5
"""


def test_every_key_of_a_full_file_is_read(tmp_path: Path) -> None:
    """Each key of a scene file (docs/cli.md, docs/scenes.md) lands in its field; an integer where a float is
    wanted becomes a float."""
    s = load_scene(write(tmp_path, FULL))
    assert s.name == "test_beam-2.v1"
    assert s.beam == Beam(rho=2.5, E=2.1e11, A=1.0e-3, I=3.0e-7, L=8.0) and isinstance(s.beam.L, float)
    assert s.supports == "simply-supported"
    assert s.motion == Motion("constant", 0.0, 4.0)
    assert s.counts == Counts(3, 4, 2, 1)
    assert (s.strain_basis1, s.strain_basis2) == ("legendre", "monomial")
    assert (s.output_x, s.t_end) == (2.0, 12.5)


@pytest.mark.parametrize("name", ["cantilever", "simply-supported"])
def test_toml_round_trip(tmp_path: Path, name: str) -> None:
    """scene_to_toml then load_scene gives back an equal Scene, also after changing every field."""
    s = builtin(name)
    assert load_scene(write(tmp_path, scene_to_toml(s))) == s
    changed = load_scene(write(tmp_path, FULL, "full.toml"))
    assert load_scene(write(tmp_path, scene_to_toml(changed), "again.toml")) == changed


def test_omitted_keys_come_from_the_builtin_of_the_same_kind(tmp_path: Path) -> None:
    """A file that sets only supports.kind and beam.E is the simply-supported built-in with that E."""
    s = load_scene(write(tmp_path, '[supports]\nkind = "simply-supported"\n[beam]\nE = 1.0e9\n'))
    ref = builtin("simply-supported")
    assert s == dataclasses.replace(ref, beam=dataclasses.replace(ref.beam, E=1.0e9))


def test_kind_defaults_to_cantilever(tmp_path: Path) -> None:
    """Without [supports] the defaults are the cantilever's."""
    s = load_scene(write(tmp_path, "[run]\nt_end = 5.0\n"))
    assert s == dataclasses.replace(builtin("cantilever"), t_end=5.0)


def test_default_output_point_follows_the_files_length(tmp_path: Path) -> None:
    """The default output point is the tip x = L or the midpoint L/2 of the file's own L."""
    assert load_scene(write(tmp_path, "[beam]\nL = 4.0\n")).output_x == 4.0
    ss = load_scene(write(tmp_path, '[supports]\nkind = "simply-supported"\n[beam]\nL = 6.0\n', "b.toml"))
    assert ss.output_x == 3.0


BAD = [
    ("beam.E", "[beam]\nE = -1.0\n"),
    ("beam.rho", "[beam]\nrho = 0\n"),
    ("beam.L", "[beam]\nL = nan\n"),
    ("beam.A", "[beam]\nA = inf\n"),
    ("beam.I", '[beam]\nI = "2e-7"\n'),
    ("beam.L", "[beam]\nL = true\n"),
    ("beam.E", "[beam]\nE = 1e20\n"),
    ("beam.L", "[beam]\nL = 9223372036854775807\n"),
    ("beam.L", "[beam]\nL = [10.0]\n"),
    ("motion.omega", "[motion]\nomega = 6.0\n"),
    ("solver", "[solver]\nrtol = 1e-6\n"),
    ("foo", "foo = 1\n"),
    ("beam.extra", "[beam.extra]\nx = 1\n"),
    ("beam", "beam = 5\n"),
    ("supports.kind", '[supports]\nkind = "free-free"\n'),
    ("supports.kind", "[supports]\nkind = 1\n"),
    ("motion.profile", '[motion]\nprofile = "ramp"\n'),
    ("motion.Omega_s", "[motion]\nOmega_s = -1.0\n"),
    ("motion.T_s", "[motion]\nT_s = 0.0\n"),
    ("modes.counts", "[modes]\ncounts = [5, 5, 5]\n"),
    ("modes.counts", '[modes]\ncounts = "5,5,5,5"\n'),
    ("modes.counts[3]", "[modes]\ncounts = [5, 5, 5, 0]\n"),
    ("modes.counts[0]", f"[modes]\ncounts = [{COUNT_RANGE[1] + 1}, 5, 5, 5]\n"),
    ("modes.counts[2]", "[modes]\ncounts = [5, 5, 5.0, 5]\n"),
    ("modes.counts[1]", "[modes]\ncounts = [5, true, 5, 5]\n"),
    ("modes.strain_basis1", '[modes]\nstrain_basis1 = "bending-curvature:clamped-free"\n'),
    ("modes.strain_basis2", '[modes]\nstrain_basis2 = "nonsense"\n'),
    ("output.x", "[output]\nx = 10.5\n"),
    ("output.x", "[output]\nx = -0.1\n"),
    ("output.x", '[supports]\nkind = "simply-supported"\n[beam]\nL = 4.0\n[output]\nx = 5.0\n'),
    ("run.t_end", "[run]\nt_end = 1e7\n"),
    ("run.t_end", "[run]\nt_end = 0\n"),
    ("name", 'name = "my beam"\n'),
    ("name", 'name = "a*/b"\n'),
    ("name", 'name = ""\n'),
    ("name", 'name = "../up"\n'),
    ("name", "name = 5\n"),
    ("name", 'name = "x\\ny"\n'),
]


@pytest.mark.parametrize(("field", "text"), BAD, ids=[f"{i}-{f}" for i, (f, _) in enumerate(BAD)])
def test_bad_scene_values_raise_one_line_input_error_naming_the_field(tmp_path: Path, field: str, text: str) -> None:
    """Unknown, mistyped, non-finite or out-of-range values: InputError, one line, file and dotted field named."""
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_scene(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(path + ": ")
    assert field in msg


BAD_FILES = [
    ("missing", None, "no such scene file"),
    ("empty", b"", "empty"),
    ("blank", b"  \n\n", "empty"),
    ("comments only", b"# nothing here\n", "sets no keys"),
    ("binary", b"\x7fELF\x02\x01\x00\x00", "binary"),
    ("not utf-8", b'name = "caf\xe9"\n', "UTF-8"),
    ("malformed", b"[beam]\nE = = 3\n", "line 2"),
    ("unclosed", b"[beam\n", "malformed TOML"),
    ("deep nesting", b"a = " + b"[" * 100000, "malformed TOML"),
]


@pytest.mark.parametrize(("case", "content", "needle"), BAD_FILES, ids=[c for c, _, _ in BAD_FILES])
def test_bad_scene_files_raise_one_line_input_error_naming_the_file(
    tmp_path: Path, case: str, content: bytes | None, needle: str
) -> None:
    """Missing, empty, binary, non-UTF-8 or malformed files: InputError, one line, file named, reason given."""
    path = str(tmp_path / "scene.toml") if content is None else write(tmp_path, content)
    with pytest.raises(InputError) as info:
        load_scene(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(path + ": ") and needle in msg, msg


def test_directory_is_not_a_scene_file(tmp_path: Path) -> None:
    """A directory gives a one-line InputError."""
    with pytest.raises(InputError, match="directory"):
        load_scene(str(tmp_path))


def test_scene_file_is_not_evaluated(tmp_path: Path) -> None:
    """Values that look like code stay strings and fail validation; nothing is executed."""
    marker = tmp_path / "pwned"
    with pytest.raises(InputError, match="beam.E"):
        load_scene(write(tmp_path, f"[beam]\nE = \"__import__('pathlib').Path('{marker}').touch() or 1.0\"\n"))
    assert not marker.exists()


# ---------------------------------------------------------------------------------------------- counts
def test_parse_counts_accepts_four_integers() -> None:
    """'MU1,MU2,NU1,NU2' with optional spaces; nu2 > mu2 is allowed."""
    assert parse_counts("5,5,6,5") == Counts(5, 5, 6, 5)
    assert parse_counts(" 1, 2 ,3,40") == Counts(1, 2, 3, 40)
    assert parse_counts("3,2,3,7").as_tuple() == (3, 2, 3, 7)


@pytest.mark.parametrize("text", ["5,5,5", "5,5,5,5,5", "a,b,c,d", "5,5,5.0,5", "0,5,5,5", "5,5,5,41", "", "5;5;5;5",
                                  "-1,5,5,5", "5,5,5,\u0665"])
def test_parse_counts_rejects_bad_text(text: str) -> None:
    """Wrong arity, non-integers, non-ASCII digits and counts outside COUNT_RANGE: one-line InputError naming --modes."""
    with pytest.raises(InputError) as info:
        parse_counts(text)
    assert "\n" not in str(info.value) and str(info.value).startswith("--modes")


def test_counts_are_validated_on_construction() -> None:
    """Counts outside COUNT_RANGE cannot be built programmatically either."""
    with pytest.raises(InputError, match="nu1"):
        Counts(5, 5, 0, 5)


# ---------------------------------------------------------------------------------------------- motion
def test_spin_up_follows_eq_42() -> None:
    """Eq. 42: omega(0) = 0, omega(T_s/2) = Omega_s/2, omega(T_s) = Omega_s, constant after; omega_dot peaks at
    2 Omega_s/T_s at T_s/2 and vanishes at 0 and from T_s on; translation slots stay zero."""
    m = Motion("spin-up", 6.0, 15.0)
    np.testing.assert_allclose(m.inputs(0.0), np.zeros(8), atol=1e-15)
    np.testing.assert_allclose(m.inputs(7.5), [3.0, 0.8, 0, 0, 0, 0, 0, 0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(m.inputs(15.0), [6.0, 0, 0, 0, 0, 0, 0, 0], atol=1e-14)
    np.testing.assert_array_equal(m.inputs(20.0), [6.0, 0, 0, 0, 0, 0, 0, 0])
    t = 3.0
    expected = 6.0 / 15.0 * (t - 15.0 / (2 * np.pi) * np.sin(2 * np.pi * t / 15.0))
    assert m.inputs(t)[0] == pytest.approx(expected, rel=1e-15)
    assert m.inputs(t).dtype == np.float64 and m.inputs(t).shape == (8,)


def test_spin_up_rate_is_derivative_of_omega() -> None:
    """omega_dot equals the central difference of omega over the whole run, including the kink-free join at T_s."""
    m = Motion("spin-up", 6.0, 15.0)
    t = np.linspace(0.01, 29.99, 300)
    h = 1e-5
    fd = (m.inputs_many(t + h)[:, 0] - m.inputs_many(t - h)[:, 0]) / (2 * h)
    np.testing.assert_allclose(m.inputs_many(t)[:, 1], fd, atol=1e-8)


def test_inputs_many_matches_inputs() -> None:
    """The vectorised form gives the same rows as the scalar form."""
    m = Motion("spin-up", 2.0, 5.0)
    t = np.array([-1.0, 0.0, 1.3, 2.5, 5.0, 9.0])
    many = m.inputs_many(t)
    assert many.shape == (6, 8)
    np.testing.assert_array_equal(many, np.stack([m.inputs(v) for v in t]))


def test_constant_profile_and_flags() -> None:
    """'constant' spins at Omega_s from t = 0 with omega_dot = 0; only the spin-up uses omega3_dot."""
    c = Motion("constant", 4.0, 15.0)
    np.testing.assert_array_equal(c.inputs_many(np.array([0.0, 3.0, 100.0])), [[4.0, 0, 0, 0, 0, 0, 0, 0]] * 3)
    assert (c.uses_omega_dot, c.uses_translation) == (False, False)
    s = Motion("spin-up", 4.0, 15.0)
    assert (s.uses_omega_dot, s.uses_translation) == (True, False)
    with pytest.raises(InputError, match="motion.profile"):
        Motion("ramp", 1.0, 1.0)
