"""``granshock analyze``: the paper's numbers from a run file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli import api
from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    SetOption,
    ThreadsOption,
    emit_summary,
    handle_errors,
)
from granshock_cli.cli.display import logger


@handle_errors
def analyze(
    run: Annotated[Path, typer.Argument(help="A finished run file (granshock shock -o RUN.h5).")],
    overrides: SetOption = None,
    c0: Annotated[Optional[float], typer.Option(  # noqa: UP045
        "--c0", help="Use this sound speed [d/t] instead of analysis.c0 of the run's config.")]
    = None,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Front speed, c0 and Mach number, shock state, fits, width and roughness of a run.

    Also the jump residuals, the profile fits and the asymmetry; stored in the
    run file (observables/analysis) and printed. --set analysis.KEY=VALUE
    changes how the run is read. Exit 2 if the file is not a finished run.

    Example:

        granshock analyze run.h5 --set analysis.c0=theory --json
    """
    summary = api.analyze(run, overrides, c0=c0, threads=threads, log=logger(quiet))
    emit_summary(summary, as_json, f"analysis of {run}")
