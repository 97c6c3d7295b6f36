"""Guards on the physics through ``granshock shock``: a run whose energy balance, largest
overlap or largest step leaves its bound stops with exit 1 and a message that names the
bound and what to change, and leaves no run file behind."""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from granshock_cli import config as cfgmod
from granshock_cli.cli import app
from granshock_cli.experiment.loop import PistonLoop
from granshock_cli.experiment.plan import make_plan
from granshock_cli.experiment.shock import checkpoint_path
from granshock_cli.storage import read_packing

runner = CliRunner()


def shock_yaml(tmp: Path, packing: Path) -> Path:
    cfg = tmp / "s.yaml"
    cfg.write_text(f"packing: {packing}\nanalysis: {{c0: theory}}\ncheckpoint: {{every: 0}}\n")
    return cfg


def shock(cfg: Path, out: Path, *args: str):
    return runner.invoke(app, ["shock", str(cfg), "-o", str(out), "-q", "--threads", "1", *args])


@pytest.mark.parametrize(
    ("sets", "bound", "change"),
    [
        # dt ~ twice the stiffest contact time: stable, but percents off in energy
        (["integration.dt=3.0"], "exceeds its bound integration.max_energy_error = 0.001",
         "lower integration.dt"),
        # u_P = 0.3 (u_P/u_P* ~ 3e3) with the refusal raised past its prediction
        (["piston.speed=0.3", "integration.max_overlap=0.5"],
         "exceeded its bound, the divergence limit of 0.45 d", "slower piston"),
    ],
)
def test_a_run_beyond_its_bound_exits_1_and_says_what_to_change(jammed_path, tmp_path, sets,
                                                                bound, change):
    out = tmp_path / "r.h5"
    res = shock(shock_yaml(tmp_path, jammed_path), out,
                *[a for s in sets for a in ("--set", s)])
    assert res.exit_code == 1, res.output
    assert bound in res.stderr and "what to change:" in res.stderr and change in res.stderr
    assert "Traceback" not in res.stderr
    assert not out.exists() and not list(tmp_path.glob(".*.tmp"))


def test_a_grain_with_an_absurd_velocity_exits_1(jammed_path, tmp_path):
    """A checkpoint whose grain 40 moves at 10 d/t (0.3 d a step against a skin
    of 0.1 d): the resumed run stops at its first step."""
    cfgfile = shock_yaml(tmp_path, jammed_path)
    out = tmp_path / "r.h5"
    cfg = cfgmod.load(cfgmod.ShockConfig, cfgfile)
    packing = read_packing(jammed_path)
    run = PistonLoop(cfg, packing, make_plan(cfg, packing), cfgmod.config_hash(cfg))
    run.start()
    ckpt = checkpoint_path(out)
    run.save_checkpoint(ckpt)
    with h5py.File(ckpt, "a") as f:
        f["vel"][40] = (10.0, 0.0)
    res = shock(cfgfile, out, "--resume")
    assert res.exit_code == 1, res.output
    assert "grain 40 moved" in res.stderr
    assert "farther than its bound, the neighbour skin 0.1 d" in res.stderr
    assert "a larger neighbors.skin" in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()


def test_a_normal_run_is_not_stopped_and_its_guards_were_judged(jammed_path, tmp_path):
    """The default preset at a strong piston (u_P/u_P* = 10): exit 0, with every
    guarded quantity far inside its bound, and the energy guard judging most
    records (those after 5 contact times)."""
    import json

    import numpy as np

    from granshock_cli.experiment.loop import ENERGY_GUARD_CONTACT_TIMES
    from granshock_cli.storage import read_run

    out = tmp_path / "r.h5"
    res = shock(shock_yaml(tmp_path, jammed_path), out, "--json", "--set",
                "piston.speed_ratio=10")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    # measured 1e-7 to 1e-6 at the default preset: 1000x inside the bound
    assert summary["energy_balance_error"] < 1e-5
    run = read_run(out)
    assert run.series["max_overlap"].max() < 0.1 * 0.45  # the divergence limit
    cfg = cfgmod.load(cfgmod.ShockConfig, tmp_path / "s.yaml", ["piston.speed_ratio=10"])
    plan = make_plan(cfg, read_packing(jammed_path))
    judged = np.asarray(run.series["time"]) >= ENERGY_GUARD_CONTACT_TIMES * plan.contact_time
    assert judged.mean() > 0.5


def test_a_strongly_damped_run_is_judged_after_its_start_up_impulse(tmp_path):
    """A chain at 10 eta_c at the default step: the dashpot's start-up impulse makes
    the error since the first record 3.6e-3 early on (over the 1e-3 bound; the guard
    stopped this run before it judged a window), 1.5e-4 at the end. Judged over the
    work since its first judged record, it runs to the end, and its final error is
    still the whole run's."""
    from granshock_cli.experiment.pipeline import shock as execute
    from tests.validation.extremes import damping_points

    point = next(p for p in damping_points() if p.name == "eta10c_chain")
    cfg = cfgmod.validate(cfgmod.ShockConfig, point.config, "test")
    s = execute(cfg, tmp_path / "r.h5")
    assert s["stop_reason"] == "front_reached_far_wall"
    assert 1e-5 < s["energy_balance_error"] < 1e-3
