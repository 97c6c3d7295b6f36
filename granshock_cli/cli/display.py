"""What the commands show a person: rich bars on stderr fed by the pipeline's
:class:`~granshock_cli.progress.Progress` reports while they work, and the
headline of a run or a plan on stdout when they are done."""

from __future__ import annotations

import contextlib

from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from granshock_cli.cli.common import console, err_console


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


@contextlib.contextmanager
def import_bar(quiet: bool):
    """A line with the frame being imported and the front in it (the frame count is
    not known before the file is read through)."""
    if quiet:
        yield None
        return
    bar = Progress(TextColumn("import"), TextColumn("frame {task.completed:>6.0f}"),
                   TextColumn("front {task.fields[front]:8.2f} d"), TimeElapsedColumn(),
                   console=err_console, transient=True)
    task = None

    def show(event):
        nonlocal task
        if task is None:
            task = bar.add_task("import", total=None, front=0.0)
        bar.update(task, completed=event.done, front=event.values.get("front", 0.0))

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
    out = console()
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


def _num(v, fmt=".4g") -> str | None:
    return None if v is None or isinstance(v, bool) else format(v, fmt)


def _pm(v, err, unit="", fmt=".5g") -> str:
    """``v +- err unit``, or ``n/a`` for a value the run could not measure."""
    if v is None:
        return "n/a"
    text = format(v, fmt) + (f" +- {err:.2g}" if err is not None else "")
    return text + (f" {unit}" if unit else "")


def headline(s: dict) -> list[str]:
    """The lines that say what a shock run measured (a person's summary: every
    number and the arrays are in --json and in the run file)."""
    lines = []
    v_s = _pm(s.get("v_S"), s.get("v_S_err"), "d/t")
    window = ""
    if s.get("window_start_time") is not None and s.get("window_end_time") is not None:
        window = (f" (front fitted over t = {s['window_start_time']:.4g} to "
                  f"{s['window_end_time']:.4g}, {s.get('n_records_used', '?')} records)")
    lines.append(f"shock speed    v_S = {v_s}{window}")
    mach = s.get("mach")
    lines.append("Mach number    " + (f"M = v_S / c0 = {mach:.4f}" if mach is not None
                                      else "M = n/a (no c0)"))
    c0_src = s.get("c0_source") or "unknown source"
    lines.append(f"sound speed    c0 = {_pm(s.get('c0'), s.get('c0_err'), 'd/t')} ({c0_src})")
    u_p, ratio, u_star = s.get("piston_speed"), s.get("speed_ratio"), s.get("u_star")
    piston = f"u_P = {_num(u_p)} d/t"
    if ratio is not None and u_star:
        piston += f" = {ratio:.4g} u_P* (u_P* = {u_star:.3g} d/t, the 1D theory's crossover)"
    lines.append(f"piston         {piston}")
    if s.get("delta0") is not None:
        n = f", N = {s['n_particles']}" if s.get("n_particles") is not None else ""
        lines.append(f"packing        {s.get('scene_kind', '')}{n}, delta0 = "
                     f"{s['delta0']:.4g} d (mean overlap)")
    behind = [f"u = {_num(s.get('u_behind'))} d/t"]
    if s.get("rho_S") is not None:
        behind.append(f"rho_S = {s['rho_S']:.5g} rho")
    if s.get("P_S") is not None:
        behind.append(f"P_S = {s['P_S']:.4g} E*")
    lines.append("behind front   " + ", ".join(behind))
    if s.get("width") is not None:
        lines.append(f"front shape    width {s['width']:.3g} d ({s.get('width_source', '')}), "
                     f"asymmetry {_num(s.get('asymmetry'), '.3g')}, roughness "
                     f"{_num(s.get('roughness'), '.3g')} d")
    if "steady" in s:
        drift, scale = s.get("steady_drift"), s.get("steady_scale")
        basis = {"M - 1": "abs(v_S - c0)"}.get(s.get("steady_basis"), "v_S")
        how = (f": the speed changed by {drift:.2g} d/t between the halves of the fit "
               f"window (tolerance {s.get('steady_tol', 0):.2g} x {basis} = "
               f"{s.get('steady_tol', 0) * scale:.2g} d/t)"
               if drift is not None and scale is not None else "")
        excess = s.get("mach_excess_resolved")
        if excess is not None:
            how += f"; M - 1 resolved by it: {'yes' if excess else 'no'}"
        lines.append(f"steady         {'yes' if s['steady'] else 'no'}{how}")
    if s.get("energy_balance_error") is not None:
        lines.append(f"energy         |W - dE| / W = {s['energy_balance_error']:.2g}")
    if s.get("n_steps") is not None and s.get("dt") is not None:
        lines.append(f"integration    {s['n_steps']} steps of dt = {s['dt']:.3g} t, "
                     f"{s.get('n_records', '?')} records")
    if s.get("wall_seconds") is not None:
        lines.append(f"wall time      {s['wall_seconds']:.1f} s (the run itself)")
    return lines


def print_block(title: str, lines: list[str]) -> None:
    """A bold title and its lines, indented, on stdout (never wrapped)."""
    out = console()
    out.print(f"[bold]{escape(title)}[/]")
    for line in lines:
        out.print(f"  {escape(line)}")


def print_headline(summary: dict, title: str) -> None:
    """The headline of a shock or an analysis on stdout, and where the rest is."""
    where = summary.get("output")
    more = f"; every quantity and the profiles: granshock info {where}" if where else ""
    print_block(title, [*headline(summary), f"(the whole summary: --json{more})"])


def plan_lines(p: dict) -> list[str]:
    """A shock dry run's plan, each number said with what it is."""
    status = {"file": "read from the packing file", "cached": "found in the packing cache",
              "to build": "to be built first"}.get(p.get("packing_status"), "")
    where = p.get("packing") or "(not built yet)"
    lines = [f"packing        {p['scene_kind']}, N = {p['n_particles']}, delta0 = "
             f"{p['delta0']:.4g} d: {status} {where}"]
    if p.get("pack_seconds"):
        lines.append(f"               building it: ~{p['pack_seconds']:.0f} s (estimated)")
    ratio = p.get("speed_ratio")
    lines.append(f"piston         u_P = {p['piston_speed']:.4g} d/t"
                 + (f" = {ratio:.4g} u_P*" if ratio else ""))
    lines.append(f"time step      dt = {p['dt']:.4g} t")
    lines.append(f"length         ~{p['steps']} steps, until the front nears the far wall "
                 f"at the assumed v_S = {p['v_s_assumed']:.4g} d/t")
    lines.append(f"records        ~{p['records']}, one every {p['record_every']} steps "
                 "(record.every, from record.n_records)")
    lines.append(f"work           {p['particle_steps']:.3g} particle-steps (grains x steps "
                 "integrated, the activation front included)")
    if p.get("c0_run"):
        lines.append(f"c0             a weak-piston run measures it first: ~"
                     f"{p['c0_seconds']:.1f} s")
    lines.append(f"predicted      ~{p['predicted_seconds']:.1f} s wall in all (start-up "
                 f"{p['startup_seconds']:.1f} s included)")
    lines.append(f"               ({p['prediction']})")
    return lines


def print_shock_plan(plan: dict, title: str) -> None:
    print_block(title, plan_lines(plan))
