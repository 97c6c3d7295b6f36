"""Ten kill -9 / resume cycles of the smoke sweep end with the table of an
uninterrupted sweep (issue 13, target: 0 lost or duplicated runs). Several
minutes: make validate. The fast version, three kills of a three-run sweep, is
tests/integration/test_interruptions.py.

The sweep is configs/sweep_smoke.yaml (15 runs, 3 packings, 3 c0 runs, N = 1000)
with checkpoints every 0.5 s. Each kill waits for an event of the sweep's
progress (tests/killing.py), not for a time: on any machine the ten kills land
while packings are built (and their c0 measured), right after a checkpoint is
written, and right after run files and so the table rows are written, the
windows that must be atomic; and each of them lands (the sweep is still
running), so the ten are ten.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from tests.killing import Trigger, kill_when

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
EXE = [sys.executable, "-m", "granshock_cli"]
# columns that differ between two folders or two clocks, not between two results
TIMING = ("wall_seconds", "particle_steps_per_second", "packing", "output")
RUNS = 15
# in order: the packing phase, the first shocks, then run files all along the
# sweep; never more than RUNS - 3 finished runs asked for, so work remains
KILLS = (Trigger(packings=1), Trigger(packings=2), Trigger(packings=3),
         Trigger(checkpoint=True, runs=1), Trigger(runs=2),
         Trigger(checkpoint=True, runs=4), Trigger(runs=6),
         Trigger(checkpoint=True, runs=8), Trigger(runs=10), Trigger(runs=RUNS - 3))


def smoke_with_checkpoints(tmp: Path) -> Path:
    data = yaml.safe_load((ROOT / "configs" / "sweep_smoke.yaml").read_text())
    data["base"]["checkpoint"] = {"every": 0.5}
    path = tmp / "sweep_smoke.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    cols = [c for c in table.columns if c not in TIMING]
    return table[cols].sort_values("run_id").reset_index(drop=True)


def test_ten_kill_9_cycles_of_the_smoke_sweep_end_with_the_uninterrupted_table(tmp_path):
    cfg = smoke_with_checkpoints(tmp_path)
    ref, out = tmp_path / "ref", tmp_path / "out"
    # separate caches: the killed sweep must build its own packings and c0 runs
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    subprocess.run([*EXE, "sweep", cfg, "-o", ref, "-q", "--workers", "2"], check=True,
                   env={**env, "GRANSHOCK_CACHE": str(tmp_path / "cache_ref")})
    env["GRANSHOCK_CACHE"] = str(tmp_path / "cache_out")
    cmd = [*EXE, "sweep", cfg, "-o", out, "-q", "--workers", "2"]
    at = [kill_when(cmd, out, trigger, env)[1] for trigger in KILLS]  # each asserts it landed
    assert len(at) == len(KILLS)
    assert at[-1].runs < RUNS  # the last resume still has work to do
    subprocess.run(cmd, check=True, env=env)
    got, want = (pd.read_parquet(d / "table.parquet") for d in (out, ref))
    assert len(want) == RUNS and got["run_id"].is_unique
    pd.testing.assert_frame_equal(comparable(got), comparable(want))
    assert sorted(p.name for p in (out / "runs").glob("*.h5")) == \
        sorted(p.name for p in (ref / "runs").glob("*.h5"))
    assert not list((out / "runs").glob("*.ckpt")) and not list(out.rglob(".*.tmp"))
