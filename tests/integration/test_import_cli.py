"""``granshock import`` end to end on a dump LAMMPS wrote (tests/data/make_lammps_dump.py):
the run file taken by analyze, info, export and report; the first frame's packing
against the packing LAMMPS started from; a GSD written with the gsd package alone;
and every bad input an exit 2 naming what is wrong, with nothing left on disk."""

from __future__ import annotations

import hashlib
import json

import gsd.hoomd
import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from granshock_cli import storage
from granshock_cli.cli import app

runner = CliRunner()
DATA = pytest.importorskip("tests.data.make_lammps_dump").HERE
DUMP = DATA / "lammps_piston_300.dump"
RADII = DATA / "lammps_piston_300.data"
GROUPS = ("--piston-type", "2", "--wall-type", "3")
U_P = 5e-3  # the fixture's piston speed (make_lammps_dump.main)


def invoke(*args):
    return runner.invoke(app, [*map(str, args)])


def import_dump(dump, out, *extra):
    return invoke("import", dump, "-o", out, "--data", RADII, "--json", "-q", *extra)


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """(the run file of the fixture dump, the import's summary)."""
    out = tmp_path_factory.mktemp("import") / "lammps.h5"
    res = import_dump(DUMP, out, *GROUPS)
    assert res.exit_code == 0, res.output
    return out, json.loads(res.stdout)


def test_the_first_frame_is_the_packing_lammps_started_from(imported, jammed):
    _, summary = imported
    # positions to 10 digits: overlaps of 1e-3 d are known to ~5e-10 d, 5e-7 of themselves
    assert summary["delta0"] == pytest.approx(jammed.diagnostics["delta0"], rel=1e-5)
    assert summary["c0_source"] == "moduli (exact Hessian)"
    assert summary["c0"] == pytest.approx(jammed.diagnostics["c_longitudinal"], rel=1e-4)
    # 300 grains less the 9 of the piston layer and the 8 of the far wall (1 d each)
    assert summary["n_particles"] == 283
    assert summary["piston_speed"] == pytest.approx(U_P, rel=1e-6)
    assert summary["piston_speed_source"] == "measured from the frames"


def test_the_run_file_says_where_it_came_from(imported):
    out, _ = imported
    with h5py.File(out, "r") as f:
        par = f["parameters"].attrs
        assert par["import_sha256"] == hashlib.sha256(DUMP.read_bytes()).hexdigest()
        assert par["import_format"] == "lammps-dump"
        assert json.loads(par["import_options_json"])["piston_type"] == 2
        assert str(DUMP.name) in par["imported_from"]


def test_analyze_info_export_and_report_take_it(imported, tmp_path):
    out, summary = imported
    res = invoke("analyze", out, "--json")
    assert res.exit_code == 0, res.output
    again = json.loads(res.stdout)
    assert again["v_S"] == summary["v_S"] and again["c0"] == summary["c0"]
    # a strong shock (u_P = 25 u_P*) in a packing of c_L = 0.133: the front outruns sound
    assert again["mach"] > 1.2 and again["steady"]
    res = invoke("info", out, "--json")
    assert res.exit_code == 0, res.output
    info = json.loads(res.stdout)
    assert info["kind"] == "run" and info["records"]["count"] == 16
    assert DUMP.name in info["provenance"]["imported_from"]
    res = invoke("export", out, "-o", tmp_path / "run.gsd", "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["frames"] == 16
    res = invoke("report", out, "-o", tmp_path / "report")
    assert res.exit_code == 0, res.output
    page = (tmp_path / "report" / "report.md").read_text()
    assert "imported_from" in page and DUMP.name in page


def test_an_imported_run_has_no_packing_for_a_weak_piston(imported):
    out, _ = imported
    res = invoke("analyze", out, "--set", "analysis.c0=measure")
    assert res.exit_code == 2 and "analysis.c0=moduli" in res.output


def test_a_layer_selects_the_grains_a_type_does(imported, tmp_path):
    _, by_type = imported
    res = import_dump(DUMP, tmp_path / "layer.h5", "--piston-layer", 1.0, "--wall-layer", 1.0)
    assert res.exit_code == 0, res.output
    by_layer = json.loads(res.stdout)
    assert by_layer["n_particles"] == by_type["n_particles"]
    assert by_layer["v_S"] == by_type["v_S"]


def frames_text(path=DUMP):
    """The fixture's frames as lists of lines, split at ITEM: TIME (the first item)."""
    text = path.read_text()
    return ["ITEM: TIME\n" + part for part in text.split("ITEM: TIME\n")[1:]]


def with_atoms(frame: str, edit) -> str:
    """``frame`` with its ATOMS header and lines replaced by ``edit(header, rows)``."""
    head, _, body = frame.partition("ITEM: ATOMS ")
    lines = body.splitlines()
    header, rows = edit(lines[0].split(), [line.split() for line in lines[1:]])
    count = head.split("ITEM: NUMBER OF ATOMS\n")
    head = count[0] + "ITEM: NUMBER OF ATOMS\n" + f"{len(rows)}\n" + \
        count[1].split("\n", 1)[1]
    return head + "ITEM: ATOMS " + " ".join(header) + "\n" + "".join(
        " ".join(r) + "\n" for r in rows)


def drop_vx(header, rows):
    k = header.index("vx")
    return header[:k] + header[k + 1:], [r[:k] + r[k + 1:] for r in rows]


def add_z(header, rows):
    return [*header, "z", "vz"], [[*r, f"{0.1 * (i % 7):.3f}", "0"] for i, r in enumerate(rows)]


def drop_last(header, rows):
    return header, rows[:-1]


def piston_at_rest(frames):
    """Every frame's piston rows as in the first frame (rows are sorted by id)."""
    first = frames[0].partition("ITEM: ATOMS ")[2].splitlines()[1:]

    def keep(header, rows):
        return header, [f.split() if r[1] == "2" else r for f, r in zip(first, rows,
                                                                         strict=True)]

    return [with_atoms(f, keep) for f in frames]


BAD = {
    "missing column": (lambda fr: [with_atoms(f, drop_vx) for f in fr], GROUPS, "'vx'"),
    "atom count": (lambda fr: [*fr[:3], with_atoms(fr[3], drop_last), *fr[4:]], GROUPS,
                   "frame 3"),
    "3D, z not periodic": (lambda fr: [with_atoms(f, add_z).replace("BOX BOUNDS ff pp pp",
                                                                     "BOX BOUNDS ff pp ff")
                                       for f in fr], GROUPS, "whose z is not periodic"),
    "3D with disk masses": (lambda fr: [with_atoms(f, add_z) for f in fr],
                            (*GROUPS, "--mass", "disk"), "--mass disk: a 3D run"),
    "piston at rest": (piston_at_rest, GROUPS, "piston has not moved"),
    "unknown type": (lambda fr: fr, ("--piston-type", "7"), "--piston-type 7"),
    "piston not at the end": (lambda fr: fr, ("--piston-type", "1"), "grains lie beyond it"),
    "no piston": (lambda fr: fr, (), "--piston-layer W"),
    "speed disagrees": (lambda fr: fr, (*GROUPS, "--piston-speed", "0.01"), "--piston-speed"),
    "lj without modulus": (lambda fr: fr, (*GROUPS, "--units", "lj"), "--modulus"),
    "bad bin width": (lambda fr: fr, (*GROUPS, "--bin-width", "0"), "record.bin_width"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_exit_2_naming_it_with_nothing_written(case, tmp_path):
    edit, options, named = BAD[case]
    dump = tmp_path / "bad.dump"
    dump.write_text("".join(edit(frames_text())))
    out = tmp_path / "out" / "run.h5"
    out.parent.mkdir()
    res = import_dump(dump, out, *options)
    assert res.exit_code == 2, res.output
    assert named in res.output
    assert list(out.parent.iterdir()) == []


def test_a_dump_without_radii_asks_for_the_data_file(tmp_path):
    out = tmp_path / "run.h5"
    res = invoke("import", DUMP, "-o", out, *GROUPS)
    assert res.exit_code == 2 and "--data DATAFILE" in res.output
    assert not out.exists()


def test_an_existing_output_needs_force(imported):
    out, _ = imported
    res = import_dump(DUMP, out, *GROUPS)
    assert res.exit_code == 2 and "--force" in res.output


def parse_dump(path):
    """(step, time, ids, types, x, y, vx, vy) of every frame, read without granshock."""
    out = []
    for frame in frames_text(path):
        lines = frame.splitlines()
        time, step = float(lines[1]), int(lines[3])
        rows = np.array([line.split() for line in lines[11:]], dtype=float)
        out.append((step, time, rows[:, 0].astype(int), rows[:, 1].astype(int),
                    *rows[:, 2:6].T))
    return out


def test_a_gsd_written_with_the_gsd_package_imports(imported, tmp_path):
    _, from_dump = imported
    radius = {int(r[0]): 0.5 * float(r[2]) for r in
              (line.split() for line in RADII.read_text().split("Atoms # sphere")[1]
               .strip().splitlines())}
    frames = parse_dump(DUMP)
    bounds = DUMP.read_text().split("ITEM: BOX BOUNDS ff pp pp\n", 1)[1].splitlines()
    (lo, hi), (_, ly) = (map(float, line.split()) for line in bounds[:2])
    path = tmp_path / "hoomd.gsd"
    with gsd.hoomd.open(str(path), "w") as traj:
        for step, _, ids, types, x, y, vx, vy in frames:
            snap = gsd.hoomd.Frame()
            snap.configuration.step = step
            snap.configuration.dimensions = 2
            snap.configuration.box = [hi - lo, ly, 0.0, 0.0, 0.0, 0.0]
            snap.particles.N = len(ids)
            snap.particles.types = ["grain", "piston", "wall"]
            snap.particles.typeid = types - 1
            snap.particles.position = np.c_[x - 0.5 * (lo + hi), y - 0.5 * ly, 0 * x]
            snap.particles.velocity = np.c_[vx, vy, 0 * x]
            snap.particles.diameter = [2.0 * radius[i] for i in ids]
            traj.append(snap)
    out = tmp_path / "gsd.h5"
    res = invoke("import", path, "-o", out, "--piston-type", 1, "--wall-type", 2,
                 "--dt", 0.02, "--json", "-q")
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    assert got["n_particles"] == from_dump["n_particles"]
    # GSD holds float32 positions: 1e-6 d at x ~ 18 d, 1e-3 of an overlap; the front
    # crossings and the fit move by far less than the fit's own error
    assert got["v_S"] == pytest.approx(from_dump["v_S"], abs=from_dump["v_S_err"])
    assert got["delta0"] == pytest.approx(from_dump["delta0"], rel=1e-3)
    assert storage.read_run(out).summary["piston_speed"] == pytest.approx(U_P, rel=1e-5)


def test_lj_units_give_the_run_in_granshock_units(imported, tmp_path):
    """The fixture in LJ units with d = 2 sigma, E* = 4 and rho = 1, so that granshock's
    time unit d sqrt(rho/E*) is 1 tau: lengths and speeds double, times stay. Imported
    with --units lj it is the same run."""
    _, from_dump = imported
    radius = {int(r[0]): 0.5 * float(r[2]) for r in
              (line.split() for line in RADII.read_text().split("Atoms # sphere")[1]
               .strip().splitlines())}
    bounds = DUMP.read_text().split("ITEM: BOX BOUNDS ff pp pp\n", 1)[1].splitlines()
    (lo, hi), (_, ly) = (map(float, line.split()) for line in bounds[:2])
    path = tmp_path / "lj.dump"
    with open(path, "w") as f:
        for step, time, ids, types, x, y, vx, vy in parse_dump(DUMP):
            f.write(f"ITEM: TIME\n{time!r}\nITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n"
                    f"{len(ids)}\nITEM: BOX BOUNDS ff pp pp\n{2 * lo!r} {2 * hi!r}\n0.0 "
                    f"{2 * ly!r}\n-0.5 0.5\nITEM: ATOMS id type x y vx vy radius\n")
            for row in zip(ids, types, 2 * x, 2 * y, 2 * vx, 2 * vy, strict=True):
                f.write(" ".join(repr(v.item()) for v in row)
                        + f" {2 * radius[int(row[0])]!r}\n")
    res = invoke("import", path, "-o", tmp_path / "lj.h5", *GROUPS, "--units", "lj",
                 "--modulus", 4, "--density", 1, "--length-unit", 2, "--piston-speed",
                 2 * U_P, "--json", "-q")
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    # doubling is exact in binary: the same numbers up to the last bits, and the width
    # from a nonlinear profile fit to that fit's convergence (~1e-8, measured 5e-9)
    for key in ("v_S", "delta0", "c0", "u_behind"):
        assert got[key] == pytest.approx(from_dump[key], rel=1e-9), key
    assert got["width"] == pytest.approx(from_dump["width"], rel=1e-7)
    assert got["piston_speed"] == pytest.approx(U_P, rel=1e-12)


def test_a_gsd_without_diameters_has_gsds_default_diameter(tmp_path):
    """Two frames of a square lattice at contact (diameter 1, GSD's default, so no
    particles/diameter chunk is written), its first column moved by the piston."""
    n_x, n_y = 12, 6
    x0 = np.repeat(np.arange(n_x) + 0.5, n_y) - 0.5 * n_x
    y = np.tile(np.arange(n_y) + 0.5, n_x) - 0.5 * n_y
    piston = np.arange(n_x * n_y) < n_y
    path = tmp_path / "unit.gsd"
    with gsd.hoomd.open(str(path), "w") as traj:
        for k in range(3):
            snap = gsd.hoomd.Frame()
            snap.configuration.step = 100 * k
            snap.configuration.dimensions = 2
            snap.configuration.box = [n_x + 4.0, float(n_y), 0.0, 0.0, 0.0, 0.0]
            snap.particles.N = n_x * n_y
            snap.particles.types = ["grain", "piston"]
            snap.particles.typeid = piston.astype(np.uint32)
            x = x0 + np.where(piston, 1e-3 * k, 0.0)
            snap.particles.position = np.c_[x, y, 0 * x]
            snap.particles.velocity = np.c_[np.where(piston, 1e-3, 0.0), 0 * x, 0 * x]
            traj.append(snap)
    with gsd.hoomd.open(str(path), "r") as traj:
        assert not traj.file.chunk_exists(frame=0, name="particles/diameter")
    res = invoke("import", path, "-o", tmp_path / "unit.h5", "--piston-type", 1, "--dt",
                 0.01, "--json", "-q")
    assert res.exit_code == 0, res.output
    run = storage.read_run(tmp_path / "unit.h5")
    np.testing.assert_array_equal(run.radius, 0.5)
    # 1e-3 d every 100 steps of 0.01 t, from float32 positions (5e-7 d at |x| ~ 5 d)
    assert run.summary["piston_speed"] == pytest.approx(1e-3, rel=1e-3)
