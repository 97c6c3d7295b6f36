"""--dry-run: the plan and the predicted cost, and nothing built or written."""

from __future__ import annotations

import json
from dataclasses import asdict

import pytest
from typer.testing import CliRunner

from granshock_cli import __version__, api
from granshock_cli.cli import app
from granshock_cli.experiment import calibration

runner = CliRunner()


def write_calibration(cache_dir, slower):
    """A calibration of this machine whose per-particle costs are ``slower`` x the base
    ones (30 ns a step, 300 ns a record, 50 ns a FIRE iteration; start-up 1.5 s)."""
    cal = calibration.Calibration(calibration.cpu_model(), __version__,
                                  calibration.numba.config.NUMBA_NUM_THREADS, "now",
                                  step_ns=30.0 * slower, step_ns_parallel=16.0 * slower,
                                  record_ns=300.0 * slower, fire_ns=50.0 * slower,
                                  startup_s=1.5)
    calibration.cache_path(cache_dir).write_text(json.dumps(asdict(cal)))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A cache holding a calibration (so no measurement runs) and nothing else."""
    (tmp_path / "cache").mkdir()
    write_calibration(tmp_path / "cache", 1.0)
    monkeypatch.setenv("GRANSHOCK_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def tree(path):
    return sorted(p.relative_to(path) for p in path.rglob("*"))


def test_a_shock_dry_run_plans_and_writes_nothing(cache, tmp_path):
    before = tree(tmp_path)
    cfg = {"scene": {"kind": "disordered", "n_particles": 2000}, "piston": {"speed_ratio": 5}}
    plan = api.shock(cfg, tmp_path / "run.h5", dry_run=True, threads=1)
    assert tree(tmp_path) == before  # no run file, no packing built into the cache
    assert plan["packing_status"] == "to build" and plan["pack_seconds"] > 0
    # the plan's records cadence and the cost model assume the same front speed (the
    # packing's sound speed, not the 1D chain's), so they agree on the run's length
    assert plan["c0_run"] and abs(plan["steps"] - plan["expected_steps"]) <= 1
    assert plan["expected_steps"] > 0
    # the activation front integrates at most every grain at every step
    assert 0 < plan["particle_steps"] <= 2000 * plan["steps"]
    assert "calibrated on" in plan["prediction"]
    # the work is counted, then priced: on a machine twice as slow at everything but
    # start-up the same plan costs twice the seconds, and the start-up is paid once
    write_calibration(cache, 2.0)
    slow = api.shock(cfg, tmp_path / "run.h5", dry_run=True, threads=1)
    assert slow["steps"] == plan["steps"] and slow["particle_steps"] == plan["particle_steps"]
    for key in ("seconds", "c0_seconds", "pack_seconds"):
        assert slow[key] == pytest.approx(2.0 * plan[key], rel=1e-12), key
    assert slow["predicted_seconds"] - 1.5 == pytest.approx(
        2.0 * (plan["predicted_seconds"] - 1.5), rel=1e-12)


def test_a_refused_piston_is_refused_by_the_dry_run_too(cache, tmp_path):
    cfg = tmp_path / "s.yaml"
    cfg.write_text("scene: {kind: chain, n_particles: 50}\npiston: {speed: 0.5}\n")
    res = runner.invoke(app, ["shock", str(cfg), "--dry-run"])
    assert res.exit_code == 2 and "integration.max_overlap" in res.stderr


def test_a_sweep_dry_run_counts_what_is_to_do(cache, tmp_path):
    cfg = tmp_path / "sw.yaml"
    cfg.write_text("base: {scene: {kind: chain, n_particles: 60}, analysis: {c0: theory}}\n"
                   "axes: {piston.speed: [1.0e-3, 2.0e-3, 0.5]}\n")
    out = tmp_path / "out"
    res = runner.invoke(app, ["sweep", str(cfg), "-o", str(out), "--dry-run", "--json"])
    assert res.exit_code == 0, res.output
    plan = json.loads(res.stdout)
    assert not out.exists()
    assert (plan["pending"], plan["refused"], plan["packings_to_build"]) == (2, 1, 1)
    refused = next(p for p in plan["points"] if p["status"] == "refused")
    assert "integration.max_overlap" in refused["reason"]
    assert plan["predicted_wall_seconds"] >= plan["cpu_seconds"] / plan["workers"]
    # run it, and the dry run knows: nothing left to do
    assert runner.invoke(app, ["sweep", str(cfg), "-o", str(out), "-q"]).exit_code == 0
    again = json.loads(runner.invoke(app, ["sweep", str(cfg), "-o", str(out), "--dry-run",
                                           "--json"]).stdout)
    assert (again["pending"], again["finished"], again["cpu_seconds"]) == (0, 2, 0)
