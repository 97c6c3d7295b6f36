"""The cost model's pieces against closed forms and hand-made cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.experiment import cost
from granshock_cli.experiment.plan import make_plan
from granshock_cli.scenes import build
from granshock_cli.scenes.geometry import PHI_JAMMED, PHI_JAMMED_3D
from granshock_cli.scenes.law import law_from, overlap_guess
from granshock_cli.sweep.dryrun import makespan


@pytest.mark.parametrize(("reach", "v", "t", "length"), [
    (10.0, 0.1, 500.0, 100.0),   # the boundary sweeps the box half-way through the run
    (10.0, 0.01, 500.0, 100.0),  # it never does
    (120.0, 0.1, 500.0, 100.0),  # everything active from the start
])
def test_active_fraction_is_the_mean_of_the_active_share(reach, v, t, length):
    times = np.linspace(0.0, t, 200001)
    want = np.minimum(1.0, (reach + v * times) / length).mean()
    assert cost.active_fraction(reach, v, t, length) == pytest.approx(want, abs=1e-5)


def test_the_estimated_box_holds_the_grains_at_the_jammed_density():
    cfg = cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "disordered",
                                                        "n_particles": 5000,
                                                        "aspect_ratio": 3.0}}, "t")
    est = cost.estimate_packing(cfg)
    # radii uniform in [0.4, 0.6]: <pi R^2> = pi (0.25 + 0.01/3)
    grains = 5000 * math.pi * (0.25 + 0.01 / 3.0)
    assert grains / est.box.area == pytest.approx(PHI_JAMMED, rel=1e-12)
    assert est.box.lx / est.box.ly == pytest.approx(3.0, rel=1e-12)
    assert est.diagnostics["delta0"] == 1e-3 and list(est.radius) == [0.4, 0.6]


def test_the_estimated_sphere_box_holds_the_spheres_at_their_jammed_density():
    """Spheres (scene.dimension 3): a box Lx x Ly x Ly holding <4/3 pi R^3> N at the
    spheres' jammed fraction, not the disks' (0.84 / 0.64 off: the check can fail),
    and a pressure target's overlap from the 3D guess (the 2D one differs)."""
    cfg = cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "disordered", "dimension": 3,
                                                        "n_particles": 5000,
                                                        "aspect_ratio": 3.0},
                                              "target": {"pressure": 1e-4}}, "t")
    est = cost.estimate_packing(cfg)
    # radii uniform in [0.4, 0.6]: <R^3> = (1 + p^2) / 8 with p = 0.2
    grains = 5000 * 4.0 / 3.0 * math.pi * (1.0 + 0.04) / 8.0
    assert est.box.dim == 3 and est.box.lz == est.box.ly
    assert grains / est.box.volume == pytest.approx(PHI_JAMMED_3D, rel=1e-12)
    assert est.box.lx / est.box.ly == pytest.approx(3.0, rel=1e-12)
    law = law_from(cfg)
    assert est.diagnostics["delta0"] == pytest.approx(overlap_guess(law, 1e-4, 3), rel=1e-15)
    assert overlap_guess(law, 1e-4, 3) != pytest.approx(overlap_guess(law, 1e-4, 2), rel=0.05)
    assert est.mass[0] == pytest.approx(4.0 / 3.0 * math.pi * 0.4**3, rel=1e-15)


def test_fire_iterations_from_the_documented_constants_and_the_stored_packing(jammed):
    """Hand-computed from the module's documented model (2.0e4 iterations at N = 1000,
    delta0 = 1e-3, as N^0.55 and delta0^-0.42): at N = 10^5, delta0 = 1e-5 it is
    2e4 x 100^0.97 = 1.7419e6. The stored jammed packing (N = 300, delta0 = 1e-3)
    took a measured 7175 iterations: the model (10314) must be within the factor 2
    the docstring gives for the scatter between random starts."""
    assert cost.fire_iterations(1000, 1e-3) == pytest.approx(2.0e4, rel=1e-12)
    assert cost.fire_iterations(100_000, 1e-5) == pytest.approx(1.7419e6, rel=1e-4)
    measured = jammed.diagnostics["fire_iterations"]
    assert 0.5 <= measured / cost.fire_iterations(jammed.n, jammed.diagnostics["delta0"]) <= 2.0
    # more grains and a packing nearer jamming both take more iterations
    sizes = [cost.fire_iterations(n, 1e-3) for n in (100, 1000, 10_000)]
    depths = [cost.fire_iterations(1000, d) for d in (1e-2, 1e-3, 1e-5)]
    assert sizes == sorted(sizes) and depths == sorted(depths)


def test_the_estimated_box_is_the_stored_packings_within_the_jammed_density_spread(jammed):
    """The estimate assumes phi = PHI_JAMMED; the stored packing of the same config
    has phi = 0.837 (0.7 % below it): the estimated area must be within 2 % of its box."""
    est = cost.estimate_packing(cfgmod.validate(cfgmod.PackConfig, jammed.config, "t"))
    assert est.box.area == pytest.approx(jammed.box.area, rel=0.02)
    assert est.n == jammed.n


def chain_cost(n, duration, activation):
    cfg = cfgmod.validate(cfgmod.ShockConfig, {
        "scene": {"kind": "chain", "n_particles": n}, "analysis": {"c0": "theory"},
        "integration": {"duration": duration}, "activation": {"enabled": activation}}, "t")
    packing = build(cfg.pack_config())
    plan = make_plan(cfg, packing)
    return cost.run_cost(cfg, plan, packing, plan.c0_theory, 30.0, 300.0)


def test_without_activation_the_cost_is_linear_in_grains_and_in_steps():
    """Every grain integrated at every step: twice the grains at a fixed duration is
    twice the work and the time; twice the duration is twice the steps (to the one
    step of rounding up) and twice the particle-steps."""
    base, wide, long = (chain_cost(200, 50.0, False), chain_cost(400, 50.0, False),
                        chain_cost(200, 100.0, False))
    assert wide.steps == base.steps and wide.seconds == pytest.approx(2 * base.seconds)
    assert wide.particle_steps == pytest.approx(2 * base.particle_steps, rel=1e-12)
    assert abs(long.steps - 2 * base.steps) <= 1
    assert long.particle_steps == pytest.approx(2 * base.particle_steps, rel=1.0 / base.steps)


def test_with_activation_a_short_run_costs_the_same_in_a_longer_box():
    """A run that ends before its activation boundary reaches the far wall integrates
    only the grains near the piston: doubling the box (and N) leaves its particle-steps
    unchanged (to the chain's end gaps, ~1e-5), and far below every grain at every step."""
    short, longer = chain_cost(200, 50.0, True), chain_cost(400, 50.0, True)
    assert longer.particle_steps == pytest.approx(short.particle_steps, rel=1e-4)
    assert short.particle_steps < 0.2 * 200 * short.steps


def test_makespan_of_a_small_graph():
    """Two workers, each paying a start-up of 1: a (3) then b (2, needs a) on one
    worker, c (4) on the other; d (1) needs b and c."""
    tasks = [("a", 3.0, ()), ("c", 4.0, ()), ("b", 2.0, ("a",)), ("d", 1.0, ("b", "c"))]
    # worker 1: a 0-4 (with start-up), b 4-6; worker 2: c 0-5; d after b and c: 6-7
    assert makespan(tasks, 2, 1.0) == pytest.approx(7.0)
    # one worker runs everything in order: 1 + 3 + 4 + 2 + 1
    assert makespan(tasks, 1, 1.0) == pytest.approx(11.0)


SPHERE_PACKINGS = [  # (N, delta0, FIRE iterations), benchmarks/NOTES.md
    (2000, 1e-3, 13914), (5000, 1e-3, 32994), (10000, 1e-3, 71342),
    (2000, 1e-2, 8147), (2000, 1e-4, 92138),
    *((20000, 1e-2, i) for i in (36573, 36323, 28838)),
    *((20000, 1e-3, i) for i in (83166, 96030, 74023)),
    *((20000, 1e-4, i) for i in (156752, 146043, 205627))]


@pytest.mark.parametrize(("n", "delta0", "measured"), SPHERE_PACKINGS)
def test_the_spheres_iteration_model_is_within_its_stated_factor_of_the_measured(
        n, delta0, measured):
    """The FIRE iterations of 14 sphere packings (benchmarks/NOTES.md, FIRE alone)
    against cost.FIRE_3D: within the 1.7x its comment states (1.75 allowed)."""
    model = cost.fire_iterations(n, delta0, 3)
    assert 1 / 1.75 < model / measured < 1.75


def test_the_spheres_model_prices_the_fig5_3d_packings_together():
    """Summed over make fig5-3d's nine packings the model is within 10 % (the
    sweep's dry run adds them up); the fit before them, N^1 delta0^-0.53 from
    1e4 at N = 1000, was 3x over and fails."""
    big = [(n, d, i) for n, d, i in SPHERE_PACKINGS if n == 20000]
    measured = sum(i for _, _, i in big)
    model = sum(cost.fire_iterations(n, d, 3) for n, d, _ in big)
    assert model / measured == pytest.approx(1.0, abs=0.1)
    before = sum(1e4 * (n / 1000) * (d / 1e-3) ** -0.53 for n, d, _ in big)
    assert before / measured > 2.5
