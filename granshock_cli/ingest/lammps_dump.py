"""LAMMPS text dumps (``dump custom``) and the radii of a LAMMPS data file.

A dump is a sequence of snapshots, each a run of ``ITEM:`` sections
(``TIMESTEP``, optionally ``TIME`` and ``UNITS``, ``NUMBER OF ATOMS``,
``BOX BOUNDS``) ending with ``ITEM: ATOMS`` and one line per atom, in the
order of the column names on that line. :func:`frames` reads one snapshot at a
time: a dump of 10^6 atoms x 100 frames never has more than one frame's lines
in memory.

Columns used: ``id`` (required), ``type``, positions ``x y [z]`` (or the
unwrapped ``xu``, or the scaled ``xs`` / ``xsu``, converted with the box),
velocities ``vx vy [vz]`` (required: the analysis is of motion), ``radius`` or
``diameter``. A dump with a z column whose values are all equal in the first
frame is 2D (LAMMPS writes z = 0 for ``dimension 2``). Everything is checked
against the first frame (the atom count, the ids, the columns); a mismatch is
an InputError naming the file, the frame (from 0) and its timestep.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import islice
from pathlib import Path

import numpy as np

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame

AXES = "xyz"
# position column names by preference: plain, unwrapped, scaled, scaled unwrapped
POSITION_FORMS = ("{a}", "{a}u", "{a}s", "{a}su")


class _Where:
    """The place a message names: file, frame, timestep, line."""

    def __init__(self, path: Path):
        self.path, self.frame, self.step, self.line = path, 0, None, 0

    def error(self, what: str) -> InputError:
        at = f"frame {self.frame}" + (f" (timestep {self.step})" if self.step is not None
                                      else "")
        return InputError(f"{self.path}: {at}, line {self.line}: {what}")


def frames(path, radius: np.ndarray | None = None) -> Iterator[Frame]:
    """The snapshots of the dump at ``path``, one at a time, rows sorted by atom id.

    radius: (N,) radii in atom-id order for a dump without a radius or
    diameter column (e.g. from :func:`read_data`); ignored when the dump has one.
    """
    path = Path(path)
    where = _Where(path)
    first: Frame | None = None
    try:
        f = open(path)  # noqa: SIM115 - held across the yields, closed by the with below
    except OSError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror})") from None
    with f:
        while True:
            header = _header(f, where)
            if header is None:
                if first is None:
                    raise where.error("no snapshot (an empty dump)")
                return
            frame = _body(f, header, where, radius, first)
            first = first or frame
            yield frame
            where.frame += 1


def _readline(f, where: _Where) -> str:
    line = f.readline()
    where.line += 1
    return line


def _value(f, where: _Where, item: str) -> str:
    line = _readline(f, where)
    if not line:
        raise where.error(f"the file ends inside ITEM: {item}")
    return line.strip()


def _header(f, where: _Where) -> dict | None:
    """The items of one snapshot up to and including ``ITEM: ATOMS``; None at the end."""
    header: dict = {}
    while True:
        line = _readline(f, where)
        if not line:
            if header:
                raise where.error("the file ends before ITEM: ATOMS")
            return None
        line = line.strip()
        if not line:
            continue
        if not line.startswith("ITEM:"):
            raise where.error(f"expected an ITEM: line, found {line[:60]!r}")
        item = line[5:].strip()
        if item.startswith("ATOMS"):
            header["ATOMS"] = item[5:].split()
            return header
        if item.startswith("BOX BOUNDS"):  # a value line per axis; every other item has one
            flags = item[10:].split()
            header["BOX BOUNDS"] = (flags, [_value(f, where, "BOX BOUNDS") for _ in AXES])
            continue
        header[item] = _value(f, where, item)  # TIMESTEP, TIME, UNITS, NUMBER OF ATOMS
        if item == "TIMESTEP":
            where.step = _integer(header[item], where, "TIMESTEP")


def _integer(text: str, where: _Where, item: str) -> int:
    try:
        return int(text.split()[0])
    except (ValueError, IndexError):
        raise where.error(f"ITEM: {item} is {text!r}, not an integer") from None


def _box(header: dict, where: _Where):
    if "BOX BOUNDS" not in header:
        raise where.error("no ITEM: BOX BOUNDS")
    flags, lines = header["BOX BOUNDS"]
    if flags[:3] == ["xy", "xz", "yz"]:
        raise where.error("a triclinic box (xy xz yz): granshock's boxes are orthogonal")
    try:
        bounds = np.array([[float(v) for v in line.split()[:2]] for line in lines])
    except ValueError:
        raise where.error(f"BOX BOUNDS lines {lines} are not numbers") from None
    if bounds.shape != (3, 2):
        raise where.error(f"BOX BOUNDS needs two numbers per axis, found {lines}")
    periodic = np.array([flag == "pp" for flag in (flags[-3:] if len(flags) >= 3
                                                    else ["pp"] * 3)])
    return bounds[:, 0], bounds[:, 1], periodic


def _columns(names: list[str], where: _Where) -> dict:
    """Where each quantity is among the ATOMS columns."""
    col = {name: k for k, name in enumerate(names)}
    if "id" not in col:
        raise where.error(f"no column 'id' (ITEM: ATOMS has {' '.join(names)})")
    out = {"id": col["id"], "type": col.get("type"), "pos": [], "scaled": [], "vel": []}
    for a in AXES:
        form = next((f for f in POSITION_FORMS if f.format(a=a) in col), None)
        if form is None:
            if a == "z":
                break
            raise where.error(f"no position column for {a} ({a}, {a}u, {a}s or {a}su; "
                              f"ITEM: ATOMS has {' '.join(names)})")
        out["pos"].append(col[form.format(a=a)])
        out["scaled"].append("s" in form[3:])
    for a in AXES[:len(out["pos"])]:
        if f"v{a}" not in col:
            raise where.error(f"no column 'v{a}' (ITEM: ATOMS has {' '.join(names)}): the "
                              "analysis needs the velocities; dump them with vx vy [vz]")
        out["vel"].append(col[f"v{a}"])
    out["radius"] = col.get("radius")
    out["diameter"] = col.get("diameter")
    return out


def _body(f, header: dict, where: _Where, radius, first: Frame | None) -> Frame:
    for item in ("TIMESTEP", "NUMBER OF ATOMS"):
        if item not in header:
            raise where.error(f"no ITEM: {item} before ITEM: ATOMS")
    step = where.step  # parsed with its item, for the messages
    n = _integer(header["NUMBER OF ATOMS"], where, "NUMBER OF ATOMS")
    if first is not None and n != first.n:
        raise where.error(f"{n} atoms, but the first frame has {first.n}")
    lo, hi, periodic = _box(header, where)
    names = header["ATOMS"]
    cols = _columns(names, where)
    start = where.line
    lines = list(islice(f, n))
    where.line += len(lines)
    if len(lines) < n:
        raise where.error(f"the file ends after {len(lines)} of the {n} atom lines")
    data = _table(lines, len(names), where, start)
    order = np.argsort(data[:, cols["id"]], kind="stable")
    data = data[order]
    ids = data[:, cols["id"]].astype(np.int64)
    if np.any(np.diff(ids) == 0):
        raise where.error("an atom id appears twice")
    if first is not None and not np.array_equal(ids, first.ids):
        raise where.error("not the atom ids of the first frame")
    pos = _positions(data, cols, lo, hi)
    dim = first.dimension if first is not None else _dimension(pos)
    vel = data[:, cols["vel"][:dim]]
    types = (data[:, cols["type"]].astype(np.int64) if cols["type"] is not None
             else np.ones(n, dtype=np.int64))
    rad = _radius(data, cols, radius, n, where)
    time = float(header["TIME"].split()[0]) if "TIME" in header else None
    return Frame(index=where.frame, step=step, time=time, ids=ids, types=types,
                 pos=np.ascontiguousarray(pos[:, :dim]), vel=np.ascontiguousarray(vel),
                 radius=rad, box_lo=lo[:dim], box_hi=hi[:dim], periodic=periodic[:dim])


def _table(lines: list[str], width: int, where: _Where, start: int) -> np.ndarray:
    try:
        data = np.loadtxt(lines, ndmin=2, dtype=np.float64)
    except ValueError as exc:
        raise where.error(f"an atom line is not {width} numbers ({exc})") from None
    if data.shape[1] != width:
        where.line = start + 1
        raise where.error(f"atom lines have {data.shape[1]} values, ITEM: ATOMS names {width}")
    return data


def _positions(data, cols, lo, hi) -> np.ndarray:
    pos = data[:, cols["pos"]]
    for k, scaled in enumerate(cols["scaled"]):
        if scaled:
            pos[:, k] = lo[k] + pos[:, k] * (hi[k] - lo[k])
    return pos


def _dimension(pos: np.ndarray) -> int:
    """3 with a z column that varies, else 2 (LAMMPS writes z = 0 in 2D)."""
    if pos.shape[1] == 3 and np.ptp(pos[:, 2]) > 0.0:
        return 3
    return 2


def _radius(data, cols, radius, n: int, where: _Where):
    if cols["radius"] is not None:
        return data[:, cols["radius"]].copy()
    if cols["diameter"] is not None:
        return 0.5 * data[:, cols["diameter"]]
    if radius is None:
        return None
    radius = np.asarray(radius, dtype=np.float64)
    if radius.shape != (n,):
        raise where.error(f"{len(radius)} radii given for {n} atoms")
    return radius


def read_data(path) -> dict:
    """The atoms of a LAMMPS data file with ``atom_style sphere``, sorted by id:
    ``ids``, ``types``, ``radius`` (half the diameter column), ``density`` and
    ``pos`` (N, 3). InputError naming the file for anything else."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror})") from None
    lines = text.splitlines()
    head = next((k for k, line in enumerate(lines) if line.split("#")[0].strip() == "Atoms"),
                None)
    if head is None:
        raise InputError(f"{path}: no Atoms section (not a LAMMPS data file?)")
    style = lines[head].partition("#")[2].strip()
    if style and style != "sphere":
        raise InputError(f"{path}: atom_style {style}, not sphere: no diameters to read")
    n = _count(lines[:head], path)
    rows = [line.split("#")[0].split() for line in lines[head + 1:]]
    rows = [r for r in rows if r][:n]
    if len(rows) < n or any(len(r) not in (7, 10) for r in rows):
        raise InputError(f"{path}: the Atoms section needs {n} lines of atom-ID atom-type "
                         "diameter density x y z [ix iy iz]")
    data = np.array([[float(v) for v in r[:7]] for r in rows])
    data = data[np.argsort(data[:, 0], kind="stable")]
    return {"ids": data[:, 0].astype(np.int64), "types": data[:, 1].astype(np.int64),
            "radius": 0.5 * data[:, 2], "density": data[:, 3], "pos": data[:, 4:7]}


def _count(header: list[str], path: Path) -> int:
    for line in header:
        parts = line.split()
        if len(parts) == 2 and parts[1] == "atoms":
            return int(parts[0])
    raise InputError(f"{path}: no 'N atoms' line before the Atoms section")
