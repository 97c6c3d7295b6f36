"""A sweep on a real Dask cluster: a scheduler and two workers, each its own process
on 127.0.0.1 (as ``dask scheduler`` / ``dask worker`` on a cluster's nodes), one
worker killed while a run is under way. The sweep must finish every point, and its
table must be the one a local sweep writes: the executor changes where a run
happens, never what it computes (bit for bit on one machine)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("dask.distributed")

ROOT = Path(__file__).resolve().parents[2]
EXE = [sys.executable, "-m", "granshock_cli"]
# what differs between two executions of the same run: when, how long, where
VOLATILE = ("wall_seconds", "per_second")


def sweep_config(path: Path) -> Path:
    path.write_text("""
name: cluster
base:
  scene: {kind: disordered, n_particles: 400, aspect_ratio: 10.0, seed: 2}
  target: {delta0: 1.0e-3}
  analysis: {c0: theory}
  record: {every: 20}
  checkpoint: {every: 0.05}
axes:
  piston.speed_ratio: [1.0, 5.0, 25.0, 60.0]
""")
    return path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(args: list[str]) -> subprocess.Popen:
    dask = Path(sys.executable).parent / "dask"
    return subprocess.Popen([str(dask), *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})


def comparable(table: pd.DataFrame, folder: Path) -> pd.DataFrame:
    """The table without its volatile columns, paths relative to the sweep folder."""
    keep = [c for c in table.columns if not any(v in c for v in VOLATILE)]
    out = table[keep].copy()
    for c in out.columns:
        if pd.api.types.is_string_dtype(out[c]):
            out[c] = out[c].map(lambda v: v.replace(str(folder), "") if isinstance(v, str)
                                else v)
    return out.sort_values(keep[0]).reset_index(drop=True)


def test_a_killed_dask_worker_loses_nothing(tmp_path):
    from dask.distributed import Client

    cfg = sweep_config(tmp_path / "cluster.yaml")
    local = subprocess.run([*EXE, "sweep", str(cfg), "-o", str(tmp_path / "local"),
                            "--workers", "1", "-q", "--json"], capture_output=True, text=True,
                           timeout=600)
    assert local.returncode == 0, local.stderr

    address = f"tcp://127.0.0.1:{free_port()}"
    procs = [start(["scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                    "--no-dashboard"])]
    try:
        for _ in range(2):  # --no-nanny: the process killed below is the worker itself
            procs.append(start(["worker", address, "--nthreads", "1", "--no-nanny",
                                "--no-dashboard"]))
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        out = tmp_path / "dask"
        sweep = subprocess.Popen([*EXE, "sweep", str(cfg), "-o", str(out), "--scheduler",
                                  address, "-q", "--json"], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 300
        while time.time() < deadline and not list((out / "runs").glob("*.ckpt")):
            time.sleep(0.05)
        finished_at_kill = len(list((out / "runs").glob("*.h5")))
        assert finished_at_kill < 4, "every run finished before the kill: nothing tested"
        os.kill(procs[1].pid, signal.SIGKILL)  # a run is under way
        stdout, stderr = sweep.communicate(timeout=600)
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
            p.wait(timeout=60)
    assert sweep.returncode == 0, stderr
    summary = json.loads(stdout)
    assert (summary["finished"], summary["failed"]) == (4, 0)
    assert len(list((out / "runs").glob("*.h5"))) == 4
    theirs = comparable(pd.read_parquet(out / "table.parquet"), out)
    ours = comparable(pd.read_parquet(tmp_path / "local" / "table.parquet"), tmp_path / "local")
    assert list(theirs.columns) == list(ours.columns)
    pd.testing.assert_frame_equal(theirs, ours, check_exact=True)
