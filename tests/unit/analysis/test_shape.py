"""Profile shape: width, asymmetry and the front-model fits on profiles known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from granshock_cli.analysis import shape
from granshock_cli.analysis.shape import (
    comoving_profile,
    fit_profile,
    front_model,
    front_problem,
    width_and_asymmetry,
)

U_P = 2e-3


def exact_shape(p, x0):
    """Width and Q of u_P / (1 + sum_i exp(p_i (X - x0))) without the module's code.

    The width from the analytic slope u_P Z' / (1 + Z)^2 maximised on a 2e-4 d grid
    (the slope is flat at its maximum: the grid error is ~1e-8 relative); Q from
    adaptive quadrature, cut where the integrands fall below e^-60.
    """
    x = np.linspace(x0 - 40.0, x0 + 40.0, 400001)
    z = sum(np.exp(pi * (x - x0)) for pi in p)
    dz = sum(pi * np.exp(pi * (x - x0)) for pi in p)
    width = 1.0 / np.max(dz / (1.0 + z) ** 2)

    def zf(xx):
        return sum(math.exp(pi * (xx - x0)) for pi in p)

    xs = brentq(lambda xx: zf(xx) - 1.0, x0 - 50.0, x0 + 50.0)  # u(x*) = u_P / 2
    ahead = quad(lambda xx: 1.0 / (1.0 + zf(xx)), xs, x0 + 60.0 / max(p), limit=200)[0]
    behind = quad(lambda xx: zf(xx) / (1.0 + zf(xx)), x0 - 60.0 / min(p), xs, limit=200)[0]
    return width, ahead / behind


@pytest.mark.parametrize("p", [0.2, 1.0])
def test_width_and_asymmetry_of_a_logistic_front(p):
    """The logistic's maximum slope is u_P p / 4, so Delta = 4 / p; it is point-symmetric
    about its midpoint, so Q = 1. np.gradient on a 0.01 d grid: relative error
    (h p)^2 / 6 < 2e-5."""
    x = np.linspace(-200, 200, 40001)
    w, q = width_and_asymmetry(x, front_model(x, 1.0, 0.0, p), 1.0)
    assert w == pytest.approx(4.0 / p, rel=1e-4)
    assert q == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize(("l_behind", "l_ahead"), [(4.0, 1.0), (1.0, 3.0)])
def test_width_and_asymmetry_of_two_exponential_tails(l_behind, l_ahead):
    """u = u_P (1 - exp(X / L1) / 2) behind, u_P exp(-X / L2) / 2 ahead: x* = 0,
    Q = (u_P L2 / 2) / (u_P L1 / 2) = L2 / L1, and the steepest slope is u_P / (2 min L)
    at X = 0, so Delta = 2 min(L1, L2). On a 1e-3 d grid the central difference next to
    the kink sees exp(-h / L) of that slope: relative error h / min L <= 1e-3."""
    x = np.linspace(-100.0, 100.0, 200001)
    u = np.where(x < 0, 1.0 - 0.5 * np.exp(x / l_behind), 0.5 * np.exp(-x / l_ahead))
    w, q = width_and_asymmetry(x, u, 1.0)
    assert w == pytest.approx(2.0 * min(l_behind, l_ahead), rel=2e-3)
    assert q == pytest.approx(l_ahead / l_behind, rel=1e-4)  # trapezoid error O(h^2)


def test_asymmetry_is_undefined_without_a_crossing():
    x = np.linspace(-10.0, 10.0, 201)
    assert math.isnan(width_and_asymmetry(x, np.full_like(x, 0.3), 1.0)[1])
    assert math.isnan(width_and_asymmetry(x, np.full_like(x, 1.0), 1.0)[1])


@pytest.mark.parametrize(("p", "terms", "width_tol", "q_tol"),
                         [((0.4,), 1, 0.005, 1e-6), ((0.15, 0.6, 2.0), 3, 0.02, 0.015)])
def test_profile_fit_recovers_a_known_front(p, terms, width_tol, q_tol):
    """The model itself with white noise of 0.1 % of u_P on 280 points. Over 20 seeds
    the fitted width is off by 0.10 % rms (1 term) and 0.44 % rms (3 terms, max
    0.76 %), Q by 0.25 % rms (3 terms; one term is exactly symmetric): the tolerances
    are 4-6 of those. The residual is the noise: its rms over 280 points is known to
    1/sqrt(560) = 4 %, so 20 %."""
    rng = np.random.default_rng(1)
    x = np.arange(-80.0, 60.0, 0.5)
    u = front_model(x, U_P, 3.0, *p) + rng.normal(scale=1e-3 * U_P, size=x.size)
    fit = fit_profile(x, u, U_P, terms)
    true_w, true_q = exact_shape(p, 3.0)
    assert fit.converged
    assert fit.residual_rms == pytest.approx(1e-3 * U_P, rel=0.2)
    assert fit.width == pytest.approx(true_w, rel=width_tol)
    assert fit.asymmetry == pytest.approx(true_q, rel=q_tol)
    if terms == 1:
        # one term is identifiable: the rate to the width's 0.1 %, the midpoint to
        # noise / max slope / sqrt(~10 points across the front) = 0.003 d
        assert fit.p[0] == pytest.approx(0.4, rel=0.005)
        assert fit.x0 == pytest.approx(3.0, abs=0.02)


def test_profile_fit_needs_points():
    x = np.arange(9.0)
    assert fit_profile(x, front_model(x, U_P, 4.0, 1.0), U_P, 3) is None  # < 2 terms + 4
    x_nan = np.where(x > 0, np.nan, 0.0)
    assert fit_profile(x, x_nan, U_P, 1) is None  # NaN points do not count


def test_profile_fit_reports_a_failed_fit():
    """A front much sharper than the grid of rates the fit starts from: the starting
    rates (0.3, 1, 3) x 4 / Delta_data exceed the bound 1e3 when Delta < 0.012 d, so the
    optimiser refuses to start and the fit says it failed, with NaN, not its guess."""
    x = np.arange(-2.0, 2.0, 5e-4)
    sharp = front_model(x, U_P, 0.0, 400.0)  # Delta = 0.01 d
    fit = fit_profile(x, sharp, U_P, 3)
    assert not fit.converged and fit.status == "failed" and "optimiser" in fit.reason
    assert all(math.isnan(v) for v in (fit.x0, *fit.p, fit.width, fit.asymmetry))
    assert fit_profile(x, front_model(x, U_P, 0.0, 200.0), U_P, 3).converged  # Delta 0.02


@pytest.mark.parametrize("profile", ["flat", "rising"])
def test_profile_fit_says_no_without_a_front(profile):
    """A profile at rest everywhere, or rising towards the undisturbed side, has no
    front: the fit is rejected (before the optimiser, which used to call both
    converged with a finite width that analyze took as the shock width)."""
    x = np.arange(-50.0, 50.0, 0.5)
    u = np.zeros_like(x) if profile == "flat" else front_model(-x, U_P, 0.0, 0.3)
    for terms in (1, 3):
        fit = fit_profile(x, u, U_P, terms)
        assert not (fit.converged and math.isfinite(fit.width))
        assert fit.status == "rejected" and "no front" in fit.reason
        assert math.isnan(fit.width) and math.isnan(fit.asymmetry)


def test_front_problem_levels():
    """The behind tenth must average above 0.75 u_P, the ahead tenth below 0.25 u_P."""
    x = np.arange(100.0)
    step = np.where(x < 50, 1.0, 0.0)
    assert front_problem(x, step, 1.0) == ""
    assert front_problem(x, 0.7 * step, 1.0) != ""  # never reaches u_P behind
    assert front_problem(x, step + 0.3, 1.0) != ""  # never comes to rest ahead


def test_profile_fit_at_a_bound_is_not_a_result():
    """Two exponential tails, a slow one behind (L1 = 30 d) and one far sharper than the
    0.5 d grid ahead (L2 = 0.02 d): the three-term fit wants a rate beyond 1e3 / d for
    the sharp side and ends at the bound, so its width and Q would be the bound's."""
    x = np.arange(-60.0, 60.0, 0.5)
    with np.errstate(over="ignore"):
        u = U_P * np.where(x < 0, 1 - 0.5 * np.exp(x / 30.0), 0.5 * np.exp(-x / 0.02))
    fit = fit_profile(x, u, U_P, 3)
    assert fit.status == "at_bound" and "upper bound" in fit.reason
    assert max(fit.p) == pytest.approx(1e3, rel=1e-3)
    assert not fit.converged and math.isnan(fit.width) and math.isnan(fit.asymmetry)
    # a step sharper than its 0.01 d grid: the one-term rate runs to the bound too
    xs = np.arange(-5.0, 5.0, 0.01) + 0.005
    step = fit_profile(xs, np.where(xs < 0, U_P, 0.0), U_P, 1)
    assert step.status == "at_bound" and "p1" in step.reason and math.isnan(step.width)


def test_profile_fit_that_never_moved_is_not_a_result(monkeypatch):
    """An optimiser that returns its starting guess (the three-term guess has Q = 0.337
    whatever the front, the value weak runs used to quote) is reported as such."""
    def stuck(model, x, u, p0, **kwargs):
        return np.asarray(p0, float), None

    monkeypatch.setattr(shape, "curve_fit", stuck)
    x = np.arange(-60.0, 60.0, 0.5)
    fit = fit_profile(x, front_model(x, U_P, 0.0, 0.3), U_P, 3)
    assert fit.status == "at_start" and math.isnan(fit.asymmetry)


def test_profile_fit_that_does_not_describe_the_profile_is_rejected():
    """A front with a 20 % dip behind it: the model (monotonic) misses the dip by more
    than 0.1 u_P rms over the profile."""
    x = np.arange(-60.0, 60.0, 0.5)
    u = front_model(x, U_P, 0.0, 0.3) * np.where(np.abs(x + 30) < 20, 0.2, 1.0)
    fit = fit_profile(x, u, U_P, 1)
    assert fit.status == "rejected" and "residual" in fit.reason


def test_comoving_average_recovers_a_travelling_profile():
    centres = np.arange(0.5, 200.0)

    def shape(xx):
        return 1e-3 / (1 + np.exp(0.5 * xx))

    fronts = 20.0 + 0.3 * np.arange(0, 400, 10)
    profs = [shape(centres - f) for f in fronts]
    grid, mean, cnt = comoving_profile(centres, profs, fronts, range(len(fronts)),
                                       lambda k: 0.0, 200.0, 0.5, behind=15, ahead=20)
    # linear interpolation on 1 d bins: error <= h^2/8 max|u''| = 3e-6 here
    np.testing.assert_allclose(mean, shape(grid), atol=4e-6)
    np.testing.assert_array_equal(cnt, len(fronts))  # every record covers [-15, 20]


def test_comoving_average_leaves_uncovered_points_empty():
    """Bins within 2 d of the piston are dropped: with the piston at 10 and the front at
    20, X < -8 has no data (NaN, count 0)."""
    centres = np.arange(0.5, 100.0)
    grid, mean, cnt = comoving_profile(centres, [np.ones(100)], [20.0], [0], lambda k: 10.0,
                                       100.0, 0.5)
    assert grid[0] == pytest.approx(-10.0)
    assert np.all(np.isnan(mean[grid < -7.5])) and np.all(cnt[grid < -7.5] == 0)
    assert np.all(mean[(grid > -7.5) & (grid < 78.5)] == 1.0)


def test_profile_fit_does_not_depend_on_the_velocity_scale():
    """The same noisy front at u_P = 1e-3 and at 1e-7 (a weak shock at delta0 = 1e-5)
    is the same fit: the model is linear in u_P. Fitting u itself, the optimiser's
    absolute tolerances stopped it near its guess at small u_P (Q -> 0.337, the
    three-term guess's, and a one-term width of 8.7 d for this 13.3 d front)."""
    rng = np.random.default_rng(0)
    x = np.arange(-80.0, 80.0, 0.5)
    shape_ = front_model(x, 1.0, 0.0, 0.3) + rng.normal(scale=0.03, size=x.size)
    for terms in (1, 3):
        big, small = (fit_profile(x, up * shape_, up, terms) for up in (1e-3, 1e-7))
        assert big.converged and small.converged
        assert small.width == pytest.approx(big.width, rel=1e-6)
        assert small.asymmetry == pytest.approx(big.asymmetry, rel=1e-6)
        assert small.residual_rms == pytest.approx(1e-4 * big.residual_rms, rel=1e-6)
        assert big.width == pytest.approx(4.0 / 0.3, rel=0.03)
