"""``granshock info``: each kind (packing, run, checkpoint, sweep folder) as text and
as one JSON object; a damaged file described; every refusal exits 2 naming the
path."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from granshock_cli import storage
from granshock_cli.cli import app

runner = CliRunner()


def info(path, *flags):
    res = runner.invoke(app, ["info", str(path), *flags])
    assert res.exit_code == 0, res.output
    return res.stdout


def as_json(path) -> dict:
    out = info(path, "--json")
    assert out.count("\n") == 1  # one object, one line
    return json.loads(out)


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """Two runs on a small packing the sweep builds, and a point the model refuses."""
    tmp = tmp_path_factory.mktemp("info_sweep")
    cfg = tmp / "tiny.yaml"
    cfg.write_text("""
name: tiny
base:
  scene: {kind: disordered, n_particles: 200, seed: 3}
  analysis: {c0: theory}
  record: {n_records: 30}
axes:
  piston.speed_ratio: [5.0, 20.0, 1.0e6]
""")
    res = runner.invoke(app, ["sweep", str(cfg), "-o", str(tmp / "tiny"), "-q",
                              "--workers", "1"])
    assert res.exit_code == 0, res.output
    return tmp / "tiny"


def test_packing(jammed_path, jammed):
    d = as_json(jammed_path)
    assert d["kind"] == "packing" and d["format_version"] == storage.FORMAT_VERSION
    assert d["config"] == jammed.config and d["summary"]["n_particles"] == jammed.n
    text = info(jammed_path)
    assert text.startswith(f"packing {jammed_path}")
    assert f"config hash {jammed.config_hash} (matches its config)" in text
    assert "granshock_version" in text and "force_residual" in text and "scene:" in text


def test_run(frames_run):
    run_path, _ = frames_run
    run = storage.read_run(run_path)
    d = as_json(run_path)
    assert d["kind"] == "run"
    assert d["frames"]["count"] == len(run.frames_step)
    assert d["frames"]["step"] == run.frames_step.tolist()
    assert d["records"]["series"]["front"] == "d"
    assert d["summary"]["v_S"] == run.summary["v_S"]
    text = info(run_path)
    assert f"frames: {len(run.frames_step)} at t = 0 to" in text
    assert "a frame every 5 records" in text and "front [d]" in text and "u_x [d/t]" in text


def test_run_without_frames_says_so(sweep_dir):
    run = next((sweep_dir / "runs").glob("*.h5"))
    assert "the initial and final states only (record.trajectory: false)" in info(run)


def test_checkpoint(tmp_path):
    ckpt = tmp_path / "run.h5.ckpt"
    storage.write_state(ckpt, {"pos": np.zeros((4, 2))}, {"step": 42, "config_hash": "h"})
    d = as_json(ckpt)
    assert d["kind"] == "checkpoint" and d["state"]["step"] == 42
    assert f"step 42 of {tmp_path / 'run.h5'}" in info(ckpt)


def test_sweep_folder(sweep_dir):
    d = as_json(sweep_dir)
    assert (d["kind"], d["name"], d["grid"]["points"]) == ("sweep", "tiny", 3)
    assert d["status"] == {"finished": 2, "refused": 1}
    assert d["format_version"] == [storage.FORMAT_VERSION] and d["packings"] == 1
    assert "max_overlap" in next(iter(d["errors"].values()))
    assert d["provenance"]["granshock_version"]
    text = info(sweep_dir)
    assert "name tiny: 3 points, axes piston.speed_ratio (3)" in text
    assert "status: 2 finished, 1 refused" in text


def test_damaged_file_is_described(jammed_path, tmp_path):
    path = tmp_path / "edited.h5"
    shutil.copyfile(jammed_path, path)
    with h5py.File(path, "a") as f:
        f["parameters"].attrs["config_hash"] = "0000000000000000"
    text = info(path)
    assert "does NOT match its config" in text and "cannot be read" in text


@pytest.mark.parametrize("make", ["missing", "directory", "text", "empty", "foreign"])
def test_refusals_exit_2_naming_the_path(tmp_path, make):
    path = tmp_path / make
    if make == "directory":
        path.mkdir()
    elif make == "text":
        path.write_text("scene: {kind: chain}\n")
    elif make == "empty":
        path.write_bytes(b"")
    elif make == "foreign":
        with h5py.File(path, "w") as f:
            f["data"] = np.arange(4)
    res = runner.invoke(app, ["info", str(path)])
    assert res.exit_code == 2, res.output
    assert str(path) in res.output
    assert {"missing": "no such file", "directory": "not a sweep folder",
            "text": "not an HDF5 file", "empty": "not an HDF5 file",
            "foreign": "did not write"}[make] in res.output
