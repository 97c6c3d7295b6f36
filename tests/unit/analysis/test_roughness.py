"""Front roughness on strips whose spread is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.front import strip_fronts
from granshock_cli.analysis.profiles import cell_velocity
from granshock_cli.analysis.roughness import plateau, roughness_series


def test_roughness_of_strips_with_a_known_spread():
    """Fronts at c - d, c, c + d have a population standard deviation d sqrt(2/3)."""
    c = np.linspace(10.0, 60.0, 5)[:, None]
    d = np.array([0.0, 0.5, 1.0, 2.0, 4.0])[:, None]
    strips = c + d * np.array([-1.0, 0.0, 1.0])
    np.testing.assert_allclose(roughness_series(strips), d[:, 0] * math.sqrt(2 / 3),
                               atol=1e-12)


def test_roughness_of_gaussian_fronts():
    """400 strips scattered by s = 2.5 about a common front: each record's std has a
    relative error 1/sqrt(800) = 3.5 %, the plateau averages 100 records, 0.35 %;
    2 % is more than five standard errors."""
    rng = np.random.default_rng(2)
    strips = 50 + rng.normal(scale=2.5, size=(300, 400))
    assert plateau(roughness_series(strips), list(range(100, 300))) == pytest.approx(2.5,
                                                                                    rel=0.02)


def test_one_strip_has_no_roughness():
    assert np.all(roughness_series(np.full((7, 1), 30.0)) == 0)
    assert len(roughness_series(np.full((7, 1), 30.0))) == 7


def test_plateau_is_the_late_half_of_the_window():
    """Roughness grows then saturates: the second half of the window is what counts."""
    series = np.array([0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0])
    assert plateau(series, [2, 3, 4, 5, 6]) == pytest.approx(3.0)  # mean of records 4, 5, 6
    assert math.isnan(plateau(series, []))


# ---- the front surface of spheres: x0(y, z) on a grid of y-z columns ----


def grid(n_y, n_z):
    """Column centres of a 1 x 1 y-z cell cut into n_y x n_z columns, in units of the
    periods."""
    y = (np.arange(n_y) + 0.5) / n_y
    z = (np.arange(n_z) + 0.5) / n_z
    return np.meshgrid(y, z, indexing="ij")


def test_roughness_of_a_planted_sinusoidal_surface():
    """x0 = c + A sin(2 pi y) cos(2 pi 3 z) on 12 x 12 columns: on a uniform grid below
    the Nyquist frequency sin^2 and cos^2 average to 1/2 exactly, so the rms is A / 2.
    Averaging the rms of each y row instead (a line's roughness, row by row) gives
    A / sqrt(2) x mean |sin| = 0.911 A / 2 here: the grid's spread is not the rows'."""
    y, z = grid(12, 12)
    a = np.array([0.0, 0.3, 1.0, 2.5])
    surface = 40.0 + a[:, None, None] * np.sin(2 * np.pi * y) * np.cos(6 * np.pi * z)
    got = roughness_series(surface)
    np.testing.assert_allclose(got, a / 2, rtol=1e-13, atol=1e-13)
    rows = surface.std(axis=2).mean(axis=1)
    assert rows[-1] == pytest.approx(a[-1] / 2 * np.abs(np.sin(2 * np.pi * y[:, 0])).mean()
                                     * math.sqrt(2), rel=1e-12)
    assert got[-1] - rows[-1] > 0.08 * got[-1]


def test_roughness_of_a_random_phase_self_affine_surface():
    """A self-affine surface of Hurst exponent H = 0.7 built from random-phase modes of
    wave vector (p, q) with 1 <= p <= 7, |q| <= 7 (below the Nyquist frequency of
    32 x 32 columns, no two modes equal or opposite), amplitudes |k|^-(H + 1) (the 2D
    interface's spectrum |k|^-(2H + 2)): by Parseval on the grid the mean-square
    spread is sum a_k^2 / 2 exactly."""
    rng = np.random.default_rng(31)
    y, z = grid(32, 32)
    hurst = 0.7
    modes = [(p, q) for p in range(1, 8) for q in range(-7, 8)]
    amp = np.array([math.hypot(p, q) ** -(hurst + 1) for p, q in modes])
    phase = rng.uniform(0, 2 * np.pi, len(modes))
    surface = 25.0 + sum(a * np.cos(2 * np.pi * (p * y + q * z) + f)
                         for a, (p, q), f in zip(amp, modes, phase, strict=True))
    assert roughness_series(surface[None])[0] == pytest.approx(
        math.sqrt(0.5 * np.sum(amp**2)), rel=1e-12)


def test_a_flat_front_surface_or_a_single_column_has_no_roughness():
    flat = np.full((5, 6, 7), 31.25)
    np.testing.assert_allclose(roughness_series(flat), 0.0, atol=1e-12)
    assert np.all(roughness_series(np.full((5, 1, 1), 30.0)) == 0)
    assert len(roughness_series(np.full((5, 1, 1), 30.0))) == 5
    # one row of columns is still a spread: fronts c - d, c + d over z
    line = np.array([[[29.0, 31.0]]])
    np.testing.assert_allclose(roughness_series(line), [1.0], rtol=1e-15)


def test_the_roughness_of_a_planted_front_among_spheres():
    """Spheres on a lattice of 16 x 4 x 4 columns of bin centres, moving at u_P behind a
    front that steps through bin edges from column to column: the columns' velocity,
    their fronts and their spread recover the planted surface exactly."""
    rng = np.random.default_rng(3)
    n_y, n_z, ly, lz, u_p = 4, 4, 8.0, 6.0, 1e-3
    edges = np.arange(0.0, 41.0)
    planted = rng.integers(10, 30, size=(n_y, n_z)).astype(float)  # on bin edges
    iy, iz, ix = np.meshgrid(np.arange(n_y), np.arange(n_z), np.arange(40), indexing="ij")
    pos = np.column_stack([ix.ravel() + 0.5, (iy.ravel() + 0.5) * ly / n_y,
                           (iz.ravel() + 0.5) * lz / n_z])
    vel = np.zeros_like(pos)
    vel[:, 0] = np.where(pos[:, 0] < planted[iy.ravel(), iz.ravel()], u_p, 0.0)
    u = cell_velocity(pos, vel, np.ones(len(pos)), edges, ly, lz, (n_y, n_z))
    fronts = strip_fronts(0.5 * (edges[1:] + edges[:-1]), u, u_p)
    np.testing.assert_allclose(fronts, planted, atol=1e-12)
    assert roughness_series(fronts[None])[0] == pytest.approx(planted.std(), rel=1e-12)
    assert planted.std() > 3.0
