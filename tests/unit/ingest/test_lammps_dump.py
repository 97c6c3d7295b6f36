"""LAMMPS text dumps read back: values against the lines written, frames one at a time,
and every malformed input an InputError naming the file, the frame and what is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.errors import InputError
from granshock_cli.ingest import detect_format, lammps_dump, open_frames

BOX2D = "ITEM: BOX BOUNDS ff pp pp\n0.0 10.0\n0.0 4.0\n-0.5 0.5\n"


def snapshot(step, rows, columns="id type x y z vx vy vz radius", box=BOX2D, n=None,
             extra=""):
    body = "".join(" ".join(repr(getattr(v, "item", lambda v=v: v)()) for v in r) + "\n"
                   for r in rows)
    return (f"ITEM: TIMESTEP\n{step}\n{extra}ITEM: NUMBER OF ATOMS\n"
            f"{len(rows) if n is None else n}\n{box}ITEM: ATOMS {columns}\n{body}")


def rows_2d(rng, n=5, shift=0.0):
    ids = rng.permutation(np.arange(1, n + 1))  # LAMMPS writes atoms in any order
    return [[int(i), 1 + int(i) % 2, 1.0 * i + shift, 0.5 * i, 0.0, 1e-3 * i, -2e-4 * i, 0.0,
             0.5 + 0.01 * i] for i in ids]


def test_a_2d_dump_reads_back_sorted_by_id(tmp_path):
    rng = np.random.default_rng(1)
    path = tmp_path / "run.dump"
    path.write_text(snapshot(0, rows_2d(rng)) + snapshot(100, rows_2d(rng, shift=0.25),
                                                          extra="ITEM: TIME\n1.5\n"))
    assert detect_format(path) == "lammps-dump"
    frames = list(open_frames(path))
    assert [f.step for f in frames] == [0, 100] and [f.time for f in frames] == [None, 1.5]
    f0, f1 = frames
    ids = np.arange(1, 6)
    assert f0.dimension == 2 and np.array_equal(f0.ids, ids)
    assert np.array_equal(f0.pos, np.c_[1.0 * ids, 0.5 * ids])
    assert np.array_equal(f1.pos[:, 0], 1.0 * ids + 0.25)
    assert np.array_equal(f0.vel, np.c_[1e-3 * ids, -2e-4 * ids])
    assert np.array_equal(f0.radius, 0.5 + 0.01 * ids)
    assert np.array_equal(f0.types, 1 + ids % 2)
    assert np.array_equal(f0.box_lo, [0.0, 0.0]) and np.array_equal(f0.box_hi, [10.0, 4.0])
    assert f0.periodic.tolist() == [False, True]


def test_3d_scaled_positions_and_diameters(tmp_path):
    path = tmp_path / "run3d.dump"
    box = "ITEM: BOX BOUNDS pp pp pp\n-1.0 3.0\n0.0 2.0\n0.0 8.0\n"
    rows = [[2, 1, 0.25, 0.5, 0.125, 0.1, 0.2, 0.3, 1.0],
            [1, 1, 0.75, 0.5, 0.5, -0.1, 0.0, 0.0, 0.9]]
    path.write_text(snapshot(7, rows, "id type xs ys zs vx vy vz diameter", box=box))
    (f,) = open_frames(path)
    assert f.dimension == 3 and f.periodic.tolist() == [True, True, True]
    assert np.allclose(f.pos, [[-1.0 + 0.75 * 4, 1.0, 4.0], [-1.0 + 0.25 * 4, 1.0, 1.0]],
                       rtol=0, atol=1e-15)
    assert np.array_equal(f.radius, [0.45, 0.5])


def test_radii_from_a_data_file(tmp_path):
    data = tmp_path / "packing.data"
    data.write_text("LAMMPS data\n\n3 atoms\n1 atom types\n\n0 5 xlo xhi\n0 2 ylo yhi\n"
                    "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n3 1 1.2 0.3 4.0 1.0 0.0\n"
                    "1 1 1.0 0.5 1.0 1.0 0.0\n2 1 0.8 0.7 2.5 1.0 0.0\n")
    atoms = lammps_dump.read_data(data)
    assert np.array_equal(atoms["ids"], [1, 2, 3])
    assert np.array_equal(atoms["radius"], [0.5, 0.4, 0.6])
    dump = tmp_path / "run.dump"
    dump.write_text(snapshot(0, [[i, 1, float(i), 1.0, 0.0, 0.0, 0.0, 0.0] for i in (3, 1, 2)],
                             "id type x y z vx vy vz"))
    (f,) = open_frames(dump, radius=atoms["radius"])
    assert np.array_equal(f.radius, [0.5, 0.4, 0.6])
    (bare,) = open_frames(dump)
    assert bare.radius is None
    data.write_text(data.read_text().replace("Atoms # sphere", "Atoms # atomic"))
    with pytest.raises(InputError, match="atom_style atomic, not sphere"):
        lammps_dump.read_data(data)


def test_frames_are_read_one_at_a_time(tmp_path):
    """A broken second frame: the first is still delivered before the error."""
    rng = np.random.default_rng(2)
    path = tmp_path / "run.dump"
    path.write_text(snapshot(0, rows_2d(rng)) + snapshot(50, rows_2d(rng)[:4]))
    it = open_frames(path)
    assert next(it).step == 0
    with pytest.raises(InputError, match=r"frame 1 \(timestep 50\).*atom lines have|frame 1"):
        next(it)


BAD = {
    "no_vx": (lambda r: snapshot(0, [x[:5] + x[6:] for x in r], "id type x y z vy vz radius"),
              r"frame 0 \(timestep 0\).*no column 'vx'"),
    "no_id": (lambda r: snapshot(0, [x[1:] for x in r], "type x y z vx vy vz radius"),
              "no column 'id'"),
    "no_y": (lambda r: snapshot(0, [x[:3] + x[4:] for x in r], "id type x z vx vy vz radius"),
             "no position column for y"),
    "count": (lambda r: snapshot(0, r) + snapshot(10, r[:4]),
              r"frame 1 \(timestep 10\).*4 atoms, but the first frame has 5"),
    "truncated": (lambda r: snapshot(0, r, n=7), "the file ends after 5 of the 7 atom lines"),
    "duplicate": (lambda r: snapshot(0, [*r[:4], r[0]]), "an atom id appears twice"),
    "other_ids": (lambda r: snapshot(0, r) + snapshot(10, [[x[0] + 10, *x[1:]] for x in r]),
                  "not the atom ids of the first frame"),
    "triclinic": (lambda r: snapshot(0, r, box="ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
                                               "0 10 0\n0 4 0\n-0.5 0.5 0\n"), "triclinic"),
    "columns": (lambda r: snapshot(0, [x[:-1] for x in r]),
                "atom lines have 8 values, ITEM: ATOMS names 9"),
    "ragged": (lambda r: snapshot(0, [*r[:4], r[4][:-1]]), "an atom line is not 9 numbers"),
    "not_a_number": (lambda r: snapshot(0, r).replace("ITEM: TIMESTEP\n0", "ITEM: TIMESTEP\nx"),
                     "ITEM: TIMESTEP is 'x', not an integer"),
    "no_box": (lambda r: snapshot(0, r, box=""), "no ITEM: BOX BOUNDS"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_dumps_are_named(tmp_path, case):
    make, message = BAD[case]
    path = tmp_path / f"{case}.dump"
    path.write_text(make(rows_2d(np.random.default_rng(3))))
    with pytest.raises(InputError, match=message) as err:
        list(open_frames(path))
    assert err.value.exit_code == 2 and str(path) in str(err.value)


def test_not_a_dump_is_refused(tmp_path):
    path = tmp_path / "x.dump"
    path.write_text("hello\n")
    with pytest.raises(InputError, match="neither a LAMMPS text dump"):
        detect_format(path)
    empty = tmp_path / "empty.dump"
    empty.write_text("")
    with pytest.raises(InputError):
        list(open_frames(empty))
    with pytest.raises(InputError, match="cannot read it"):
        detect_format(tmp_path / "missing.dump")
