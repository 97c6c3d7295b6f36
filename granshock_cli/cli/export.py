"""``granshock export``: a packing or a run in a format viewers and analysis codes read."""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import ForceOption, JsonOption, emit_summary, handle_errors


class Format(enum.StrEnum):
    gsd = "gsd"
    xyz = "xyz"
    lammps_data = "lammps-data"


@handle_errors
def export(
    source: Annotated[Path, typer.Argument(metavar="FILE", help="A packing or run file "
                                                               "(HDF5).")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", metavar="OUT", help="The file to write: .gsd, .xyz (or .extxyz), "
        ".data (or .lmp) "
        "for lammps-data.")],
    fmt: Annotated[Optional[Format], typer.Option(  # noqa: UP045
        "--format", metavar="FORMAT", help="gsd, xyz or lammps-data: the format, instead "
        "of the output's suffix.")] = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Write a packing or run as GSD, extended XYZ or a LAMMPS data file.

    gsd (OVITO, MDAnalysis, freud): every stored frame, 2D disks or 3D spheres,
    with the grains' diameters and masses, the piston and the far wall as
    particles of their own types, the time in each frame's log. xyz (OVITO,
    ASE): the same as text, float64 exact. lammps-data: a packing for read_data,
    atom_style sphere, dimension 2 or 3, with the density column that gives
    LAMMPS granshock's disk or sphere masses. Exit 2 for a
    file that is not a packing or run, an unknown suffix, or a run asked for
    lammps-data; nothing is half-written.

    Example:

        granshock export results/run.h5 -o results/run.gsd
        granshock export results/packing.h5 -o results/packing.data
    """
    from granshock_cli import api

    summary = api.export(source, output, fmt.value if fmt is not None else None, force=force)
    emit_summary(summary, as_json, f"{summary['kind']} exported to {summary['output']}")
