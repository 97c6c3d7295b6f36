"""A sweep folder's layout and its small atomic writes, on hand-built folders."""

from __future__ import annotations

import json
import math

import pytest

from granshock_cli.config.sweep import SweepConfig
from granshock_cli.sweep import folder
from granshock_cli.sweep.grid import expand

CHAIN = {"scene": {"kind": "chain", "n_particles": 20}, "analysis": {"c0": "theory"}}


def point(base=None):
    return expand(SweepConfig(base=base or CHAIN))[0]


def test_remove_temporaries_takes_only_the_atomic_writers_temporaries(tmp_path):
    """``.NAME.XXXX.tmp`` in runs/, packings/ and the folder itself go; a finished file,
    a non-hidden .tmp and a temporary two levels down stay."""
    for sub in ("runs", "packings", "runs/deeper"):
        (tmp_path / sub).mkdir(parents=True, exist_ok=True)
    doomed = [tmp_path / "runs" / ".a.h5.x1.tmp", tmp_path / "packings" / ".b.h5.x2.tmp",
              tmp_path / ".table.csv.x3.tmp"]
    kept = [tmp_path / "runs" / "a.h5", tmp_path / "runs" / "visible.tmp",
            tmp_path / "runs" / "deeper" / ".c.h5.x4.tmp", tmp_path / "sweep.yaml"]
    for p in doomed + kept:
        p.write_text("x")
    assert folder.remove_temporaries(tmp_path) == 3
    assert [p.exists() for p in doomed] == [False] * 3
    assert all(p.exists() for p in kept)
    assert folder.remove_temporaries(tmp_path) == 0


def test_paths_of_a_point(tmp_path):
    """Runs and failures under runs/ by the run id; the packing by the pack id, or the
    point's own ``packing:`` file wherever it is."""
    p = point()
    assert folder.run_path(tmp_path, p) == tmp_path / "runs" / f"{p.run_id}.h5"
    assert folder.failed_path(tmp_path, p) == tmp_path / "runs" / f"{p.run_id}.failed.json"
    assert folder.packing_path(tmp_path, p) == tmp_path / "packings" / f"{p.pack_id}.h5"
    own = tmp_path / "elsewhere" / "mine.h5"
    q = point({"packing": str(own), "analysis": {"c0": "theory"}})
    assert folder.packing_path(tmp_path, q) == own


def test_is_finished_only_for_a_readable_run_file(tmp_path, jammed_path):
    assert not folder.is_finished(tmp_path / "missing.h5")
    (tmp_path / "junk.h5").write_bytes(b"not hdf5")
    assert not folder.is_finished(tmp_path / "junk.h5")
    assert not folder.is_finished(jammed_path)  # a packing is not a run


def test_a_failure_round_trips_with_plain_values(tmp_path):
    p = expand(SweepConfig(base=CHAIN, axes={"piston.speed": [1e-3]}))[0]
    (tmp_path / "runs").mkdir()
    folder.record_failure(tmp_path, p, "diverged at step 12", "Traceback ...")
    assert folder.read_failure(tmp_path, p) == "diverged at step 12"
    data = json.loads(folder.failed_path(tmp_path, p).read_text())
    assert data == {"run_id": p.run_id, "values": {"piston.speed": 1e-3},
                    "error": "diverged at step 12", "traceback": "Traceback ..."}


def test_write_json_refuses_nan_and_leaves_nothing(tmp_path):
    """A table of NaN would not be JSON a reader accepts: refused, and no file or
    temporary left; an object JSON cannot hold is written as null."""
    with pytest.raises(ValueError):
        folder.write_json(tmp_path / "c.json", {"x": math.nan})
    assert list(tmp_path.iterdir()) == []
    folder.write_json(tmp_path / "c.json", {"b": object(), "a": [1, 2]})
    assert json.loads((tmp_path / "c.json").read_text()) == {"a": [1, 2], "b": None}
