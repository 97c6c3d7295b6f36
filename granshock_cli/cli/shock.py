"""``granshock shock``: drive a piston into a packing and record the shock."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    ForceOption,
    JsonOption,
    QuietOption,
    ThreadsOption,
    handle_errors,
    set_option,
    threads_value,
    write_json,
)
from granshock_cli.cli.display import logger, print_headline, print_shock_plan, shock_bar

SetOption = set_option("shock", "piston.speed_ratio=10")


@handle_errors
def shock(
    config: Annotated[Path, typer.Argument(
        metavar="CONFIG", help="Shock config (YAML): packing, or scene/target/contact, and "
        "piston, integration, record ...")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", metavar="RUN.h5", help="Output run file (HDF5).")] = Path("run.h5"),
    overrides: SetOption = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue from the checkpoint "
                                         "OUTPUT.ckpt of an interrupted run.")] = False,
    force: ForceOption = False,
    cache: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "--cache", metavar="DIR", help="Packing cache directory (default $GRANSHOCK_CACHE or "
        "~/.cache/granshock).")] = None,
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="Write nothing: print the plan (dt, steps, records, the packing) "
        "and the predicted wall time.")] = False,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Drive the left wall into the packing at piston.speed and record the shock.

    Records profiles, fronts and energies every record.every steps into OUTPUT
    (H5MD particles + observables), analyses the run and prints a headline (all
    of it with --json). An existing OUTPUT, or a checkpoint OUTPUT.ckpt left by an
    interrupted run, is refused unless --resume (continue it) or --force (start
    again). Exit codes: 0 success, 2 bad input, 1 the run failed (diverged).

    Example:

        granshock shock configs/shock.yaml -o results/run.h5 --set piston.speed=1.0e-2
    """
    from granshock_cli import api

    threads = threads_value(threads)
    if dry_run:
        plan = api.shock(config, output, overrides=overrides, cache_dir=cache, threads=threads,
                         log=logger(quiet), dry_run=True, force=True)
        if as_json:
            write_json(plan)
        else:
            print_shock_plan(plan, f"plan of {config} (dry run: nothing written)")
        return
    with shock_bar(quiet) as progress:
        summary = api.shock(config, output, resume, overrides=overrides, cache_dir=cache,
                            threads=threads, log=logger(quiet), progress=progress, force=force)
    if as_json:
        write_json(summary)
    else:
        print_headline(summary, f"run written to {output}")
