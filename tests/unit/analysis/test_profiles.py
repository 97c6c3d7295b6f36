"""Binned profiles on grains placed by hand and on flows with known moments."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from granshock_cli.analysis.profiles import (
    bin_edges,
    bin_index,
    disk_area_below,
    profiles,
    split_totals,
    strip_velocity,
)
from tests.naive import area_split


def chord(x, r):
    """Length of the chord of a disk of radius r at distance x from its centre."""
    return 2.0 * math.sqrt(max(r * r - x * x, 0.0))


def quad_area(a, b, x0, r):
    """Area of a disk (centre x0, radius r) between the lines x = a and x = b, by quadrature."""
    a, b = max(a, x0 - r), min(b, x0 + r)
    if b <= a:
        return 0.0
    return quad(lambda x: chord(x - x0, r), a, b, epsabs=1e-14, epsrel=1e-13)[0]


@pytest.mark.parametrize("r", [0.4, 0.5, 0.6])
def test_disk_area_below_a_line_against_quadrature(r):
    """The segment integral against quad of the chord 2 sqrt(R^2 - x^2), including
    the limits 0, half and the whole disk and the lines beyond the disk."""
    for s in (-2.0, -r, -0.37 * r, 0.0, 0.05, 0.9 * r, r, 3.0, -np.inf, np.inf):
        expected = quad_area(-np.inf, s, 0.0, r) if math.isfinite(s) else (
            0.0 if s < 0 else math.pi * r * r)
        assert disk_area_below(s, r) == pytest.approx(expected, rel=1e-12, abs=1e-15), s
    assert disk_area_below(0.0, r) == pytest.approx(0.5 * math.pi * r * r, rel=1e-15)


def test_a_disk_straddling_a_bin_edge():
    """A disk of R = 0.5 whose centre is 0.2 right of the edge at x = 2: the part left
    of the edge is the circular segment of height R - 0.2, R^2 acos(d/R) - d sqrt(R^2 - d^2)
    with d = 0.2 (the textbook form, not the module's asin form); the rest is in bin 2."""
    r, d = 0.5, 0.2
    segment = r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)
    per_bin, _ = split_totals(np.array([2.0 + d]), np.array([r]), np.array([1.0]),
                              np.arange(0.0, 6.0))
    np.testing.assert_allclose(per_bin, [0.0, segment, math.pi * r * r - segment, 0.0, 0.0],
                               rtol=1e-13, atol=1e-16)


def test_the_split_on_uneven_bins_matches_quadrature_and_conserves_area():
    """300 disks, random centres and radii (some beyond the edges, the end bins take
    those parts), uneven bins down to 0.05 d so one disk spans up to ~25 bins: each
    bin's area against quad, each disk's total against pi R^2 to rounding."""
    rng = np.random.default_rng(7)
    edges = np.cumsum(np.r_[0.0, rng.uniform(0.05, 1.5, 30)])
    x = rng.uniform(-0.5, edges[-1] + 0.5, 300)
    r = rng.uniform(0.4, 0.6, 300)
    inner = np.r_[-np.inf, edges[1:-1], np.inf]
    for i in range(0, 300, 15):  # one disk at a time: its own split
        per_bin, _ = split_totals(x[i:i + 1], r[i:i + 1], np.ones(1), edges)
        assert per_bin.sum() == pytest.approx(math.pi * r[i] ** 2, rel=1e-13)
        expected = [quad_area(inner[j], inner[j + 1], x[i], r[i]) for j in range(30)]
        np.testing.assert_allclose(per_bin, expected, rtol=1e-10, atol=1e-13)
    total, _ = split_totals(x, r, np.ones(300), edges)
    assert total.sum() == pytest.approx(math.pi * np.sum(r**2), rel=1e-13)


def test_packing_fraction_and_density_sum_to_the_grains_whatever_the_bins():
    """sum_bins phi x bin area = sum pi R^2 and sum_bins rho x bin area = sum m, for
    bins of 0.3 d (disks over 4 bins) and of 7 d."""
    rng = np.random.default_rng(8)
    n = 500
    pos = np.column_stack([rng.uniform(0, 40, n), rng.uniform(0, 5, n)])
    radius = rng.uniform(0.4, 0.6, n)
    mass = 4.0 / 3.0 * np.pi * radius**3  # a mass model that is not the area
    for width in (0.3, 7.0):
        edges = bin_edges(0.0, 40.0, width)
        prof = profiles(pos, np.zeros((n, 2)), radius, mass, np.zeros((n, 7)), edges, 5.0)
        cell = np.diff(edges) * 5.0
        assert (prof["packing_fraction"] * cell).sum() == pytest.approx(
            np.sum(np.pi * radius**2), rel=1e-13)
        assert (prof["density"] * cell).sum() == pytest.approx(mass.sum(), rel=1e-13)


def test_density_moves_continuously_with_a_grain():
    """The derivative of a bin's area in the centre position is the chord at its left
    edge minus the chord at its right edge (the area flux through the edges): a
    centred finite difference of the profile against it. Centre binning would jump."""
    edges = np.array([0.0, 1.0, 2.0, 3.0])
    r, x0, h = 0.45, 1.3, 1e-6

    def phi(x):
        pos = np.array([[x, 0.5]])
        return profiles(pos, np.zeros((1, 2)), np.array([r]), np.ones(1), np.zeros((1, 7)),
                        edges, 2.0)["packing_fraction"] * 2.0  # x bin area 2: the grain area

    fd = (phi(x0 + h) - phi(x0 - h)) / (2 * h)
    flux = [-chord(1.0 - x0, r), chord(1.0 - x0, r) - chord(2.0 - x0, r), chord(2.0 - x0, r)]
    np.testing.assert_allclose(fd, flux, rtol=1e-6, atol=1e-9)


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
    # the density splits grains between bins: only the total is the count's
    assert (prof["density"] * 50.0).sum() == pytest.approx(n * mass[0], rel=1e-12)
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


def test_split_totals_sum_the_area_split_per_bin():
    """The recorder's one-pass split equals the per-slot split of area_split summed
    per bin (to rounding of asin), conserves every disk's area and mass, and is
    not fooled by a disk spanning several bins (a radius larger than a bin)."""
    rng = np.random.default_rng(4)
    n = 3000
    x = np.sort(rng.uniform(-1.0, 61.0, n))  # some beyond the end edges
    r = rng.uniform(0.4, 1.7, n)
    m = rng.uniform(0.5, 2.0, n)
    edges = np.linspace(0.0, 60.0, 121)  # bins of 0.5: disks span up to 8
    idx, a = area_split(x, r, edges)
    nb = len(edges) - 1
    want_a = np.bincount(idx.ravel(), weights=a.ravel(), minlength=nb)
    want_m = np.bincount(idx.ravel(), weights=(a * (m / (np.pi * r**2))[:, None]).ravel(),
                         minlength=nb)
    got_a, got_m = split_totals(x, r, m, edges)
    np.testing.assert_allclose(got_a, want_a, rtol=1e-13, atol=1e-13 * want_a.max())
    np.testing.assert_allclose(got_m, want_m, rtol=1e-13, atol=1e-13 * want_m.max())
    assert got_a.sum() == pytest.approx(np.pi * np.sum(r**2), rel=1e-12)
    assert got_m.sum() == pytest.approx(m.sum(), rel=1e-12)
    # the same disks on edges shifted by a quarter bin give other totals
    shifted, _ = split_totals(x, r, m, edges + 0.125)
    assert np.abs(shifted - want_a).max() > 1e-3 * want_a.max()
