"""A sweep's dry run: list scheduling of the task graph and the sweep's predicted cost."""

from __future__ import annotations

import pytest

from granshock_cli.config.sweep import SweepConfig
from granshock_cli.errors import InputError
from granshock_cli.experiment.calibration import Calibration
from granshock_cli.sweep import folder
from granshock_cli.sweep.dryrun import makespan, sweep_plan
from granshock_cli.sweep.grid import expand

CAL = Calibration("test cpu", "0", 1, "now", step_ns=30.0, step_ns_parallel=16.0,
                  record_ns=300.0, fire_ns=50.0, startup_s=1.5)
CHAIN = {"scene": {"kind": "chain", "n_particles": 40}, "analysis": {"c0": "theory"}}


def test_independent_tasks_fill_the_workers():
    """Six tasks of 1 s on 3 workers: two rounds, 2 s plus one start-up each; on more
    workers than tasks the longest task is the makespan."""
    tasks = [(f"t{i}", 1.0, ()) for i in range(6)]
    assert makespan(tasks, 3, 0.5) == pytest.approx(2.5)
    assert makespan([("a", 4.0, ()), ("b", 1.0, ())], 8, 0.0) == pytest.approx(4.0)
    assert makespan([], 2, 1.0) == 0.0


def test_a_chain_of_dependencies_runs_serially_whatever_the_workers():
    """c needs b needs a: no worker can start a task before the one it needs ends."""
    chain = [("a", 1.0, ()), ("b", 2.0, ("a",)), ("c", 3.0, ("b",))]
    for workers in (1, 2, 5):
        assert makespan(chain, workers, 0.0) == pytest.approx(6.0)


def test_a_dependency_outside_the_graph_counts_as_done():
    """A packing already on disk has no task: its runs wait for nothing."""
    assert makespan([("run", 2.0, ("pack:on-disk",))], 1, 0.0) == pytest.approx(2.0)


def test_the_sweeps_wall_time_on_one_worker_is_every_task_after_two_start_ups(tmp_path):
    """One worker runs every task in turn: the sweep's start-up, the worker's, then the
    CPU seconds of all the tasks. On two workers the sweep still starts, a worker still
    starts, and the CPU seconds shared out are a lower bound."""
    sweep = SweepConfig(base=CHAIN, axes={"piston.speed": [1e-3, 2e-3, 4e-3]})
    one = sweep_plan(sweep, tmp_path / "out", 1, CAL)
    two = sweep_plan(sweep, tmp_path / "out", 2, CAL)
    assert one["pending"] == 3 and one["packings_to_build"] == 1 and one["c0_runs"] == 0
    assert one["cpu_seconds"] == pytest.approx(sum(p["seconds"] for p in one["points"]))
    assert one["predicted_wall_seconds"] == pytest.approx(2 * 1.5 + one["cpu_seconds"])
    assert two["predicted_wall_seconds"] >= 2 * 1.5 + one["cpu_seconds"] / 2
    assert not (tmp_path / "out").exists()


def test_failed_and_refused_points_are_priced_at_nothing(tmp_path):
    """u_P = 0.5 is refused; a point with a failed record is kept failed (not retried):
    neither has a cost, and with retry_failed the failed one is pending again."""
    sweep = SweepConfig(base=CHAIN, axes={"piston.speed": [1e-3, 0.5]})
    slow = expand(sweep)[0]
    (tmp_path / "runs").mkdir()
    folder.record_failure(tmp_path, slow, "ran away")
    plan = sweep_plan(sweep, tmp_path, 1, CAL)
    assert (plan["pending"], plan["failed"], plan["refused"]) == (0, 1, 1)
    assert plan["cpu_seconds"] == 0 and plan["predicted_wall_seconds"] == 0.0
    assert {p["reason"] for p in plan["points"]} >= {"ran away"}
    again = sweep_plan(sweep, tmp_path, 1, CAL, retry_failed=True)
    assert again["pending"] == 1 and again["cpu_seconds"] > 0
    assert folder.failed_path(tmp_path, slow).exists()  # a dry run removes nothing


def test_a_missing_packing_file_is_an_input_error_naming_the_key(tmp_path):
    sweep = SweepConfig(base={"packing": str(tmp_path / "absent.h5"),
                              "analysis": {"c0": "theory"}, "piston": {"speed": 1e-3}})
    with pytest.raises(InputError) as exc:
        sweep_plan(sweep, tmp_path / "out", 1, CAL)
    assert exc.value.exit_code == 2 and "absent.h5" in str(exc.value)


def test_a_sweep_of_disks_and_spheres_prices_each_with_its_own_calibration(tmp_path):
    """scene.kind as an axis, hexagonal (disks) and fcc (spheres): with a calibration
    per dimension, the spheres' run costs its calibration's (3x the disks' per
    particle here, so 3x the one-calibration price) and the disks' is unchanged;
    both calibrations are described."""
    from dataclasses import replace
    spheres = replace(CAL, step_ns=90.0, record_ns=900.0, dim=3)
    base = {"scene": {"n_particles": 800, "aspect_ratio": 8.0, "polydispersity": 0.0},
            "target": {"delta0": 1e-3}, "analysis": {"c0": "theory"},
            "piston": {"speed": 1e-3}}
    sweep = SweepConfig(base=base, axes={"scene.kind": ["hexagonal", "fcc"]})
    one = {p["values"]["scene.kind"]: p for p in sweep_plan(sweep, tmp_path, 1, CAL)["points"]}
    plan = sweep_plan(sweep, tmp_path, 1, {2: CAL, 3: spheres})
    each = {p["values"]["scene.kind"]: p for p in plan["points"]}
    assert each["fcc"]["seconds"] == pytest.approx(3.0 * one["fcc"]["seconds"], rel=1e-12)
    assert each["hexagonal"]["seconds"] == one["hexagonal"]["seconds"]
    assert plan["prediction"].count("throughput calibrated") == 2
    assert "spheres" in plan["prediction"]
