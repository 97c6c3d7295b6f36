"""GSD read back: a file written by hand with the gsd package (as HOOMD writes one),
granshock's own export of a run against the run's stored frames, and the inputs
that must be refused."""

from __future__ import annotations

import gsd.hoomd
import h5py
import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.export import export
from granshock_cli.ingest import detect_format, open_frames


def hoomd_file(path, n_frames=3, n=6, dim=2, velocity=True, n_last=None):
    rng = np.random.default_rng(4)
    with gsd.hoomd.open(str(path), "w") as traj:
        for k in range(n_frames):
            m = n if (n_last is None or k < n_frames - 1) else n_last
            snap = gsd.hoomd.Frame()
            snap.configuration.step = 1000 * k
            snap.configuration.dimensions = dim
            snap.configuration.box = [20.0, 5.0, 0.0 if dim == 2 else 5.0, 0, 0, 0]
            snap.particles.N = m
            snap.particles.types = ["A", "B"]
            snap.particles.typeid = np.arange(m) % 2
            pos = rng.uniform(-2.0, 2.0, (m, 3)).astype(np.float32)
            if dim == 2:
                pos[:, 2] = 0.0
            snap.particles.position = pos
            if velocity:
                snap.particles.velocity = np.full((m, 3), 0.01 * k, dtype=np.float32)
            snap.particles.diameter = np.linspace(0.8, 1.2, m).astype(np.float32)
            traj.append(snap)
    return path


def test_a_hand_written_gsd_reads(tmp_path):
    path = hoomd_file(tmp_path / "hoomd.gsd")
    assert detect_format(path) == "gsd"
    frames = list(open_frames(path))
    assert [f.step for f in frames] == [0, 1000, 2000]
    f = frames[2]
    assert f.dimension == 2 and f.n == 6 and f.time is None
    with gsd.hoomd.open(str(path), "r") as traj:
        snap = traj[2]
        assert np.array_equal(f.pos, snap.particles.position[:, :2].astype(np.float64))
    assert np.allclose(f.vel, 0.02, rtol=1e-7)
    assert np.allclose(f.radius, np.linspace(0.4, 0.6, 6), rtol=1e-7)
    assert np.array_equal(f.box_lo, [-10.0, -2.5]) and np.array_equal(f.box_hi, [10.0, 2.5])
    assert np.array_equal(f.types, np.arange(6) % 2)
    f3 = list(open_frames(hoomd_file(tmp_path / "3d.gsd", n_frames=2, dim=3)))[1]
    assert f3.dimension == 3 and f3.pos.shape == (6, 3)


def test_granshock_export_reads_back_as_the_run(frames_run, tmp_path):
    run_path, _ = frames_run
    out = tmp_path / "run.gsd"
    export(run_path, out)
    run = storage.read_run(run_path, frames=True)
    with h5py.File(run_path, "r") as h5:
        velocity = h5["particles/all/velocity/value"][()]
    frames = list(open_frames(out))
    assert len(frames) == len(run.frames_step) > 2
    n = run.positions.shape[1]
    for k, f in enumerate(frames):
        assert f.step == run.frames_step[k]
        assert f.time == pytest.approx(run.frames_time[k], rel=1e-6)  # float32 in the log
        # float32 in the file (the GSD schema), granshock's coordinates restored
        scale = np.abs(run.positions[k]).max()
        assert np.abs(f.pos[:n] - run.positions[k]).max() <= 2e-7 * scale
        vscale = max(np.abs(velocity[k]).max(), 1e-30)
        assert np.abs(f.vel[:n] - velocity[k]).max() <= 1e-6 * vscale
    assert np.allclose(frames[0].radius[:n], run.radius, rtol=1e-7)


def test_refusals_name_the_frame(tmp_path):
    with pytest.raises(InputError, match="no frame has particles/velocity"):
        list(open_frames(hoomd_file(tmp_path / "novel.gsd", velocity=False)))
    with pytest.raises(InputError, match=r"frame 2 \(step 2000\): 4 particles, but the first"):
        list(open_frames(hoomd_file(tmp_path / "count.gsd", n_last=4)))
    bad = tmp_path / "bad.gsd"
    bad.write_bytes(bytes.fromhex("df65df65df65df65") + b"\0" * 100)
    with pytest.raises(InputError, match="not a readable GSD file"):
        list(open_frames(bad))
