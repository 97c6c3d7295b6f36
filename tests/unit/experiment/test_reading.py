"""Analysing a written run file, and storing that analysis in it: a round trip."""

from __future__ import annotations

import math

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.experiment import shock
from granshock_cli.experiment.reading import analyze_file

RUN = {"scene": {"kind": "chain", "n_particles": 20}, "target": {"delta0": 1e-3},
       "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A run file as shock.run leaves it: the records, no analysis yet."""
    d = tmp_path_factory.mktemp("reading")
    cfg = cfgmod.validate(cfgmod.ShockConfig, RUN, "t")
    res = shock.run(cfg, d / "run.h5", cache_dir=d, threads=1)
    return d / "run.h5", cfg, float(res.summary["c0_theory"])


def test_without_save_the_file_is_not_touched(written):
    path, cfg, c0 = written
    before = path.read_bytes()
    got = analyze_file(path, c0, None, "1D theory", cfg.analysis, save=False)
    assert path.read_bytes() == before and storage.analysis_config(path) is None
    # the chain is the 1D theory's own system: its front is a shock at u_P / c0 > 0
    assert got["v_S"] > c0 and got["c0_source"] == "1D theory"


def test_a_saved_analysis_reads_back_with_the_config_that_made_it(written, tmp_path):
    path, cfg, c0 = written
    copy = tmp_path / "run.h5"
    copy.write_bytes(path.read_bytes())
    options = cfg.analysis.model_copy(update={"c0": 0.5 * c0})
    got = analyze_file(copy, 0.5 * c0, 1e-3, "config", options)
    stored = storage.read_run(copy).analysis
    scalars = {k: v for k, v in got.items() if isinstance(v, (int, float, str, bool))}
    for key, value in scalars.items():
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(stored[key]), key
        else:
            assert stored[key] == value, key
    assert storage.analysis_config(copy) == options.model_dump(mode="json")

