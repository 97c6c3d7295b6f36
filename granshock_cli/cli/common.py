"""Shared pieces of the commands: error handling, consoles, JSON output."""

from __future__ import annotations

import functools
import json
import sys
from typing import Annotated, Optional

import typer
from rich.console import Console

from granshock_cli import interrupts
from granshock_cli.errors import InputError, RunFailure
from granshock_cli.summary import plain

err_console = Console(stderr=True, highlight=False)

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
    SIGTERM to 130 / 143, each with one message and no traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            with interrupts.handled():
                return fn(*args, **kwargs)
        except InputError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", markup=True, soft_wrap=True)
            raise typer.Exit(code=2) from None
        except RunFailure as exc:
            err_console.print(f"[bold red]run failed:[/] {exc}", markup=True, soft_wrap=True)
            raise typer.Exit(code=1) from None
        except interrupts.Interrupted as exc:
            err_console.print(f"{exc}; no output file was left half-written", soft_wrap=True)
            raise typer.Exit(code=exc.exit_code) from None
        except KeyboardInterrupt:
            err_console.print("interrupted; no output file was left half-written")
            raise typer.Exit(code=130) from None

    return wrapper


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
