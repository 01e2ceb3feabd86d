"""Every option of every command explained: help text, its default and its values, in the rendered --help and in
docs/cli.md; simulate's epilog (columns, frame, units, integrators, exit codes); --version; the program name."""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from generator import cli
from generator.cli.options import HelpFormatter, choices_of, mentions, shown
from generator.names import COMPILED_INTEGRATORS, SCIPY_INTEGRATORS, program
from generator.version import __version__

ROOT = Path(__file__).resolve().parents[2]
CLI_MD = ROOT / "docs" / "cli.md"


def commands() -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def arguments(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]


def flat(text: str) -> str:
    return " ".join(text.split())


def rendered(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """The action's help as --help prints it (whitespace collapsed), checked to be in the printed page."""
    text = flat(HelpFormatter(parser.prog)._get_help_string(action) % {**vars(action), "prog": parser.prog})
    bare = lambda t: re.sub(r"\s+", "", t)  # noqa: E731  (argparse wraps lines, also after hyphens)
    assert bare(text) in bare(parser.format_help()), f"{parser.prog} {action.dest}: help not on the page"
    return text


def takes_a_default(action: argparse.Action) -> bool:
    """An option with a value whose default is something (not None, not an empty list, not a flag's False)."""
    return (bool(action.option_strings) and action.nargs != 0 and action.default is not None
            and action.default is not False and action.default != [] and action.default != argparse.SUPPRESS)


CASES = [(name, action) for name, parser in commands().items() for action in arguments(parser)]
IDS = [f"{name} {action.option_strings[0] if action.option_strings else action.dest}" for name, action in CASES]


@pytest.mark.parametrize("name, action", CASES, ids=IDS)
def test_every_argument_has_help_with_its_default_and_values(name, action):
    parser = commands()[name]
    assert action.help and len(action.help.split()) >= 3, f"{name} {action.option_strings}: no real help text"
    text = rendered(parser, action)
    if takes_a_default(action):
        assert "default" in text and mentions(text, shown(action.default)), \
            f"{name} {action.option_strings}: the default {shown(action.default)!r} is not shown in {text!r}"
    for value in choices_of(action):
        assert mentions(text, value), f"{name} {action.option_strings}: the value {value!r} is not listed"


def test_the_walk_sees_every_command_and_a_value_option_of_each_kind():
    # the walk above is only as good as what it visits: all ten commands, the options typed by names.choice
    # (no argparse choices) and plain argparse choices
    assert set(commands()) == {c.__name__.rsplit(".", 1)[1].replace("_", "-") for c in cli.COMMANDS}
    simulate = {a.dest: a for a in arguments(commands()["simulate"])}
    assert choices_of(simulate["integrator"]) == tuple(COMPILED_INTEGRATORS) + tuple(SCIPY_INTEGRATORS)
    assert choices_of(simulate["method"]) == ("mixed", "nnc", "hdv", "cl", "exact")
    assert choices_of({a.dest: a for a in arguments(commands()["inspect"])}["format"]) == ("text", "latex", "markdown")


def test_the_formatter_adds_a_missing_default_and_missing_values():
    parser = cli.Parser(prog="x")
    parser.add_argument("--step", type=float, default=1e-6, help="a step in s")
    parser.add_argument("--kind", choices=("a", "bb"), default="a", help="the kind of thing")
    page = flat(parser.format_help())
    assert "a step in s (default: 1e-6)" in page
    assert "the kind of thing (one of a, bb; default: a)" in page


@pytest.mark.parametrize("name", sorted(commands()))
def test_every_command_has_a_description(name):
    parser = commands()[name]
    assert parser.description and len(parser.description.split()) >= 4


def _cli_md_sections() -> dict[str, str]:
    text = CLI_MD.read_text()
    parts = re.split(r"^## ", text, flags=re.M)[1:]
    out = {}
    for part in parts:
        title, _, body = part.partition("\n")
        for word in re.findall(r"[a-z]+(?:-[a-z]+)*", title):
            out[word] = out.get(word, "") + body
    return out


@pytest.mark.parametrize("name", sorted(commands()))
def test_docs_cli_md_names_every_option_of_the_command(name):
    sections = _cli_md_sections()
    section = sections.get(name)
    assert section, f"docs/cli.md has no section for {name}"
    section += sections["every"]  # the options every command has
    missing = [a.option_strings[-1] for a in arguments(commands()[name])
               if a.option_strings and not mentions(section, a.option_strings[-1])]
    assert not missing, f"docs/cli.md, section {name}: not documented: {', '.join(missing)}"


def test_simulate_help_explains_the_output_the_integrators_and_the_exit_codes():
    page = commands()["simulate"].format_help()
    text = flat(page)
    for column in ("t", "u1", "u2"):
        assert re.search(rf"^  {column} +\S", page, re.M), f"column {column} not listed"
    assert "u1 axial displacement in m" in text and "u2 transverse (lateral) displacement in m" in text
    assert "rotating frame A" in text and "the tip x=L of a cantilever and mid-span x=L/2" in text
    for name in COMPILED_INTEGRATORS:
        assert re.search(rf"^  {name} +.*compiled", page, re.M), name
    for name in SCIPY_INTEGRATORS:
        assert re.search(rf"^  {name} +scipy's", page, re.M), name
    assert "native and rodas are compiled into the C kernel; radau, bdf, lsoda, rk45, dop853 are " \
           "scipy.integrate.solve_ivp's" in text
    exits = page[page.index("exit status"):]
    assert re.search(r"^  0 +success", exits, re.M)
    assert re.search(r"^  2 +bad input", exits, re.M) and re.search(r"^  3 +the integration failed", exits, re.M)
    assert "docs/cli.md" in text


def test_simulate_help_states_the_limits_the_validation_applies():
    from generator.model.scene import MAX_T_END
    from generator.runtime.simulate import MAX_ROWS

    options = {a.dest: a for a in arguments(commands()["simulate"])}
    assert f"at most {shown(float(MAX_T_END))}" in options["t_end"].help
    assert f"at most {shown(float(MAX_ROWS))} rows" in options["dt_out"].help


def test_version_prints_the_package_version():
    proc = subprocess.run([sys.executable, "-m", "generator", "--version"], capture_output=True, text=True, cwd=ROOT)
    assert (proc.returncode, proc.stdout) == (0, f"beamgen {__version__}\n")
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"] == __version__


def test_the_program_name_is_the_one_invoked(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["/usr/local/bin/beamgen", "simulate"])
    assert program() == "beamgen"
    assert cli.main(["simulate"]) == 2
    assert capsys.readouterr().err == "error: beamgen simulate: the following arguments are required: SCENE\n"
    assert cli.build_parser().format_usage().startswith("usage: beamgen ")
    monkeypatch.setattr(sys, "argv", [str(ROOT / "generator" / "__main__.py")])
    assert program() == "python -m generator"
    proc = subprocess.run([sys.executable, "-m", "generator", "simulate", "--help"], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.stdout.startswith("usage: python -m generator simulate ")
