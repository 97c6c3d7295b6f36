"""``granshock pack``: build a packing and write it to HDF5."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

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
from granshock_cli.cli.display import logger, pack_status


@handle_errors
def pack(
    config: Annotated[
        Path,
        typer.Argument(
            help="Pack config (YAML): scene, target, contact, neighbors, minimize sections."
        ),
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Output packing file (HDF5, H5MD layout).")
    ] = Path("packing.h5"),
    overrides: SetOption = None,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Build a jammed disordered packing, a hexagonal crystal or a chain.

    Disordered packings are force-balanced by FIRE 2.0 with the box as a degree of
    freedom, at the target mean overlap (target.delta0) or pressure (target.pressure).
    Exit codes: 0 success, 2 bad input, 1 the minimisation did not converge.

    Example:

        granshock pack configs/pack_disordered.yaml -o packing.h5 --set target.delta0=1e-4
    """
    with pack_status(quiet) as progress:
        summary = api.pack(config, output, overrides=overrides, threads=threads,
                           log=logger(quiet), progress=progress)
    emit_summary(summary, as_json, f"packing written to {output}")
