"""Profiles of spheres ((N, 3) positions): each sphere's volume split between x slabs
(spherical caps) against quadrature, Monte Carlo and a naive per-bin reference,
and the fields whose 3D form differs from the disks' (u_z, kinetic_zz, sigma_zz,
sigma_xz, sigma_yz, the pressure as the trace over three, three degrees of freedom
per grain)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from granshock_cli.analysis.profiles import (
    FIELDS_3D,
    bin_edges,
    cell_velocity,
    disk_area_below,
    profiles,
    sphere_volume_below,
    split_totals,
)
from granshock_cli.md.grain_table import G_WXZ, G_WYZ, G_WZZ, WIDTH, WIDTH_3D
from tests.naive import sphere_slab_volumes


def quad_volume(a, b, x0, r):
    """Volume of a sphere (centre x0, radius r) between the planes x = a and x = b: quad
    of the cross-section pi (r^2 - t^2)."""
    a, b = max(a, x0 - r), min(b, x0 + r)
    if b <= a:
        return 0.0
    return quad(lambda x: math.pi * (r * r - (x - x0) ** 2), a, b, epsabs=1e-15,
                epsrel=1e-13)[0]


@pytest.mark.parametrize("r", [0.4, 0.5, 0.6])
def test_sphere_volume_below_a_plane_against_quadrature(r):
    for s in (-2.0, -r, -0.99 * r, -0.37 * r, 0.0, 0.05, 0.9 * r, r, 3.0):
        assert sphere_volume_below(s, r) == pytest.approx(quad_volume(-np.inf, s, 0.0, r),
                                                          rel=1e-12, abs=1e-15), s
    assert sphere_volume_below(-np.inf, r) == 0.0
    assert sphere_volume_below(np.inf, r) == pytest.approx(4 / 3 * math.pi * r**3, rel=1e-15)
    assert sphere_volume_below(0.0, r) == pytest.approx(2 / 3 * math.pi * r**3, rel=1e-15)


def test_the_slabs_of_a_sphere_sum_to_its_volume():
    """One sphere over 40 slabs of 0.03 d: the parts sum to 4/3 pi R^3 to round-off (a
    few ulps per slab, 1e-14 relative over 40)."""
    r = 0.55
    edges = np.linspace(0.0, 1.2, 41)
    per_bin, mass = split_totals(np.array([0.61]), np.array([r]), np.array([2.0]), edges, 3)
    assert np.count_nonzero(per_bin) >= 36
    assert per_bin.sum() == pytest.approx(4 / 3 * math.pi * r**3, rel=1e-14)
    assert mass.sum() == pytest.approx(2.0, rel=1e-14)
    np.testing.assert_allclose(mass, 2.0 * per_bin / (4 / 3 * math.pi * r**3), rtol=1e-14)


def test_the_split_on_uneven_bins_matches_quadrature():
    """Random spheres (some beyond the edges) on uneven bins down to 0.05 d: each bin's
    volume against quad of the cross-section."""
    rng = np.random.default_rng(17)
    edges = np.cumsum(np.r_[0.0, rng.uniform(0.05, 1.5, 25)])
    x = rng.uniform(-0.5, edges[-1] + 0.5, 40)
    r = rng.uniform(0.4, 0.6, 40)
    inner = np.r_[-np.inf, edges[1:-1], np.inf]
    for i in range(40):
        per_bin, _ = split_totals(x[i:i + 1], r[i:i + 1], np.ones(1), edges, 3)
        expected = [quad_volume(inner[j], inner[j + 1], x[i], r[i]) for j in range(25)]
        np.testing.assert_allclose(per_bin, expected, rtol=1e-10, atol=1e-13)


def test_the_split_against_a_monte_carlo_sphere():
    """Points uniform in the sphere's bounding cube, kept inside the sphere, counted
    per slab: 4e5 draws keep ~2.1e5; the fraction in a slab has a binomial standard
    error <= sqrt(0.25 / 2.1e5) = 1.1e-3, and 5e-3 is 4.5 of them."""
    rng = np.random.default_rng(5)
    r, x0 = 0.5, 1.17
    edges = np.array([0.0, 0.8, 1.0, 1.1, 1.3, 2.0])
    pts = rng.uniform(-r, r, size=(400_000, 3))
    inside = pts[np.einsum("ij,ij->i", pts, pts) < r * r]
    counts = np.histogram(inside[:, 0] + x0, edges)[0]
    per_bin, _ = split_totals(np.array([x0]), np.array([r]), np.ones(1), edges, 3)
    np.testing.assert_allclose(per_bin / (4 / 3 * math.pi * r**3), counts / len(inside),
                               atol=5e-3)


def test_the_disk_formula_is_wrong_for_a_sphere():
    """A sphere whose centre is R/2 left of an edge: the cap formula gives 27/32 of it
    below the edge, the disk's segment (pi/2 + pi/6 + sqrt(3)/4) / pi = 0.8045: a
    difference of 0.039 of the grain that the dimension must select."""
    r = 0.5
    edges = np.array([0.0, 1.0, 2.0])
    x = np.array([1.0 - 0.5 * r])
    sphere, _ = split_totals(x, np.array([r]), np.ones(1), edges, 3)
    disk, _ = split_totals(x, np.array([r]), np.ones(1), edges, 2)
    assert sphere[0] / sphere.sum() == pytest.approx(27 / 32, rel=1e-14)
    disk_fraction = (2 * math.pi / 3 + math.sqrt(3) / 4) / math.pi
    assert disk[0] / disk.sum() == pytest.approx(disk_fraction, rel=1e-14)
    assert sphere[0] / sphere.sum() - disk[0] / disk.sum() == pytest.approx(
        27 / 32 - disk_fraction, rel=1e-12)
    assert disk_area_below(0.5 * r, r) / (math.pi * r * r) == pytest.approx(disk_fraction)


def random_spheres(n, rng, lx=30.0, ly=6.0, lz=5.0):
    pos = np.column_stack([rng.uniform(-0.5, lx + 0.5, n), rng.uniform(0, ly, n),
                           rng.uniform(0, lz, n)])
    radius = rng.uniform(0.4, 0.6, n)
    mass = rng.uniform(0.3, 1.5, n)  # not the volume: the split must carry the mass
    return pos, radius, mass


def test_density_of_a_random_configuration_against_the_naive_split():
    """400 spheres on bins of 0.35 d (a sphere spans up to 4 bins): packing fraction
    and density per slab of 0.35 x ly x lz against the naive per-sphere, per-bin
    volumes; totals equal the spheres' volume and mass."""
    rng = np.random.default_rng(23)
    n, ly, lz = 400, 6.0, 5.0
    pos, radius, mass = random_spheres(n, rng, ly=ly, lz=lz)
    edges = bin_edges(0.0, 30.0, 0.35)
    prof = profiles(pos, np.zeros((n, 3)), radius, mass, np.zeros((n, WIDTH_3D)), edges, ly,
                    lz=lz)
    vol = sphere_slab_volumes(pos[:, 0], radius, edges)
    slab = np.diff(edges) * ly * lz
    want_phi = vol.sum(axis=0) / slab
    want_rho = (vol * (mass / (4 / 3 * np.pi * radius**3))[:, None]).sum(axis=0) / slab
    np.testing.assert_allclose(prof["packing_fraction"], want_phi, rtol=1e-12,
                               atol=1e-14 * want_phi.max())
    np.testing.assert_allclose(prof["density"], want_rho, rtol=1e-12,
                               atol=1e-14 * want_rho.max())
    assert (prof["density"] * slab).sum() == pytest.approx(mass.sum(), rel=1e-13)
    assert (prof["packing_fraction"] * slab).sum() == pytest.approx(
        np.sum(4 / 3 * np.pi * radius**3), rel=1e-13)
    assert list(prof) == list(FIELDS_3D)


def test_spheres_by_hand_velocity_and_stress():
    """Two spheres in one 2 x 3 x 4 slab (volume 24): m = 1 at v = (1, 0, 2) and m = 3
    at v = (3, 2, -2): u = (2.5, 1.5, -1); fluctuations (-1.5, -1.5, 3) and (0.5, 0.5,
    -1): sum m dv_k^2 = (3, 3, 12), T = 1/2 x 18 / (2 grains x 3 dof) = 1.5. Virials
    W_xx = 0.6 + 1.2, W_yy = 0.3 + 0.6, W_zz = 0.9 + 0.3, W_xy = 0.06 - 0.06, W_xz =
    0.02 + 0.04, W_yz = -0.01; the pressure (1.8 + 0.9 + 1.2) / 3 / 24 (the disks'
    (W_xx + W_yy) / 2 would give 1.35 / 24, not 1.3 / 24)."""
    pos = np.array([[0.5, 0.5, 0.5], [1.5, 2.5, 3.5]])
    vel = np.array([[1.0, 0.0, 2.0], [3.0, 2.0, -2.0]])
    grain = np.zeros((2, WIDTH_3D))
    grain[:, :WIDTH] = [[0.1, 0.6, 0.3, 0.06, 2, 0, 0.004], [0.2, 1.2, 0.6, -0.06, 3, 0, 0.011]]
    grain[:, G_WZZ] = [0.9, 0.3]
    grain[:, G_WXZ] = [0.02, 0.04]
    grain[:, G_WYZ] = [-0.01, 0.0]
    prof = profiles(pos, vel, np.array([0.5, 0.5]), np.array([1.0, 3.0]), grain,
                    np.array([0.0, 2.0]), 3.0, lz=4.0)
    expected = {"count": 2, "u_x": 2.5, "u_y": 1.5, "u_z": -1.0, "temperature": 1.5,
                "kinetic_xx": 3 / 24, "kinetic_yy": 3 / 24, "kinetic_zz": 12 / 24,
                "sigma_xx": 1.8 / 24, "sigma_yy": 0.9 / 24, "sigma_xy": 0.0,
                "sigma_zz": 1.2 / 24, "sigma_xz": 0.06 / 24, "sigma_yz": -0.01 / 24,
                "pressure": 1.3 / 24,
                "overlap": 0.003, "elastic_energy": 0.3 / 24, "density": 4 / 24,
                "packing_fraction": 2 * (4 / 3) * np.pi * 0.125 / 24}
    for name, value in expected.items():
        np.testing.assert_allclose(prof[name], [value], rtol=1e-12, atol=1e-15, err_msg=name)
    assert set(prof) == set(FIELDS_3D)
    # the disks' 7-column table has no z virials: refused, not read as zeros
    with pytest.raises(ValueError, match="3D per-grain table"):
        profiles(pos, vel, np.array([0.5, 0.5]), np.array([1.0, 3.0]), grain[:, :WIDTH],
                 np.array([0.0, 2.0]), 3.0, lz=4.0)


def test_temperature_of_a_3d_thermal_gas():
    """Gaussian velocities of variance s^2 per component: T = m s^2 / 2 per degree of
    freedom with three per grain (counting two would give 3/4 m s^2, 50 % off). 1e5
    grains: the sample variance's relative error is sqrt(2 / 3e5) = 0.26 %; 1 % is
    four standard errors."""
    rng = np.random.default_rng(9)
    n, s = 100_000, 1e-3
    pos = np.column_stack([rng.uniform(0, 10, n), rng.uniform(0, 4, n), rng.uniform(0, 4, n)])
    vel = rng.normal(scale=s, size=(n, 3)) + np.array([5e-3, 0.0, -2e-3])
    prof = profiles(pos, vel, np.full(n, 0.5), np.ones(n), np.zeros((n, WIDTH_3D)),
                    bin_edges(0, 10, 10.0), 4.0, lz=4.0)
    assert prof["temperature"][0] == pytest.approx(0.5 * s**2, rel=0.01)
    assert prof["u_z"][0] == pytest.approx(-2e-3, abs=5 * s / math.sqrt(n))
    assert prof["kinetic_zz"][0] == pytest.approx(n * s**2 / 160.0, rel=0.01)


def test_the_dimension_comes_from_the_positions():
    one = (np.zeros((1, WIDTH_3D)), np.array([0.0, 1.0]), 2.0)
    with pytest.raises(ValueError, match="lz"):
        profiles(np.zeros((1, 3)), np.zeros((1, 3)), np.ones(1), np.ones(1), *one)
    with pytest.raises(ValueError, match="lz"):
        profiles(np.zeros((1, 2)), np.zeros((1, 2)), np.ones(1), np.ones(1), *one, lz=2.0)
    with pytest.raises(ValueError, match="shape"):
        profiles(np.zeros((1, 4)), np.zeros((1, 4)), np.ones(1), np.ones(1), *one)
    with pytest.raises(ValueError, match="dimension 4"):
        split_totals(np.zeros(1), np.ones(1), np.ones(1), np.array([0.0, 1.0]), 4)


def test_cell_velocity_of_spheres_placed_by_hand():
    """2 x 2 columns of a 4 x 6 y-z cell, two x bins: grains 0 and 1 share the column
    (0, 1) and bin 0 (u = (1 x 1 + 3 x 3) / 4 = 2.5); grain 2 at y = 5.2, z = -1
    wraps to (1.2, 5.0): column (0, 1), bin 1; grain 3 in column (1, 0), bin 1."""
    pos = np.array([[0.5, 0.5, 3.5], [1.5, 1.9, 4.0], [3.0, 5.2, -1.0], [2.5, 2.5, 0.1]])
    vel = np.array([[1.0, 9.0, 9.0], [3.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.25, 0.0, 0.0]])
    u = cell_velocity(pos, vel, np.array([1.0, 3.0, 2.0, 1.0]), np.array([0.0, 2.0, 4.0]),
                      4.0, 6.0, (2, 2))
    want = np.zeros((2, 2, 2))
    want[0, 1] = [2.5, -1.0]
    want[1, 0] = [0.0, 0.25]
    np.testing.assert_allclose(u, want, rtol=1e-15)
