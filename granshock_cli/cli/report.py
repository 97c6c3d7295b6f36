"""``granshock report``: the paper's figures from our data, and a report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    ForceOption,
    JsonOption,
    QuietOption,
    emit_summary,
    handle_errors,
)
from granshock_cli.cli.display import logger


@handle_errors
def report(
    inputs: Annotated[list[Path], typer.Argument(
        metavar="INPUT", help="Sweep directories and/or run files.")],
    output: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "-o", "--output", metavar="DIR", help="Report directory (default: INPUT/report, or "
        "INPUT_report beside a run file).")] = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """The paper's figures remade from the data, in report.html and report.md.

    Figures (PNG and PDF) with the theory drawn over them, beside report.html.
    A figure whose data are missing is skipped with a note. A run with trajectory
    frames (record.trajectory) gets a movie of the shock: movie.mp4 when ffmpeg is
    on the path, else movie.gif. Exit 2 if an input is neither a sweep directory
    nor a run file.

    Example:

        granshock report results/sweep_smoke results/run.h5 -o results/report
    """
    from granshock_cli import api

    summary = api.report(inputs, output, log=logger(quiet), force=force)
    emit_summary(summary, as_json, f"report written to {summary['report']}")
