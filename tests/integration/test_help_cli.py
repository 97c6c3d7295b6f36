"""Every command's ``--help``: exits 0, shows an example, keeps every word of its
source text (no markup eaten), and has no sentence broken in the middle of a
line; shell completion is offered and completes command names."""

from __future__ import annotations

import itertools
import os
import re
import subprocess
import sys
from pathlib import Path

import click
import pytest
import typer
from typer.testing import CliRunner

from granshock_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
WIDTH = 100
COMMANDS = ["pack", "shock", "analyze", "sweep", "report", "export", "config", "info"]
# rich's panel borders (vertical bar, corners, horizontal bar), as escapes: ASCII source
V = "\u2502"
BOX = V + "\u256d\u2570\u2500\u256e\u256f"


def render(args: list[str]) -> str:
    res = runner.invoke(app, [*args, "--help"], env={"COLUMNS": str(WIDTH)},
                        prog_name="granshock")
    assert res.exit_code == 0, res.output
    return res.output


def _is_panel(line: str) -> bool:
    return line.lstrip()[:1] in tuple(BOX)


def _is_code(line: str) -> bool:
    # an example command line, set apart as code
    return line.strip().startswith("granshock ")


def broken_prose(text: str, width: int = WIDTH) -> list[str]:
    """Prose lines (outside the panels) that end although the next line's first word
    would have fitted: a hard line break from the source, not the wrapping."""
    lines = text.splitlines()
    out = []
    for a, b in itertools.pairwise(lines):
        if not a.strip() or not b.strip() or _is_panel(a) or _is_panel(b):
            continue
        if _is_code(a) or _is_code(b):
            continue
        if len(a.rstrip()) + 1 + len(b.split()[0]) <= width - 2:
            out.append(a.strip())
    return out


def broken_cells(text: str) -> list[str]:
    """The same inside the panels: a help cell continued on the next row although
    the continuation's first word would have fitted on the row before. Rows that
    typer starts itself ([default: ...], [required]) are not continuations."""
    lines = text.splitlines()
    out = []
    for a, b in itertools.pairwise(lines):
        if not (a.strip().startswith(V) and b.strip().startswith(V)):
            continue
        inner_a, inner_b = a.strip()[1:-1], b.strip()[1:-1]
        body = inner_b.lstrip()
        offset = len(inner_b) - len(body)
        if not body or body.startswith(("[", "-")) or offset < 8:
            continue  # an empty row, typer's own marker, or a new row (name, option)
        if inner_a[offset - 1] != " " or inner_a[offset] == " ":
            continue  # the row above has no text in this column
        cell = inner_a[offset:].rstrip()
        if len(cell) + 1 + len(body.split()[0]) <= len(inner_a) - offset - 1:
            out.append(cell)
    return out


def test_the_checks_see_a_broken_sentence():
    """The checks fail on help as typer showed it before (hard breaks kept)."""
    prose = ("\n Records profiles, fronts and energies every record.every steps into OUTPUT\n"
             " (H5MD particles + observables).\n")
    assert broken_prose(prose) == ["Records profiles, fronts and energies every "
                                   "record.every steps into OUTPUT"]
    row = " analyze  Front speed, c0 and Mach number, shocked state and jump residuals,"
    more = "          fits, width"
    cells = "".join(V + text.ljust(99) + V + "\n" for text in (row, more))
    assert broken_cells(cells) == ["Front speed, c0 and Mach number, shocked state and jump "
                                   "residuals,"]


@pytest.mark.parametrize("command", [[], *([c] for c in COMMANDS)])
def test_help_reads_well(command):
    text = render(command)
    assert "Example" in text
    assert broken_prose(text) == []
    assert broken_cells(text) == []


def _source_texts(cmd: click.Command) -> list[str]:
    texts = [cmd.help or ""]
    texts += [p.help for p in cmd.params if getattr(p, "help", None)]
    return texts


def _words(text: str) -> set[str]:
    return {w.strip(".,;:()") for w in text.split() if w not in BOX}


@pytest.mark.parametrize("command", COMMANDS)
def test_help_keeps_every_word(command):
    """Nothing of the source text is taken for markup: units in brackets ([d/t]),
    stars (E*) and underscores (table_mean) are all shown."""
    group = typer.main.get_command(app)
    cmd = group.commands[command]
    shown = _words(render([command]).replace(V, " "))
    for text in _source_texts(cmd):
        missing = {w for w in _words(text) if w} - shown
        assert missing == set(), (command, missing)


def test_units_in_brackets_survive():
    assert "[d/t]" in render(["analyze"])


def _granshock(args: list[str], **env) -> subprocess.CompletedProcess:
    """The app in a process of its own, named granshock as the console script is."""
    code = "from granshock_cli.cli import app; app(prog_name='granshock')"
    return subprocess.run([sys.executable, "-c", code, *args], env={**os.environ, **env},
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


def test_completion_is_offered():
    text = render([])
    assert "--install-completion" in text and "--show-completion" in text
    # typer's switch that lets --show-completion take the shell's name instead of
    # detecting the shell this process runs in
    res = _granshock(["--show-completion", "bash"],
                     _TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION="1")
    assert res.returncode == 0, res.stderr
    assert "complete -o default -F _granshock_completion granshock" in res.stdout


def test_completion_completes_commands():
    """What bash's completion function asks for: the commands starting with "sh"."""
    res = _granshock([], _GRANSHOCK_COMPLETE="complete_bash", COMP_WORDS="granshock sh",
                     COMP_CWORD="1")
    assert res.returncode == 0, res.stderr
    assert re.findall(r"\w+", res.stdout) == ["shock"]
