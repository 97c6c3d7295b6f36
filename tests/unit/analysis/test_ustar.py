"""The per-delta0 u_P* estimators on master-curve data with known u_P* (and alpha)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.ustar import (
    CROSSING_MACH,
    Curve,
    c0_sensitivity,
    crossing_speed,
    fit_ustar,
    fit_ustar_shape,
    template,
    template_crossing,
    total_error,
)


def coverage(z):
    """Fractions of |z| within 1, 2 and 3."""
    z = np.abs(np.asarray(z))
    return [float(np.mean(z <= k)) for k in (1, 2, 3)]


@pytest.mark.parametrize("alpha", [2.05, 2.5, 3.0, 6.0])
@pytest.mark.parametrize("delta0", [0.0, 1e-5, 1e-2])
def test_template_is_the_master_curve(alpha, delta0):
    """The interpolated template against the exact (bisection) master curve."""
    y = np.geomspace(1e-5, 1e5, 500)
    exact = theory.master_curve(y, alpha=alpha, delta0=delta0)
    assert np.max(np.abs(template(y, alpha, delta0) / exact - 1)) < 1e-6


def test_ustar_fit_recovers_the_scale_with_an_honest_error():
    """M from theory.master_curve at a known u_P* = 3.3e-4 with 1 % noise, 40 seeds:
    measured over 60 seeds u_P* within 1 / 2 / 3 sigma in 75 / 95 / 100 %; the residual
    is the noise level (0.9 % rms)."""
    u_star = 3.3e-4
    u = u_star * np.geomspace(0.1, 300, 12)
    mach = theory.master_curve(u / u_star, delta0=1e-3)
    z, resid = [], []
    for seed in range(40):
        noisy = mach * (1 + 0.01 * np.random.default_rng(seed).normal(size=12))
        fit = fit_ustar(u, noisy, 2.5, 1e-3)
        z.append((fit["u_star"] - u_star) / fit["u_star_err"])
        resid.append(fit["residual"])
    _, within2, within3 = coverage(z)
    assert within2 >= 0.85 and within3 >= 0.95
    assert np.mean(resid) == pytest.approx(0.01, rel=0.2)  # 480 draws: 3 % spread


def test_shape_fit_recovers_ustar_and_alpha_eff():
    """M(u_P/u_P*; alpha = 2.7) on 12 points over 0.1..300 u_P*: noise-free, both come
    back to 1e-6; with 1 % noise (60 seeds) both are within 2 sigma in >= 88 % (Student
    t with 10 dof: 93 %) and the median pull is near 0."""
    u_star, alpha = 2e-4, 2.7
    u = u_star * np.geomspace(0.1, 300, 12)
    mach = theory.master_curve(u / u_star, alpha=alpha, delta0=1e-3)
    exact = fit_ustar_shape(u, mach, 2.5, 1e-3)
    assert exact["u_star"] == pytest.approx(u_star, rel=1e-6)
    assert exact["alpha_eff"] == pytest.approx(alpha, abs=1e-6)
    zu, za = [], []
    for seed in range(60):
        noisy = mach * (1 + 0.01 * np.random.default_rng(seed).normal(size=12))
        f = fit_ustar_shape(u, noisy, 2.5, 1e-3)
        zu.append((f["u_star"] - u_star) / f["u_star_err"])
        za.append((f["alpha_eff"] - alpha) / f["alpha_eff_err"])
    assert coverage(zu)[1] >= 0.88 and coverage(za)[1] >= 0.88
    assert abs(np.median(za)) < 0.3


def test_shape_fit_needs_three_points():
    f = fit_ustar_shape([1e-4, 2e-4], [1.1, 1.2], 2.5, 1e-3)
    assert math.isnan(f["u_star"]) and math.isnan(f["alpha_eff"])


def test_crossing_is_exact_on_a_power_law_in_log():
    """M = 1.1 (u/1e-4)^0.1 is a straight line in log-log: the log interpolation is
    exact, u_c = 1e-4 (1.2/1.1)^10; sens = dlog u/dlog c0 = 1/0.1."""
    u = 1e-4 * np.geomspace(0.5, 64, 8)
    m = 1.1 * (u / 1e-4) ** 0.1
    x = crossing_speed(u, m, np.full(8, 0.01), 1.2)
    assert x["u_cross"] == pytest.approx(1e-4 * (1.2 / 1.1) ** 10, rel=1e-12)
    assert x["sens_c0"] == pytest.approx(10.0, rel=1e-12)
    assert x["reason"] is None


def test_crossing_says_why_when_the_data_do_not_bracket_it():
    u = np.geomspace(1e-4, 1e-3, 4)
    low = crossing_speed(u, np.array([1.01, 1.02, 1.05, 1.1]), np.full(4, 0.01), 1.2)
    assert math.isnan(low["u_cross"]) and "never reaches 1.2" in low["reason"]
    high = crossing_speed(u, np.array([1.3, 1.4, 1.5, 1.6]), np.full(4, 0.01), 1.2)
    assert math.isnan(high["u_cross"]) and "already at the weakest" in high["reason"]


def test_crossing_error_is_honest():
    """The template with 1 % noise on a factor-2 grid, 400 seeds: ln(u_c / true u_c)
    over the quoted error is within 2 sigma in >= 92 % (normal: 95 %); the first-order
    propagation misses the curvature of a ratio of noisy logs, by a few per cent."""
    u_star = 1e-4
    u = u_star * np.geomspace(0.1, 300, 12)
    m = theory.master_curve(u / u_star, delta0=1e-3)
    true = u_star * template_crossing(CROSSING_MACH, 2.5, 1e-3)
    z = []
    for seed in range(400):
        noisy = m * (1 + 0.01 * np.random.default_rng(seed).normal(size=12))
        x = crossing_speed(u, noisy, np.full(12, 0.01))
        z.append(math.log(x["u_cross"] / true) / x["err_rel"])
    assert coverage(z)[1] >= 0.92
    # the straight line in log between points a factor 2 apart cuts the curve's chord:
    # noise-free, u_c is 2.4 % low, 0.4 sigma. The same factor at every delta0 when
    # the grid is the same in u_P/u_P*, so it leaves the exponent alone.
    exact = crossing_speed(u, m, np.full(12, 0.01))
    assert abs(math.log(exact["u_cross"] / true)) < 0.5 * exact["err_rel"]


def test_template_crossing_inverts_the_master_curve():
    y_c = template_crossing(1.2, 2.5, 1e-3)
    assert float(theory.master_curve(y_c, delta0=1e-3)) == pytest.approx(1.2, rel=1e-6)
    assert 2.0 < y_c < 3.5  # the end of the weak regime on the Hertz template


def test_c0_sensitivity_of_the_template_fit():
    """Scaling M by 1/(1 + e) is c0 -> c0 (1 + e); on the strong branch alone
    M ~ y^0.19, so u_P* moves by 1/0.19 ~ 5 per unit log c0; on the weak branch,
    where M - 1 is small, much more."""
    u_star = 1e-4
    strong = u_star * np.geomspace(100, 1000, 6)
    weak = u_star * np.geomspace(0.1, 1, 6)

    def fit(u, m):
        return fit_ustar(u, m, 2.5, 1e-3)

    s_strong = c0_sensitivity(fit, strong, theory.master_curve(strong / u_star, delta0=1e-3))
    s_weak = c0_sensitivity(fit, weak, theory.master_curve(weak / u_star, delta0=1e-3))
    assert s_strong == pytest.approx(1 / 0.195, rel=0.05)
    assert s_weak > 20


def test_total_error_adds_the_parts_in_quadrature():
    c = Curve("k", 1e-3, np.ones(3), np.ones(3), np.ones(3), 0.1, c0_err_norm=0.01,
              c0_err_ensemble=0.02, c0_err_law=0.03)
    assert total_error(2.0, 0.03, 4.0, c) == pytest.approx(2.0 * math.sqrt(0.03**2 + 0.04**2
                                                                           + 0.02**2))
    unknown = Curve("k", 1e-3, np.ones(3), np.ones(3), np.ones(3), 0.1, math.nan, math.nan,
                    math.nan)
    assert total_error(2.0, 0.03, 4.0, unknown) == pytest.approx(0.06)
    assert math.isnan(total_error(2.0, math.nan, 4.0, c))
