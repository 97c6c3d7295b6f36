"""One piston experiment on file: simulate refuses before a packing is built and writes
a summary whose numbers agree with each other and with the file; analyze_file reads
and stores the analysis (a round trip)."""

from __future__ import annotations

import math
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
    res = shock.simulate(cfgmod.validate(cfgmod.ShockConfig, RUN, "t"), d / "run.h5",
                         cache_dir=d, threads=1)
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
        shock.simulate(cfg, tmp_path / "run.h5", cache_dir=tmp_path / "cache")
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


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A run file as simulate leaves it: the records, no analysis yet."""
    d = tmp_path_factory.mktemp("reading")
    cfg = cfgmod.validate(cfgmod.ShockConfig, RUN, "t")
    res = shock.simulate(cfg, d / "run.h5", cache_dir=d, threads=1)
    return d / "run.h5", cfg, float(res.summary["c0_theory"])


def test_without_save_the_file_is_not_touched(written):
    path, cfg, c0 = written
    before = path.read_bytes()
    got = shock.analyze_file(path, c0, None, "1D theory", cfg.analysis, save=False)
    assert path.read_bytes() == before and storage.analysis_config(path) is None
    # the chain is the 1D theory's own system: its front is a shock at u_P / c0 > 0
    assert got["v_S"] > c0 and got["c0_source"] == "1D theory"


def test_a_saved_analysis_reads_back_with_the_config_that_made_it(written, tmp_path):
    path, cfg, c0 = written
    copy = tmp_path / "run.h5"
    copy.write_bytes(path.read_bytes())
    options = cfg.analysis.model_copy(update={"c0": 0.5 * c0})
    got = shock.analyze_file(copy, 0.5 * c0, 1e-3, "config", options)
    stored = storage.read_run(copy).analysis
    scalars = {k: v for k, v in got.items() if isinstance(v, (int, float, str, bool))}
    for key, value in scalars.items():
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(stored[key]), key
        else:
            assert stored[key] == value, key
    assert storage.analysis_config(copy) == options.model_dump(mode="json")

