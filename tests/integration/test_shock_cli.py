"""``granshock shock`` end to end: conservation, closed forms, crystal profiles,
the activation front, checkpoints and resume, bad input."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.special import gamma
from typer.testing import CliRunner

from granshock_cli import config as cfgmod
from granshock_cli import theory
from granshock_cli.cli import app
from granshock_cli.experiment.pipeline import shock as execute
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.system import Box, System
from granshock_cli.storage import read_run

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


@pytest.fixture(scope="module")
def packing_file(tmp_path_factory):
    """A disordered packing, N = 2000, delta0 = 1e-3, 180 d long and 11 d high."""
    path = tmp_path_factory.mktemp("pack") / "packing.h5"
    res = runner.invoke(app, ["pack", str(ROOT / "configs/pack_disordered.yaml"), "-o", str(path),
                              "-q", "--set", "scene.n_particles=2000",
                              "--set", "scene.aspect_ratio=16", "--threads", "1"])
    assert res.exit_code == 0, res.output
    return path


def shock_cfg(packing, **sets):
    data = {"packing": str(packing), "checkpoint": {"every": 0}}
    data = cfgmod.apply_overrides(data, [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def test_work_equals_energy_change(packing_file, tmp_path):
    """eta = 0: piston work = d(kinetic + elastic) to < 1e-4 at the default dt."""
    s = execute(shock_cfg(packing_file, **{"piston.speed": 2e-3}), tmp_path / "r.h5")
    assert s["energy_balance_error"] < 1e-4
    run = read_run(tmp_path / "r.h5")
    w = run.series["work"]
    assert w[-1] > 0 and np.all(np.diff(w) >= -1e-15 * w[-1])  # the piston only pushes


def test_dashpot_dissipation_is_accounted(packing_file, tmp_path):
    s = execute(shock_cfg(packing_file, **{"piston.speed": 2e-3, "dissipation.eta": 0.05}),
                tmp_path / "r.h5")
    run = read_run(tmp_path / "r.h5")
    assert run.series["dissipated"][-1] > 0.05 * run.series["work"][-1]
    # the dashpot uses half-step velocities: an O(dt) error in the dissipated energy
    assert s["energy_balance_error"] < 1e-3


def test_mean_velocity_behind_front_is_piston_speed(packing_file, tmp_path):
    """Mass-weighted mean u_x between the piston and the front, averaged over the
    second half of the run, equals u_P. Measured deficit: 6 % for a 80 d box, 2-3 %
    at 180 d (this one), 1-2 % at 250 d: long sound waves ringing in the shocked
    region and the initial transient, both shrinking with the box. Hence 4 %."""
    u_p = 2e-3
    execute(shock_cfg(packing_file, **{"piston.speed": u_p}), tmp_path / "r.h5")
    run = read_run(tmp_path / "r.h5")
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    means = []
    for k in range(len(run.series["time"]) // 2, len(run.series["time"])):
        x_p, x_f = run.series["piston_position"][k], run.series["front"][k]
        sel = (centres > x_p + 2) & (centres < x_f - 20)
        rho, u = run.profiles["density"][k][sel], run.profiles["u_x"][k][sel]
        means.append((rho * u).sum() / rho.sum())
    assert np.mean(means) == pytest.approx(u_p, rel=0.04)


def test_single_grain_struck_by_piston():
    """A free grain touching a piston moving at u leaves at 2u after the Hertz
    contact time t_c = (2 d_max / u) sqrt(pi) Gamma(1 + 1/a) / Gamma(1/2 + 1/a)."""
    law = ContactLaw(2.5, "hertz")
    r, u, alpha = 0.5, 1e-2, 2.5
    mass = np.pi * r**2
    s = System(np.array([[r, 2.0]]), np.zeros((1, 2)), np.array([r]), np.array([mass]),
               Box(0.0, 50.0, 4.0), law)
    eps_w = 4.0 / 3.0 * math.sqrt(r)
    d_max = (alpha * mass * u**2 / (2 * eps_w)) ** (1 / alpha)
    t_c = 2 * d_max / u * math.sqrt(math.pi) * gamma(1 + 1 / alpha) / gamma(0.5 + 1 / alpha)
    dt = t_c / 2000
    vv = VelocityVerlet(s, dt, piston=Piston(0.0, u))
    vv.prime()
    t_end = None
    for _ in range(3000):
        vv.run(1)
        if t_end is None and s.pos[0, 0] - r > vv.piston_position() and vv.step > 10:
            t_end = vv.step * dt
    assert s.vel[0, 0] == pytest.approx(2 * u, rel=1e-5)  # VV error ~ (dt/t_c)^2
    assert s.vel[0, 1] == 0.0
    assert t_end == pytest.approx(t_c, abs=2 * dt)


def crystal_run(tmp_path, eta):
    data = {"scene": {"kind": "hexagonal", "n_particles": 1500, "aspect_ratio": 12.0},
            "target": {"delta0": 0.0}, "piston": {"speed": 1e-3},
            "dissipation": {"eta": eta}, "checkpoint": {"every": 0}}
    cfg = cfgmod.validate(cfgmod.ShockConfig, data, "test")
    execute(cfg, tmp_path / f"hex{eta}.h5", cache_dir=tmp_path)
    run = read_run(tmp_path / f"hex{eta}.h5")
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    u = run.profiles["u_x"][-1] / 1e-3
    x_front = run.series["front"][-1]
    return centres, u, x_front


def test_crystal_profiles_oscillate_without_dissipation_and_not_above_critical(tmp_path):
    """Paper Fig. 3: the sonic-vacuum crystal rings behind the front (b); with a
    dashpot above the critical viscosity the profile is monotonic (c)."""
    r, m, eps = theory.chain_parameters(2.5, "hertz")
    v_s = theory.shock_speed(1e-3, 0.0, R=r, m=m, eps=eps)
    eta_c = m * theory.critical_viscosity(v_s, 0.0, R=r, m=m, eps=eps)  # dashpot units
    c, u, xf = crystal_run(tmp_path, 0.0)
    behind = (c > 10) & (c < xf - 5)
    assert u[behind].std() > 0.2  # coherent plane oscillations, of order u_P
    c, u, xf = crystal_run(tmp_path, 0.25 * eta_c)
    near = (c > xf - 15) & (c < xf)
    assert u[near].max() > 1.05  # underdamped: overshoot behind the front
    c, u, xf = crystal_run(tmp_path, 3.0 * eta_c)
    near = (c > xf - 40) & (c < xf + 10)
    assert u[near].max() < 1.01  # overdamped: no overshoot
    assert np.all(np.diff(u[near]) < 0.01)  # and decreasing across the front


def test_activation_front_changes_nothing(packing_file, tmp_path):
    """Integrating only the grains the shock can have reached leaves the records
    unchanged within stated tolerances.

    Frozen grains skip only their creep under the packing's 1e-9 residual forces
    and the sub-threshold precursor; a disordered packing is chaotic, so that
    difference grows exponentially: measured 1e-10 of u_P in u_x at a third of the
    run, 2e-5 at the end; 3.5e-7 relative in the energies, 2e-10 d in the front.
    Tolerances: 30-50x the measured values, and tight bounds early on."""
    out = {}
    for on in (True, False):
        cfg = shock_cfg(packing_file, **{"piston.speed": 2e-3, "activation.enabled": on})
        out[on] = (execute(cfg, tmp_path / f"a{on}.h5"), read_run(tmp_path / f"a{on}.h5"))
    (s_on, r_on), (s_off, r_off) = out[True], out[False]
    assert s_on["integrated_fraction"] < 0.85 < s_off["integrated_fraction"] == 1.0
    assert len(r_on.series["time"]) == len(r_off.series["time"])  # same stopping record
    third = len(r_on.series["time"]) // 3
    for key in ("front", "kinetic_energy", "elastic_energy", "work"):
        a, b = r_on.series[key], r_off.series[key]
        scale = np.abs(b).max()
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * scale, err_msg=key)
        np.testing.assert_allclose(a[:third], b[:third], rtol=0, atol=1e-8 * scale, err_msg=key)
    du = np.abs(r_on.profiles["u_x"] - r_off.profiles["u_x"]).max(axis=1) / 2e-3
    assert du.max() < 1e-3
    assert du[:third].max() < 1e-8


def test_activation_boundary_stays_inside_the_signal_cone(packing_file, tmp_path):
    """A packing with large residual forces (positions jittered by 1e-7 d: residuals
    ~1e-4 of the mean contact force) sets every integrated grain drifting above the
    threshold. The boundary must still stay within the signal cone plus its reach:
    the integrated share is at most the cone's, where following the drift (the
    boundary moved on by its reach every record, issue 15) integrates far more."""
    from granshock_cli.experiment.cost import active_fraction
    from granshock_cli.experiment.plan import make_plan
    from granshock_cli.storage import read_packing, write_packing

    p = read_packing(packing_file)
    p.pos = p.pos + np.random.default_rng(3).normal(0.0, 1e-7, p.pos.shape)
    jittered = tmp_path / "jittered.h5"
    write_packing(jittered, p, {})
    cfg = shock_cfg(jittered, **{"piston.speed": 2e-3, "analysis.c0": "theory"})
    s = execute(cfg, tmp_path / "r.h5")
    plan = make_plan(cfg, read_packing(jittered))
    interval = plan.record_every * plan.dt
    reach = cfg.activation.margin + plan.v_signal * interval
    t_end = s["n_steps"] * plan.dt
    cone = active_fraction(reach, plan.v_signal, t_end, p.box.lx)
    runaway = active_fraction(reach, reach / interval + plan.v_signal, t_end, p.box.lx)
    assert cone + 0.1 < runaway  # the two can be told apart on this run
    assert s["integrated_fraction"] <= cone + 0.02
    run = read_run(tmp_path / "r.h5")
    x0 = np.sort(p.pos[:, 0])
    bound = np.searchsorted(x0, p.box.x_lo + plan.v_signal * run.series["time"] + 2 * reach,
                            side="right")
    assert np.all(run.series["n_active"] <= bound)


def files_equal(a: Path, b: Path) -> None:
    """Every dataset identical (provenance and timings excepted)."""
    with h5py.File(a) as fa, h5py.File(b) as fb:
        names = []
        fa.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for n in names:
            if "wall_seconds" in n or "particle_steps_per_second" in n:
                continue
            assert np.array_equal(fa[n][()], fb[n][()]), n


@pytest.mark.portable  # bit for bit on one machine, whatever its kernels
def test_resume_is_bit_identical(packing_file, tmp_path):
    """Stop at a checkpoint, resume: the same file as an uninterrupted run."""
    cfg = shock_cfg(packing_file, **{"piston.speed": 2e-3})
    execute(cfg, tmp_path / "full.h5")
    from granshock_cli.experiment import source
    from granshock_cli.experiment.loop import PistonLoop
    from granshock_cli.experiment.plan import make_plan

    packing, _ = source.resolve(cfg)
    plan = make_plan(cfg, packing)
    chash = cfgmod.config_hash(cfg)
    run = PistonLoop(cfg, packing, plan, chash)
    run.start()
    calls = {"n": 0}

    class Stop(Exception):
        pass

    def stop_after(r, values):
        calls["n"] += 1
        if calls["n"] == 37:
            r.save_checkpoint(tmp_path / "half.h5.ckpt")
            raise Stop

    with pytest.raises(Stop):
        run.run(stop_after)
    execute(cfg, tmp_path / "half.h5", resume=True)
    files_equal(tmp_path / "full.h5", tmp_path / "half.h5")
    assert not (tmp_path / "half.h5.ckpt").exists()


def test_kill_and_resume_from_the_command_line(packing_file, tmp_path):
    """kill -9 a running ``granshock shock``; --resume ends with the same file."""
    cfgfile = tmp_path / "s.yaml"
    cfgfile.write_text(f"packing: {packing_file}\npiston: {{speed: 2.0e-3}}\n"
                       "record: {every: 20}\ncheckpoint: {every: 0.1}\n")
    exe = [sys.executable, "-m", "granshock_cli", "shock", str(cfgfile), "-q", "--threads", "1"]
    ref = subprocess.run([*exe, "-o", str(tmp_path / "ref.h5")], capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "run.h5"
    ckpt = tmp_path / "run.h5.ckpt"
    proc = subprocess.Popen([*exe, "-o", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    # killed by progress, not after a time: the moment its first checkpoint exists
    # (the run deletes it when it ends, so the run is still going), and the kill
    # must land; 120 s without a checkpoint is a hang guard, not a verdict
    deadline = time.time() + 120
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.005)
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before its first checkpoint"
    assert not out.exists()  # nothing half-written at the output path
    assert ckpt.exists()
    res = subprocess.run([*exe, "-o", str(out), "--resume"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    files_equal(tmp_path / "ref.h5", out)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("piston: {speed: -1.0e-3}", "piston.speed:"),
        ("piston: {speed: 0.5}", "integration.max_overlap"),
        ("scene: {kind: hexagonal}", "a disordered packing, but the config's scene.kind"),
        ("contact: {alpha: 3.0}", "packed with alpha = 2.5"),
    ],
)
def test_bad_shock_input_exits_2(packing_file, tmp_path, text, needle):
    cfgfile = tmp_path / "bad.yaml"
    cfgfile.write_text(f"packing: {packing_file}\n{text}\n")
    out = tmp_path / "r.h5"
    res = runner.invoke(app, ["shock", str(cfgfile), "-o", str(out), "-q", "--threads", "1"])
    assert res.exit_code == 2, res.output
    assert needle in res.stderr
    assert not out.exists()


def test_missing_packing_file_exits_2(tmp_path):
    cfgfile = tmp_path / "s.yaml"
    cfgfile.write_text("packing: nowhere.h5\n")
    res = runner.invoke(app, ["shock", str(cfgfile), "-o", str(tmp_path / "r.h5")])
    assert res.exit_code == 2
    assert "nowhere.h5: packing file not found" in res.stderr


def test_example_config_runs(tmp_path):
    res = runner.invoke(app, ["shock", str(ROOT / "configs/shock.yaml"), "-o",
                              str(tmp_path / "r.h5"), "--json", "-q", "--cache", str(tmp_path),
                              "--set", "scene.n_particles=600", "--threads", "1"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    for key in ("piston_speed", "delta0", "dt", "n_steps", "energy_balance_error",
                "wall_seconds"):
        assert key in summary
    assert summary["stop_reason"] == "front_reached_far_wall"


def test_chain_resume_is_bit_identical(tmp_path):
    """The chain runs as a 1D system (integration.reduced_models): stopped at a
    checkpoint and resumed, it writes the same file as an uninterrupted run."""
    data = {"scene": {"kind": "chain", "n_particles": 300}, "target": {"delta0": 1e-3},
            "piston": {"speed_ratio": 5.0}, "dissipation": {"eta": 0.01},
            "checkpoint": {"every": 0}}
    cfg = cfgmod.validate(cfgmod.ShockConfig, data, "test")
    execute(cfg, tmp_path / "full.h5", cache_dir=tmp_path)
    from granshock_cli.experiment import source
    from granshock_cli.experiment.loop import PistonLoop
    from granshock_cli.experiment.plan import make_plan
    from granshock_cli.md.chain import ChainVerlet

    packing, _ = source.resolve(cfg, tmp_path)
    run = PistonLoop(cfg, packing, make_plan(cfg, packing), cfgmod.config_hash(cfg))
    assert isinstance(run.vv, ChainVerlet)
    run.start()

    class Stop(Exception):
        pass

    def stop_after(r, values):
        if r.recorder.n_records == 50:
            r.save_checkpoint(tmp_path / "half.h5.ckpt")
            raise Stop

    with pytest.raises(Stop):
        run.run(stop_after)
    execute(cfg, tmp_path / "half.h5", resume=True, cache_dir=tmp_path)
    files_equal(tmp_path / "full.h5", tmp_path / "half.h5")
