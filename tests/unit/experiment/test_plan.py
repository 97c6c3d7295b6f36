"""What a shock run decides before its first step: dt, duration, records, refusals."""

from __future__ import annotations

import math

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import theory
from granshock_cli.errors import InputError
from granshock_cli.experiment.limits import of_packing, refusal
from granshock_cli.experiment.loop import PistonLoop
from granshock_cli.experiment.plan import c0_ratio, make_plan
from granshock_cli.md.contact import ContactLaw
from granshock_cli.scenes import build
from tests.unit.experiment.fcc3d import fcc_speed

N_CHAIN = 80


def chain(delta0=1e-3, mass="disk"):
    cfg = cfgmod.validate(cfgmod.PackConfig, {
        "scene": {"kind": "chain", "n_particles": N_CHAIN}, "target": {"delta0": delta0},
        "contact": {"mass": mass}}, "test")
    return build(cfg)


def shock_cfg(**sets):
    data = cfgmod.apply_overrides({"packing": "unused.h5", "checkpoint": {"every": 0}},
                                  [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def run(cfg, packing):
    plan = make_plan(cfg, packing)
    r = PistonLoop(cfg, packing, plan)
    r.start()
    return plan, r.run()


def test_auto_dt_resolves_the_stiffest_contact_the_run_sees():
    """The plan predicts the stiffest overlap from the 1D theory (times
    overlap_factor); the chain is that theory's own system, so the largest overlap
    the run meets must lie between the theory's delta_S and the prediction."""
    packing = chain()
    plan, out = run(shock_cfg(**{"piston.speed_ratio": 10.0}), packing)
    seen = max(out.recorder.series["max_overlap"])
    assert plan.delta_s_theory * 0.9 < seen <= plan.delta_stiff
    assert out.recorder.energy_balance_error() < 1e-5


def test_auto_dt_adapts_to_the_piston():
    """A strong shock under the weak shock's dt integrates visibly worse: the
    step must shrink as the contacts stiffen (error ~ dt^2 k)."""
    packing = chain()
    weak, _ = run(shock_cfg(**{"piston.speed_ratio": 1.0}), packing)
    strong_cfg = shock_cfg(**{"piston.speed_ratio": 100.0})
    strong, s_out = run(strong_cfg, packing)
    assert strong.dt < 0.5 * weak.dt
    fixed = shock_cfg(**{"piston.speed_ratio": 100.0, "integration.dt": weak.dt})
    _, f_out = run(fixed, packing)
    e_auto, e_fixed = s_out.recorder.energy_balance_error(), f_out.recorder.energy_balance_error()
    assert e_fixed > 3.0 * e_auto


def test_an_explicit_duration_is_integrated_exactly():
    packing = chain()
    cfg = shock_cfg(**{"piston.speed": 1e-3, "integration.duration": 37.3,
                       "integration.dt": 0.01})
    plan, out = run(cfg, packing)
    assert plan.expected_steps == math.ceil(37.3 / 0.01)
    assert out.vv.step == round(37.3 / 0.01) and out.stop_reason == "duration"


def test_auto_duration_stops_near_the_far_wall():
    packing = chain()
    cfg = shock_cfg(**{"piston.speed_ratio": 3.0, "integration.front_margin": 0.2})
    plan, out = run(cfg, packing)
    assert out.stop_reason == "front_reached_far_wall"
    front = out.recorder.series["front"]
    assert front[-1] >= plan.stop_front > front[-2]
    assert plan.stop_front == pytest.approx(packing.box.x_hi - 0.2 * packing.box.lx)
    # about n_records records over the run (the theory's v_S sets the cadence)
    assert 0.5 * 200 < out.recorder.n_records < 2 * 200


def test_crossover_speed_follows_the_mass_model():
    """u_P* ~ c0 delta0 ~ m^(-1/2): spheres of the same radius are lighter by 2/3."""
    disk = make_plan(shock_cfg(), chain(mass="disk"))
    sphere = make_plan(shock_cfg(), chain(mass="sphere"))
    assert sphere.u_star / disk.u_star == pytest.approx(math.sqrt(1.5), rel=1e-12)
    assert sphere.c0_theory / disk.c0_theory == pytest.approx(math.sqrt(1.5), rel=1e-12)


def test_refusal_names_the_limit_and_the_keys():
    packing = chain()
    subject = of_packing(packing)
    slow = shock_cfg(**{"piston.speed": 1e-3})
    assert refusal(slow, subject) is None
    fast = shock_cfg(**{"piston.speed": 0.2})
    why = refusal(fast, subject)
    assert "piston.speed" in why and "integration.max_overlap" in why
    with pytest.raises(InputError, match=r"integration\.max_overlap"):
        make_plan(fast, packing)
    # raising the limit is the documented way out
    ok = shock_cfg(**{"piston.speed": 0.2, "integration.max_overlap": 0.5})
    assert refusal(ok, subject) is None


def test_speed_ratio_has_no_meaning_in_a_sonic_vacuum():
    packing = chain(delta0=0.0)
    with pytest.raises(InputError, match=r"piston\.speed_ratio"):
        make_plan(shock_cfg(**{"piston.speed_ratio": 2.0}), packing)
    assert make_plan(shock_cfg(**{"piston.speed": 1e-3}), packing).u_star == 0.0


@pytest.mark.parametrize("delta0", [1e-4, 1e-3, 1e-2])
def test_fcc_sound_ratio_is_the_lattice_sums(delta0):
    """An fcc packing without measured moduli is planned with sqrt(C11 / rho) of its
    lattice sums (tests/unit/experiment/fcc3d.py) over the chain's c0: 1 to O(delta0),
    not the disordered packings' 0.63."""
    law = ContactLaw()
    eps = float(law.pair_eps(0.5, 0.5))
    mass = math.pi / 6.0
    chain = float(theory.sound_speed(delta0, alpha=law.alpha, R=0.5, m=mass, eps=eps))
    assert fcc_speed(law, delta0, mass) / chain == pytest.approx(c0_ratio("fcc"),
                                                                 rel=2 * delta0)
    assert c0_ratio("fcc") != c0_ratio("disordered")
