"""Interruptions: SIGINT and SIGTERM exit cleanly (130 / 143) with a checkpoint where
there is one and no half-written file; kill -9 at moments of a sweep's progress loses and
duplicates nothing; a write that fails (a full disk) says so and keeps earlier files."""

from __future__ import annotations

import contextlib
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from granshock_cli import api
from granshock_cli.storage import read_run
from tests.killing import Trigger, kill_when

EXE = [sys.executable, "-m", "granshock_cli"]
# columns that differ between two folders or two clocks, not between two results
TIMING = ("wall_seconds", "particle_steps_per_second", "packing", "output")


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    path = tmp_path_factory.mktemp("int") / "pack.h5"
    api.pack({"scene": {"kind": "disordered", "n_particles": 800, "aspect_ratio": 12.0,
                        "seed": 4}, "target": {"delta0": 1e-3}}, path, threads=1)
    return path


def shock_yaml(tmp: Path, packing: Path, every: float) -> Path:
    cfg = tmp / "s.yaml"
    cfg.write_text(f"packing: {packing}\npiston: {{speed_ratio: 10.0}}\nanalysis: {{c0: theory}}"
                   f"\ncheckpoint: {{every: {every}}}\nrecord: {{every: 10}}\n")
    return cfg


def wait_for(path: Path, timeout: float = 120.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline and not path.exists():
        time.sleep(0.02)
    assert path.exists(), f"{path} never appeared"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_checkpoints_and_resume_finishes_bit_identically(sig, packing, tmp_path):
    cfg = shock_yaml(tmp_path, packing, every=0.02)
    full = tmp_path / "full.h5"
    subprocess.run([*EXE, "shock", cfg, "-o", full, "-q", "--threads", "1"], check=True)
    out = tmp_path / "cut.h5"
    proc = subprocess.Popen([*EXE, "shock", cfg, "-o", out, "-q", "--threads", "1"],
                            stderr=subprocess.PIPE, text=True)
    wait_for(tmp_path / "cut.h5.ckpt")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert f"interrupted by {signal.Signals(sig).name}" in err and "--resume" in err
    assert "Traceback" not in err
    assert not out.exists() and (tmp_path / "cut.h5.ckpt").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left
    res = subprocess.run([*EXE, "shock", cfg, "-o", out, "-q", "--threads", "1", "--resume"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    a, b = read_run(full, frames=True), read_run(out, frames=True)
    assert (a.positions == b.positions).all()
    for k in a.series:
        assert (a.series[k] == b.series[k]).all(), k
    assert not (tmp_path / "cut.h5.ckpt").exists()


def test_a_signal_during_packing_leaves_nothing(tmp_path):
    out = tmp_path / "p.h5"
    cfg = tmp_path / "p.yaml"
    cfg.write_text("scene: {kind: disordered, n_particles: 3000, seed: 2}\n"
                   "target: {delta0: 1.0e-5}\n")
    proc = subprocess.Popen([*EXE, "pack", cfg, "-o", out, "--threads", "1"],
                            stderr=subprocess.PIPE, text=True)
    # by progress, not after a time: the first stage's line says the imports are done
    # and FIRE is under way (a signal during the imports kills Python by default,
    # exit -15: it did after a fixed 4 s on a loaded machine); then minutes of FIRE
    lines = []
    while not lines or "stage" not in lines[-1]:
        lines.append(proc.stderr.readline())
        assert lines[-1], "pack ended before its first stage: " + "".join(lines)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, "".join(lines) + err
    assert list(tmp_path.iterdir()) == [cfg]


def tiny_sweep(tmp: Path) -> Path:
    cfg = tmp / "tiny.yaml"
    cfg.write_text("name: tiny\nbase:\n  scene: {kind: disordered, n_particles: 500, "
                   "aspect_ratio: 10.0, seed: 2}\n  checkpoint: {every: 0.05}\n"
                   "  record: {every: 20}\naxes:\n  piston.speed_ratio: [1.0, 5.0, 25.0]\n")
    return cfg


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    cols = [c for c in table.columns if c not in TIMING]
    return table[cols].sort_values("run_id").reset_index(drop=True)


def test_kill_9_at_moments_of_progress_loses_and_duplicates_nothing(tmp_path):
    """Three kill -9, each when the sweep reaches a point of its progress (a packing
    written; a checkpoint written or a run finished), each landing while the
    sweep runs (tests/killing.py); make validate does ten on the smoke sweep."""
    cfg = tiny_sweep(tmp_path)
    env = {**os.environ, "GRANSHOCK_CACHE": str(tmp_path / "cache")}
    ref = tmp_path / "ref"
    subprocess.run([*EXE, "sweep", cfg, "-o", ref, "-q", "--workers", "2"], check=True, env=env)
    out = tmp_path / "out"
    cmd = [*EXE, "sweep", cfg, "-o", out, "-q", "--workers", "2"]
    # its own cache: the killed sweep builds its packing and c0 run too. 3 runs: at
    # most 1 finished run asked for, so 2 remain at every kill (a kill whose trigger
    # has already fired lands at the start, during the imports)
    env["GRANSHOCK_CACHE"] = str(tmp_path / "cache_out")
    for trigger in (Trigger(packings=1), Trigger(checkpoint=True, runs=1),
                    Trigger(checkpoint=True, runs=1)):
        kill_when(cmd, out, trigger, env)
    subprocess.run(cmd, check=True, env=env)
    got, want = (pd.read_parquet(d / "table.parquet") for d in (out, ref))
    pd.testing.assert_frame_equal(comparable(got), comparable(want))
    assert len(list((out / "runs").glob("*.h5"))) == 3
    assert not list((out / "runs").glob("*.ckpt")) and not list(out.rglob(".*.tmp"))


def test_a_failed_write_says_so_and_keeps_earlier_files(packing, tmp_path):
    """RLIMIT_FSIZE makes every write past 200 kB fail with EFBIG, as a full disk would."""
    cfg = shock_yaml(tmp_path, packing, every=0)
    before = packing.read_bytes()

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))

    res = subprocess.run([*EXE, "shock", cfg, "-o", tmp_path / "r.h5", "-q", "--threads", "1"],
                         capture_output=True, text=True, preexec_fn=small_files)
    assert res.returncode == 1, res.stderr
    assert "could not write" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "r.h5").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert packing.read_bytes() == before
    json.dumps(res.stderr)


def workers(pid: int) -> list[int]:
    """The sweep's worker processes (multiprocessing spawns them: spawn_main)."""
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    found = []
    for child in out.split():
        with contextlib.suppress(OSError):
            if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes():
                found.append(int(child))
    return found


def test_sigterm_stops_a_sweep_and_its_workers(tmp_path):
    """The sweep passes the signal on: every process is gone within seconds, exit 143."""
    cfg = tmp_path / "sw.yaml"
    cfg.write_text("base: {scene: {kind: disordered, n_particles: 3000, seed: 5}}\n"
                   "axes: {target.delta0: [1.0e-5, 2.0e-5]}\n")  # minutes of FIRE each
    proc = subprocess.Popen([*EXE, "sweep", cfg, "-o", tmp_path / "out", "--workers", "2",
                             "-q"], stderr=subprocess.PIPE, text=True, start_new_session=True)
    # by progress, not after a time (6 s did not cover the imports on a loaded
    # machine): both workers started, so the sweep is past its imports and its
    # handlers are set; the workers may be importing or in FIRE, both must stop
    deadline = time.time() + 120  # a hang guard, not a verdict
    while len(workers(proc.pid)) < 2 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert len(workers(proc.pid)) == 2, "the sweep did not start its two workers"
    proc.send_signal(signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=60)
        time.sleep(1.0)
        ps = subprocess.run(["pgrep", "-a", "-g", str(proc.pid)], capture_output=True,
                            text=True).stdout.splitlines()
        left = [line for line in ps if "<defunct>" not in line]  # zombies run nothing
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 143, err
    assert left == []  # no worker left running
    assert not (tmp_path / "out" / ".sweep.lock").exists()
