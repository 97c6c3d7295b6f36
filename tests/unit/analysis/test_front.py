"""front_position and strip_fronts on hand-made profiles whose crossing is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.front import front_position, momentum_fronts, strip_fronts

U_P = 1e-3


def test_front_is_exact_on_a_linear_ramp():
    """u falls linearly from u_P at x = 10 to 0 at x = 30, so u = u_P / 2 at x = 20;
    linear interpolation between bins is exact on a linear profile."""
    x = np.arange(0.5, 50.0)
    u = U_P * np.clip((30.0 - x) / 20.0, 0.0, 1.0)
    assert front_position(x, u, U_P) == pytest.approx(20.0, abs=1e-12)


def test_front_interpolates_a_logistic_front():
    """u = u_P / (1 + exp(0.7 (x - 41.3))) crosses u_P / 2 at 41.3. The crossing is
    near the inflection point, so the chord between the bins at 40.5 and 41.5 misses
    it by only 0.004 d (from the closed form at those two bins); 0.01 is the bound."""
    x = np.arange(0.5, 100.0)
    u = U_P / (1 + np.exp(0.7 * (x - 41.3)))
    assert front_position(x, u, U_P) == pytest.approx(41.3, abs=0.01)


def test_front_is_the_last_crossing_seen_from_the_undisturbed_side():
    """A dip below u_P / 2 behind the front does not count: the rightmost bin at or
    above u_P / 2 (0.8 u_P at x = 3.5) and its neighbour (0 at 4.5) place the front at
    3.5 + 0.3 / 0.8 = 3.875."""
    x = np.arange(0.5, 6.0)
    u = U_P * np.array([1.0, 1.0, 0.2, 0.8, 0.0, 0.0])
    assert front_position(x, u, U_P) == pytest.approx(3.875, abs=1e-12)


def test_front_before_and_after_the_box_is_crossed():
    x = np.arange(0.5, 20.0)
    assert front_position(x, np.zeros_like(x), U_P) == x[0]  # nothing disturbed yet
    assert front_position(x, np.full_like(x, U_P), U_P) == x[-1]  # everything disturbed


def test_strip_fronts_are_one_front_per_strip():
    x = np.arange(0.5, 100.0)
    strips = np.stack([U_P * np.clip((c + 5.0 - x) / 10.0, 0.0, 1.0) for c in (30.0, 35.5)])
    np.testing.assert_allclose(strip_fronts(x, strips, U_P), [30.0, 35.5], atol=1e-12)


def test_momentum_front_of_a_step_is_the_step():
    """u = u_P from the piston to x = 37 (a bin edge), 0 beyond: X = 37 wherever the
    piston is, even inside a bin (the piston's bin counts from the piston on)."""
    edges = np.arange(0.0, 101.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    u = np.where(centres < 37.0, U_P, 0.0)
    fronts = momentum_fronts(edges, np.stack([u, u, u]), np.array([0.0, 2.0, 2.4]), U_P)
    np.testing.assert_allclose(fronts, 37.0, atol=1e-12)


def test_momentum_front_of_a_symmetric_and_of_an_asymmetric_front():
    """A linear ramp centred at 40.3 (point-symmetric): X = 40.3, the half-height
    point, exactly (the binned integral of a linear function is exact). Two
    exponential tails u_P (1 - e^(X/L1)/2) behind and u_P e^(-X/L2)/2 ahead of 50:
    X - 50 = (L2 - L1) / 2, the integral of the tails, less the part of the tail
    behind the piston at x = 0 (L1 / 2 e^(-50 / L1) = 7e-4 d for L1 = 6); on 0.01 d
    bins the midpoint rule is exact to ~1e-5 d."""
    edges = np.arange(0.0, 101.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ramp = U_P * np.clip((50.3 - centres) / 20.0, 0.0, 1.0)
    assert momentum_fronts(edges, ramp, np.array([0.0]), U_P)[0] == pytest.approx(40.3,
                                                                                  abs=1e-12)
    fine = np.arange(0.0, 200.0 + 1e-9, 0.01)
    x = 0.5 * (fine[1:] + fine[:-1]) - 50.0
    l1, l2 = 6.0, 2.0
    u = U_P * np.where(x < 0, 1.0 - 0.5 * np.exp(x / l1), 0.5 * np.exp(-x / l2))
    got = momentum_fronts(fine, u, np.array([0.0]), U_P)[0]
    exact = 50.0 - 0.5 * l1 * (1 - math.exp(-50 / l1)) + 0.5 * l2 * (1 - math.exp(-150 / l2))
    assert got == pytest.approx(exact, abs=1e-4)


def test_momentum_front_ignores_bins_behind_the_piston():
    """Bins left of the piston hold no grains; a value there (here u_P) must not count."""
    edges = np.arange(0.0, 21.0)
    u = np.full(20, U_P)
    u[10:] = 0.0
    assert momentum_fronts(edges, u, np.array([4.5]), U_P)[0] == pytest.approx(10.0)


def test_fronts_of_a_grid_of_columns_keep_the_grid():
    """(n_y, n_z, n_bins) profiles give an (n_y, n_z) front surface, each column's front
    where its own step crosses u_P / 2 (midway between the last moving bin's centre
    and the next)."""
    x = np.arange(0.5, 40.0)
    steps = np.array([[10.0, 12.0, 15.0], [20.0, 11.0, 30.0]])
    cols = np.where(x[None, None, :] < steps[:, :, None], U_P, 0.0)
    fronts = strip_fronts(x, cols, U_P)
    assert fronts.shape == (2, 3)
    np.testing.assert_allclose(fronts, steps, atol=1e-12)
    np.testing.assert_array_equal(strip_fronts(x, cols.reshape(6, 40), U_P), fronts.ravel())
