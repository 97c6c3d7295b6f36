"""Shared pieces of the commands: error handling, consoles, JSON output."""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console

from granshock_cli.errors import InputError, RunFailure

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
    """Map :class:`InputError` to exit 2 and :class:`RunFailure` to exit 1."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", markup=True, soft_wrap=True)
            raise typer.Exit(code=2) from None
        except RunFailure as exc:
            err_console.print(f"[bold red]run failed:[/] {exc}", markup=True, soft_wrap=True)
            raise typer.Exit(code=1) from None
        except KeyboardInterrupt:
            err_console.print("interrupted; nothing was written")
            raise typer.Exit(code=130) from None

    return wrapper


def check_output(path: Path) -> Path:
    """Fail early (exit 2) if ``path`` cannot be written, before any work is done."""
    if path.is_dir():
        raise InputError(f"{path}: is a directory, not an output file")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{path}: the directory {parent} does not exist")
    return path


def clean_json(value):
    """Plain JSON data: numpy scalars to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): clean_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean_json(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def emit_summary(summary: dict, as_json: bool, title: str) -> None:
    if as_json:
        sys.stdout.write(json.dumps(clean_json(summary), allow_nan=False) + "\n")
        sys.stdout.flush()
        return
    out = Console(highlight=False)
    out.print(f"[bold]{title}[/]")
    width = max(len(k) for k in summary)
    for key, val in summary.items():
        if isinstance(val, float):
            val = f"{val:.6g}"
        out.print(f"  {key:<{width}}  {val}")
