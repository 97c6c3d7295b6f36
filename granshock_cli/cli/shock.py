"""``granshock shock``: drive a piston into a packing and record the shock."""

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
from granshock_cli.cli.display import logger, shock_bar


@handle_errors
def shock(
    config: Annotated[Path, typer.Argument(help="Shock config (YAML): packing or scene/target/"
                                                "contact, and piston, integration, record ...")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output run file (HDF5).")]
    = Path("run.h5"),
    overrides: SetOption = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue from the checkpoint "
                                         "OUTPUT.ckpt if there is one.")] = False,
    cache: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "--cache", help="Packing cache directory (default $GRANSHOCK_CACHE or "
        "~/.cache/granshock).")] = None,
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="Write nothing: print the plan (dt, steps, particle-steps, the "
        "packing) and the predicted wall time.")] = False,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Drive the left wall into the packing at piston.speed and record the shock.

    Records profiles, fronts and energies every record.every steps into OUTPUT
    (H5MD particles + observables). Exit codes: 0 success, 2 bad input, 1 the
    run failed (diverged).

    Example:

        granshock shock configs/shock.yaml -o run.h5 --set piston.speed_ratio=10 --json
    """
    if dry_run:
        plan = api.shock(config, output, overrides=overrides, cache_dir=cache, threads=threads,
                         log=logger(quiet), dry_run=True)
        emit_summary(plan, as_json, f"plan of {config} (dry run: nothing written)")
        return
    with shock_bar(quiet) as progress:
        summary = api.shock(config, output, resume, overrides=overrides, cache_dir=cache,
                            threads=threads, log=logger(quiet), progress=progress)
    emit_summary(summary, as_json, f"run written to {output}")
