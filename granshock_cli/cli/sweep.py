"""``granshock sweep``: a grid of shock runs, locally or on a Dask cluster."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    emit_summary,
    handle_errors,
    set_option,
    threads_value,
)
from granshock_cli.cli.display import logger, print_sweep_plan, sweep_bar
from granshock_cli.errors import InputError, RunFailure

SetOption = set_option("sweep", "scene.n_particles=500")


@handle_errors
def sweep(
    config: Annotated[Path, typer.Argument(
        metavar="SWEEP", help="Sweep config (YAML): base, axes, seeds.")],
    output: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "-o", "--output", metavar="DIR", help="Output directory (default: results/NAME, "
        "NAME the sweep's name: key or its file's stem).")] = None,
    workers: Annotated[Optional[int], typer.Option(  # noqa: UP045
        "--workers", metavar="N", help="Local worker processes, N >= 1 (default: the core "
        "count).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(  # noqa: UP045
        "--scheduler", metavar="ADDRESS", help="Run on a Dask cluster: tcp://host:port of "
        "its scheduler.")] = None,
    retry_failed: Annotated[bool, typer.Option(
        "--retry-failed", help="Rerun the runs that failed before.")] = False,
    overrides: SetOption = None,
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="Write nothing: print every point's plan and status, the packings "
        "and c0 runs to do, and the predicted CPU and wall time.")] = False,
    as_json: JsonOption = False,
    threads: Annotated[Optional[int], typer.Option(  # noqa: UP045
        "--threads", metavar="N", help="Numba threads in each local worker, N >= 1 "
        "(default 1: the workers already use every core; --workers 1 --threads 2 runs one "
        "run at a time on two cores). Results do not depend on it.")] = None,
    quiet: QuietOption = False,
) -> None:
    """Run every point of the grid (product of the axes and the seeds), once.

    Packings are built once per distinct pack config and shared; c0 is measured
    once per packing. Rerunning skips finished runs and resumes interrupted ones.
    Writes table.parquet/.csv (one row per run), table_mean.* (seed averages) and
    collapse.json. Exit 1 if any run failed (the others still run).

    Example:

        granshock sweep configs/sweep_smoke.yaml -o results/sweep_smoke --workers 2
    """
    from granshock_cli import api

    if workers is not None and workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    threads = threads_value(threads)
    if dry_run:
        plan = api.sweep(config, output, workers, scheduler, retry_failed=retry_failed,
                         overrides=overrides, log=logger(quiet), dry_run=True,
                         threads=threads)
        if as_json:
            emit_summary(plan, True, "")
        else:
            print_sweep_plan(plan)
        return
    with sweep_bar(quiet) as progress:
        summary = api.sweep(config, output, workers, scheduler, retry_failed=retry_failed,
                            overrides=overrides, log=logger(quiet), progress=progress,
                            threads=threads)
    emit_summary(summary, as_json, f"sweep written to {summary['output']}")
    if summary["failed"]:
        raise RunFailure(f"{summary['failed']} of {summary['runs']} runs failed (first: "
                         f"{summary.get('first_error', '')}); details in "
                         f"{summary['output']}/runs/*.failed.json",
                         hint="fix the cause and rerun with --retry-failed")
