"""``granshock pack``: build a packing and write it to HDF5."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from granshock_cli.cli.common import (
    ForceOption,
    JsonOption,
    QuietOption,
    ThreadsOption,
    emit_summary,
    handle_errors,
    set_option,
    threads_value,
)
from granshock_cli.cli.display import logger, pack_status

SetOption = set_option("pack", "scene.n_particles=4000")


@handle_errors
def pack(
    config: Annotated[Path, typer.Argument(
        metavar="CONFIG", help="Pack config (YAML): scene, target, contact, neighbors, "
        "minimize sections.")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", metavar="PACKING.h5", help="Output packing file (HDF5, H5MD "
        "layout).")] = Path("packing.h5"),
    overrides: SetOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Build a jammed disordered packing (disks, or spheres with scene.dimension: 3), a
    hexagonal crystal, an fcc crystal of spheres or a chain.

    Disordered packings are force-balanced by FIRE 2.0 with the box as a degree of
    freedom, at the target mean overlap (target.delta0) or pressure (target.pressure).
    An existing OUTPUT is refused unless --force. Exit codes: 0 success, 2 bad
    input, 1 the minimisation did not converge.

    Example:

        granshock pack configs/pack_disordered.yaml -o results/packing.h5 --set target.delta0=1e-4

        granshock pack configs/pack_3d.yaml -o results/spheres.h5
    """
    from granshock_cli import api

    with pack_status(quiet) as progress:
        summary = api.pack(config, output, overrides=overrides, threads=threads_value(threads),
                           log=logger(quiet), progress=progress, force=force)
    emit_summary(summary, as_json, f"packing written to {output}")
