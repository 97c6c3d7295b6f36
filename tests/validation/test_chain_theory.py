"""Slow physics validation (make validate): simulation against the paper's theory
on the theory's own system, the chain, and the paper's claims at larger N.

References: the mass and momentum jump conditions of Sec. IV with the chain's
exact density rho = m / (2R - delta) (theory.shock_speed(exact_density=True));
the dashpot conserves both (App. B), and damping above the critical viscosity
makes the shock steady, so the measured front speed must match it.
"""

from __future__ import annotations

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import theory
from granshock_cli.experiment.pipeline import shock as execute

pytestmark = pytest.mark.slow


def chain_run(tmp_path, delta0, u_p, n=3000):
    r, m, eps = theory.chain_parameters(2.5, "hertz")
    v_th = float(theory.shock_speed(u_p, delta0, R=r, m=m, eps=eps, exact_density=True))
    eta = 3.0 * m * float(theory.critical_viscosity(v_th, delta0, R=r, m=m, eps=eps))
    data = {"scene": {"kind": "chain", "n_particles": n}, "target": {"delta0": delta0},
            "piston": {"speed": u_p}, "dissipation": {"eta": eta},
            "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}
    cfg = cfgmod.validate(cfgmod.ShockConfig, data, "validation")
    summary = execute(cfg, tmp_path / "chain.h5", cache_dir=tmp_path)
    return summary, v_th


@pytest.mark.parametrize(("delta0", "ratio"), [(1e-3, 0.5), (1e-3, 10.0), (1e-3, 100.0),
                                               (1e-2, 3.0)])
def test_chain_shock_speed_matches_the_jump_conditions(tmp_path, delta0, ratio):
    u_p = ratio * float(theory.crossover_speed(delta0))
    s, v_th = chain_run(tmp_path, delta0, u_p)
    assert s["steady"]
    # the steady front of a damped chain obeys the jump conditions exactly; 0.5 %
    # covers the binning of the front and the fit's statistical error (~0.1 %)
    assert s["v_S"] == pytest.approx(v_th, rel=5e-3)
    assert s["u_behind"] == pytest.approx(u_p, rel=5e-3)


def test_sonic_vacuum_chain(tmp_path):
    """delta0 = 0: no linear sound, v_S = 2R sqrt(eps/m) delta_S^(1/4) (Sec. IV)."""
    s, v_th = chain_run(tmp_path, 0.0, 1e-3)
    assert s["v_S"] == pytest.approx(v_th, rel=5e-3)
    r, m, eps = theory.chain_parameters(2.5, "hertz")
    d_s = float(theory.shocked_overlap(1e-3, 0.0, R=r, m=m, eps=eps, exact_density=True))
    assert s["delta_S"] == pytest.approx(d_s, rel=0.01)


def test_disordered_flow_behind_the_front_is_the_piston_speed(tmp_path):
    """At 250 d the mean velocity behind the front is u_P to 2 % (the paper's Fig. 2b)."""
    data = {"scene": {"kind": "disordered", "n_particles": 6000, "aspect_ratio": 12.0,
                      "seed": 7},
            "piston": {"speed_ratio": 10.0}, "analysis": {"c0": "theory"},
            "checkpoint": {"every": 0}}
    cfg = cfgmod.validate(cfgmod.ShockConfig, data, "validation")
    s = execute(cfg, tmp_path / "dis.h5", cache_dir=tmp_path)
    # the front speed is well defined (its two half-windows agree within 5 % of v_S);
    # whether it is steady on the scale of M - 1 is not what this test is about
    assert abs(s["steady_drift"]) < 0.05 * s["v_S"]
    assert s["u_behind"] == pytest.approx(s["piston_speed"], rel=0.02)
    assert abs(s["mass_residual"]) < 0.01
