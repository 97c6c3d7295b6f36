"""What an export is made from: the packing's frame or the run's frames, y wrapped,
the piston and the far wall where the run file has them."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.export.frames import TYPES, open_source, with_walls, wrapped_y


def test_packing_is_one_frame_at_rest(jammed_path, jammed):
    src = open_source(jammed_path)
    assert (src.kind, src.n_frames, src.n_particles) == ("packing", 1, jammed.n)
    (frame,) = list(src.frames())
    np.testing.assert_array_equal(frame.pos, wrapped_y(jammed.pos, jammed.box.ly))
    assert not frame.vel.any() and frame.piston_x == jammed.box.x_lo and frame.piston_v == 0


def test_run_frames_are_the_stored_frames(frames_run):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    src = open_source(run_path)
    frames = list(src.frames())
    assert [f.step for f in frames] == run.frames_step.tolist()
    assert [f.time for f in frames] == run.frames_time.tolist()
    assert src.n_frames == len(frames) > 10
    for f, pos in zip(frames, run.positions, strict=True):
        np.testing.assert_array_equal(f.pos, wrapped_y(pos, run.box.ly))
    # the piston where the records have it, moving at u_P after the start
    steps = run.series["step"].tolist()
    for f in frames[1:]:
        assert f.piston_x == run.series["piston_position"][steps.index(f.step)]
        assert f.piston_v == run.summary["piston_speed"]
    assert frames[0].piston_x == run.box.x_lo and frames[-1].piston_x > run.box.x_lo


def test_walls_come_after_the_grains(jammed_path):
    src = open_source(jammed_path)
    parts = with_walls(src, next(src.frames()))
    n = src.n_particles
    assert parts["typeid"].tolist() == [0] * n + [1, 2]
    assert TYPES[1:] == ("piston", "wall")
    np.testing.assert_array_equal(parts["pos"][n:, 0], [src.box.x_lo, src.box.x_hi])
    assert parts["mass"][n:].tolist() == [0.0, 0.0]
    np.testing.assert_array_equal(parts["diameter"][:n], 2 * src.radius)


def test_y_is_wrapped_into_the_period():
    ly = 3.0
    pos = np.array([[1.0, -0.5], [1.0, 3.25], [1.0, -1e-18], [2.0, 1.0]])
    y = wrapped_y(pos, ly)[:, 1]
    np.testing.assert_allclose(y, [2.5, 0.25, 0.0, 1.0])
    assert np.all((y >= 0) & (y < ly))


def test_other_files_are_refused(tmp_path):
    ckpt = tmp_path / "run.h5.ckpt"
    storage.write_state(ckpt, {"a": np.zeros(2)}, {})
    with pytest.raises(InputError, match="checkpoint file; export takes a packing or a run"):
        open_source(ckpt)
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    with pytest.raises(InputError, match="did not write"):
        open_source(foreign)
