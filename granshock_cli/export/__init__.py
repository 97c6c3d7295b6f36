"""``granshock export``: packings and runs in the formats viewers and analysis
codes read, which H5MD is not for them (OVITO has no H5MD reader, MDAnalysis's
takes only 3D boxes).

* ``gsd`` (:mod:`.gsd`): every frame, disks (2D) or spheres (3D); OVITO, MDAnalysis, freud;
* ``xyz`` (:mod:`.xyz`): extended XYZ, every frame; OVITO, ASE;
* ``lammps-data`` (:mod:`.lammps`): a packing for LAMMPS's ``read_data`` (2D or 3D).

The format comes from the output's suffix or is named. The output is written
under a temporary name and renamed when complete.
"""

from __future__ import annotations

from pathlib import Path

from granshock_cli import atomic
from granshock_cli.errors import InputError
from granshock_cli.export import gsd, lammps, xyz
from granshock_cli.export.frames import Source, open_source

WRITERS = {"gsd": gsd.write, "xyz": xyz.write, "lammps-data": lammps.write}
FORMATS = tuple(WRITERS)
SUFFIXES = {".gsd": "gsd", ".xyz": "xyz", ".extxyz": "xyz", ".data": "lammps-data",
            ".lmp": "lammps-data"}

__all__ = ["FORMATS", "SUFFIXES", "Source", "export", "format_of", "open_source"]


def format_of(output: Path, fmt: str | None = None) -> str:
    """The format named (``fmt``) or given by the output's suffix; InputError naming
    the output otherwise."""
    if fmt is not None:
        if fmt not in WRITERS:
            raise InputError(f"--format {fmt}: unknown format (one of {', '.join(FORMATS)})")
        return fmt
    found = SUFFIXES.get(Path(output).suffix.lower())
    if found is None:
        known = ", ".join(f"{s} ({f})" for s, f in SUFFIXES.items())
        raise InputError(f"{output}: no format for the suffix {Path(output).suffix or '(none)'!r}"
                         f": give --format ({', '.join(FORMATS)}) or a suffix {known}")
    return found


def export(source, output, fmt: str | None = None) -> dict:
    """Write the packing or run file ``source`` to ``output`` in ``fmt`` (default: from
    the suffix); what was written: output, format, kind, frames, n_particles, bytes."""
    source, output = Path(source), Path(output)
    fmt = format_of(output, fmt)
    atomic.check_writable(output)
    if output.resolve() == source.resolve():
        raise InputError(f"{output}: is the file being exported; write elsewhere")
    src = open_source(source)
    if fmt == "lammps-data" and src.kind != "packing":
        raise InputError(f"{source}: a run file ({src.n_frames} frames); lammps-data holds one "
                         "packing: export the run as gsd or xyz, or its packing file")
    with atomic.atomic_path(output) as tmp:
        n_frames = WRITERS[fmt](src, tmp)
    return {"output": str(output), "format": fmt, "source": str(source), "kind": src.kind,
            "frames": n_frames, "n_particles": src.n_particles,
            "bytes": output.stat().st_size}
