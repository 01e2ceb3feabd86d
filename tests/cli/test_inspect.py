"""``inspect``'s printed equations (text and LaTeX) and its legend (generator/cli/notation.py, printing what
generator/codegen/inspection.py computes).

The LaTeX form is compiled where a LaTeX engine is installed; everywhere its structure is checked: one balanced
align* environment, ``\\\\`` only inside it, every line outside it a ``%`` comment or empty. The text and the
LaTeX form name each symbol the same way, and the legend (``inspect --legend``, docs/legend.md) names every
symbol family that inspect prints. Small counts (2,2,2,2) keep it fast.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from generator.cli import main as cli_main
from generator.cli.notation import latex_name, legend, render
from generator.codegen.inspection import inspection
from generator.model.scene import builtin, parse_counts, with_counts

ROOT = Path(__file__).resolve().parents[2]
PAPER_METHODS = ("mixed", "nnc", "hdv", "cl")
COUNTS = (2, 2, 2, 2)
TOKEN = re.compile(r"\b[A-Za-z][A-Za-z0-9_]*\b")
ENGINE = shutil.which("pdflatex") or shutil.which("lualatex")


def _scene():
    return with_counts(builtin("cantilever"), parse_counts("2,2,2,2"))


@pytest.fixture(scope="module")
def printed():
    """{(method, format): inspect's output} at counts 2,2,2,2."""
    scene = _scene()
    shown = {m: inspection(scene, m, COUNTS) for m in PAPER_METHODS}
    return {(m, fmt): render(shown[m], fmt) for m in PAPER_METHODS for fmt in ("text", "latex")}


def _symbols(text_output: str) -> set[str]:
    """The symbol names of the text form's equations (not its comments, the [q1_1] labels or the op counts)."""
    names = set()
    for line in text_output.splitlines():
        if not line or line.startswith("#") or line.startswith("ops "):
            continue
        line = re.sub(r"^\[[^\]]*\]", "", line)
        names |= {t for t in TOKEN.findall(line) if not t.isdigit()}
    return names


def _structure_problems(fragment: str) -> list[str]:
    problems, depth, opened = [], 0, 0
    for n, line in enumerate(fragment.splitlines(), 1):
        stripped = line.strip()
        if stripped.startswith(r"\begin{align"):
            depth += 1
            opened += 1
            continue
        if stripped.startswith(r"\end{align"):
            depth -= 1
            if depth < 0:
                problems.append(f"line {n}: \\end without \\begin")
            continue
        if stripped.startswith("#"):
            problems.append(f"line {n}: a '#' comment: {line}")
        if depth == 0:
            if stripped and not stripped.startswith("%"):
                problems.append(f"line {n}: outside align and not a % comment: {line}")
        elif not stripped.startswith("%") and stripped.count("&=") > 1:
            problems.append(f"line {n}: more than one &= on a row: {line}")
    if depth != 0:
        problems.append("unbalanced align environment")
    if opened == 0:
        problems.append("no align environment")
    rows = fragment.split(r"\begin{align*}")[1].split(r"\end{align*}")[0].strip().splitlines()
    if rows and rows[-1].rstrip().endswith("\\\\"):
        problems.append("the last row of the environment ends in \\\\")
    return problems


@pytest.mark.parametrize("method", PAPER_METHODS)
def test_latex_fragment_is_one_align_with_percent_comments(printed, method):
    fragment = printed[(method, "latex")]
    assert _structure_problems(fragment) == []
    # the operation counts come after the equations, as % comments
    assert re.search(r"^% ops rhs \d+$", fragment, re.M) and not re.search(r"^ops ", fragment, re.M)
    # every equation of motion has its &=: as many as auxiliary definitions plus coordinates
    n_rows = printed[(method, "text")].count("\n[q") + sum(
        1 for line in printed[(method, "text")].splitlines() if re.match(r"^[ep][12]_\d+ = ", line))
    assert fragment.count("&=") == n_rows


@pytest.mark.skipif(ENGINE is None, reason="no pdflatex or lualatex on this machine (the structure test stands in)")
@pytest.mark.parametrize("method", ("mixed", "nnc"))
def test_latex_fragment_compiles_without_overfull_lines(printed, method, tmp_path):
    (tmp_path / "eqs.tex").write_text(printed[(method, "latex")] + "\n")
    (tmp_path / "legend.tex").write_text(legend("latex") + "\n")
    (tmp_path / "doc.tex").write_text("\\documentclass{article}\n\\usepackage{amsmath}\n\\begin{document}\n"
                                      "\\input{eqs}\n\\input{legend}\n\\end{document}\n")
    r = subprocess.run([ENGINE, "-interaction=nonstopmode", "-halt-on-error", "doc.tex"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    log = (tmp_path / "doc.log").read_text(errors="replace")
    assert r.returncode == 0, log[-3000:]
    assert "Overfull \\hbox" not in log, [line for line in log.splitlines() if "Overfull" in line]


def test_text_and_latex_name_the_inverse_and_every_other_symbol_the_same_way(printed):
    text, tex = printed[("mixed", "text")], printed[("mixed", "latex")]
    assert "KSinv_1_2" in text and "KBinv_1_2" in text
    assert "GS_" not in text and "GB_" not in text
    assert r"(K^S)^{-1}_{1 2}" in tex and r"(K^B)^{-1}_{1 2}" in tex
    for method in PAPER_METHODS:
        text, tex = printed[(method, "text")], printed[(method, "latex")]
        for name in _symbols(text):
            if name.startswith("qdd"):
                continue  # the text form writes M qdd; the LaTeX form \ddot q, both from the table
            tex_name = latex_name(name)
            assert tex_name is not None, f"{method}: {name} has no LaTeX name"
            assert tex_name in tex, f"{method}: {name} is printed as {tex_name} in the table but not in the LaTeX"


def _legend_patterns(capsys) -> list[re.Pattern]:
    """The families of ``inspect --legend`` (its first column) as patterns of printed names."""
    assert cli_main(["inspect", "--legend"]) == 0
    out = capsys.readouterr().out
    patterns = []
    for line in out.splitlines():
        if not line or line.startswith("#") or line.startswith(" "):
            continue
        family = line.split()[0]
        parts = [r"\d+" if len(p) == 1 and p in "ijklm" else re.escape(p) for p in family.split("_")]
        patterns.append(re.compile("^" + "_".join(parts) + "$"))
    return patterns


def test_legend_names_every_symbol_family_inspect_prints(printed, capsys):
    patterns = _legend_patterns(capsys)
    assert len(patterns) > 30
    for method in PAPER_METHODS:
        names = _symbols(printed[(method, "text")])
        assert names, method
        missing = sorted(n for n in names if not any(p.match(n) for p in patterns))
        assert missing == [], f"{method}: no legend entry for {missing}"
    # the families the paper names and the project adds are all there
    for example in ("R1_1", "S2_1", "m12_1_2", "A122_1_1_2", "C_1_2", "KS_1_2", "KB_1_1", "K11_1_1", "D2222_1_1_1_1",
                    "KG_1_2", "KH_1_1", "M0", "S0", "J0", "phi2o_3", "H2o_1_2", "Minv_1_2", "KSinv_1_2", "e1_1",
                    "p2_1"):
        assert any(p.match(example) for p in patterns), example


def test_docs_legend_is_what_the_code_renders():
    assert (ROOT / "docs" / "legend.md").read_text() == legend("markdown") + "\n", (
        "docs/legend.md is out of date: python -m generator inspect --legend --format markdown > docs/legend.md")


def test_markdown_is_only_for_the_legend_and_a_scene_is_needed_otherwise(capsys):
    assert cli_main(["inspect", "cantilever", "--format", "markdown"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--format" in err
    assert cli_main(["inspect"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--legend" in err


def _trace(output: str) -> list[str]:
    """The scene's trace: the comment block before the equations' header."""
    block = output.split("\n\n")[0].splitlines()
    assert block[0].startswith("# scene "), block[0]
    return block


def test_inspect_shows_the_scene_that_reached_the_equations(tmp_path, capsys):
    """A hub radius and a tip mass are seen in inspect's output: the features in force, the inputs they keep, and
    the numbers folded in, which are the beam's with the tip mass added (M0 = rho L + m_t, S0 = rho L^2/2 + m_t L,
    J0 = rho L^3/3 + m_t L^2: the tip body is a point weight at x = L)."""
    path = tmp_path / "my-beam.toml"
    path.write_text('name = "my-beam"\n[beam]\nL = 8.0\nhub_radius = 0.5\n[tip]\nmass = 0.6\n')
    shown = {}
    for name, scene, extra in (("my-beam", str(path), []), ("cantilever", "cantilever", []),
                               ("general", str(path), ["--no-specialize"])):
        assert cli_main(["inspect", scene, "--modes", "2,2,2,2", *extra]) == 0
        shown[name] = capsys.readouterr().out
    mine, plain, general = (_trace(shown[k]) for k in ("my-beam", "cantilever", "general"))
    text = "\n".join(mine)
    assert "#   hub radius: r = 0.5 m" in text and "#   tip body: m_t = 0.6 kg" in text
    assert "hub radius" not in "\n".join(plain) and "tip body" not in "\n".join(plain)
    assert "# inputs kept: omega3, omega3_dot, v2, v2_dot (dropped with their terms: v1, v1_dot)" in mine
    assert "# inputs kept: omega3, omega3_dot (dropped with their terms: v1, v2, v1_dot, v2_dot)" in plain

    def number(block: list[str], name: str) -> float:
        found = re.search(rf"(?:^|  ){name} = (\S+)", "\n".join(line[4:] for line in block if line.startswith("#   ")),
                          re.M)
        assert found, name
        return float(found.group(1))

    rho, L, m_t = 1.2, 8.0, 0.6
    assert number(mine, "M0") == pytest.approx(rho * L + m_t, rel=1e-5)
    assert number(mine, "S0") == pytest.approx(rho * L**2 / 2 + m_t * L, rel=1e-5)
    assert number(mine, "J0") == pytest.approx(rho * L**3 / 3 + m_t * L**2, rel=1e-5)
    assert number(plain, "M0") == pytest.approx(1.2 * 10.0, rel=1e-5)
    assert re.search(r"^# numbers folded in \((\d+); (\d+) more are exact zeros, dropped\):$", text, re.M)
    assert "# numbers: none folded in; the kernel binds its" in "\n".join(general)
    assert "# inputs kept: omega3, omega3_dot, v1, v2, v1_dot, v2_dot" in general
    assert cli_main(["inspect", str(path), "--modes", "2,2,2,2", "--ops"]) == 0
    assert all(line.startswith("ops ") for line in capsys.readouterr().out.splitlines())  # --ops: the counts only
