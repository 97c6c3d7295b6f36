"""``granshock export`` end to end, the files read by the real readers (gsd.hoomd,
MDAnalysis), the refusals (exit 2 naming the file) and atomic writes."""

from __future__ import annotations

import errno
import json
import warnings

import gsd.hoomd
import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from granshock_cli import export, storage
from granshock_cli.cli import app
from granshock_cli.export.frames import wrapped_y

mda = pytest.importorskip("MDAnalysis")  # the test extra
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, ["export", *map(str, args)])


def universe(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis guesses elements from the type names
        return mda.Universe(str(path), **kw)


def test_run_to_gsd_read_by_gsd_and_mdanalysis(frames_run, tmp_path):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    out = tmp_path / "run.gsd"
    res = invoke(run_path, "-o", out, "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    n = run.radius.size
    assert summary["frames"] == len(run.frames_step) and summary["n_particles"] == n
    with gsd.hoomd.open(str(out), "r") as traj:
        times = [snap.log["granshock/time"][0] for snap in traj]
        origin = traj[0].log["granshock/origin"]
    np.testing.assert_array_equal(times, run.frames_time)
    u = universe(out)
    assert len(u.trajectory) == len(run.frames_step)
    grains = u.select_atoms("type grain")
    assert len(grains) == n and set(u.atoms.types[n:]) == {"piston", "wall"}
    np.testing.assert_array_equal(grains.radii, (2 * run.radius).astype(np.float32) / 2)
    for ts, pos in zip(u.trajectory, run.positions, strict=True):
        want = (wrapped_y(pos, run.box.ly) - origin).astype(np.float32)
        np.testing.assert_array_equal(grains.positions[:, :2], want)
        assert ts.dimensions[0] == pytest.approx(run.box.lx + 2 * export.gsd.PAD)


def test_run_to_xyz_read_by_mdanalysis(frames_run, tmp_path):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    out = tmp_path / "run.xyz"
    assert invoke(run_path, "-o", out).exit_code == 0
    u = universe(out)
    assert len(u.trajectory) == len(run.frames_step)
    n = run.radius.size
    for _, pos in zip(u.trajectory, run.positions, strict=True):
        want = wrapped_y(pos, run.box.ly).astype(np.float32)  # MDAnalysis keeps float32
        np.testing.assert_array_equal(u.atoms.positions[:n, :2], want)


def test_packing_to_each_format(jammed_path, jammed, tmp_path):
    for suffix, fmt in ((".gsd", "gsd"), (".extxyz", "xyz"), (".data", "lammps-data")):
        out = tmp_path / f"packing{suffix}"
        res = invoke(jammed_path, "-o", out, "--json")
        assert res.exit_code == 0, res.output
        s = json.loads(res.stdout)
        assert (s["format"], s["kind"], s["frames"], s["bytes"]) == (
            fmt, "packing", 1, out.stat().st_size)
    u = universe(tmp_path / "packing.data", format="DATA", atom_style="id type diameter "
                 "density x y z")
    np.testing.assert_array_equal(u.atoms.positions[:, :2], jammed.pos.astype(np.float32))
    # --format beats the suffix
    out = tmp_path / "packing.txt"
    assert invoke(jammed_path, "-o", out, "--format", "xyz").exit_code == 0
    assert out.read_text().startswith(f"{jammed.n + 2}\nLattice=")


def refused(args, *names):
    res = invoke(*args)
    assert res.exit_code == 2, res.output
    for name in names:
        assert str(name) in res.output
    return res.output


def test_refusals_name_the_file(frames_run, jammed_path, tmp_path):
    run_path, _ = frames_run
    text = tmp_path / "notes.txt"
    text.write_text("not a packing\n")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    ckpt = tmp_path / "run.h5.ckpt"
    storage.write_state(ckpt, {"pos": np.zeros((2, 2))}, {})
    out = tmp_path / "out.gsd"
    assert "lammps-data holds one packing" in refused([run_path, "-o", tmp_path / "r.data"],
                                                      run_path)
    assert "no format for the suffix '.vtk'" in refused(
        [jammed_path, "-o", tmp_path / "p.vtk"], tmp_path / "p.vtk")
    refused([text, "-o", out], text)
    assert "did not write" in refused([foreign, "-o", out], foreign)
    assert "checkpoint" in refused([ckpt, "-o", out], ckpt)
    refused([tmp_path / "missing.h5", "-o", out], tmp_path / "missing.h5")
    refused([tmp_path, "-o", out], tmp_path)
    refused([jammed_path, "-o", tmp_path / "no/dir/p.gsd"], tmp_path / "no/dir")
    refused([jammed_path, "-o", out, "--format", "pdb"], "pdb")
    assert not out.exists()
    assert list(tmp_path.glob(".*.tmp")) == []


def test_a_failed_write_leaves_nothing_half_written(jammed_path, tmp_path, monkeypatch):
    """A writer that dies part-way (a full disk): exit 1, the old output intact, no
    temporary file left."""
    out = tmp_path / "packing.gsd"
    out.write_text("the previous export\n")

    def dies(src, path):
        path.write_bytes(b"GSD half a file")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setitem(export.WRITERS, "gsd", dies)
    res = invoke(jammed_path, "-o", out, "--force")
    assert res.exit_code == 1, res.output
    assert "No space left on device" in res.output
    assert out.read_text() == "the previous export\n"
    assert [p.name for p in tmp_path.iterdir()] == ["packing.gsd"]


def test_an_interrupted_write_leaves_nothing(jammed_path, tmp_path, monkeypatch):
    def interrupted(src, path):
        path.write_bytes(b"partial")
        raise KeyboardInterrupt

    monkeypatch.setitem(export.WRITERS, "xyz", interrupted)
    res = invoke(jammed_path, "-o", tmp_path / "p.xyz")
    assert res.exit_code == 130
    assert list(tmp_path.iterdir()) == []
