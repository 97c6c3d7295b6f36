"""``granshock sweep`` end to end: the smoke sweep, idempotence, killed workers and
sweeps, failed-run isolation (a real Dask cluster: test_dask_cluster.py)."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from granshock_cli.cli import app
from granshock_cli.summary import SHOCK_KEYS

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
EXE = [sys.executable, "-m", "granshock_cli"]


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "smoke"
    res = runner.invoke(app, ["sweep", str(ROOT / "configs/sweep_smoke.yaml"), "-o", str(out),
                              "--workers", "2", "-q", "--json"])
    assert res.exit_code == 0, res.output
    return out, json.loads(res.stdout)


def test_smoke_sweep_recovers_the_paper_exponents(smoke):
    """3 delta0 x 5 u_P at N = 1000 (measured: 0.254; u_P* 1.41 +- 0.13 (stat) +-
    0.19 (syst) by template_shape, the validated primary; strong 0.220). Tolerances:
    the c0 fit spans 1.3 decades of delta0 with 1-5 % errors per point (+-0.05);
    u_P* from the template's shape fitted per delta0 on 5 points of one seed is
    noisy, so it is judged on its own errors (within 2 of them, which must stay
    below 0.2 each: an estimate whose errors grew would pass anything); the strong
    branch has 2 points per delta0 at u_P / u_P* = 20 and 80, where the theory
    curve's own local slope is 0.18-0.19, not yet 1/5 (+-0.05)."""
    out, s = smoke
    assert s["finished"] == 15 and s["failed"] == 0
    assert s["c0_exponent"] == pytest.approx(0.25, abs=0.05)
    stat, syst = s["ustar_exponent_err"], s["ustar_exponent_syst"]
    assert stat < 0.2 and syst < 0.2
    assert abs(s["ustar_exponent"] - 1.25) <= 2.0 * math.hypot(stat, syst)
    assert s["strong_exponent"] == pytest.approx(0.2, abs=0.05)
    assert s["collapse_residual"] < 0.06
    # Dyakov on the measured Hugoniot (one seed, N = 1000): no point beyond a bound, but
    # the weakest one or two pistons of each delta0 are not resolved from the linear
    # limit L = -1 (5 points, margins -1.6 to 2.7 sigma measured; the others 3.3 to 33):
    # unresolved, so dyakov_stable is false
    col = json.loads((out / "collapse.json").read_text())
    assert col["dyakov_verdict"] in ("stable", "unresolved")
    assert not col["dyakov_unstable_points"]
    assert s["dyakov_stable"] == (col["dyakov_verdict"] == "stable")


def test_tables_and_collapse_file(smoke):
    out, _ = smoke
    table = pd.read_parquet(out / "table.parquet")
    assert len(table) == 15 and set(table["status"]) == {"finished"}
    for key in (*SHOCK_KEYS, "target.delta0", "piston.speed_ratio", "seed", "status"):
        assert key in table.columns, key
    assert len(pd.read_csv(out / "table.csv")) == 15
    mean = pd.read_parquet(out / "table_mean.parquet")
    assert len(mean) == 15 and "v_S_sem" in mean.columns
    col = json.loads((out / "collapse.json").read_text())
    for key in ("c0_exponent", "ustar_exponent", "strong_exponent", "c0_exponent_err",
                "ustar_exponent_err", "strong_exponent_err"):
        assert key in col
    assert len(col["per_delta0"]) == 3
    for g in col["per_delta0"].values():
        assert g["c0"] > 0 and g["u_star"] > 0 and "hugoniot" in g


def test_each_packing_is_built_once(smoke):
    out, _ = smoke
    assert len(list((out / "packings").glob("*.h5"))) == 3  # 3 delta0, 5 runs each


def test_rerun_recomputes_nothing(smoke):
    out, summary = smoke
    files = [*(out / "runs").glob("*.h5"), *(out / "packings").glob("*.h5")]
    before = {p: p.stat().st_mtime_ns for p in files}
    res = runner.invoke(app, ["sweep", str(ROOT / "configs/sweep_smoke.yaml"), "-o", str(out),
                              "--workers", "2", "--json"])
    assert res.exit_code == 0
    assert "15 runs: 15 already done or failed, 0 refused, 0 to run" in res.stderr
    assert {p: p.stat().st_mtime_ns for p in files} == before  # not even c0 rewritten
    again = json.loads(res.stdout)
    for key in ("finished", "c0_exponent", "ustar_exponent", "strong_exponent"):
        assert again[key] == summary[key], key


def tiny_sweep(path: Path, extra_axes: str = "", checkpoint: float = 0.0) -> Path:
    path.write_text(f"""
name: tiny
base:
  scene: {{kind: disordered, n_particles: 600, aspect_ratio: 10.0, seed: 2}}
  target: {{delta0: 1.0e-3}}
  analysis: {{c0: theory}}
  record: {{every: 20}}
  checkpoint: {{every: {checkpoint}}}
axes:
  piston.speed_ratio: [1.0, 5.0, 25.0]
{extra_axes}
""")
    return path


def children(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def test_killed_worker_and_killed_sweep_both_recover(tmp_path):
    cfg = tiny_sweep(tmp_path / "tiny.yaml", checkpoint=0.05)
    out = tmp_path / "out"
    cmd = [*EXE, "sweep", str(cfg), "-o", str(out), "--workers", "1", "-q", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # wait for a run to be under way (its checkpoint exists), then kill the worker
    deadline = time.time() + 120
    while time.time() < deadline and not list((out / "runs").glob("*.ckpt")):
        time.sleep(0.02)
    workers = [c for c in children(proc.pid) if "spawn_main" in cmdline(c)]
    assert workers, "no worker process found"
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert json.loads(stdout)["finished"] == 3
    # now kill the whole sweep (with a new axis: more runs to do) and rerun it
    cfg = tiny_sweep(tmp_path / "tiny.yaml", "  dissipation.eta: [0.0, 0.01]", checkpoint=0.05)
    done_before = {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "runs").glob("*.h5"))) < 4:
        time.sleep(0.02)
    kids = children(proc.pid)  # before the parent dies and they are re-parented
    os.kill(proc.pid, signal.SIGKILL)
    for c in kids:
        os.kill(c, signal.SIGKILL)
    proc.wait()
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["finished"] == 6
    runs = list((out / "runs").glob("*.h5"))
    assert len(runs) == 6  # nothing lost, nothing twice
    for p, mtime in done_before.items():  # the 3 runs of the first sweep were eta = 0 ones
        if p.exists():
            assert p.stat().st_mtime_ns == mtime


def test_failed_run_is_isolated_and_retried_alone(tmp_path):
    cfg = tiny_sweep(tmp_path / "f.yaml", "  integration.dt: [auto, 40.0]")
    out = tmp_path / "out"
    res = runner.invoke(app, ["sweep", str(cfg), "-o", str(out), "--workers", "2", "-q",
                              "--json"])
    assert res.exit_code == 1
    s = json.loads(res.stdout)
    assert s["finished"] == 3 and s["failed"] == 3
    # a step of 40 time units blows up: the guard on the displacement between list
    # builds (or the overlap limit) stops it, whichever comes first
    blew_up = ("diverged", "ran away")
    assert any(w in res.stderr for w in blew_up) and "--retry-failed" in res.stderr
    failed = list((out / "runs").glob("*.failed.json"))
    assert len(failed) == 3
    assert any(w in json.loads(failed[0].read_text())["error"] for w in blew_up)
    table = pd.read_csv(out / "table.csv")
    assert sorted(table["status"]) == ["failed"] * 3 + ["finished"] * 3
    good = {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    res = runner.invoke(app, ["sweep", str(cfg), "-o", str(out), "--workers", "2", "-q",
                              "--json", "--retry-failed"])
    assert res.exit_code == 1 and json.loads(res.stdout)["failed"] == 3  # same cause again
    assert {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")} == good
