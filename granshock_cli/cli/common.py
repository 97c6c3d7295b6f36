"""Shared pieces of the commands: error handling, consoles, JSON output."""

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

err_console = Console(stderr=True, highlight=False)
STATE = {"debug": False}  # granshock --debug: show tracebacks

SetOption = Annotated[
    Optional[list[str]],  # noqa: UP045 - typer needs Optional here
    typer.Option(
        "--set",
        help="Override a config key: --set scene.n_particles=4000 (value parsed as YAML); "
        "repeatable.",
        metavar="KEY.PATH=VALUE",
    ),
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Print the summary as one JSON object on stdout.")
]
ThreadsOption = Annotated[
    Optional[int],  # noqa: UP045
    typer.Option(
        "--threads", min=1, help="Numba threads (default: all cores). Results do not depend on it."
    ),
]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="No progress on stderr.")]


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
            err_console.print(text, markup=True, soft_wrap=True)
            raise typer.Exit(code=code) from None

    return wrapper


def exit_of(exc: BaseException) -> tuple[int, str]:
    """(exit code, message with rich markup) for an error the commands report."""
    if isinstance(exc, InputError):
        return 2, f"[bold red]error:[/] {escape(str(exc))}"
    if isinstance(exc, RunFailure):
        return 1, f"[bold red]run failed:[/] {escape(str(exc))}"
    if isinstance(exc, interrupts.Interrupted):
        return exc.exit_code, f"{escape(str(exc))}; no output file was left half-written"
    return 130, "interrupted; no output file was left half-written"


def emit_summary(summary: dict, as_json: bool, title: str) -> None:
    if as_json:
        sys.stdout.write(json.dumps(plain(summary), allow_nan=False) + "\n")
        sys.stdout.flush()
        return
    out = Console(highlight=False)
    out.print(f"[bold]{title}[/]")
    width = max(len(k) for k in summary)
    for key, val in summary.items():
        if isinstance(val, float):
            val = f"{val:.6g}"
        out.print(f"  {key:<{width}}  {val}")
