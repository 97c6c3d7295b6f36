"""Running a sweep on an in-process executor: outcomes, failures kept and retried,
progress, the folder's files; a second sweep recomputes nothing."""

from __future__ import annotations

import concurrent.futures as cf

import pandas as pd
import pytest

from granshock_cli.config import sweep as sweep_config
from granshock_cli.config.sweep import SweepConfig
from granshock_cli.sweep import folder
from granshock_cli.sweep.runner import SweepResult, run_sweep


class Inline:
    """The executor interface, each task run at once in this process."""

    name, workers = "inline", 1

    def __init__(self):
        self.submitted = []

    def submit(self, fn, *args):
        self.submitted.append(fn.__name__)
        fut = cf.Future()
        try:
            fut.set_result(fn(*args))
        except Exception as exc:  # the scheduler reads it from the future, as from a pool
            fut.set_exception(exc)
        return fut

    def wait_first(self, futures, timeout=None):
        return set(futures), set()

    @staticmethod
    def worker_died(exc):
        return False

    def restart(self):
        raise AssertionError("no worker can die in this process")


# u_P = 0.5 overlaps beyond integration.max_overlap (refused whatever the step); a step
# of 40 time units blows the chain apart (failed); the other point runs
SWEEP = SweepConfig(base={"scene": {"kind": "chain", "n_particles": 20},
                          "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}},
                    axes={"integration.dt": ["auto", 40.0], "piston.speed": [1e-3, 0.5]})


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "out"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / ".left.h5.abc.tmp").write_text("a killed sweep's")
    logs, events = [], []
    ex = Inline()
    res = run_sweep(SWEEP, out, ex, log=logs.append, progress=events.append)
    return out, res, logs, events, ex


def test_each_point_ends_as_the_model_and_the_run_decide(swept):
    out, res, _, _, ex = swept
    assert res.counts == {"finished": 1, "failed": 1, "refused": 2, "pending": 0}
    assert len(res.points) == 4 and res.out_dir == out and res.wall_seconds > 0
    by_values = {(p.values["integration.dt"], p.values["piston.speed"]): p.run_id
                 for p in res.points}
    assert res.status[by_values[("auto", 1e-3)]] == "finished"
    assert res.status[by_values[(40.0, 1e-3)]] == "failed"
    # the collapse counts the runs, but one run at one delta0 fits no exponent
    assert (res.collapse["n_runs"], res.collapse["n_finished"]) == (4, 1)
    assert res.collapse["c0_exponent"] is None
    # one packing for all four points (the step is not a packing setting), two runs
    assert ex.submitted == ["pack_task", "run_task", "run_task"]


def test_the_folder_holds_the_outcomes(swept):
    out, res, logs, _, _ = swept
    failed = next(p for p in res.points if res.status[p.run_id] == "failed")
    assert folder.read_failure(out, failed) == res.errors[failed.run_id]
    assert [p.name for p in (out / "runs").glob("*.h5")] == [
        f"{p.run_id}.h5" for p in res.points if res.status[p.run_id] == "finished"]
    assert sweep_config.load(out / "sweep.yaml") == SWEEP  # round trip of what was run
    table = pd.read_csv(out / "table.csv")
    assert sorted(table["status"]) == ["failed", "finished", "refused", "refused"]
    assert not list(out.rglob(".*.tmp"))
    assert "removed 1 temporary files left by an interrupted sweep" in logs
    assert sum(line.startswith("refused ") for line in logs) == 2


def test_progress_counts_every_outcome_to_the_total(swept):
    """The refused points count as ended from the start; each run adds one."""
    _, _, _, events, _ = swept
    assert [(e.task, e.done, e.total) for e in events] == [("sweep", 3, 4), ("sweep", 4, 4)]
    finished = [e for e in events if e.values]
    assert len(finished) == 1 and finished[0].values["point"]["integration.dt"] == "auto"
    assert finished[0].values["summary"]["n_particles"] == 20


def test_a_second_sweep_runs_nothing_and_retries_the_failed_on_request(swept):
    out, res, _, _, _ = swept
    again = Inline()
    assert run_sweep(SWEEP, out, again).status == res.status
    assert again.submitted == []
    retry = Inline()
    third = run_sweep(SWEEP, out, retry, retry_failed=True)
    assert retry.submitted == ["run_task"] and third.counts["failed"] == 1


def test_counts_include_every_status_even_when_absent():
    assert SweepResult([], {"a": "finished", "b": "refused"}).counts == {
        "finished": 1, "failed": 0, "refused": 1, "pending": 0}
