"""Tests of granshock_cli.theory.solitary: solitary waves of the undamped chain (App. B).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, M, R


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_solitary_wave_peak_is_a_turning_point(d0, exact):
    # The peak delta_sol is where the effective particle turns: W(delta_sol, v) = 0, with
    # W the code's App. B potential (a different function).  Relative to the size of its
    # terms 12 eps/(m a) delta_sol^a: round-off, 1e-13.
    kw = {"exact_density": exact}
    dsol = np.array([1.2e-3, 5e-3, 0.05])
    dsol = dsol[dsol > d0]
    v = th.solitary_wave_speed(dsol, d0, **kw)
    w = th.effective_potential(dsol, v, d0, **kw)
    assert np.all(np.abs(w) < 1e-13 * 12 * EPS / (M * 2.5) * dsol**2.5)
    # the inverse (a bisection) recovers the peak; well conditioned here
    np.testing.assert_allclose(th.solitary_overlap(v, d0, **kw), dsol, rtol=1e-12)
    # a solitary wave of the same speed is taller than the shock: W falls below zero
    # between delta0 and its minimum delta_S and only climbs back to zero beyond it
    assert np.all(th.overlap_from_shock_speed(v, d0, **kw) < dsol)


def test_solitary_wave_speed_matches_the_papers_formula():
    # App. B, Solitary waves: v_S/c0 = sqrt(2/(a(a-1)) [(x^a - 1)/(x - 1)^2 - a/(x - 1)]),
    # x = delta_sol/delta0 >= 1.2: the printed form cancels by < 2 digits, so 1e-12.
    d0, a = 1e-3, 2.5
    x = np.array([1.2, 5.0, 50.0])
    v = th.solitary_wave_speed(x * d0, d0)
    printed = np.sqrt(2 / (a * (a - 1)) * ((x**a - 1) / (x - 1) ** 2 - a / (x - 1)))
    np.testing.assert_allclose(v / th.sound_speed(d0), printed, rtol=1e-12)
    # a vanishing wave travels at c0 (series branch; the exact value differs from c0 by
    # O(1e-9), the relative height)
    assert th.solitary_wave_speed(d0 * (1 + 1e-9), d0) == pytest.approx(
        th.sound_speed(d0), rel=1e-9
    )
    # sonic vacuum: W(delta_sol) = 0 gives v^2 = 8 R^2 eps/(a m) delta_sol^(a-2), by hand
    ds = x * d0
    np.testing.assert_allclose(
        th.solitary_wave_speed(ds, 0.0), np.sqrt(8 * R**2 * EPS / (a * M)) * ds**0.25, rtol=1e-14
    )
    with pytest.raises(ValueError):
        th.solitary_wave_speed(0.5 * d0, d0)


def test_no_solitary_wave_at_or_below_the_sound_speed():
    # v_S < c0 leaves delta0 a minimum of W: no wave, nan.  Harmonic contacts: W is
    # quadratic and has no second zero, nan at any speed.
    d0 = 1e-3
    c0 = float(th.sound_speed(d0))
    assert np.all(np.isnan(th.solitary_overlap([0.5 * c0, 0.999 * c0], d0)))
    # at v_S = c0 itself the wave has zero height (nan or delta0, depending on the
    # rounding of c0; the height grows like (v - c0)/c0, ~1e-16 here)
    at_c0 = th.solitary_overlap(c0, d0)
    assert np.isnan(at_c0) or at_c0 == pytest.approx(d0, rel=1e-13)
    assert np.isnan(th.solitary_overlap(2 * c0, d0, alpha=2.0))
    assert np.isfinite(th.solitary_overlap(1.01 * c0, d0))
