"""``granshock sweep``: a grid of shock runs, locally or on a Dask cluster."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    SetOption,
    emit_summary,
    err_console,
    handle_errors,
)
from granshock_cli.errors import RunFailure
from granshock_cli.sweep import grid
from granshock_cli.sweep.executor import DaskExecutor, LocalExecutor


def _fmt(v):
    if v is None:  # e.g. the Mach number of a sonic vacuum, whose c0 is 0
        return "n/a"
    return f"{v:.3g}" if isinstance(v, float) else str(v)


@handle_errors
def sweep(
    config: Annotated[Path, typer.Argument(help="Sweep config (YAML): base, axes, seeds.")],
    output: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "-o", "--output", help="Output directory (default results/<sweep name>).")] = None,
    workers: Annotated[Optional[int], typer.Option(  # noqa: UP045
        "--workers", min=1, help="Local worker processes (default: the core count).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(  # noqa: UP045
        "--scheduler", help="Run on a Dask cluster: tcp://host:port of its scheduler.")] = None,
    retry_failed: Annotated[bool, typer.Option(
        "--retry-failed", help="Rerun the runs that failed before.")] = False,
    overrides: SetOption = None,
    as_json: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """Run every point of the grid (product of the axes and the seeds), once.

    Packings are built once per distinct pack config and shared; c0 is measured
    once per packing. Rerunning skips finished runs and resumes interrupted ones.
    Writes table.parquet/.csv (one row per run), table_mean.* (seed averages) and
    collapse.json. Exit 1 if any run failed (the others still run).
    """
    # imported here: the runner pulls in pandas, which every other command can do without
    from granshock_cli.sweep.runner import run_sweep

    sw = grid.load(config, overrides)
    points = grid.expand(sw, str(config))  # validate everything before starting
    out = output or Path("results") / (sw.name or config.stem)
    executor = DaskExecutor(scheduler) if scheduler else LocalExecutor(workers)
    log = (lambda msg: None) if quiet else (lambda msg: err_console.print(f"  {msg}"))
    bar = None
    if not quiet:
        bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                       TimeRemainingColumn(), console=err_console, transient=True)
        task = bar.add_task("sweep", total=len(points))
        bar.start()

    def on_progress(done, total, info):
        if bar is not None:
            bar.update(task, completed=done)
        if info is not None and not quiet:
            p, summ = info
            vals = ", ".join(f"{k}={_fmt(v)}" for k, v in p.values.items())
            err_console.print(f"  done {done}/{total}: {vals}: v_S = {_fmt(summ.get('v_S'))}, "
                              f"M = {_fmt(summ.get('mach'))}, {summ.get('wall_seconds', 0):.1f} s")

    try:
        result = run_sweep(sw, out, executor, retry_failed=retry_failed, log=log,
                           on_progress=on_progress, source=str(config))
    finally:
        if bar is not None:
            bar.stop()
        executor.shutdown()
    counts = result.counts
    summary = {"output": str(out), "runs": len(points), **counts,
               "wall_seconds": result.wall_seconds}
    if result.collapse:
        for k in ("c0_exponent", "c0_exponent_err", "ustar_exponent", "ustar_exponent_err",
                  "strong_exponent", "strong_exponent_err", "collapse_residual", "dyakov_stable"):
            summary[k] = result.collapse.get(k)
    emit_summary(summary, as_json, f"sweep written to {out}")
    if counts["failed"]:
        first = next(iter(result.errors.values()), "")
        raise RunFailure(f"{counts['failed']} of {len(points)} runs failed (first: {first}); "
                         f"details in {out}/runs/*.failed.json",
                         hint="fix the cause and rerun with --retry-failed")
