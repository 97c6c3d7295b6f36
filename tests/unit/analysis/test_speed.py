"""The front speed fit on trajectories with a known speed and noise of known size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.speed import (
    corrected_error,
    fit_front_speed,
    fit_trajectory,
    linear_fit,
    steadiness,
)

from .synthetic import ar1

V_TRUE = 0.2


def noisy_fits(rho, n_trials, seed=0):
    """Fits of x = 3 + 0.2 t + AR(1) noise (sigma 0.5 d, lag-1 correlation rho), 300 records."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 500, 300)
    return [fit_front_speed(t, 3 + V_TRUE * t + ar1(300, 0.5, rho, rng), x_min=0.0, x_max=1e9)
            for _ in range(n_trials)]


def test_linear_fit_and_its_error_on_known_data():
    """x = 1 + 2 t + e, e = +0.1 at even t and -0.1 at odd t, t = 0..9. The noise has a
    slope of its own, 0.1 (sum_even (t - 4.5) - sum_odd (t - 4.5)) / sum (t - 4.5)^2
    = 0.1 (-2.5 - 2.5) / 82.5; the standard error is numpy.polyfit's."""
    t = np.arange(10.0)
    x = 1 + 2 * t + 0.1 * (-1.0) ** np.arange(10)
    b, a, se, res = linear_fit(t, x)
    assert b == pytest.approx(2 - 0.5 / 82.5, abs=1e-12)
    assert a + b * 4.5 == pytest.approx(x.mean(), abs=1e-12)  # the line passes the centroid
    _, cov = np.polyfit(t, x, 1, cov=True)
    assert se == pytest.approx(np.sqrt(cov[0, 0]), rel=1e-10)
    assert np.sum(res) == pytest.approx(0.0, abs=1e-12)


def test_error_inflation_for_correlated_residuals():
    """Residuals with lag-1 correlation r inflate the variance by (1 + r) / (1 - r):
    a slowly alternating sign pattern has r < 0 (clipped to 0, no inflation), a smooth
    one r near 1 (clipped to 0.95, inflation sqrt(39))."""
    assert corrected_error(1.0, (-1.0) ** np.arange(50)) == (1.0, 0.0)
    err, r = corrected_error(1.0, np.sin(np.linspace(0, 3, 200)))
    assert r == 0.95 and err == pytest.approx(np.sqrt(1.95 / 0.05))


@pytest.mark.parametrize(("rho", "min_2sigma", "min_3sigma"), [(0.0, 0.88, 0.97),
                                                            (0.8, 0.75, 0.9)])
def test_speed_and_an_honest_error(rho, min_2sigma, min_3sigma):
    """An honest error puts the true speed within 1, 2, 3 sigma in 68, 95, 99.7 % of
    trials. Measured over 200 trials: 1.0x the scatter, 96 % / 100 % for white noise;
    for rho = 0.8 the error is ~1.4x too small (see the xfail below), 90 % / 98 %. With
    100 trials a rate of 95 % (90 %) has a binomial spread of 2 % (3 %): the bounds are
    2.5-5 spreads below the measured rates. Not inflated either: a 2x error would
    put ~95 % within 1 sigma."""
    fits = noisy_fits(rho, 100)
    z = np.array([(f.v_s - V_TRUE) / f.v_s_err for f in fits])
    assert np.mean(np.abs(z) <= 2) >= min_2sigma
    assert np.mean(np.abs(z) <= 3) >= min_3sigma
    assert np.mean(np.abs(z) <= 1) <= 0.85
    # a steady front is called steady: at this noise the two halves of the ~150-record
    # window differ by ~2 % of v_S (one standard deviation), the tolerance is 5 %
    assert np.mean([f.steady for f in fits]) >= 0.95


def test_correlated_error_is_honest_over_a_fixed_window():
    """At the residual autocorrelation real runs show (0.87, 0.88, 0.91 for the three
    runs of configs/shock.yaml), the AR(1)-corrected error of a fit over all records
    matches the scatter of the slope over trials: measured 1.03 over 200 trials; 100
    trials estimate the ratio to ~7 %, so [0.8, 1.25] is three of those either side."""
    rng = np.random.default_rng(5)
    t = np.linspace(0, 500, 300)
    fits = []
    for _ in range(100):
        b, _, se, res = linear_fit(t, 3 + V_TRUE * t + ar1(300, 0.5, 0.87, rng))
        fits.append((b, corrected_error(se, res)[0]))
    v, err = np.array(fits).T
    assert 0.8 <= v.std() / err.mean() <= 1.25


def test_speed_error_is_honest_at_the_autocorrelation_of_real_runs():
    """The same data as above through fit_front_speed, window rule included: the
    ratio is 1.00 (1.17 with seed 6); with naive errors in the transient rule it was
    1.5, the window start following the noise. 1.25 is the bound above."""
    fits = noisy_fits(0.87, 100, seed=5)
    v = np.array([f.v_s for f in fits])
    assert v.std() / np.mean([f.v_s_err for f in fits]) <= 1.25


def test_transient_rule_does_not_follow_correlated_noise():
    """On a steady front with correlated noise the window starts at the first record
    in most trials (the rule finds no transient to drop), so v_S_err, which does not
    count a window choice, has none to count. Measured (seed 5): at t = 0 in 98 of 100
    trials; the rule with naive errors started there in 61 and at t = 44 on average."""
    fits = noisy_fits(0.87, 100, seed=5)
    starts = np.array([f.t_start for f in fits])
    assert np.mean(starts == 0.0) >= 0.8


def test_speed_fit_drops_the_transient():
    t = np.linspace(0, 400, 400)
    # accelerating start (x ~ t^2 / 400 for t < 100), then steady at 0.5
    x = np.where(t < 100, t**2 / 400, 25 + 0.5 * (t - 100))
    fit = fit_front_speed(t, x, x_min=0.0, x_max=1e9)
    # a few points of the bend may pass the 3-sigma test; they bias v by < 1e-4
    assert fit.v_s == pytest.approx(0.5, rel=1e-4)
    assert fit.t_start >= 90.0
    assert fit.steady


@pytest.mark.parametrize("x_of_t", [lambda t: 1e-3 * t**2, lambda t: 20.0 * np.sqrt(t),
                                    lambda t: 300.0 - 0.5 * t],
                         ids=["accelerating", "decelerating", "receding"])
def test_speed_fit_says_unsteady(x_of_t):
    t = np.linspace(1, 400, 400)
    assert not fit_front_speed(t, x_of_t(t), x_min=0.0, x_max=1e9).steady


def test_steady_tolerance_on_a_known_acceleration():
    """x = t + a t^2: the least-squares slope of a quadratic over equally spaced points
    is its derivative at their mid-time, so the half-window slopes are 1 + 2 a m_i
    (m_i the halves' mid-times) whatever window the transient rule picks; steady iff
    |b2 - b1| <= steady_tol v_S."""
    a = 2e-4
    t = np.arange(0.0, 200.0)
    x = t + a * t**2
    fit = fit_front_speed(t, x, x_min=0.0, x_max=1e9)
    tw = t[t >= fit.t_start]
    h = len(tw) // 2
    m1, m2 = tw[:h].mean(), tw[h:].mean()
    assert fit.slope_first == pytest.approx(1 + 2 * a * m1, rel=1e-10)
    assert fit.slope_second == pytest.approx(1 + 2 * a * m2, rel=1e-10)
    spread = (fit.slope_second - fit.slope_first) / fit.v_s
    assert spread > 0.01  # a measurable acceleration, then on either side of it:
    assert not fit_front_speed(t, x, 0.0, 1e9, steady_tol=0.9 * spread).steady
    assert fit_front_speed(t, x, 0.0, 1e9, steady_tol=1.1 * spread).steady


def test_speed_fit_respects_exclusions_and_needs_points():
    t = np.arange(50.0)
    assert fit_front_speed(t, t, x_min=0, x_max=5) is None  # 6 records in [0, 5]: too few
    fit = fit_front_speed(t, t, x_min=10, x_max=30)
    assert fit.t_start >= 10 and fit.t_end <= 30
    assert fit.v_s == pytest.approx(1.0, rel=1e-12)


def quadratic_fit(a, v=0.2):
    """The fit of x = v t + a t^2 over t = 0..199: half slopes v + 2 a m_i (see above)."""
    t = np.arange(0.0, 200.0)
    return fit_front_speed(t, v * t + a * t**2, x_min=-1e9, x_max=1e9)


def test_steady_is_the_fronts_constancy_and_m_minus_1_its_own_question():
    """A drift of 1.9 % of v_S (a = 3e-5; the window starts at t = 70, the half
    mid-times 102 and 167 apart by 64): steady on v_S (within 5 %) whatever c0;
    for M = 1.01 it is twice the excess v_S - c0, so M - 1 is not resolved; at
    M = 2 it is 3.7 % of the excess v_S / 2, resolved; c0 unknown: no answer."""
    fit = quadratic_fit(3e-5)
    drift = fit.slope_second - fit.slope_first
    assert drift / fit.v_s == pytest.approx(0.019, rel=0.05)
    unknown = steadiness(fit, None, 0.05)
    assert unknown["steady"] and unknown["steady_basis"] == "v_S"
    assert unknown["steady_scale"] == fit.v_s and unknown["steady_drift"] == drift
    assert unknown["mach_excess_resolved"] is None
    weak = steadiness(fit, fit.v_s / 1.01, 0.05)
    assert weak["steady"] is True and weak["steady_basis"] == "v_S"
    assert weak["mach_excess_resolved"] is False
    assert weak["mach_excess_scale"] == pytest.approx(fit.v_s * (1 - 1 / 1.01), rel=1e-12)
    assert steadiness(fit, fit.v_s / 2.0, 0.05)["mach_excess_resolved"] is True
    assert steadiness(fit, math.nan, 0.05)["mach_excess_resolved"] is None  # NaN: unknown
    # the same front at 2 x the acceleration drifts by 3.8 % of v_S: still steady;
    # at 4 x (7.6 %) it is not, whatever c0
    assert steadiness(quadratic_fit(6e-5), None, 0.05)["steady"]
    fast = quadratic_fit(1.2e-4)
    assert (fast.slope_second - fast.slope_first) / fast.v_s > 0.05
    assert not steadiness(fast, fast.v_s / 2.0, 0.05)["steady"]


def test_a_weak_front_at_constant_speed_is_steady():
    """The issue's case: a front at exactly constant speed with M = 1.006 (a weak
    run at delta0 = 1e-3) is steady, whether or not its excess is resolved; the
    old rule (drift against |v_S - c0|) could not call it steady."""
    t = np.arange(0.0, 200.0)
    rng = np.random.default_rng(5)
    fit = fit_front_speed(t, 0.3 * t + 0.05 * rng.normal(size=len(t)), -1e9, 1e9)
    s = steadiness(fit, fit.v_s / 1.006, 0.05)
    assert s["steady"] is True and s["steady_resolved"] is True


def test_steadiness_below_sound_and_in_a_sonic_vacuum():
    """M = 0.99 is judged on |M - 1| like M = 1.01 (no jump at M = 1); c0 = 0 (sonic
    vacuum) on v_S, whose excess over c0 it is."""
    fit = quadratic_fit(3e-5)
    below = steadiness(fit, fit.v_s / 0.99, 0.05)
    assert below["steady"] and below["mach_excess_resolved"] is False
    assert below["mach_excess_scale"] == pytest.approx(fit.v_s * (1 / 0.99 - 1), rel=1e-12)
    vacuum = steadiness(fit, 0.0, 0.05)
    assert vacuum["mach_excess_resolved"] is True and vacuum["mach_excess_scale"] == fit.v_s


def test_steadiness_says_no_to_a_receding_front():
    fit = fit_front_speed(np.arange(100.0), 300.0 - 0.5 * np.arange(100.0), -1e9, 1e9)
    assert not steadiness(fit, None, 0.05)["steady"]
    assert not steadiness(fit, 0.2, 0.9)["steady"]


@pytest.mark.parametrize("rho", [0.0, 0.87])
def test_drift_error_matches_the_scatter_of_the_drift(rho):
    """The drift b2 - b1 of a steady front is noise: its scatter over 100 trials
    against steady_drift_err. Measured over 200 trials: 0.95 (white) and 1.12
    (rho = 0.87); 100 trials estimate the ratio to ~7 %, so [0.75, 1.4]."""
    fits = noisy_fits(rho, 100, seed=9)
    drift = np.array([f.slope_second - f.slope_first for f in fits])
    err = np.array([steadiness(f, None, 0.05)["steady_drift_err"] for f in fits])
    assert 0.75 <= drift.std() / err.mean() <= 1.4
    # resolved on v_S (drift error ~2 % of v_S against a 5 % tolerance)
    assert all(steadiness(f, None, 0.05)["steady_resolved"] for f in fits)


def test_fit_trajectory_slope_and_error():
    """Exact on a line; on AR(1) noise (rho 0.87) the error matches the slope's scatter
    (the fixed-window test above, through this function); NaN without enough records."""
    t = np.arange(50.0)
    assert fit_trajectory(t, 2.0 + 0.3 * t)[0] == pytest.approx(0.3, rel=1e-12)
    rng = np.random.default_rng(5)
    tt = np.linspace(0, 500, 300)
    fits = np.array([fit_trajectory(tt, 3 + V_TRUE * tt + ar1(300, 0.5, 0.87, rng))
                     for _ in range(100)])
    assert 0.8 <= fits[:, 0].std() / fits[:, 1].mean() <= 1.25
    x = np.where(t < 45, np.nan, t)
    assert all(math.isnan(v) for v in fit_trajectory(t, x))


def test_a_short_window_gets_its_drift_error_from_the_noise_it_cannot_measure_itself():
    """Eight records, the first four a faster transient: the window is the last four,
    and a line through each pair of its halves has no residual. The drift error must
    still come from the records' noise (sigma = 0.05 d, the dt = 1 halves of two points:
    slope error ~ sigma sqrt(2) per half), not be round-off (before: ~1e-16 d/t, and a
    short imported run read "differs by 1.7e11 sigma")."""
    rng = np.random.default_rng(3)
    t = np.arange(8.0)
    x = np.where(t < 4, 2.0 * t, 6.0 + 0.5 * (t - 3)) + rng.normal(0, 0.05, 8)
    fit = fit_front_speed(t, x, x_min=-1e9, x_max=1e9)
    assert fit.n_points == 4
    drift_err = math.hypot(fit.slope_first_err, fit.slope_second_err)
    # the late half of all 8 records (4 points, 2 dof) estimates sigma to within ~3x
    # at 95 %; the drift error is 2 sigma (two halves of sqrt(2) sigma each) times
    # the correlation inflation (>= 1)
    assert 2 * 0.05 / 4 < drift_err < 2 * 0.05 * 4 * math.sqrt((1 + 0.95) / (1 - 0.95))
