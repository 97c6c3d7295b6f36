"""Runs of other engines read into granshock's terms: LAMMPS text dumps and GSD files.

:func:`open_frames` tells the format from the file's content, not its name, and
returns an iterator of :class:`~granshock_cli.ingest.frames.Frame`, one
snapshot at a time, so that a dump larger than memory streams through.
"""

from __future__ import annotations

from pathlib import Path

from granshock_cli.errors import InputError
from granshock_cli.ingest import lammps_dump
from granshock_cli.ingest.frames import Frame

# GSD files start with the magic number 0x65DF65DF65DF65DF, little-endian
GSD_MAGIC = bytes.fromhex("df65df65df65df65")

__all__ = ["Frame", "detect_format", "open_frames"]


def detect_format(path) -> str:
    """"lammps-dump" or "gsd" from the first bytes of ``path``; InputError otherwise."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            head = f.read(64)
    except OSError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror})") from None
    if head[:8] == GSD_MAGIC:
        return "gsd"
    if head.lstrip().startswith(b"ITEM:"):
        return "lammps-dump"
    raise InputError(f"{path}: neither a LAMMPS text dump (starting with 'ITEM:') nor a GSD "
                     "file")


def open_frames(path, radius=None, kind: str | None = None):
    """The frames of ``path`` one at a time (see :mod:`granshock_cli.ingest.frames`).

    radius: per-atom radii by atom id order, for a dump without a radius or
    diameter column (from a LAMMPS data file, :func:`lammps_dump.read_data_radii`).
    kind: the file's :func:`detect_format`, when the caller has it already.
    """
    kind = kind or detect_format(path)
    if kind == "lammps-dump":
        return lammps_dump.frames(path, radius=radius)
    from granshock_cli.ingest import gsd_file

    return gsd_file.frames(path, radius=radius)
