"""Ten kill -9 / resume cycles of the smoke sweep end with the table of an
uninterrupted sweep (issue 13, target: 0 lost or duplicated runs). Several
minutes: make validate. The fast version, three kills of a three-run sweep, is
tests/integration/test_interruptions.py.

The sweep is configs/sweep_smoke.yaml (15 runs, 3 packings, 3 c0 runs, N = 1000)
with checkpoints every 0.5 s, so that kills also land while checkpoints, run
files, packings, c0 results and the table are being written, the windows that
must be atomic.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
EXE = [sys.executable, "-m", "granshock_cli"]
# columns that differ between two folders or two clocks, not between two results
TIMING = ("wall_seconds", "particle_steps_per_second", "packing", "output")
CYCLES = 10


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
    t0 = time.perf_counter()
    subprocess.run([*EXE, "sweep", cfg, "-o", ref, "-q", "--workers", "2"], check=True,
                   env={**env, "GRANSHOCK_CACHE": str(tmp_path / "cache_ref")})
    uninterrupted = time.perf_counter() - t0
    env["GRANSHOCK_CACHE"] = str(tmp_path / "cache_out")
    cmd = [*EXE, "sweep", cfg, "-o", out, "-q", "--workers", "2"]
    rng = random.Random(13)
    # kill moments uniform in [2 s, span]: the ten cycles together last about as
    # long as an uninterrupted sweep, so kills land in every phase (packings, c0
    # runs, shocks, the table) and the last resume still has work to do
    span = max(4.0, 2.0 * uninterrupted / CYCLES - 2.0)
    kills = 0
    for _ in range(CYCLES):
        proc = subprocess.Popen(cmd, env=env, start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(2.0, span))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
    assert kills >= CYCLES - 2, "the sweep finished before most kills: kill sooner"
    subprocess.run(cmd, check=True, env=env)
    got, want = (pd.read_parquet(d / "table.parquet") for d in (out, ref))
    assert len(want) == 15 and got["run_id"].is_unique
    pd.testing.assert_frame_equal(comparable(got), comparable(want))
    assert sorted(p.name for p in (out / "runs").glob("*.h5")) == \
        sorted(p.name for p in (ref / "runs").glob("*.h5"))
    assert not list((out / "runs").glob("*.ckpt")) and not list(out.rglob(".*.tmp"))
