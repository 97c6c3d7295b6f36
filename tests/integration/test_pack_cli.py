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


# ---- a stalled minimisation, end to end ----
# The stall of tests/unit/scenes/test_disordered.py (force_tol 1e-12, ~5x below
# what float64 resolves in this packing, the float64 guard off, a window of 2000
# iterations): accepted with minimize.stall_accept_factor = 10, refused at 3.

@pytest.fixture
def stalling(monkeypatch):
    import functools

    from granshock_cli.md.fire import FireParams
    from granshock_cli.scenes import disordered

    monkeypatch.setattr(disordered, "effective_force_tol", lambda system, d, tol, log: tol)
    monkeypatch.setattr(disordered, "FireParams", functools.partial(FireParams,
                                                                    stall_window=2000))
    return ["--set", "scene.n_particles=120", "--set", "scene.seed=3",
            "--set", "target.delta0=1e-3", "--set", "minimize.force_tol=1e-12"]


def test_an_accepted_stall_is_a_warning_in_the_file_and_the_summary(stalling, tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_disordered.yaml", "-o", out, "--json", *stalling,
              "--set", "minimize.stall_accept_factor=10")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert "accepted, within minimize.stall_accept_factor = 10" in summary["fire_warning"]
    assert "warning: stage" in res.stderr
    assert summary["fire_restarts"] >= 3
    with h5py.File(out) as f:
        assert f["parameters"].attrs["fire_warning"] == summary["fire_warning"]
        assert "fire_warning" not in f["observables/pack"]  # numbers only there
    assert read_packing(out).diagnostics["fire_warning"] == summary["fire_warning"]
    # the residual is the stalled one: 3 to 10 times the tolerance
    assert 3e-12 < summary["force_residual"] <= 1e-11


def test_a_packing_that_converges_carries_no_warning(tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_disordered.yaml", "-o", out, "--json", "-q",
              "--set", "scene.n_particles=120")
    assert res.exit_code == 0, res.output
    assert "fire_warning" not in json.loads(res.stdout)
    with h5py.File(out) as f:
        assert "fire_warning" not in f["parameters"].attrs
    assert "fire_warning" not in read_packing(out).diagnostics


def test_a_stall_beyond_the_accept_factor_exits_1_and_writes_nothing(stalling, tmp_path):
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs/pack_disordered.yaml", "-o", out, "-q", *stalling)
    assert res.exit_code == 1, res.output
    assert "beyond minimize.stall_accept_factor = 3" in res.stderr
    assert "what to change: loosen minimize.force_tol" in res.stderr
    assert "Traceback" not in res.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("config", ["pack_3d.yaml", "pack_fcc.yaml"])
def test_sphere_packings_are_stored_in_3d_and_described(config, tmp_path):
    """A 3D packing file: H5MD dimension 3, periodic y and z, (N, 3) positions, sphere
    masses, read back with box.dim 3; granshock info names its z period."""
    out = tmp_path / "p.h5"
    res = run("pack", ROOT / "configs" / config, "-o", out, "-q", "--json",
              "--set", "scene.n_particles=250")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    with h5py.File(out) as f:
        box = f["particles/all/box"]
        assert box.attrs["dimension"] == 3
        assert [b.decode() for b in box.attrs["boundary"]] == ["none", "periodic", "periodic"]
        n = f["particles/all/radius"].shape[0]
        assert f["particles/all/position/value"].shape == (1, n, 3)
    packing = read_packing(out)
    assert packing.box.dim == 3 and packing.pos.shape == (n, 3)
    assert packing.box.lz == pytest.approx(summary["lz"], rel=1e-15)
    assert packing.mass_model == "sphere" and packing.config["scene"]["dimension"] == 3
    assert packing.diagnostics["sigma_zz"] == summary["sigma_zz"]
    info = runner.invoke(app, ["info", str(out)])
    assert info.exit_code == 0, info.output
    assert f"y and z periods {packing.box.ly:.6g} and {packing.box.lz:.6g} d" in info.output
