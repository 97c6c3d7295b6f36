"""GSD export read back with the gsd package (HOOMD's own reader): the HOOMD schema,
2D, positions and diameters equal to granshock's rounded to float32, and the
frames' steps and times."""

from __future__ import annotations

import gsd.hoomd
import numpy as np

from granshock_cli import storage
from granshock_cli.export import gsd as gsd_export
from granshock_cli.export.frames import open_source, wrapped_y


def f32(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).astype(np.float32)


def test_run_round_trips_to_float32(frames_run, tmp_path):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    src = open_source(run_path)
    out = tmp_path / "run.gsd"
    assert gsd_export.write(src, out) == len(run.frames_step)
    centre = gsd_export.origin(src)
    n = src.n_particles
    with gsd.hoomd.open(str(out), "r") as traj:
        assert len(traj) == len(run.frames_step)
        for i, snap in enumerate(traj):
            assert snap.configuration.dimensions == 2
            assert snap.configuration.step == run.frames_step[i]
            assert snap.log["granshock/time"][0] == run.frames_time[i]
            np.testing.assert_array_equal(snap.log["granshock/origin"], centre)
            want = wrapped_y(run.positions[i], run.box.ly) - centre
            np.testing.assert_array_equal(snap.particles.position[:n, :2], f32(want))
            assert not snap.particles.position[:, 2].any()
            np.testing.assert_array_equal(snap.particles.diameter[:n], f32(2 * run.radius))
            np.testing.assert_array_equal(snap.particles.mass[:n], f32(run.mass))
        assert list(snap.particles.types) == ["grain", "piston", "wall"]
        assert snap.particles.typeid.tolist() == [0] * n + [1, 2]
        box = snap.configuration.box
        np.testing.assert_allclose(box[:3], [run.box.lx + 2 * gsd_export.PAD, run.box.ly, 0])


def test_velocities_of_the_last_frame(frames_run, tmp_path):
    run_path, _ = frames_run
    src = open_source(run_path)
    last = list(storage.iter_frames(run_path))[-1]
    out = tmp_path / "run.gsd"
    gsd_export.write(src, out)
    with gsd.hoomd.open(str(out), "r") as traj:
        snap = traj[-1]
    n = src.n_particles
    np.testing.assert_array_equal(snap.particles.velocity[:n, :2], f32(last[3]))
    u_p = storage.read_run(run_path).summary["piston_speed"]
    assert snap.particles.velocity[n, 0] == np.float32(u_p)  # the piston


def test_everything_fits_in_the_padded_box(frames_run, tmp_path):
    """GSD boxes are periodic: every particle, walls included, lies inside, and no
    grain is within 2 d of another's image across x."""
    run_path, _ = frames_run
    out = tmp_path / "run.gsd"
    gsd_export.write(open_source(run_path), out)
    with gsd.hoomd.open(str(out), "r") as traj:
        for snap in traj:
            half = np.asarray(snap.configuration.box[:2]) / 2
            pos = snap.particles.position[:, :2]
            assert np.all(pos >= -half) and np.all(pos < half)
            grains = pos[snap.particles.typeid == 0, 0]
            gap = 2 * half[0] - (grains.max() - grains.min())
            assert gap > 2.0
