"""``info.describe_file``: each kind of granshock file described from what it holds, a
damaged one described with the reason, anything else refused."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest

from granshock_cli import info, storage
from granshock_cli.errors import InputError
from granshock_cli.summary import PACK_KEYS, SHOCK_KEYS


def test_packing(jammed_path, jammed):
    d = info.describe_file(jammed_path)
    assert (d["kind"], d["format_version"], d["complete"], d["readable"]) == (
        "packing", storage.FORMAT_VERSION, True, True)
    assert d["config"] == jammed.config and d["config_hash"] == jammed.config_hash
    assert d["config_hash_ok"] and d["n_particles"] == jammed.n
    assert list(d["summary"])[:len(PACK_KEYS)] == [k for k in PACK_KEYS
                                                   if k in jammed.diagnostics]
    assert set(d["provenance"]) >= {"granshock_version", "git_revision", "created_utc"}


def test_run(frames_run):
    run_path, packing = frames_run
    run = storage.read_run(run_path)
    d = info.describe_file(run_path)
    assert d["kind"] == "run" and d["readable"] and d["analysed"]
    assert d["frames"]["count"] == len(run.frames_step) and d["frames"]["trajectory"]
    assert d["frames"]["time"] == run.frames_time.tolist()
    assert d["records"]["count"] == len(run.series["time"])
    assert d["packing_source"] == str(packing)
    assert list(d["summary"])[:3] == list(SHOCK_KEYS[:3])
    assert d["config"] == run.config


def test_checkpoint(tmp_path):
    ckpt = tmp_path / "run.h5.ckpt"
    storage.write_state(ckpt, {"pos": np.zeros((5, 2))}, {"step": 120, "config_hash": "abc"})
    d = info.describe_file(ckpt)
    assert d["kind"] == "checkpoint" and d["state"] == {"step": 120, "config_hash": "abc"}
    assert d["arrays"] == {"pos": [5, 2]} and d["run_file"] == str(tmp_path / "run.h5")


def test_damaged_file_is_described_with_the_reason(jammed_path, tmp_path):
    edited = tmp_path / "edited.h5"
    shutil.copyfile(jammed_path, edited)
    with h5py.File(edited, "a") as f:
        cfg = json.loads(f["parameters"].attrs["config_json"])
        cfg["scene"]["seed"] = 99
        f["parameters"].attrs["config_json"] = json.dumps(cfg)
    d = info.describe_file(edited)
    assert not d["readable"] and "does not match its hash" in d["problem"]
    assert d["config_hash_ok"] is False and d["config"]["scene"]["seed"] == 99
    with h5py.File(edited, "a") as f:
        f.attrs["complete"] = False
    d = info.describe_file(edited)
    assert d["complete"] is False and "incomplete" in d["problem"]


def test_other_files_are_refused(tmp_path):
    empty = tmp_path / "empty.h5"
    empty.write_bytes(b"")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f.attrs["granshock_file"] = "movie"
    with pytest.raises(InputError, match="not an HDF5 file"):
        info.describe_file(empty)
    with pytest.raises(InputError, match="unknown kind 'movie'"):
        info.describe_file(foreign)
