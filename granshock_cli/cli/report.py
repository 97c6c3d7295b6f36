"""``granshock report``: the paper's figures from our data, and a report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    emit_summary,
    err_console,
    handle_errors,
)


@handle_errors
def report(
    inputs: Annotated[list[Path], typer.Argument(help="Sweep directories and/or run files.")],
    output: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "-o", "--output", help="Report directory (default: INPUT/report, or "
        "INPUT_report beside a run file).")] = None,
    as_json: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """Write the paper's figures (PNG and PDF) remade from the data with the theory
    drawn over them, report.html (figures beside it) and report.md.

    A figure whose data are missing is skipped with a note. Exit 2 if an input is
    neither a sweep directory nor a run file.
    """
    from granshock_cli.report import data as rdata
    from granshock_cli.report import figures, html

    data = rdata.load(inputs)
    first = inputs[0]
    out = output or (first / "report" if first.is_dir() else
                     first.with_name(first.stem + "_report"))
    out.mkdir(parents=True, exist_ok=True)
    figs = figures.build_all(data, out)
    page, md = html.write(data, figs, out)
    made = [f.name for f in figs if not f.skipped]
    skipped = {f.name: f.skipped for f in figs if f.skipped}
    if not quiet:
        for name, why in skipped.items():
            err_console.print(f"  skipped {name}: {why}")
    emit_summary({"report": page, "markdown": md, "figures": made, "skipped": skipped},
                 as_json, f"report written to {page}")
