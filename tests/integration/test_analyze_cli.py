"""``granshock analyze`` on real runs: jump conditions, c0, storage, errors."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from granshock_cli import theory
from granshock_cli.cli import app
from granshock_cli.storage import read_run
from granshock_cli.summary import SHOCK_KEYS

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("an")
    pack = d / "p.h5"
    res = runner.invoke(app, ["pack", str(ROOT / "configs/pack_disordered.yaml"), "-o", str(pack),
                              "-q", "--threads", "1", "--set", "scene.n_particles=2000",
                              "--set", "scene.aspect_ratio=16"])
    assert res.exit_code == 0, res.output
    cfg = d / "s.yaml"
    cfg.write_text(f"packing: {pack}\npiston: {{speed: 4.0e-3}}\n")
    res = runner.invoke(app, ["shock", str(cfg), "-o", str(d / "r.h5"), "-q", "--threads", "1",
                              "--json"])
    assert res.exit_code == 0, res.output
    return d / "r.h5", pack, json.loads(res.stdout)


def test_shock_summary_has_every_public_key(run_file):
    _, _, summary = run_file
    for key in SHOCK_KEYS:
        assert key in summary, key
    # steady is judged on the drift of the front speed against tol x v_S, and whether
    # M - 1 is resolved on the same drift against tol x abs(v_S - c0): each verdict must
    # be the one its own numbers give
    drift, tol = summary["steady_drift"], summary["steady_tol"]
    assert summary["steady_scale"] == pytest.approx(summary["v_S"], rel=1e-12)
    assert summary["steady"] == (abs(drift) <= tol * summary["v_S"])
    excess = summary["mach_excess_scale"]
    assert excess == pytest.approx(abs(summary["v_S"] - summary["c0"]), rel=1e-12)
    assert summary["mach_excess_resolved"] == (abs(drift) <= tol * excess)
    # a shock outruns sound, and the 2D packing's u_P* is larger than the chain's
    # (measured 1.2-1.6x), so it is no faster than the 1D theory at the same u_P/u_P*
    upper = float(theory.master_curve(summary["speed_ratio"], delta0=summary["delta0"]))
    assert 1.0 < summary["mach"] < 1.05 * upper


def test_jump_conditions_hold_on_a_real_run(run_file):
    """Mass and momentum balance across the front (measured: 0.3 % and 2.5 %).

    Tolerances: the mass balance only needs rho_S, u and v_S, each known to
    ~0.5 %; the momentum balance also needs sigma_xx behind the front, which
    relaxes slowly in a disordered packing (Q < 1), so 6 %."""
    _, _, s = run_file
    assert abs(s["mass_residual"]) < 0.02
    assert abs(s["momentum_residual"]) < 0.06
    assert s["u_behind"] == pytest.approx(s["piston_speed"], rel=0.04)
    assert s["delta_S"] > s["delta0"] and s["P_S"] > s["P0"]


def test_c0_is_measured_once_and_cached_in_the_packing(run_file):
    path, pack, s = run_file
    with h5py.File(pack) as f:
        assert "observables/c0" in f
        (key,) = f["observables/c0"].keys()
        c0 = f[f"observables/c0/{key}/c0"][()]
        c0_err = json.loads(f[f"observables/c0/{key}"].attrs["json"])["c0_err"]
    assert c0 == pytest.approx(s["c0"])
    # the weak run's fit error travels with c0: positive, and a fit over a steady
    # window of tens of records pins v_S to well under a percent
    assert s["c0_err"] == pytest.approx(c0_err) and 0 < s["c0_err"] < 0.01 * c0
    res = runner.invoke(app, ["analyze", str(path), "--json", "-q", "--threads", "1"])
    assert res.exit_code == 0, res.output
    again = json.loads(res.stdout)
    assert again["c0"] == s["c0"]
    assert "cached" in read_run(path).analysis["c0_source"]
    # a weak shock is close to c0: between the 2D value and the 1D chain value
    assert 0.4 * s["c0_theory"] < c0 < 1.1 * s["c0_theory"]


def test_analyze_stores_results_in_the_run_file_with_save(run_file):
    path, _, _ = run_file
    before = path.read_bytes()
    res = runner.invoke(app, ["analyze", str(path), "--json", "-q", "--c0", "0.1"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["c0"] == 0.1
    assert path.read_bytes() == before  # a second opinion only: the file is untouched
    res = runner.invoke(app, ["analyze", str(path), "--json", "-q", "--c0", "0.1", "--save"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["c0"] == 0.1 and out["c0_source"] == "config"
    with h5py.File(path) as f:
        assert f["observables/analysis/v_S"][()] == pytest.approx(out["v_S"])
        assert f["observables/analysis/v_S"].attrs["unit"] == "d/t"
    assert read_run(path).analysis["c0"] == 0.1


def test_analyze_rejects_what_is_not_a_finished_run(run_file, tmp_path):
    _, pack, _ = run_file
    res = runner.invoke(app, ["analyze", str(pack)])
    assert res.exit_code == 2 and "not a granshock run file" in res.stderr
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    res = runner.invoke(app, ["analyze", str(junk)])
    assert res.exit_code == 2 and "junk.h5: a text file, not a granshock" in res.stderr
    res = runner.invoke(app, ["analyze", str(tmp_path / "none.h5")])
    assert res.exit_code == 2 and "file not found" in res.stderr
    broken = tmp_path / "broken.h5"
    with h5py.File(broken, "w") as f:
        f.attrs["granshock_file"] = "run"
        f.attrs["complete"] = True
    res = runner.invoke(app, ["analyze", str(broken)])
    assert res.exit_code == 2 and "corrupt run file" in res.stderr
    path, _, _ = run_file
    res = runner.invoke(app, ["analyze", str(path), "--set", "piston.speed=1"])
    assert res.exit_code == 2 and "only analysis.* keys" in res.stderr
