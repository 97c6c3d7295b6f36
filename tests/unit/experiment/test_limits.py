"""The refusals of experiment.limits, each constructed, and its suggested fix admitted.

Every refusal is judged here on a config before its packing is built
(:func:`config_refusal`), as sweeps and ``shock`` do; the message must name the
key of the limit, and the value it suggests, pasted back, must be admitted (the
limit's other side). One packing-level case checks the plan says the same.
"""

from __future__ import annotations

import re

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import theory
from granshock_cli.errors import InputError
from granshock_cli.experiment.limits import (
    config_refusal,
    of_config,
    of_packing,
    refusal,
    rounded,
)
from granshock_cli.experiment.plan import make_plan
from granshock_cli.scenes import build

DISORDERED = {"kind": "disordered", "n_particles": 300, "aspect_ratio": 4.0}


def shock_cfg(scene=None, delta0=1e-5, alpha=2.5, **sets):
    data = {"scene": {**DISORDERED, **(scene or {})}, "target": {"delta0": delta0},
            "contact": {"alpha": alpha}, "checkpoint": {"every": 0}}
    data = cfgmod.apply_overrides(data, [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def suggested(why: str, pattern: str) -> float:
    return float(re.search(pattern, why).group(1))


def u_star(delta0, alpha=2.5):
    r, m, eps = theory.chain_parameters(alpha, "hertz", 1.0, "disk")
    return float(theory.crossover_speed(delta0, alpha=alpha, R=r, m=m, eps=eps))


def test_rounding_never_crosses_the_limit_it_states():
    """0.051816 to 4 figures is 0.05182 by nearest rounding: above an "at most"."""
    assert rounded(0.051816, 4, up=False) == "0.05181"
    assert rounded(0.051811, 4, up=True) == "0.05182"
    assert rounded(2.0, 3, up=True) == "2" and rounded(2.0, 3, up=False) == "2"


def test_speed_ratio_in_a_sonic_vacuum_is_refused_and_a_speed_is_not():
    for kind, n in (("chain", 100), ("hexagonal", 300)):
        scene = {"kind": kind, "n_particles": n}
        why = config_refusal(shock_cfg(scene, delta0=0.0, **{"piston.speed_ratio": 10}))
        assert "piston.speed_ratio = 10" in why and "sonic vacuum" in why
        assert "give piston.speed" in why
        assert config_refusal(shock_cfg(scene, delta0=0.0, **{"piston.speed": 0.01})) is None


@pytest.mark.parametrize("alpha", [2.0, 2.5, 3.0])
def test_a_piston_above_the_largest_overlap_is_refused_just_below_admitted(alpha):
    """The shocked overlap of the 1D theory against integration.max_overlap: 1 % above
    the largest speed refused, the speed the message suggests admitted."""
    r, m, eps = theory.chain_parameters(alpha, "hertz", 1.0, "disk")
    u_max = float(theory.piston_speed_from_overlap(0.1, 1e-5, alpha=alpha, R=r, m=m, eps=eps))
    why = config_refusal(shock_cfg(alpha=alpha, **{"piston.speed": 1.01 * u_max}))
    assert "integration.max_overlap = 0.1" in why and "piston.speed" in why
    fix = suggested(why, r"at most ([0-9.e+-]+) d/t")
    assert 0.999 * u_max <= fix <= u_max
    assert config_refusal(shock_cfg(alpha=alpha, **{"piston.speed": fix})) is None
    ratio = suggested(why, r"at most [0-9.e+-]+ d/t \(u_P/u_P\* = ([0-9.e+-]+)\)")
    assert config_refusal(shock_cfg(alpha=alpha, **{"piston.speed_ratio": ratio})) is None


def test_a_packing_already_at_the_largest_overlap_refuses_every_piston():
    why = config_refusal(shock_cfg(delta0=0.1, **{"piston.speed": 1e-9}))
    assert "target.delta0 = 0.1" in why and "already reaches integration.max_overlap" in why
    assert config_refusal(shock_cfg(delta0=0.1, **{"piston.speed": 1e-9,
                                                   "integration.max_overlap": 0.3})) is None
    assert config_refusal(shock_cfg(delta0=0.09, **{"piston.speed_ratio": 1e-3})) is None


def test_a_chain_too_short_for_the_fit_window_is_refused_and_its_fix_admitted():
    """N = 2 up: the message names scene.n_particles and the length that fits."""
    chain = {"kind": "chain", "n_particles": 2}
    why = config_refusal(shock_cfg(chain, **{"piston.speed_ratio": 10}))
    assert "scene.n_particles = 2" in why and "front-speed fit" in why
    n = int(suggested(why, r"scene\.n_particles to at least (\d+)"))
    assert config_refusal(shock_cfg({**chain, "n_particles": n},
                                    **{"piston.speed_ratio": 10})) is None
    # the boundary itself: 3 bins of window need Lx >= 18 d, 19 grains at delta0 = 1e-5
    assert config_refusal(shock_cfg({**chain, "n_particles": 18},
                                    **{"piston.speed_ratio": 10})) is not None
    assert config_refusal(shock_cfg({**chain, "n_particles": 19},
                                    **{"piston.speed_ratio": 10})) is None


def test_a_flat_box_is_refused_by_its_length_and_its_suggestions_fit():
    low = {"aspect_ratio": 0.25}
    why = config_refusal(shock_cfg(low, **{"piston.speed_ratio": 10}))
    assert "scene.aspect_ratio = 0.25" in why and "front-speed fit" in why
    n = int(suggested(why, r"scene\.n_particles to about (\d+)"))
    assert config_refusal(shock_cfg({**low, "n_particles": n},
                                    **{"piston.speed_ratio": 10})) is None


def test_a_box_too_low_for_the_neighbour_list_is_refused_before_it_is_built():
    """Aspect ratio 50 at N = 300: Ly ~ 2.3 d at phi_initial, below 2 (2 R_max + skin)."""
    tall = {"aspect_ratio": 50.0}
    cfg = shock_cfg(tall, **{"piston.speed_ratio": 10})
    why = config_refusal(cfg)
    assert "scene.aspect_ratio = 50" in why and "periodic height" in why
    with pytest.raises(InputError, match="periodic height"):
        build(cfg.pack_config())
    ar = suggested(why, r"scene\.aspect_ratio to at most ([0-9.]+)")
    n = int(suggested(why, r"scene\.n_particles to at least about (\d+)"))
    assert config_refusal(shock_cfg({"aspect_ratio": ar}, **{"piston.speed_ratio": 10})) is None
    assert config_refusal(shock_cfg({**tall, "n_particles": n},
                                    **{"piston.speed_ratio": 10})) is None


def test_a_piston_too_weak_for_the_residual_forces_is_refused():
    """A loose packing (force_tol 1e-4, residual ~ 2.5e-5 of a contact force expected)
    at delta0 = 1e-5: its drift over a weak run (~1e-9 d/t) is above u_P / 2 at 1e-3
    u_P* (6e-10 d/t); at the suggested speed it is not; the default tolerance admits
    the same piston."""
    loose = {"minimize.force_tol": 1e-4}
    why = config_refusal(shock_cfg(**loose, **{"piston.speed_ratio": 1e-3}))
    assert "too weak for this packing" in why and "minimize.force_tol" in why
    u_min = suggested(why, r"to at least ([0-9.e+-]+) d/t")
    assert u_min > 0.5e-3 * u_star(1e-5)
    assert config_refusal(shock_cfg(**loose, **{"piston.speed": u_min})) is None
    assert config_refusal(shock_cfg(**{"piston.speed_ratio": 1e-3})) is None


def test_the_estimate_before_building_is_lenient_against_the_packing_itself():
    """A point admitted up front must not be refused by the plan for its estimate's
    sake: the config's box and residual are estimates with slack, so the packing's
    own numbers refuse no less (a chain: its box is the lattice's, the walls' overlap
    set to delta0, off by 2e-5 d from the built walls')."""
    cfg = shock_cfg({"kind": "chain", "n_particles": 19}, **{"piston.speed_ratio": 10})
    packing = build(cfg.pack_config())
    est, own = of_config(cfg), of_packing(packing)
    assert est.lx == pytest.approx(own.lx, abs=1e-4)
    assert est.residual_force <= own.residual_force or own.residual_force < 1e-20
    assert refusal(cfg, own) is None
    make_plan(cfg, packing)
    short = shock_cfg({"kind": "chain", "n_particles": 18}, **{"piston.speed_ratio": 10})
    with pytest.raises(InputError, match=r"scene\.n_particles = 18"):
        make_plan(short, build(short.pack_config()))


def test_a_sphere_packing_too_short_gets_the_3d_scaling_in_its_suggestion():
    """The fcc crystal of 24 layers x 3 x 3 cells (N = 432, 17.2 d) from its file's
    numbers: the suggested N and aspect ratio, with the box length they imply on a
    square section (Lx ~ (N aspect^2)^(1/3)), fit the window; the disks' suggestion
    (N scale^2, Lx ~ sqrt(N aspect)) taken in 3D still leaves the box too short."""
    from dataclasses import replace

    from granshock_cli.experiment.limits import window_refusal
    from tests.unit.experiment.fcc3d import fcc_packing

    packing = fcc_packing(nx=24, n=3, with_moduli=False)
    cfg = cfgmod.validate(cfgmod.ShockConfig, {"packing": "p.h5", "checkpoint": {"every": 0}},
                          "test")
    s = of_packing(packing)
    assert s.dim == 3
    why = window_refusal(cfg, s)
    assert "(N x aspect_ratio^2)^(1/3)" in why
    n = suggested(why, r"scene\.n_particles to about (\d+)")
    aspect = suggested(why, r"scene\.aspect_ratio to about ([\d.]+)")
    longer = replace(s, n=int(n), lx=s.lx * (n / s.n) ** (1 / 3))
    assert window_refusal(cfg, longer) is None
    assert window_refusal(cfg, replace(s, lx=s.lx * (aspect / s.aspect_ratio) ** (2 / 3))) is None
    n_2d = s.n * (n / s.n) ** (2 / 3)  # the disks' N scale^2 for the same shortfall
    assert window_refusal(cfg, replace(s, n=int(n_2d), lx=s.lx * (n_2d / s.n) ** (1 / 3)))
