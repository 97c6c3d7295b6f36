"""What the commands show on stderr while they work: rich bars fed by the
pipeline's :class:`~granshock_cli.progress.Progress` reports."""

from __future__ import annotations

import contextlib

from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeRemainingColumn,
)

from granshock_cli.cli.common import err_console


def logger(quiet: bool):
    """``log(message)`` for the pipeline: indented lines on stderr (none with --quiet)."""
    if quiet:
        return lambda msg: None
    return lambda msg: err_console.print(f"  {msg}")


@contextlib.contextmanager
def pack_status(quiet: bool):
    """A status line showing the FIRE iteration, residual and pressure."""
    if quiet:
        yield None
        return
    status = err_console.status("packing ...")
    status.start()
    try:
        yield lambda event: status.update(event.message)
    finally:
        status.stop()


@contextlib.contextmanager
def shock_bar(quiet: bool):
    """A bar over the expected steps, with the front position and the throughput."""
    if quiet:
        yield None
        return
    bar = Progress(
        TextColumn("shock"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
        TimeRemainingColumn(), TextColumn("front {task.fields[front]:8.2f} d"),
        TextColumn("{task.fields[rate]:.2e} particle-steps/s"),
        console=err_console, transient=True,
    )
    task = None

    def show(event):
        nonlocal task
        if task is None:
            task = bar.add_task("shock", total=max(event.total or 1, 1), front=0.0, rate=0.0)
        bar.update(task, completed=event.done, **event.values)

    bar.start()
    try:
        yield show
    finally:
        bar.stop()


def _fmt(v):
    if v is None:  # e.g. the Mach number of a sonic vacuum, whose c0 is 0
        return "n/a"
    return f"{v:.3g}" if isinstance(v, float) else str(v)


@contextlib.contextmanager
def sweep_bar(quiet: bool):
    """A bar over the runs, and a line per finished run (v_S, M, wall time)."""
    if quiet:
        yield None
        return
    bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                   TimeRemainingColumn(), console=err_console, transient=True)
    task = None

    def show(event):
        nonlocal task
        if task is None:
            task = bar.add_task("sweep", total=event.total)
        bar.update(task, completed=event.done)
        if "summary" in event.values:
            summ = event.values["summary"]
            vals = ", ".join(f"{k}={_fmt(v)}" for k, v in event.values["point"].items())
            err_console.print(f"  done {event.done:g}/{event.total:g}: {vals}: v_S = "
                              f"{_fmt(summ.get('v_S'))}, M = {_fmt(summ.get('mach'))}, "
                              f"{summ.get('wall_seconds', 0):.1f} s")

    bar.start()
    try:
        yield show
    finally:
        bar.stop()


def print_sweep_plan(plan: dict) -> None:
    """A dry run's plan for a person: one line per point, then the totals."""
    from rich.console import Console

    out = Console(highlight=False)
    out.print(f"[bold]plan of the sweep into {plan['output']} (dry run: nothing written)[/]")
    for row in plan["points"]:
        vals = ", ".join(f"{k}={_fmt(v)}" for k, v in row["values"].items())
        if row["status"] == "pending":
            out.print(f"  {vals}: {row['steps']} steps of dt {row['dt']:.3g}, "
                      f"{row['particle_steps']:.3g} particle-steps, ~{row['seconds']:.1f} s")
        else:
            why = f": {row['reason']}" if row.get("reason") else ""
            out.print(f"  {vals}: {row['status']}{why}")
    for key in ("runs", "pending", "finished", "failed", "refused", "packings_to_build",
                "c0_runs", "workers"):
        out.print(f"  {key:<24} {plan[key]}")
    out.print(f"  {'cpu_seconds':<24} {plan['cpu_seconds']:.0f}")
    out.print(f"  {'predicted_wall_seconds':<24} {plan['predicted_wall_seconds']:.0f}")
    out.print(f"  ({plan['prediction']})")
