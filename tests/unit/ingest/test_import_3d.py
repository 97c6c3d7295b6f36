"""3D runs of another engine read into granshock's terms: a LAMMPS text dump written
here from the fcc crystal (its first layer the piston, moved at u_P; its last the far
wall), granshock's own 3D GSD export read back, the 3D layout and records against
closed forms and naive sums, and the mixtures that are refused."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from granshock_cli.analysis.profiles import auto_strips
from granshock_cli.errors import InputError
from granshock_cli.export import export
from granshock_cli.ingest import open_frames, to_run
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.record import FrameRecorder, Layout
from granshock_cli.md.material import grain_mass
from tests.unit.export.fcc_files import DELTA0, LAW, fcc_packing, write_fcc_packing, write_fcc_run

U_P = 0.01  # [d/t] the dump's piston speed
DT = 0.5  # [t] between the dump's frames


def fcc_frames(n_frames: int = 4, nx: int = 6, n: int = 2):
    """(packing, [(pos, vel)] per frame): the fcc crystal at rest but for its first
    layer (the piston, type 2), moved rigidly at U_P; its last layer is type 3."""
    packing = fcc_packing(nx, n)
    x = packing.pos[:, 0]
    piston = x == x.min()
    out = []
    for k in range(n_frames):
        pos, vel = packing.pos.copy(), np.zeros_like(packing.pos)
        pos[piston, 0] += U_P * DT * k
        vel[piston, 0] = U_P if k else 0.0
        out.append((pos, vel))
    return packing, out


def dump_text(packing, frames, flags: str = "ff pp pp", order=None) -> str:
    """The frames as ``dump custom`` writes them (id type x y z vx vy vz radius, full
    precision), atoms in ``order`` (default: by id)."""
    x = packing.pos[:, 0]
    types = np.where(x == x.min(), 2, np.where(x == x.max(), 3, 1))
    box = packing.box
    order = np.arange(packing.n) if order is None else order
    parts = []
    for k, (pos, vel) in enumerate(frames):
        parts += ["ITEM: TIME", repr(DT * k), "ITEM: TIMESTEP", str(100 * k),
                  "ITEM: NUMBER OF ATOMS", str(packing.n), f"ITEM: BOX BOUNDS {flags}",
                  f"{box.x_lo - 1.0!r} {box.x_hi + 1.0!r}", f"0.0 {box.ly!r}",
                  f"0.0 {box.lz!r}", "ITEM: ATOMS id type x y z vx vy vz radius"]
        parts += [f"{i + 1} {types[i]} " + " ".join(repr(float(v)) for v in (
            *pos[i], *vel[i], packing.radius[i])) for i in order]
    return "\n".join(parts) + "\n"


def test_a_3d_dump_reads_as_spheres_in_id_order(tmp_path):
    packing, frames = fcc_frames()
    path = tmp_path / "fcc.dump"
    order = np.random.default_rng(2).permutation(packing.n)
    path.write_text(dump_text(packing, frames, order=order))
    got = list(open_frames(path))
    assert len(got) == len(frames)
    for f, (pos, vel) in zip(got, frames, strict=True):
        assert f.dimension == 3 and f.periodic.tolist() == [False, True, True]
        np.testing.assert_array_equal(f.ids, np.arange(1, packing.n + 1))
        np.testing.assert_array_equal(f.pos, pos)  # repr: every double back exactly
        np.testing.assert_array_equal(f.vel, vel)
        np.testing.assert_array_equal(f.radius, packing.radius)
    np.testing.assert_array_equal(got[0].box_hi - got[0].box_lo,
                                  [packing.box.lx + 2.0, packing.box.ly, packing.box.lz])


def test_a_3d_dump_whose_z_is_not_periodic_is_refused(tmp_path):
    packing, frames = fcc_frames(n_frames=2)
    path = tmp_path / "walled_z.dump"
    path.write_text(dump_text(packing, frames, flags="ff pp ff"))
    with pytest.raises(InputError, match=r"walled_z.dump: a 3D run .* z is not periodic"):
        to_run.frames_of(path, to_run.Options(), "lammps-dump")
    ok = tmp_path / "ok.dump"
    ok.write_text(dump_text(packing, frames))
    first, _ = to_run.frames_of(ok, to_run.Options(), "lammps-dump")
    assert first.dimension == 3


def test_the_mass_model_follows_the_dimension_and_disks_are_refused_in_3d():
    assert to_run.resolved_mass(to_run.Options(), 3).mass == "sphere"
    assert to_run.resolved_mass(to_run.Options(), 2).mass == "disk"
    assert to_run.resolved_mass(to_run.Options(mass="sphere"), 2).mass == "sphere"
    with pytest.raises(InputError, match="--mass disk: a 3D run's grains are spheres"):
        to_run.resolved_mass(to_run.Options(mass="disk"), 3)
    with pytest.raises(InputError, match="--mass cube: one of disk, sphere"):
        to_run.resolved_mass(to_run.Options(mass="cube"), 2)


def test_granshock_3d_gsd_export_reads_back_in_granshock_coordinates(tmp_path):
    """The export stores positions less the box centre (x, y, z); read back, z must
    have its centre added again (lz / 2 off otherwise), to float32's rounding."""
    packing = write_fcc_packing(tmp_path / "fcc.h5")
    write_fcc_run(tmp_path / "run.h5", packing)
    export(tmp_path / "run.h5", tmp_path / "run.gsd")
    from granshock_cli.export.frames import open_source

    src = open_source(tmp_path / "run.h5")
    for f, want in zip(open_frames(tmp_path / "run.gsd"), src.frames(), strict=True):
        assert f.dimension == 3
        # float32 of coordinates below 2 d plus the centre: within 2^-22 of the double
        np.testing.assert_allclose(f.pos[:packing.n], want.pos, rtol=0, atol=2e-6)
        np.testing.assert_allclose(f.radius[:packing.n], packing.radius, rtol=1e-7)


def layout_of_fcc(nx=6, n=2, strips=None):
    packing, frames = fcc_frames(nx=nx, n=n)
    x = packing.pos[:, 0]
    box = packing.box
    first = Frame(0, 0, 0.0, np.arange(1, packing.n + 1), np.ones(packing.n, int),
                  frames[0][0], frames[0][1], packing.radius, np.array([-1.0, 0.0, 0.0]),
                  np.array([box.x_hi + 1.0, box.ly, box.lz]), np.array([False, True, True]))
    mass = grain_mass(packing.radius, "sphere")
    lay = Layout.build(first, x == x.min(), x == x.max(), mass, LAW, 1.0, strips)
    return packing, frames, first, lay


def test_the_3d_layout_has_the_z_period_and_a_grid_of_columns():
    packing, _, first, lay = layout_of_fcc()
    box = packing.box
    assert lay.box.lz == box.lz and lay.box.dim == 3
    assert lay.box.x_lo == pytest.approx(packing.pos[:, 0].min() + 0.5, abs=1e-15)
    assert auto_strips(10.0, 10.0) == 2 and auto_strips(10.0) == 2
    assert auto_strips(10.0, 40.0) == 4  # sqrt(ly lz) / 5
    shift = np.array([0.0, 0.0, -3.0 * box.lz])  # three periods below the box
    got, want = lay.positions(replace(first, pos=first.pos + shift)), lay.positions(first)
    dz = np.abs(got[:, 2] - want[:, 2])
    assert np.max(np.minimum(dz, box.lz - dz)) < 1e-12  # the same z, up to one period
    assert np.all((got[:, 2] >= 0.0) & (got[:, 2] < box.lz))
    np.testing.assert_array_equal(got[:, :2], want[:, :2])
    assert set(lay.fields) >= {"u_z", "u_x", "density"}


def test_3d_records_match_closed_forms_and_naive_sums():
    """On the fcc crystal at overlap delta0 every contact stores eps / alpha delta0^alpha
    (4 in-layer neighbours and 4 in each adjacent layer, piston and wall layers
    included); the kinetic energy is the shocked grains' 1/2 m v^2 (the piston's and
    the wall's rows excluded); u_x per bin is the naive mass average of the centres
    in it."""
    packing, _, first, lay = layout_of_fcc()
    rec = FrameRecorder(lay, U_P)
    values = rec.record(first, 0, 0.0, lay.box.x_lo)
    n_layer = packing.n // 6
    pairs = packing.n * 4 // 2 + 5 * n_layer * 4
    eps = float(LAW.pair_eps(0.5, 0.5))
    want = pairs * eps / LAW.alpha * DELTA0**LAW.alpha
    assert values["elastic_energy"] == pytest.approx(want, rel=1e-9)  # the lattice's rounding
    assert values["kinetic_energy"] == 0.0
    rng = np.random.default_rng(5)
    vel = rng.normal(scale=1e-3, size=first.vel.shape)
    moving = replace(first, vel=vel)
    values = rec.record(moving, 100, 0.5, lay.box.x_lo + U_P * 0.5)
    g = lay.grains
    m = lay.mass[g]
    assert values["kinetic_energy"] == pytest.approx(0.5 * np.sum(m[:, None] * vel[g]**2),
                                                     rel=1e-13)
    x = first.pos[g, 0]
    u = rec.profiles["u_x"][-1]
    for b in range(len(lay.edges) - 1):
        inside = (x >= lay.edges[b]) & (x < lay.edges[b + 1])
        naive = (np.sum(m[inside] * vel[g][inside, 0]) / np.sum(m[inside]) if inside.any()
                 else 0.0)
        assert u[b] == pytest.approx(naive, rel=1e-12, abs=1e-18)
    assert rec.strips[-1].shape == (lay.n_strips, lay.n_strips)
    arrays = rec.arrays()
    assert arrays["frames/position"].shape == (2, len(g), 3)
    assert math.isclose(rec.capacity * 48 * len(g), 128 * 2**20, rel_tol=1e-3)


def diagnose_takes_spheres() -> bool:
    """Whether scenes.packing.diagnose measures a 3D System: the first frame's packing
    needs it (issue 25 item 1, the 3D scenes), and the import waits for it."""
    from granshock_cli.scenes.packing import diagnose

    try:
        diagnose(fcc_packing(2, 2).system())
    except ValueError:
        return False
    return True


def test_a_3d_dump_imports_into_a_3d_run_file(tmp_path):
    """End to end (before the analysis): the run file has the 3D box, (frames, N, 3)
    positions, sphere masses, the crystal's delta0 and the piston's speed."""
    if not diagnose_takes_spheres():
        pytest.skip("scenes.packing.diagnose does not measure spheres yet (issue 25 item 1)")
    from granshock_cli import storage

    packing, frames = fcc_frames(n_frames=5, nx=8)
    dump = tmp_path / "fcc.dump"
    dump.write_text(dump_text(packing, frames))
    out = tmp_path / "run.h5"
    summary = to_run.convert(dump, out, to_run.Options(piston_type=2, wall_type=3,
                                                       moduli="no"))
    assert summary["piston_speed"] == pytest.approx(U_P, rel=1e-12)
    assert summary["delta0"] == pytest.approx(DELTA0, rel=1e-9)
    run = storage.read_run(out, frames=True)
    n_grains = packing.n - 2 * packing.n // 8  # less the piston's and the wall's layers
    assert run.box.lz == packing.box.lz and run.box.ly == packing.box.ly
    assert run.positions.shape == (5, n_grains, 3)
    np.testing.assert_array_equal(run.mass, 4.0 / 3.0 * np.pi * run.radius**3)
    assert "u_z" in run.profiles and run.strips.shape[1:] == (1, 1)


PISTON_DECK = """units lj
dimension 3
atom_style sphere
boundary f p p
read_data {data}
region near block INF {x_cut} INF INF INF INF units box
group piston region near
fix push piston move linear {u_p} 0.0 0.0
timestep 0.01
dump d all custom 50 {dump} id type x y z vx vy vz radius
dump_modify d sort id time yes format float %.17g
run 150
"""


@pytest.mark.slow
def test_a_3d_dump_lammps_writes_reads_back(tmp_path):
    """LAMMPS itself (``.venv-ref``, make bench) reads the data file of a 3D packing
    file, moves its first layer at U_P and dumps: granshock reads 4 frames of spheres
    in a box periodic in y and z, the first at the data file's positions, the piston
    measured at U_P."""
    import subprocess

    from tests.validation import test_export_readers as readers

    if not readers.LMP.exists():
        pytest.skip("LAMMPS is installed into .venv-ref by make bench")
    packing = write_fcc_packing(tmp_path / "fcc.h5", nx=6, n=2)
    export(tmp_path / "fcc.h5", tmp_path / "fcc.data")
    x_cut = float(packing.pos[:, 0].min()) + 0.1
    deck = tmp_path / "in.piston"
    deck.write_text(PISTON_DECK.format(data=tmp_path / "fcc.data", dump=tmp_path / "fcc.dump",
                                       x_cut=x_cut, u_p=U_P))
    subprocess.run([str(readers.LMP), "-in", str(deck), "-log", "none", "-screen", "none"],
                   check=True, cwd=tmp_path, timeout=120)
    first, rest = to_run.frames_of(tmp_path / "fcc.dump", to_run.Options(), "lammps-dump")
    frames = [first, *rest]
    assert len(frames) == 4 and first.dimension == 3
    assert first.periodic.tolist() == [False, True, True]
    wrapped = packing.pos.copy()
    wrapped[:, 1:] = np.mod(wrapped[:, 1:], [packing.box.ly, packing.box.lz])
    np.testing.assert_array_equal(first.pos, wrapped)
    np.testing.assert_array_equal(first.box_hi[1:] - first.box_lo[1:],
                                  [packing.box.ly, packing.box.lz])
    piston = first.pos[:, 0] < x_cut
    assert piston.sum() == packing.n // 6
    track = to_run.PistonTrack(float(first.pos[piston, 0].mean()), first.time)
    for f in frames[1:]:
        track.update(f.index, f.step, f.time, float(f.pos[piston, 0].mean()))
    assert track.speed == pytest.approx(U_P, rel=1e-9)
    still = frames[-1].pos[~piston]
    np.testing.assert_array_equal(still, first.pos[~piston])  # nothing else integrates
