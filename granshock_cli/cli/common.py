"""Shared pieces of the commands: error handling, consoles, options, JSON output.

Nothing here imports the pipeline: ``granshock --help`` and ``--version`` load
only typer and rich, and each command imports :mod:`granshock_cli.api` when it
runs.
"""

from __future__ import annotations

import functools
import json
import sys
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape

from granshock_cli import interrupts
from granshock_cli.errors import InputError, RunFailure
from granshock_cli.summary import plain

STATE = {"debug": False}  # granshock --debug: show tracebacks


def console(stderr: bool = False) -> Console:
    """A console for lines of text. ``soft_wrap``: a line is never broken by rich (a
    terminal wraps it itself, and a pipe gets it whole, so grep finds whole lines)."""
    return Console(stderr=stderr, highlight=False, soft_wrap=True)


err_console = console(stderr=True)


def set_keys_completion(kind: str):
    """Shell completion of ``--set`` for a ``kind`` of config: the key paths of its
    schema that start with what was typed, each ending in ``=``."""

    def complete(incomplete: str) -> list[str]:
        from granshock_cli.config.keys import key_paths

        if "=" in incomplete:
            return []
        return [f"{k}=" for k in key_paths(kind) if k.startswith(incomplete)]

    return complete


def set_option(kind: str, example: str):
    """The repeatable ``--set KEY.PATH=VALUE`` option of a command whose config is of
    ``kind`` (pack, shock, sweep, analysis), with an example key that command takes."""
    return Annotated[
        Optional[list[str]],  # noqa: UP045 - typer needs Optional here
        typer.Option(
            "--set",
            help=f"Override a config key: --set {example} (value parsed as YAML); repeatable. "
            "A key the config gives the alternative of (piston.speed / speed_ratio, "
            "target.delta0 / pressure) replaces it only if the config file does not set it.",
            metavar="KEY.PATH=VALUE",
            autocompletion=set_keys_completion(kind),
        ),
    ]


JsonOption = Annotated[
    bool, typer.Option("--json", help="Print the whole summary as one JSON object on stdout.")
]
ThreadsOption = Annotated[
    Optional[int],  # noqa: UP045
    typer.Option(
        "--threads", metavar="N",
        help="Numba threads, N >= 1 (default: all cores). Results do not depend on it.",
    ),
]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="No progress on stderr.")]
ForceOption = Annotated[bool, typer.Option(
    "--force", help="Replace an existing output (and a checkpoint for it) instead of refusing.")]


def threads_value(threads: int | None) -> int | None:
    """--threads checked here, not by click: its range message is a type name."""
    if threads is not None and threads < 1:
        raise InputError(f"--threads {threads}: must be at least 1")
    return threads


def handle_errors(fn):
    """Map :class:`InputError` to exit 2, :class:`RunFailure` to exit 1 and SIGINT /
    SIGTERM to 130 / 143, each with one message and no traceback (``--debug``
    prints it too)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            with interrupts.handled():
                return fn(*args, **kwargs)
        except (InputError, RunFailure, interrupts.Interrupted, KeyboardInterrupt) as exc:
            if STATE["debug"]:
                err_console.print_exception()
            code, text = exit_of(exc)
            err_console.print(text, markup=True)
            raise typer.Exit(code=code) from None

    return wrapper


def exit_of(exc: BaseException) -> tuple[int, str]:
    """(exit code, message with rich markup) for an error the commands report. A
    message of several lines (one per offending key) keeps them, each indented."""
    if isinstance(exc, InputError):
        return 2, f"[bold red]error:[/] {_lines(str(exc))}"
    if isinstance(exc, RunFailure):
        return 1, f"[bold red]run failed:[/] {_lines(str(exc))}"
    if isinstance(exc, interrupts.Interrupted):
        return exc.exit_code, f"{escape(str(exc))}; no output file was left half-written"
    return 130, "interrupted; no output file was left half-written"


def _lines(text: str) -> str:
    lines = text.splitlines() or [""]
    if len(lines) == 1:
        return escape(lines[0])
    return escape(lines[0]) + "".join(f"\n  {escape(s.strip())}" for s in lines[1:])


def write_json(data: dict) -> None:
    sys.stdout.write(json.dumps(plain(data), allow_nan=False) + "\n")
    sys.stdout.flush()


def emit_summary(summary: dict, as_json: bool, title: str) -> None:
    """The summary as JSON on stdout, or for a person: its scalars, one per line
    (lists and tables are in the file and in --json)."""
    if as_json:
        write_json(summary)
        return
    out = console()
    out.print(f"[bold]{escape(title)}[/]")
    shown = {k: v for k, v in summary.items() if not isinstance(v, (dict, list, tuple))}
    width = max((len(k) for k in shown), default=0)
    for key, val in shown.items():
        if isinstance(val, float):
            val = f"{val:.6g}"
        out.print(f"  {key:<{width}}  {escape(str(val))}")
