"""The ``granshock`` command line (one thin module per command).

The command modules import the pipeline (numba, scipy, h5py) only when a
command runs, so ``--help`` costs typer alone; ``main`` answers ``--version``
before typer is imported at all.
"""

from __future__ import annotations

import typer

from granshock_cli import __version__
from granshock_cli.cli import common, helpstyle
from granshock_cli.cli.analyze import analyze
from granshock_cli.cli.config import config
from granshock_cli.cli.export import export
from granshock_cli.cli.import_run import import_run
from granshock_cli.cli.info import info
from granshock_cli.cli.pack import pack
from granshock_cli.cli.report import report
from granshock_cli.cli.shock import shock
from granshock_cli.cli.sweep import sweep

HELP = """Piston-compression shock experiments in jammed granular packings (Gomez,
Turner & Vitelli, PRE 86, 041302, 2012).

Units: mean grain diameter d, grain density 1, effective Young's modulus E* = 1.

Example:

    granshock pack configs/pack_disordered.yaml -o results/packing.h5
    granshock shock configs/shock.yaml -o results/run.h5
    granshock analyze results/run.h5
"""

helpstyle.apply()

# Help texts are Markdown: paragraphs reflow to the terminal's width (the source's
# line breaks are not kept), examples are indented code blocks, and units in
# brackets ([d/t]) stay text; in typer's "rich" mode they were taken for markup
# and vanished.
app = typer.Typer(
    name="granshock",
    help=HELP,
    no_args_is_help=True,
    rich_markup_mode="markdown",
    pretty_exceptions_enable=False,
)


def _version(value: bool):
    if value:
        typer.echo(f"granshock {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    debug: bool = typer.Option(
        False, "--debug", help="On an error, also print the Python traceback."
    ),
) -> None:
    """granshock: piston-driven shocks in jammed packings."""
    common.STATE["debug"] = debug


app.command("pack")(pack)
app.command("shock")(shock)
app.command("analyze")(analyze)
app.command("sweep")(sweep)
app.command("report")(report)
app.command("export")(export)
app.command("import")(import_run)
app.command("config")(config)
app.command("info")(info)


def main() -> None:
    app()
