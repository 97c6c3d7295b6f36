"""``granshock pack`` end to end: configs, targets, files, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from granshock_cli.cli import app
from granshock_cli.storage import read_packing
from granshock_cli.summary import PACK_KEYS

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted((ROOT / "configs").glob("pack_*.yaml"))
runner = CliRunner()


def run(*args):
    return runner.invoke(app, [*(str(a) for a in args), "--threads", "1"])


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_every_example_config_packs(config, tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", config, "-o", out, "--json", "-q", "--set", "scene.n_particles=300")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert set(PACK_KEYS) <= set(summary)
    packing = read_packing(out)
    assert packing.n == summary["n_particles"]
    assert summary["force_residual"] <= 1e-9


def test_h5md_layout_and_round_trip(tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_chain.yaml", "-o", out, "-q", "--json")
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        assert f.attrs["complete"]
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        box = f["particles/all/box"]
        assert [b.decode() for b in box.attrs["boundary"]] == ["none", "periodic"]
        assert box.attrs["dimension"] == 2
        n = f["particles/all/radius"].shape[0]
        assert f["particles/all/position/value"].shape == (1, n, 2)
        assert f["particles/all/position/step"][0] == 0
        par = f["parameters"].attrs
        for key in ("config", "config_hash", "seed", "granshock_version", "git_revision"):
            assert key in par
        assert "scene:" in par["config"]
    packing = read_packing(out)
    summary = json.loads(res.stdout)
    assert packing.diagnostics["delta0"] == summary["delta0"]
    assert packing.config["scene"]["kind"] == "chain"
    assert packing.config_hash == summary["config_hash"]


@pytest.mark.parametrize(
    ("setting", "needle"),
    [
        ("scene.n_partcles=10", "scene.n_partcles: unknown key"),
        ("scene.n_particles=lots", "scene.n_particles:"),
        ("contact.alpha=1.2", "contact.alpha:"),
        ("target.delta0=-1", "target.delta0:"),
    ],
)
def test_bad_config_exits_2_and_writes_nothing(setting, needle, tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_chain.yaml", "-o", out, "--set", setting)
    assert res.exit_code == 2
    assert needle in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_missing_config_file_exits_2(tmp_path):
    res = run("pack", tmp_path / "nope.yaml", "-o", tmp_path / "p.h5")
    assert res.exit_code == 2
    assert "nope.yaml: config file not found" in res.stderr


def test_non_convergence_exits_1_and_writes_nothing(tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_disordered.yaml", "-o", out, "-q",
              "--set", "scene.n_particles=200", "--set", "minimize.max_iter=20")
    assert res.exit_code == 1
    assert "did not converge" in res.stderr and "what to change" in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_console_script_exit_codes(tmp_path):
    """The installed entry point, in a real process."""
    exe = [sys.executable, "-m", "granshock_cli"]
    args = ["pack", ROOT / "configs/pack_chain.yaml", "-o", tmp_path / "c.h5", "--json", "-q"]
    ok = subprocess.run([*exe, *args], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["n_particles"] == 400
    bad = subprocess.run([*exe, "pack", tmp_path / "missing.yaml"], capture_output=True,
                         text=True)
    assert bad.returncode == 2
