"""``granshock analyze``: the paper's numbers from a run file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    ThreadsOption,
    handle_errors,
    set_option,
    threads_value,
    write_json,
)
from granshock_cli.cli.display import logger, print_headline

SetOption = set_option("analysis", "analysis.c0=theory")


@handle_errors
def analyze(
    run: Annotated[Path, typer.Argument(
        metavar="RUN.h5", help="A finished run file (granshock shock -o RUN.h5).")],
    overrides: SetOption = None,
    c0: Annotated[Optional[float], typer.Option(  # noqa: UP045
        "--c0", metavar="C0", help="Use this sound speed [d/t] instead of analysis.c0 of "
        "the run's config.")] = None,
    save: Annotated[bool, typer.Option(
        "--save", help="Store this analysis in the run file, replacing the one there (the "
        "file records the analysis config it came from).")] = False,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Front speed, c0 and Mach number, shocked state, width and roughness of a run.

    Prints a headline (everything with --json: the jump residuals, the profile
    fits, the asymmetry, ...). --set analysis.KEY=VALUE or --c0 reads the run
    another way: a second opinion, printed; only --save writes it into the file.
    Exit 2 if the file is not a finished run.

    Example:

        granshock analyze results/run.h5
        granshock analyze results/run.h5 --set analysis.c0=theory --json
    """
    from granshock_cli import api

    summary = api.analyze(run, overrides, c0=c0, threads=threads_value(threads),
                          log=logger(quiet), save=save)
    if as_json:
        write_json(summary)
        return
    state = "stored in the file" if save else "not stored (--save stores it)"
    print_headline(summary, f"analysis of {run}, {state}")
