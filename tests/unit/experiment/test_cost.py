"""The cost model's pieces against closed forms and hand-made cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.experiment import cost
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
    assert grains / est.box.area == pytest.approx(cost.PHI_JAMMED, rel=1e-12)
    assert est.box.lx / est.box.ly == pytest.approx(3.0, rel=1e-12)
    assert est.diagnostics["delta0"] == 1e-3 and list(est.radius) == [0.4, 0.6]


def test_fire_iterations_grow_towards_jamming_and_with_size():
    base = cost.fire_iterations(1000, 1e-3)
    assert base == pytest.approx(cost.FIRE_ITERATIONS)
    assert cost.fire_iterations(1000, 1e-5) == pytest.approx(
        base * 100.0 ** -cost.FIRE_DELTA_EXPONENT)
    assert cost.fire_iterations(10000, 1e-3) > base


def test_makespan_of_a_small_graph():
    """Two workers, each paying a start-up of 1: a (3) then b (2, needs a) on one
    worker, c (4) on the other; d (1) needs b and c."""
    tasks = [("a", 3.0, ()), ("c", 4.0, ()), ("b", 2.0, ("a",)), ("d", 1.0, ("b", "c"))]
    # worker 1: a 0-4 (with start-up), b 4-6; worker 2: c 0-5; d after b and c: 6-7
    assert makespan(tasks, 2, 1.0) == pytest.approx(7.0)
    # one worker runs everything in order: 1 + 3 + 4 + 2 + 1
    assert makespan(tasks, 1, 1.0) == pytest.approx(11.0)
