"""One piston experiment to file: refused before a packing is built, and a summary
whose numbers agree with each other and with the file."""

from __future__ import annotations

from pathlib import Path

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.experiment import shock

RUN = {"scene": {"kind": "chain", "n_particles": 20}, "target": {"delta0": 1e-3},
       "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    d = tmp_path_factory.mktemp("shock")
    res = shock.run(cfgmod.validate(cfgmod.ShockConfig, RUN, "t"), d / "run.h5", cache_dir=d,
                    threads=1)
    return d / "run.h5", res


def test_the_checkpoint_sits_beside_the_output():
    assert shock.checkpoint_path(Path("a/run.h5")) == Path("a/run.h5.ckpt")


def test_a_refused_piston_is_refused_before_its_packing_is_built(tmp_path):
    """A disordered packing of 5000 grains takes minutes to build: a piston the model
    refuses (u_P = 0.5, overlaps beyond max_overlap) must fail at once, exit 2, naming
    the key, and leave no packing in the cache nor a run file."""
    cfg = cfgmod.validate(cfgmod.ShockConfig, {
        "scene": {"kind": "disordered", "n_particles": 5000}, "piston": {"speed": 0.5}}, "t")
    with pytest.raises(InputError, match=r"integration\.max_overlap") as exc:
        shock.run(cfg, tmp_path / "run.h5", cache_dir=tmp_path / "cache")
    assert exc.value.exit_code == 2
    assert not (tmp_path / "cache").exists() and not (tmp_path / "run.h5").exists()


def test_the_summary_is_consistent_with_itself(ran):
    _, res = ran
    s = res.summary
    assert s["duration"] == pytest.approx(s["n_steps"] * s["dt"], rel=1e-12)
    assert s["integrated_fraction"] == pytest.approx(
        s["particle_steps"] / (s["n_particles"] * s["n_steps"]), rel=1e-12)
    assert 0.0 < s["integrated_fraction"] <= 1.0
    assert s["speed_ratio"] == pytest.approx(s["piston_speed"] / s["u_star"], rel=1e-12)
    assert s["n_particles"] == res.packing.n == 20 and s["scene_kind"] == "chain"
    # the run stops when its front reaches the far wall's margin: inside the box
    assert 0.0 < s["front_final"] <= res.packing.box.x_hi
    assert s["stop_reason"] == "front_reached_far_wall"


def test_the_file_holds_the_summary_and_the_config(ran):
    path, res = ran
    data = storage.read_run(path)
    assert data.summary["n_steps"] == res.summary["n_steps"]
    assert data.summary["config_hash"] == res.summary["config_hash"]
    assert data.config["scene"] == {**data.config["scene"], "kind": "chain", "n_particles": 20}
    assert len(data.series["front"]) == res.summary["n_records"]
