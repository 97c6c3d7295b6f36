"""The whole pipeline on spheres, tiny (issue 25): pack, shock, analyze, export, sweep
and report a jammed packing of 400 Hertzian spheres through the command line."""

from __future__ import annotations

import json

import gsd.hoomd
import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from granshock_cli import storage
from granshock_cli.cli import app

runner = CliRunner()

SCENE = {"kind": "disordered", "dimension": 3, "n_particles": 400, "aspect_ratio": 6.0,
         "seed": 2}


def invoke(*args) -> dict:
    res = runner.invoke(app, [*map(str, args), "-q", "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def spheres(tmp_path_factory):
    """The packing (delta0 = 1e-3) and a shock at 5 u_P* in it."""
    root = tmp_path_factory.mktemp("spheres")
    pack_cfg = root / "pack.yaml"
    pack_cfg.write_text(yaml.safe_dump({"scene": SCENE, "target": {"delta0": 1e-3}}))
    pack = invoke("pack", pack_cfg, "-o", root / "pack.h5")
    shock_cfg = root / "shock.yaml"
    shock_cfg.write_text(yaml.safe_dump({"packing": str(root / "pack.h5"),
                                         "piston": {"speed_ratio": 5.0}}))
    shock = invoke("shock", shock_cfg, "-o", root / "run.h5")
    return root, pack, shock


def test_a_sphere_packing_is_jammed_in_a_3d_box(spheres):
    """The stored packing is 3D (lz, sphere masses) at its target overlap, with more
    contacts per grain than the spheres' isostatic 6 (less the walls' share) could
    lack: a packing that came out 2D (Z ~ 4) or unjammed would fail."""
    root, pack, _ = spheres
    packing = storage.read_packing(root / "pack.h5")
    assert packing.box.dim == 3 and packing.mass_model == "sphere"
    assert np.allclose(packing.mass, 4.0 / 3.0 * np.pi * packing.radius**3, rtol=1e-15)
    assert pack["delta0"] == pytest.approx(1e-3, rel=1e-2)
    assert 5.5 < pack["contact_number_no_rattlers"] < 7.0
    # the box lengths relax independently at the target pressure from Lz = Ly
    assert pack["lz"] == packing.box.lz and pack["lz"] == pytest.approx(pack["ly"], rel=0.05)


def test_a_shock_in_spheres_runs_faster_than_sound_and_keeps_its_energy(spheres):
    """A compressive shock travels faster than the packing's sound speed c0 (the
    weak-piston measurement), and the piston's work balances the energy change to
    the integrator's 1e-4 (issue 25, item 5(e)); analyze reproduces the stored v_S."""
    root, _, shock = spheres
    assert shock["v_S"] > shock["c0"] > 0.0
    assert shock["energy_balance_error"] < 1e-4
    again = invoke("analyze", root / "run.h5")
    assert again["v_S"] == pytest.approx(shock["v_S"], rel=1e-12)
    run = storage.read_run(root / "run.h5")
    assert run.box.dim == 3 and "sigma_zz" in run.profiles and run.strips.ndim == 3


def test_a_sphere_run_exports_to_a_3d_gsd(spheres):
    root, _, _ = spheres
    res = runner.invoke(app, ["export", str(root / "run.h5"), "-o", str(root / "run.gsd")])
    assert res.exit_code == 0, res.output
    with gsd.hoomd.open(str(root / "run.gsd")) as traj:
        frame = traj[0]
        assert frame.configuration.dimensions == 3
        run = storage.read_run(root / "run.h5")
        assert frame.configuration.box[2] == pytest.approx(run.box.lz, rel=1e-6)
        assert (frame.particles.typeid == 0).sum() == len(run.radius)


def test_a_sweep_of_spheres_and_its_report(spheres, tmp_path):
    """Two piston speeds on one sphere packing: both runs finish, the stronger
    shock is the faster one, and the report renders the sweep and the run."""
    root, _, _ = spheres
    sweep_cfg = tmp_path / "sweep.yaml"
    sweep_cfg.write_text(yaml.safe_dump({
        "name": "spheres", "base": {"scene": SCENE, "target": {"delta0": 1e-3}},
        "axes": {"piston.speed_ratio": [2.0, 20.0]}}))
    out = tmp_path / "sweep"
    summary = invoke("sweep", sweep_cfg, "-o", out, "--workers", "1")
    assert summary["finished"] == 2 and summary["failed"] == 0
    table = pd.read_parquet(out / "table.parquet").sort_values("piston.speed_ratio")
    assert table["v_S"].is_monotonic_increasing and len(table) == 2
    res = runner.invoke(app, ["report", str(out), str(root / "run.h5"), "-o",
                              str(tmp_path / "report"), "-q"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "report" / "report.md").read_text()
    assert "mid-plane" in text
    assert "These runs are sphere packings (3D)" in text
