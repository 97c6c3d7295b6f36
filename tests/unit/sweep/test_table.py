"""The sweep tables: one row per run, seed averages with standard errors."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from granshock_cli.sweep.table import aggregate, rows_to_frame, write


def frame():
    rows = []
    rng = np.random.default_rng(1)
    for d0 in (1e-3, 1e-4):
        for seed in (1, 2, 3):
            rows.append({"target.delta0": d0, "scene.seed": seed, "status": "finished",
                         "group": d0, "run_id": f"{d0}-{seed}", "v_S": rng.normal(1.0, 0.1),
                         "steady": seed != 2})
    rows.append({"target.delta0": 1e-3, "scene.seed": 4, "status": "failed", "group": 1e-3,
                 "run_id": "x", "v_S": 99.0, "steady": False})
    return rows_to_frame(rows)


def test_seed_means_and_standard_errors():
    t = frame()
    mean = aggregate(t, ["target.delta0", "scene.seed"])
    assert len(mean) == 2
    for d0 in (1e-3, 1e-4):
        vals = t[(t["target.delta0"] == d0) & (t["status"] == "finished")]["v_S"].to_numpy()
        row = mean[mean["target.delta0"] == d0].iloc[0]
        assert row["n_seeds"] == 3  # the failed run is not averaged in
        assert row["v_S"] == pytest.approx(sum(vals) / 3, rel=1e-14)
        sem = math.sqrt(sum((v - vals.mean()) ** 2 for v in vals) / 2) / math.sqrt(3)
        assert row["v_S_sem"] == pytest.approx(sem, rel=1e-12)
        assert not row["steady"]  # steady only if every seed is


def test_mixed_type_columns_survive_parquet(tmp_path):
    t = rows_to_frame([{"integration.dt": "auto", "status": "finished"},
                       {"integration.dt": 40.0, "status": "failed"}])
    write(t, tmp_path / "table")
    back = pd.read_parquet(tmp_path / "table.parquet")
    assert back["integration.dt"].tolist() == ["auto", "40.0"]
    assert len(pd.read_csv(tmp_path / "table.csv")) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv", "table.parquet"]


def test_nothing_finished_gives_an_empty_mean():
    t = rows_to_frame([{"a": 1.0, "status": "failed", "group": 1.0, "v_S": 1.0}])
    assert aggregate(t, ["a"]).empty
