"""Tests of granshock_cli.theory.master: u_P*, the master curve and the exponents (Fig. 5).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, R


def test_hertz_exponents_are_the_papers():
    # Sec. III.C and Fig. 5: c0 ~ delta0^(1/4) ~ P^(1/6), u_P* ~ delta0^(5/4),
    # v_S ~ u_P^(1/5).  Exponents are ratios of small integers: round-off only.
    assert th.sound_speed_exponent(2.5) == 0.25
    assert th.sound_speed_exponent(2.5, "pressure") == pytest.approx(1.0 / 6.0, rel=1e-15)
    assert th.crossover_exponent(2.5) == 1.25
    assert th.strong_shock_exponent(2.5) == pytest.approx(0.2, rel=1e-15)
    assert th.strong_shock_exponent(2.0) == 0.0  # harmonic: v_S = c0
    with pytest.raises(ValueError):
        th.sound_speed_exponent(2.5, "volume")


@pytest.mark.parametrize("alpha", [2.5, 3.0, 4.2])
def test_exponents_are_the_measured_log_slopes(alpha):
    # The exponents against the log-slopes of the computed laws: c0 and u_P* against
    # delta0 and c0 against P0 = contact_force(delta0) are pure power laws, so the slope
    # between any two points is exact up to round-off (1e-12 on a slope over a decade).
    d0 = np.array([1e-4, 1e-3, 1e-2])
    log_d0 = np.log(d0)
    c0 = th.sound_speed(d0, alpha=alpha)
    p0 = th.contact_force(d0, alpha=alpha)
    np.testing.assert_allclose(
        np.diff(np.log(c0)) / np.diff(log_d0), th.sound_speed_exponent(alpha), atol=1e-12
    )
    np.testing.assert_allclose(
        np.diff(np.log(c0)) / np.diff(np.log(p0)),
        th.sound_speed_exponent(alpha, "pressure"),
        atol=1e-12,
    )
    u_star = th.crossover_speed(d0, alpha=alpha)
    np.testing.assert_allclose(
        np.diff(np.log(u_star)) / np.diff(log_d0), th.crossover_exponent(alpha), atol=1e-12
    )
    # the strong-shock law is only asymptotic: the slope of the master curve over
    # y in [1e9, 1e10] misses it by O(1/x) ~ y^(-2/alpha) < 1e-3
    y = np.array([1e9, 1e10])
    slope = np.diff(np.log(th.master_curve(y, alpha=alpha, exact_density=True)))[0] / np.log(10)
    assert slope == pytest.approx(th.strong_shock_exponent(alpha), abs=1e-3)


def test_crossover_speed_is_where_linear_strain_equals_precompression():
    # u_P* is the piston speed at which the strain u_P/c0 of a linear wave equals the
    # precompression strain: delta0/2R per undeformed length (paper c0) or
    # delta0/(2R - delta0) per deformed length (lab c0).  Closed forms, round-off: 1e-14.
    d0 = np.array([1e-4, 1e-2, 0.05])
    u_star = th.crossover_speed(d0)
    np.testing.assert_allclose(u_star / th.sound_speed(d0), d0 / (2 * R), rtol=1e-14)
    np.testing.assert_allclose(
        u_star / th.sound_speed(d0, exact_density=True), d0 / (2 * R - d0), rtol=1e-14
    )
    # it does not depend on R (the two conventions agree on it); by hand for Hertz:
    # sqrt(3/2 eps/m) delta0^(5/4), eps/m = (2/3)/(pi/4)
    assert th.crossover_speed(1e-2, R=0.3) == pytest.approx(
        np.sqrt(1.5 * EPS / (np.pi / 4)) * 1e-2**1.25, rel=1e-14
    )


def test_master_curve_collapses_the_dimensional_theory():
    x = np.geomspace(1 + 1e-6, 1e4, 50)
    y, mach = th.master_curve_parametric(x, exact_density=True)
    # solving for x at the parametric y returns the parametric M (bisection to ~1e-15)
    np.testing.assert_allclose(th.master_curve(y, exact_density=True), mach, rtol=1e-13)
    # the dimensionless curve equals the dimensional theory in the exact convention, for
    # any delta0 (round-off of two bisections: 1e-13)
    for d0 in (3e-3, 0.04):
        u = y * th.crossover_speed(d0)
        np.testing.assert_allclose(
            th.shock_speed(u, d0, exact_density=True) / th.sound_speed(d0, exact_density=True),
            mach,
            rtol=1e-13,
        )
        # and, with delta0 given, also in the paper's convention
        y_p, _ = th.master_curve_parametric(x, delta0=d0)
        np.testing.assert_allclose(
            th.shock_speed(y_p * th.crossover_speed(d0), d0) / th.sound_speed(d0),
            mach,
            rtol=1e-13,
        )
    with pytest.raises(ValueError):
        th.master_curve_parametric(0.5)  # delta_S < delta0 is no compression


@pytest.mark.parametrize("alpha", [2.5, 3.0, 4.2])
def test_master_curve_limits(alpha):
    # Weak shocks, expanded by hand: with e = x - 1, M^2 = 1 + b1 e + b2 e^2 + ..., b1 =
    # (alpha-2)/2, b2 = (alpha-2)(alpha-3)/6 (Taylor series of the secant slope), and
    # y = M e, so M = 1 + b1/2 y + c2 y^2 + O(y^3) with c2 = b2/2 - 3 b1^2/8 (-0.0443 for
    # Hertz).  The quotient (M - weak limit)/y^2 must tend to c2: the O(y^3) term moves it
    # by < 0.3 y for these alpha, round-off (2e-16/y^2 <= 2e-6) by far less than 1e-5.
    y = np.logspace(-5, -2, 4)
    b1, b2 = (alpha - 2) / 2, (alpha - 2) * (alpha - 3) / 6
    c2 = b2 / 2 - 3 * b1**2 / 8
    weak = th.master_curve(y, alpha=alpha, exact_density=True)
    quotient = (weak - th.master_curve_weak_limit(y, alpha=alpha)) / y**2
    assert np.all(np.abs(quotient - c2) < 0.3 * y + 1e-5)
    # Strong shocks: M -> (alpha-1)^(-1/alpha) y^((alpha-2)/alpha); the relative error is
    # O(1/x), x ~ y^(2/alpha): < 1e-2 at y = 1e4 for Hertz and shrinking with y.
    y = np.array([1e4, 1e6, 1e8])
    strong = th.master_curve(y, alpha=alpha, exact_density=True)
    rel = np.abs(strong / th.master_curve_strong_limit(y, alpha=alpha) - 1)
    assert rel[0] < 3e-2 and np.all(np.diff(rel) < 0)


def test_master_curve_interpolator():
    # PCHIP on 400 log-spaced points: documented accuracy 1e-6; nan outside the range
    f = th.master_curve_interpolator()
    yy = np.geomspace(1e-6, 1e8, 2001)
    np.testing.assert_allclose(f(yy), th.master_curve(yy), rtol=1e-6)
    assert np.isnan(f(1e9)) and np.isnan(f(1e-7))
