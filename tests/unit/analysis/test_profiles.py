"""Binned profiles on grains placed by hand and on flows with known moments."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.analysis.profiles import bin_edges, bin_index, profiles, strip_velocity


def test_bin_edges_cover_the_interval_with_about_the_width():
    np.testing.assert_allclose(bin_edges(0.0, 10.0, 3.0), [0.0, 10 / 3, 20 / 3, 10.0])
    np.testing.assert_allclose(bin_edges(2.0, 2.5, 1.0), [2.0, 2.5])  # never fewer than one


def test_grains_outside_the_edges_go_to_the_end_bins():
    edges = np.array([0.0, 2.0, 4.0])
    np.testing.assert_array_equal(bin_index(np.array([-0.1, 0.0, 1.99, 2.0, 4.0, 4.5]), edges),
                                  [0, 0, 0, 1, 1, 1])


def hand_placed():
    """Three grains in two 2 d x 3 d bins (area 6).

    bin 0: m = 1 at v = (1, 0) and m = 3 at v = (3, 2): momentum (10, 6) over mass 4,
    so u = (2.5, 1.5); fluctuations (-1.5, -1.5) and (0.5, 0.5), kinetic energy
    1/2 (1 x 4.5 + 3 x 0.5) = 3 over 2 grains x 2 dof: T = 0.75; sum m dvx^2 = 3.
    Virials (W_xx, W_yy, W_xy) = (0.6, 0.3, 0.06) and (1.2, 0.6, -0.06); contacts 2
    and 3 with overlap sums 0.004 and 0.011: mean overlap 0.015 / 5 = 0.003.
    bin 1: one grain of m = 2 at v = (-1, 1), no contact; its y = 4.2 wraps to 1.2.
    """
    pos = np.array([[0.5, 0.5], [1.5, 2.5], [3.0, 4.2]])
    vel = np.array([[1.0, 0.0], [3.0, 2.0], [-1.0, 1.0]])
    mass = np.array([1.0, 3.0, 2.0])
    radius = np.array([0.5, 0.5, 0.4])
    grain = np.array([[0.1, 0.6, 0.3, 0.06, 2, 0, 0.004],
                      [0.2, 1.2, 0.6, -0.06, 3, 0, 0.011],
                      [0.3, 0.0, 0.0, 0.0, 0, 1, 0.0]])
    return pos, vel, radius, mass, grain, np.array([0.0, 2.0, 4.0]), 3.0


def test_profiles_of_grains_placed_by_hand():
    prof = profiles(*hand_placed())
    expected = {
        "count": [2, 1], "density": [4 / 6, 2 / 6], "u_x": [2.5, -1.0], "u_y": [1.5, 1.0],
        "packing_fraction": [2 * np.pi * 0.25 / 6, np.pi * 0.16 / 6],
        "temperature": [0.75, 0.0], "kinetic_xx": [3.0 / 6, 0.0], "kinetic_yy": [3.0 / 6, 0.0],
        "sigma_xx": [1.8 / 6, 0.0], "sigma_yy": [0.9 / 6, 0.0], "sigma_xy": [0.0, 0.0],
        "pressure": [1.35 / 6, 0.0], "overlap": [0.003, 0.0], "elastic_energy": [0.3 / 6, 0.05],
    }
    assert set(prof) == set(expected)
    for name, values in expected.items():
        np.testing.assert_allclose(prof[name], values, rtol=1e-12, atol=1e-15, err_msg=name)


def test_strip_velocity_of_grains_placed_by_hand():
    """Three strips of height 1: grain 0 in strip 0, grain 1 in strip 2, grain 2
    (y = 4.2, periodic) in strip 1; empty cells read 0."""
    pos, vel, _, mass, _, edges, ly = hand_placed()
    np.testing.assert_allclose(strip_velocity(pos, vel, mass, edges, ly, 3),
                               [[1.0, 0.0], [0.0, -1.0], [3.0, 0.0]])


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
    np.testing.assert_allclose(strip_velocity(pos, vel, mass, edges, 10.0, 4), 2e-3)


def test_temperature_of_a_thermal_gas():
    """Gaussian velocities of variance s^2 per component about a drift: T = m s^2 / 2
    per dof. 2e5 grains: the sample variance has a relative error sqrt(2 / 4e5) =
    0.2 %, so 1 % is five standard errors."""
    rng = np.random.default_rng(4)
    n = 200_000
    pos = np.column_stack([rng.uniform(0, 10, n), rng.uniform(0, 10, n)])
    s = 1e-3
    vel = rng.normal(scale=s, size=(n, 2)) + np.array([5e-3, 0.0])
    prof = profiles(pos, vel, np.full(n, 0.5), np.ones(n), np.zeros((n, 7)),
                    bin_edges(0, 10, 10.0), 10.0)
    assert prof["temperature"][0] == pytest.approx(0.5 * s**2, rel=0.01)
    assert prof["kinetic_xx"][0] == pytest.approx(n * s**2 / 100.0, rel=0.01)
