"""``granshock info`` of a sweep folder, on hand-built folders (no run needed)."""

from __future__ import annotations

import json

import pytest

from granshock_cli import info
from granshock_cli.config import sweep as sweep_config
from granshock_cli.errors import InputError
from granshock_cli.sweep import folder, grid

SWEEP = """\
base:
  scene: {kind: chain, n_particles: 20}
  analysis: {c0: theory}
axes:
  piston.speed: [1.0e-3, 2.0e-3, 0.5]
"""


@pytest.fixture
def sweep_dir(tmp_path):
    """A folder of three points: one failed, one interrupted (a checkpoint), one that
    the model refuses (u_P = 0.5 overlaps beyond integration.max_overlap)."""
    d = tmp_path / "my_sweep"
    (d / "runs").mkdir(parents=True)
    (d / "packings").mkdir()
    (d / "sweep.yaml").write_text(SWEEP)
    points = grid.expand(sweep_config.load(d / "sweep.yaml"))
    slow, mid, _ = points
    folder.record_failure(d, slow, "ran away")
    folder.run_path(d, mid).with_name(f"{mid.run_id}.h5.ckpt").write_bytes(b"ckpt")
    return d, points


def test_a_folder_without_sweep_yaml_is_refused_naming_it(tmp_path):
    with pytest.raises(InputError, match=r"no sweep\.yaml") as exc:
        info.describe_sweep(tmp_path)
    assert exc.value.exit_code == 2 and str(tmp_path) in str(exc.value)


def test_status_interruptions_and_errors_of_a_hand_built_folder(sweep_dir):
    d, (slow, mid, fast) = sweep_dir
    got = info.describe_sweep(d)
    assert got["kind"] == "sweep" and got["name"] == "my_sweep"  # unnamed: the folder's
    assert got["grid"] == {"points": 3, "axes": {"piston.speed": [1e-3, 2e-3, 0.5]},
                           "seeds": None}
    assert got["status"] == {"failed": 1, "pending": 1, "refused": 1}
    assert got["interrupted"] == [mid.run_id]
    assert got["errors"][slow.run_id] == "ran away"
    assert "integration.max_overlap" in got["errors"][fast.run_id]
    assert (got["packings"], got["table"], got["collapse"], got["format_version"]) == \
        (0, False, None, [])
    assert got["config"]["axes"] == {"piston.speed": [1e-3, 2e-3, 0.5]}


def test_only_the_collapse_summary_keys_are_shown(sweep_dir):
    d, _ = sweep_dir
    (d / "collapse.json").write_text(json.dumps({"c0_exponent": 0.26, "dyakov_stable": True,
                                                 "per_delta0": {"0.001": {"c0": 0.1}}}))
    assert info.describe_sweep(d)["collapse"] == {"c0_exponent": 0.26, "dyakov_stable": True}


def test_describe_writes_nothing(sweep_dir):
    """A dry classification: the failed record of a point stays, nothing is added."""
    d, _ = sweep_dir
    before = sorted(p.relative_to(d) for p in d.rglob("*"))
    info.describe_sweep(d)
    assert sorted(p.relative_to(d) for p in d.rglob("*")) == before
