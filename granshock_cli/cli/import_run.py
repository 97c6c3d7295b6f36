"""``granshock import``: another engine's piston run (LAMMPS dump, GSD) as a granshock run."""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli.cli.common import (
    ForceOption,
    JsonOption,
    QuietOption,
    handle_errors,
    write_json,
)
from granshock_cli.cli.display import import_bar, logger, print_headline


class Prefactor(enum.StrEnum):
    hertz = "hertz"
    paper = "paper"
    constant = "constant"


class UnitSystem(enum.StrEnum):
    granshock = "granshock"
    lj = "lj"


class Moduli(enum.StrEnum):
    auto = "auto"
    yes = "yes"
    no = "no"


class Mass(enum.StrEnum):
    disk = "disk"
    sphere = "sphere"


def _opt(name: str, metavar: str, text: str):
    return typer.Option(name, metavar=metavar, help=text)


Num = Optional[float]  # noqa: UP045 - typer needs Optional
Int = Optional[int]  # noqa: UP045


PistonSpeedOpt = Annotated[Num, _opt("--piston-speed", "U", "The piston's speed in the "
                                     "file's units; default: measured from the frames.")]

PistonLayerOpt = Annotated[Num, _opt("--piston-layer", "W", "The piston: the grains whose "
                                     "centre is within W of the low-x end (file lengths).")]

PistonTypeOpt = Annotated[Int, _opt("--piston-type", "T", "The piston: the atoms of type "
                                    "T.")]

WallLayerOpt = Annotated[Num, _opt("--wall-layer", "W", "The far wall: the grains within W "
                                   "of the high-x end (default: no far-wall grains).")]

WallTypeOpt = Annotated[Int, _opt("--wall-type", "T", "The far wall: the atoms of type T.")]

DataOpt = Annotated[Optional[Path], _opt(  # noqa: UP045
    "--data", "DATAFILE", "LAMMPS data file (atom_style sphere) with the radii of a "
    "dump that has no radius or diameter column (a GSD file without diameters has "
    "GSD's default, 1).")]

AlphaOpt = Annotated[float, _opt("--alpha", "A", "Contact law exponent, U = eps/alpha "
                                 "delta^alpha.")]

PrefactorOpt = Annotated[Prefactor, _opt("--prefactor", "P", "hertz: 4/3 sqrt(R_ij); paper: "
                                         "4/3 R_ij; constant: --eps.")]

EpsOpt = Annotated[float, _opt("--eps", "EPS", "The prefactor for --prefactor "
                               "constant.")]

MassOpt = Annotated[Optional[Mass], _opt(  # noqa: UP045
    "--mass", "MODEL", "Grain masses at density 1: disk pi R^2 or sphere 4/3 pi R^3 (as "
    "the run had them); default: disk in 2D, sphere in 3D (where disk is refused).")]

UnitsOpt = Annotated[UnitSystem, _opt("--units", "SYSTEM", "granshock (lengths in d, times "
                                      "in d sqrt(rho/E*)) or lj (give --modulus and "
                                      "--density).")]

ModulusOpt = Annotated[Num, _opt("--modulus", "E", "With --units lj: E* in LJ units "
                                 "(3/4 Kn of gran/hertz/history).")]

DensityOpt = Annotated[Num, _opt("--density", "RHO", "With --units lj: the grains' "
                                 "density in LJ units.")]

LengthUnitOpt = Annotated[Num, _opt("--length-unit", "L", "With --units lj: the length "
                                    "of d (default: the first frame's mean diameter).")]

DtOpt = Annotated[Num, _opt("--dt", "DT", "The engine's timestep (file units), for frames "
                            "without a time (a dump without ITEM: TIME).")]

BinWidthOpt = Annotated[float, _opt("--bin-width", "D", "Width of the profiles' x bins "
                                    "[d].")]

ModuliOpt = Annotated[Moduli, _opt("--moduli", "WHEN", "The first frame's moduli (c0 "
                                   "through the exact Hessian): auto (up to 10^5 atoms, "
                                   "~5 KB a grain), yes or no.")]

StripsOpt = Annotated[Int, _opt("--strips", "N", "y strips of the roughness (default: "
                                "strips ~5 d high).")]


@handle_errors
def import_run(
    source: Annotated[Path, typer.Argument(
        metavar="FILE", help="A LAMMPS text dump (dump custom) or a GSD file; the format "
        "is read from its content.")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", metavar="RUN.h5", help="The run file to write (HDF5).")],
    piston_speed: PistonSpeedOpt = None,
    piston_layer: PistonLayerOpt = None,
    piston_type: PistonTypeOpt = None,
    wall_layer: WallLayerOpt = None,
    wall_type: WallTypeOpt = None,
    data: DataOpt = None,
    alpha: AlphaOpt = 2.5,
    prefactor: PrefactorOpt = Prefactor.hertz,
    eps: EpsOpt = 1.0,
    mass: MassOpt = None,
    units: UnitsOpt = UnitSystem.granshock,
    modulus: ModulusOpt = None,
    density: DensityOpt = None,
    length_unit: LengthUnitOpt = None,
    dt: DtOpt = None,
    bin_width: BinWidthOpt = 1.0,
    strips: StripsOpt = None,
    moduli: ModuliOpt = Moduli.auto,
    force: ForceOption = False,
    as_json: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """Import a LAMMPS or GSD piston run as a run file, and analyse it.

    The run file is one that analyze, info, export and report take as they take
    a native run: profiles, fronts and energies measured on every frame with
    granshock's own observables under the stated contact law, the first frame's
    packing (delta0, moduli, c_longitudinal: c0 through the exact Hessian,
    analysis.c0 = moduli), and where it came from (file, format, sha256,
    options). The piston is a group of grains moved at one speed (a frozen layer
    under LAMMPS fix move); the first frame is the packing at rest. Dump
    positions with full precision (dump_modify format float %.17g): overlaps are
    ~1e-3 d. 2D disks or 3D spheres (a z that varies: walls in x, y and z
    periodic). Exit 2, with nothing written, for a dump with missing columns,
    atom counts that change, a piston that does not move or an unknown piston
    type, a 3D file whose z is not periodic or stated to have disk masses.

    Example:

        granshock import piston.dump -o results/lammps.h5 --piston-type 2 --wall-type 3

        granshock import run.dump -o lj.h5 --piston-layer 1.0 --wall-layer 1.0 \
            --units lj --modulus 0.75 --density 1 --data packing.data --dt 0.02
    """
    from granshock_cli import api

    with import_bar(quiet) as progress:
        options = {"piston_speed": piston_speed, "piston_layer": piston_layer,
                   "piston_type": piston_type, "wall_layer": wall_layer, "wall_type": wall_type,
                   "data": str(data) if data is not None else None, "alpha": alpha,
                   "prefactor": prefactor.value, "eps": eps,
                   "mass": mass.value if mass is not None else None,
                   "units": units.value, "modulus": modulus, "density": density,
                   "length_unit": length_unit, "dt": dt, "bin_width": bin_width,
                   "strips": strips, "moduli": moduli.value}
        summary = api.import_run(source, output, options, log=logger(quiet),
                                 progress=progress, force=force)
    if as_json:
        write_json(summary)
    else:
        print_headline(summary, f"{source} imported to {output}")
