"""Each analysis function on synthetic data with a known answer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.front import front_position, strip_fronts
from granshock_cli.analysis.profiles import bin_edges, profiles, strip_velocity
from granshock_cli.analysis.roughness import plateau, roughness_series
from granshock_cli.analysis.run import wall_approach_index
from granshock_cli.analysis.shape import (
    comoving_profile,
    fit_profile,
    front_model,
    width_and_asymmetry,
)
from granshock_cli.analysis.speed import fit_front_speed


def ar1(n, sigma, rho, rng):
    e = np.zeros(n)
    for i in range(1, n):
        e[i] = rho * e[i - 1] + rng.normal(scale=sigma * math.sqrt(1 - rho**2))
    return e


def test_front_position_interpolates_the_half_crossing():
    x = np.arange(0.5, 100.0)
    u = 1e-3 / (1 + np.exp(0.7 * (x - 41.3)))
    assert front_position(x, u, 1e-3) == pytest.approx(41.3, abs=0.05)  # linear interp of a tanh
    assert front_position(x, np.zeros_like(x), 1e-3) == x[0]
    strips = np.stack([1e-3 / (1 + np.exp(0.7 * (x - c))) for c in (30.0, 35.0)])
    np.testing.assert_allclose(strip_fronts(x, strips, 1e-3), [30.0, 35.0], atol=0.05)


def test_speed_fit_recovers_speed_and_honest_error():
    """x = 3 + 0.2 t + AR(1) noise: v within 3 sigma, and sigma not underestimated."""
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(40):
        t = np.linspace(0, 500, 300)
        x = 3 + 0.2 * t + ar1(300, 0.5, 0.8, rng)
        fit = fit_front_speed(t, x, x_min=0.0, x_max=1e9)
        hits += abs(fit.v_s - 0.2) <= 2 * fit.v_s_err
        assert fit.steady
    # a 2-sigma interval should cover ~95 %; the AR(1) correction keeps it honest
    assert hits >= 32


def test_speed_fit_drops_the_transient_and_flags_unsteady_fronts():
    t = np.linspace(0, 400, 400)
    # accelerating start (x ~ t^2 / 400 for t < 100), then steady at 0.5
    x = np.where(t < 100, t**2 / 400, 25 + 0.5 * (t - 100))
    fit = fit_front_speed(t, x, x_min=0.0, x_max=1e9)
    # a few points of the bend may pass the 3-sigma test; they bias v by < 1e-4
    assert fit.v_s == pytest.approx(0.5, rel=1e-4)
    assert fit.t_start >= 90.0
    accelerating = fit_front_speed(t, 1e-3 * t**2, x_min=0.0, x_max=1e9)
    assert not accelerating.steady


def test_speed_fit_respects_exclusions_and_needs_points():
    t = np.arange(50.0)
    assert fit_front_speed(t, t, x_min=0, x_max=5) is None  # < 8 points in the window
    fit = fit_front_speed(t, t, x_min=10, x_max=30)
    assert fit.t_start >= 10 and fit.t_end <= 30


@pytest.mark.parametrize("p", [0.2, 1.0])
def test_width_and_asymmetry_of_a_symmetric_front(p):
    x = np.linspace(-200, 200, 40001)
    w, q = width_and_asymmetry(x, front_model(x, 1.0, 0.0, p), 1.0)
    assert w == pytest.approx(4.0 / p, rel=1e-4)  # max slope of a logistic is u_P p / 4
    assert q == pytest.approx(1.0, rel=1e-4)


def test_asymmetry_of_a_slowly_relaxing_front():
    """Two terms with different rates: u_P - u decays like exp(p_small X) behind,
    u like exp(-p_large X) ahead, so Q < 1 (the paper's strong shocks)."""
    x = np.linspace(-400, 400, 80001)
    _, q = width_and_asymmetry(x, front_model(x, 1.0, 0.0, 0.1, 2.0), 1.0)
    assert q < 0.5


@pytest.mark.parametrize(("p", "terms"), [((0.4,), 1), ((0.15, 0.6, 2.0), 3)])
def test_profile_fit_recovers_the_model(p, terms):
    rng = np.random.default_rng(1)
    x = np.arange(-80.0, 60.0, 0.5)
    u_p = 2e-3
    u = front_model(x, u_p, 3.0, *p) + rng.normal(scale=1e-3 * u_p, size=x.size)
    fit = fit_profile(x, u, u_p, terms)
    true_w, true_q = width_and_asymmetry(np.linspace(-80, 60, 20001),
                                         front_model(np.linspace(-80, 60, 20001), u_p, 3.0, *p),
                                         u_p)
    assert fit.converged
    assert fit.residual_rms == pytest.approx(1e-3 * u_p, rel=0.2)  # fits down to the noise
    assert fit.width == pytest.approx(true_w, rel=0.02)
    assert fit.asymmetry == pytest.approx(true_q, rel=0.05)


def test_comoving_average_recovers_a_travelling_profile():
    centres = np.arange(0.5, 200.0)
    shape = lambda X: 1e-3 / (1 + np.exp(0.5 * X))  # noqa: E731
    fronts = 20.0 + 0.3 * np.arange(0, 400, 10)
    profs = [shape(centres - f) for f in fronts]
    grid, mean, cnt = comoving_profile(centres, profs, fronts, range(len(fronts)),
                                       lambda k: 0.0, 200.0, 0.5, behind=15, ahead=20)
    # linear interpolation on 1 d bins: error <= h^2/8 max|u''| = 3e-6 here
    np.testing.assert_allclose(mean, shape(grid), atol=4e-6)
    assert cnt.min() > 0


def test_roughness_of_known_fronts():
    rng = np.random.default_rng(2)
    strips = 50 + rng.normal(scale=2.5, size=(300, 400))
    series = roughness_series(strips)
    assert plateau(series, list(range(100, 300))) == pytest.approx(2.5, rel=0.02)
    assert np.all(roughness_series(strips[:, :1]) == 0)


def test_wall_approach_is_detected_from_the_wall_force():
    piston = np.linspace(1.0, 2.0, 100)
    wall = np.ones(100)
    wall[70:] += 0.2 * (1 + np.arange(30))
    assert wall_approach_index({"piston_force": piston, "wall_force": wall}, 0.05) == 70
    assert wall_approach_index({"piston_force": piston, "wall_force": np.ones(100)}, 0.05) == 100


def test_profiles_on_a_uniform_flow():
    """Every grain at velocity (u, w): u_x = u, temperature 0, density = mass / area."""
    rng = np.random.default_rng(3)
    n = 2000
    pos = np.column_stack([rng.uniform(0, 50, n), rng.uniform(0, 10, n)])
    vel = np.tile([2e-3, -1e-4], (n, 1))
    radius = np.full(n, 0.5)
    mass = np.pi * radius**2
    grain = np.zeros((n, 7))
    grain[:, 1] = 1e-3  # W_xx per grain
    edges = bin_edges(0.0, 50.0, 5.0)
    prof = profiles(pos, vel, radius, mass, grain, edges, 10.0)
    np.testing.assert_allclose(prof["u_x"], 2e-3)
    np.testing.assert_allclose(prof["u_y"], -1e-4)
    np.testing.assert_allclose(prof["temperature"], 0.0, atol=1e-20)
    assert prof["count"].sum() == n
    np.testing.assert_allclose(prof["sigma_xx"] * 50.0, prof["count"] * 1e-3)
    np.testing.assert_allclose(prof["density"], prof["count"] * mass[0] / 50.0)
    us = strip_velocity(pos, vel, mass, edges, 10.0, 4)
    np.testing.assert_allclose(us, 2e-3)


def test_temperature_of_a_thermal_gas():
    """Gaussian velocities of variance s^2 per component: T = m s^2 / 2 per dof."""
    rng = np.random.default_rng(4)
    n = 200_000
    pos = np.column_stack([rng.uniform(0, 10, n), rng.uniform(0, 10, n)])
    s = 1e-3
    vel = rng.normal(scale=s, size=(n, 2)) + np.array([5e-3, 0.0])
    mass = np.ones(n)
    prof = profiles(pos, vel, np.full(n, 0.5), mass, np.zeros((n, 7)),
                    bin_edges(0, 10, 10.0), 10.0)
    assert prof["temperature"][0] == pytest.approx(0.5 * s**2, rel=0.01)
    assert prof["kinetic_xx"][0] == pytest.approx(n * s**2 / 100.0, rel=0.01)
