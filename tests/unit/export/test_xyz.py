"""Extended XYZ export, parsed back as its own comment line declares: the cell and
periodicity, float64 values exactly, the frames' times and steps."""

from __future__ import annotations

import re
import shlex

import numpy as np

from granshock_cli import storage
from granshock_cli.export import xyz
from granshock_cli.export.frames import open_source, wrapped_y


def read_frames(path):
    """(comment fields, columns by name) of every frame, per the Properties key."""
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n = int(lines[i])
        fields = dict(item.split("=", 1) for item in shlex.split(lines[i + 1]))
        spec = fields["Properties"].split(":")
        rows = [line.split() for line in lines[i + 2:i + 2 + n]]
        cols, k = {}, 0
        for name, kind, width in zip(spec[::3], spec[1::3], spec[2::3], strict=True):
            conv = {"S": str, "R": float, "I": int}[kind]
            cols[name] = [[conv(r[k + j]) for j in range(int(width))] for r in rows]
            k += int(width)
        frames.append((fields, cols))
        i += 2 + n
    return frames


def test_run_round_trips_exactly(frames_run, tmp_path):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    src = open_source(run_path)
    out = tmp_path / "run.xyz"
    assert xyz.write(src, out) == len(run.frames_step)
    frames = read_frames(out)
    assert len(frames) == len(run.frames_step)
    n = src.n_particles
    for i, (fields, cols) in enumerate(frames):
        assert float(fields["Time"]) == run.frames_time[i]
        assert int(fields["Step"]) == run.frames_step[i]
        assert fields["pbc"] == "F T F"
        lattice = np.array(fields["Lattice"].split(), float).reshape(3, 3)
        np.testing.assert_array_equal(np.diag(lattice), [run.box.lx, run.box.ly, 1.0])
        assert float(fields["Origin"].split()[0]) == run.box.x_lo
        pos = np.array(cols["pos"])
        np.testing.assert_array_equal(pos[:n, :2], wrapped_y(run.positions[i], run.box.ly))
        np.testing.assert_array_equal(np.array(cols["radius"])[:n, 0], run.radius)
        assert [c[0] for c in cols["species"]] == ["grain"] * n + ["piston", "wall"]
        assert [c[0] for c in cols["id"]] == list(range(n + 2))


def test_comment_line_is_what_ovito_reads():
    src_box = type("S", (), {})()
    src_box.box = type("B", (), {"x_lo": 0.0, "x_hi": 10.0, "ly": 4.0})()
    line = xyz.comment(src_box, 7, 0.5)
    assert re.search(r'Lattice="10\.0 0\.0 0\.0 0\.0 4\.0 0\.0 0\.0 0\.0 1\.0"', line)
    assert "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:id:I:1" in line
