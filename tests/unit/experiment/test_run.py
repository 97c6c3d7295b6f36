"""The run loop's reduced models give the full model's observables; resume stays bit-identical."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError
from granshock_cli.experiment.plan import make_plan
from granshock_cli.experiment.run import ShockRun
from granshock_cli.md.chain import ChainVerlet
from granshock_cli.md.integrate import VelocityVerlet
from granshock_cli.scenes import build

# Series compared exactly, extensive (scaled by the grain count), and the rest.
EXACT = ("step", "time", "piston_position")
ENERGIES = ("kinetic_energy", "elastic_energy", "work", "dissipated")
FORCES = ("piston_force", "wall_force")


def shock_cfg(scene, **sets):
    data = {**scene, "checkpoint": {"every": 0}}
    data = cfgmod.apply_overrides(data, [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def chain_scene(n=300, delta0=1e-3):
    return {"scene": {"kind": "chain", "n_particles": n}, "target": {"delta0": delta0}}


def run(cfg, packing=None, on_record=None):
    packing = packing or build(cfg.pack_config())
    r = ShockRun(cfg, packing, make_plan(cfg, packing))
    r.start()
    return r, r.run(on_record)


def differences(ref, red, u_p, ratio=1.0) -> dict:
    """max |red - ref| of every recorded series and profile of two runs, each over a
    scale of its own kind; ``ratio``: N_ref / N_red, by which extensive records
    (energies, wall forces, counts) of the reduced run are multiplied."""
    a, b = ref.recorder.arrays(), red.recorder.arrays()
    assert a["series/step"].shape == b["series/step"].shape, "the runs stopped apart"
    work = np.abs(a["series/work"]).max()
    force = np.abs(a["series/piston_force"]).max()
    sigma = np.abs(a["profiles/sigma_xx"]).max()
    rho = np.abs(a["profiles/density"]).max()
    m = ref.packing.mass.mean()
    scales = {"front": ref.packing.box.lx, "u_x": u_p, "u_y": u_p, "temperature": m * u_p**2,
              "kinetic_xx": rho * u_p**2, "kinetic_yy": rho * u_p**2,
              **dict.fromkeys(ENERGIES, work), **dict.fromkeys(FORCES, force),
              **dict.fromkeys(("sigma_xx", "sigma_yy", "sigma_xy", "pressure"), sigma)}
    extensive = set(ENERGIES + FORCES) | {"n_active", "count"}
    out = {}
    for key, x in a.items():
        name = key.split("/")[-1]
        y = b[key] if key != "strips" else np.broadcast_to(b[key][:, :1], x.shape)
        y = y * ratio if name in extensive else y
        scale = scales.get(name, np.abs(x).max() or 1.0) if name not in EXACT else 1.0
        out[name if key.startswith("series") or key == "strips" else key] = float(
            np.abs(x - y).max() / scale)
    return out


def test_a_chain_runs_as_a_1d_system_unless_switched_off():
    cfg = shock_cfg(chain_scene(40))
    packing = build(cfg.pack_config())
    r = ShockRun(cfg, packing, make_plan(cfg, packing))
    assert isinstance(r.vv, ChainVerlet) and r.static_nl is None
    off = shock_cfg(chain_scene(40), **{"integration.reduced_models": False})
    assert isinstance(ShockRun(off, packing, make_plan(off, packing)).vv, VelocityVerlet)
    hexagonal = shock_cfg({"scene": {"kind": "hexagonal", "n_particles": 60}})
    hp = build(hexagonal.pack_config())
    assert isinstance(ShockRun(hexagonal, hp, make_plan(hexagonal, hp)).vv, VelocityVerlet)


def test_a_chain_off_its_line_is_refused():
    cfg = shock_cfg(chain_scene(40))
    packing = build(cfg.pack_config())
    packing.pos[5, 1] += 1e-3
    with pytest.raises(InputError, match="reduced_models: false"):
        ShockRun(cfg, packing, make_plan(cfg, packing))


CHAIN_CASES = [(3.0, 0.0), (30.0, 0.0), (10.0, 0.05)]


@pytest.mark.parametrize(("ratio", "eta"), CHAIN_CASES)
def test_the_1d_chain_records_what_the_2d_machinery_records(ratio, eta):
    """Every series and profile of a whole run, 1D against 2D (N = 300, ~25000
    steps). The two integrate the same equations; they differ in the rounding of
    the pair force ((f / r) dx against f) and of the dashpot, and a shocked chain
    amplifies such differences: measured up to 2.3e-10 of each quantity's scale
    (u_x at 30 u_P*; u_P for velocities, the piston's work for energies, ...),
    1e-15 at 3 u_P*. Tolerance 1e-8;
    counts, steps, times and the piston are exact."""
    sets = {"piston.speed_ratio": ratio, "dissipation.eta": eta}
    cfg = shock_cfg(chain_scene(), **sets)
    packing = build(cfg.pack_config())
    red = run(cfg, packing)[0]
    ref = run(shock_cfg(chain_scene(), **sets, **{"integration.reduced_models": False}),
              packing)[0]
    diff = differences(ref, red, red.plan.u_p)
    for key in ("step", "time", "piston_position", "n_active", "profiles/count"):
        assert diff[key] == 0.0, key
    worst = max(diff, key=diff.get)
    assert diff[worst] < 1e-8, (worst, diff[worst])
    assert red.vv.work > 0.0 and (red.vv.dissipated > 0.0) == (eta > 0.0)


def test_the_chain_comparison_sees_a_wrong_1d_force():
    """The test above can fail: the same run with the 1D bond prefactor off by 1e-6
    differs by 1.5e-4 of u_P in u_x (measured), 10^4 x the tolerance."""
    cfg = shock_cfg(chain_scene(), **{"piston.speed_ratio": 3.0})
    packing = build(cfg.pack_config())
    broken = ShockRun(cfg, packing, make_plan(cfg, packing))
    broken.vv.sys.bond_eps *= 1.0 + 1e-6
    broken.start()
    broken.run()
    ref = run(shock_cfg(chain_scene(), **{"piston.speed_ratio": 3.0,
                                          "integration.reduced_models": False}), packing)[0]
    diff = differences(ref, broken, broken.plan.u_p)
    assert max(diff.values()) > 1e-5


class Stop(Exception):
    pass


@pytest.mark.parametrize("reduced", [True, False])
def test_a_resumed_chain_run_is_bit_identical(tmp_path, reduced):
    """Stop at a checkpoint after 37 records, resume in a new run: every record
    and the final state equal an uninterrupted run's, bit for bit."""
    cfg = shock_cfg(chain_scene(200), **{"piston.speed_ratio": 5.0, "dissipation.eta": 0.01,
                                         "integration.reduced_models": reduced})
    packing = build(cfg.pack_config())
    full = run(cfg, packing)[0]
    ckpt = tmp_path / "run.ckpt"

    def stop_after(r, values):
        if r.recorder.n_records == 38:
            r.save_checkpoint(ckpt)
            raise Stop

    with pytest.raises(Stop):
        run(cfg, packing, stop_after)
    resumed = ShockRun(cfg, packing, make_plan(cfg, packing))
    resumed.restore_checkpoint(ckpt)
    resumed.run()
    a, b = full.recorder.arrays(), resumed.recorder.arrays()
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    for name in ("pos", "vel", "force"):
        assert np.array_equal(getattr(full.vv.sys, name), getattr(resumed.vv.sys, name))
    assert np.array_equal(full.vv.totals, resumed.vv.totals)
