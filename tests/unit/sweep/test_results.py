"""A sweep's tables from what is on disk: groups, contact exponents, rows, files."""

from __future__ import annotations

import pandas as pd
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.config.sweep import SweepConfig
from granshock_cli.experiment.source import build_and_write
from granshock_cli.sweep import results
from granshock_cli.sweep.grid import expand

CHAIN = {"scene": {"kind": "chain", "n_particles": 20}, "analysis": {"c0": "theory"}}


def test_a_point_is_grouped_by_its_target_or_as_a_file(jammed_path):
    by_delta = expand(SweepConfig(base={**CHAIN, "target": {"delta0": 2e-3}}))[0]
    by_pressure = expand(SweepConfig(base={**CHAIN, "target": {"pressure": 1e-4,
                                                                "delta0": None}}))[0]
    from_file = expand(SweepConfig(base={"packing": str(jammed_path),
                                         "analysis": {"c0": "theory"}}))[0]
    assert results.group_of(by_delta) == 2e-3
    assert results.group_of(by_pressure) == 1e-4
    assert results.group_of(from_file) == "file"


def test_the_contact_exponent_is_the_configs_or_the_packing_files(tmp_path):
    """alpha 3 in the config; a chain packing file built with alpha 2 says 2 (neither
    is the default 2.5, so neither answer can come from a default)."""
    own = expand(SweepConfig(base={**CHAIN, "contact": {"alpha": 3.0}}))[0]
    assert results.contact_alpha(own, tmp_path) == 3.0
    path = tmp_path / "alpha2.h5"
    build_and_write(cfgmod.validate(cfgmod.PackConfig, {"scene": CHAIN["scene"],
                                                        "contact": {"alpha": 2.0}}, "t"), path)
    filed = expand(SweepConfig(base={"packing": str(path), "analysis": {"c0": "theory"}}))[0]
    assert results.contact_alpha(filed, tmp_path) == 2.0


def test_swept_keys_add_the_seed_only_when_seeds_are_given():
    axes = {"piston.speed": [1e-3, 2e-3]}
    assert results.swept_keys(SweepConfig(base=CHAIN, axes=axes)) == ["piston.speed"]
    seeded = SweepConfig(base={**CHAIN, "scene": {"kind": "disordered", "n_particles": 50}},
                         axes=axes, seeds=[1, 2])
    assert results.swept_keys(seeded) == ["piston.speed", "scene.seed"]


def test_rows_and_tables_of_a_sweep_with_nothing_finished(tmp_path):
    """Two failed points: one row each with its values, status and error, written as
    table.parquet and table.csv; no finished run, so no collapse."""
    sweep = SweepConfig(base=CHAIN, axes={"piston.speed": [1e-3, 2e-3]})
    points = expand(sweep)
    status = {p.run_id: "failed" for p in points}
    errors = {p.run_id: f"error {i}" for i, p in enumerate(points)}
    rows = results.table_rows(points, status, errors, tmp_path, ["piston.speed"])
    assert [r["piston.speed"] for r in rows] == [1e-3, 2e-3]
    assert [r["error"] for r in rows] == ["error 0", "error 1"]
    assert all(r["status"] == "failed" and r["group"] == 1e-3 for r in rows)
    assert "v_S" not in rows[0]  # no summary without a finished run
    assert results.write_results(sweep, points, status, errors, tmp_path) is None
    for table in (pd.read_parquet(tmp_path / "table.parquet"), pd.read_csv(tmp_path /
                                                                           "table.csv")):
        assert list(table["run_id"]) == [p.run_id for p in points]
        assert list(table["status"]) == ["failed", "failed"]
    assert not (tmp_path / "collapse.json").exists()


@pytest.mark.parametrize("status", ["refused", "pending"])
def test_an_unfinished_point_reads_no_file(tmp_path, status):
    """The folder has no run files: a row of a point that did not finish must not look."""
    p = expand(SweepConfig(base=CHAIN))[0]
    row = results.table_rows([p], {p.run_id: status}, {}, tmp_path / "nowhere", [])[0]
    assert row["status"] == status and row["pack_id"] == p.pack_id
