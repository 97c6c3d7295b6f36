"""Exponent fits and the master-curve collapse on synthetic data with known answers."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from granshock_cli import theory
from granshock_cli.analysis.collapse import (
    collapse,
    dyakov_from_fit,
    fit_ustar,
    power_law,
    strong_exponent,
)


def coverage(z):
    """Fractions of |z| within 1, 2 and 3."""
    z = np.abs(np.asarray(z))
    return [float(np.mean(z <= k)) for k in (1, 2, 3)]


def test_power_law_recovers_exponent_with_an_honest_error():
    """y = 3 x^0.31 with 1 % noise on 8 points, 100 seeds. With 6 degrees of freedom
    the 1- and 2-sigma intervals of an honest error hold 64 % and 91 % (Student t);
    measured 61 % / 89 % over 200 seeds. Binomial spread over 100 seeds: 5 % / 3 %."""
    x = np.geomspace(1e-5, 1e-2, 8)
    z = []
    for seed in range(100):
        y = 3.0 * x**0.31 * (1 + 0.01 * np.random.default_rng(seed).normal(size=8))
        fit = power_law(x, y)
        z.append((fit["exponent"] - 0.31) / fit["exponent_err"])
    within1, within2, _ = coverage(z)
    assert 0.5 <= within1 <= 0.8
    assert within2 >= 0.82


def test_power_law_weights_by_the_errors():
    """A point 10x off but with a 1e6 relative error has no weight: the exact power
    law through the other points comes back."""
    x = np.geomspace(1.0, 100.0, 6)
    y = 2.0 * x**-0.5
    y[2] *= 10.0
    yerr = np.where(np.arange(6) == 2, 1e6 * y, 1e-3 * y)
    fit = power_law(x, y, yerr)
    assert fit["exponent"] == pytest.approx(-0.5, abs=1e-6)
    assert fit["prefactor"] == pytest.approx(2.0, rel=1e-6)
    assert abs(power_law(x, y)["exponent"] + 0.5) > 0.01  # unweighted, the outlier pulls


def test_power_law_needs_two_positive_points():
    fit = power_law([1.0, -2.0, 3.0], [1.0, 2.0, np.nan])
    assert fit["n"] == 1 and math.isnan(fit["exponent"])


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


def test_strong_exponent_with_separate_intercepts():
    groups = []
    for a, us in ((1.0, 1e-4), (2.0, 1e-3)):
        u = us * np.geomspace(10, 1000, 6)
        groups.append((u, a * u**0.2, us))
    assert strong_exponent(groups)["exponent"] == pytest.approx(0.2, abs=1e-9)


def test_strong_exponent_ignores_weak_points():
    """Points below 10 u_P* follow another law; with only those there is no fit."""
    u = 1e-4 * np.geomspace(0.1, 1000, 9)
    v = np.where(u / 1e-4 >= 10, 0.7 * u**0.2, 5.0 * u**0.9)
    assert strong_exponent([(u, v, 1e-4)])["exponent"] == pytest.approx(0.2, abs=1e-9)
    weak = u[u < 1e-3]
    assert math.isnan(strong_exponent([(weak, 0.7 * weak**0.2, 1e-4)])["exponent"])


def test_dyakov_on_the_master_curve_tends_to_its_limits():
    """L = -(1 - k)/(1 + k) with k = dlog M / dlog u_P: the weak limit is acoustic
    (k -> 0, L -> -1); the strong branch M ~ u_P^(1/5) (Hertz) gives L -> -2/3.
    At u_P / u_P* = 1e-4 and 1e6 the curve is within 1e-4 of both limits."""
    dy = dyakov_from_fit(np.array([1e-4, 1e6]), 1.0, 2.5, 1e-3)
    assert dy[0] == pytest.approx(-1.0, abs=1e-4)
    assert dy[1] == pytest.approx(-2.0 / 3.0, abs=1e-4)


def sweep_table(rows_of):
    rows = []
    for d0, c0, pairs in rows_of:
        for u_p, v_s in pairs:
            rows.append({"delta0_group": d0, "delta0": d0, "piston_speed": u_p, "v_S": v_s,
                         "v_S_err": 0.01 * v_s, "c0": c0, "c0_err": 0.01 * c0, "rho0": 0.84,
                         "P0": d0**1.5, "rho_S": 0.86, "P_S": 2 * d0**1.5})
    return pd.DataFrame(rows)


def test_collapse_of_synthetic_sweep_with_unusual_exponents():
    """Data made from the master curve with c0 ~ delta0^0.3 and u* ~ delta0^1.1
    (not the paper's values, so the fit cannot just return its priors)."""
    rng = np.random.default_rng(2)
    groups = []
    for d0 in (1e-5, 1e-4, 1e-3, 1e-2):
        c0 = 2.0 * d0**0.3
        us = 0.5 * d0**1.1
        ratios = np.geomspace(0.2, 200, 10)
        m = theory.master_curve(ratios, delta0=d0) * (1 + 0.01 * rng.normal(size=10))
        groups.append((d0, c0, list(zip(ratios * us, m * c0, strict=True))))
    out = collapse(sweep_table(groups), 2.5)
    # four delta0 decades, 1 % noise: the exponents' errors are ~0.005 and ~0.01
    assert out["c0_exponent"] == pytest.approx(0.3, abs=0.01)
    assert out["ustar_exponent"] == pytest.approx(1.1, abs=0.03)
    # the theory curve's local slope at u/u* in [10, 200] is 0.17-0.19, tending to 1/5
    assert 0.15 < out["strong_exponent"] < 0.2
    assert out["collapse_residual"] < 0.02  # the 1 % noise
    assert out["dyakov_stable"]
    assert set(out["per_delta0"]) == {"1e-05", "0.0001", "0.001", "0.01"}
    first = out["per_delta0"]["1e-05"]
    assert first["u_star"] == pytest.approx(0.5 * 1e-5**1.1, rel=0.03)
    # Hugoniot V/V0 = 1 - u_P / v_S, point by point
    np.testing.assert_allclose(first["hugoniot"]["V_over_V0"],
                               1 - np.array(first["u_p"]) / np.array(first["v_s"]))


@pytest.mark.xfail(strict=True, reason="dyakov_stable is judged on the fitted theory curve "
                   "(L in [-1, 0] for any data), not on the data's Hugoniot: it cannot say no")
def test_dyakov_says_unstable_for_a_hugoniot_that_bends_back():
    """v_S ~ u_P^-1/2: along this Hugoniot L = -(1 - k)/(1 + k) = -3 < -1 (k = -1/2),
    unstable at every point. The data's own L_data says so (np.gradient on 30 points
    of ratio 1.17 gives -3.06 inside, -2.9 at the ends); the verdict does not."""
    u = np.geomspace(1e-4, 1e-2, 30)
    v = 0.2 * (u / 1e-4) ** -0.5
    out = collapse(sweep_table([(1e-3, 0.2, list(zip(u, v, strict=True)))]), 2.5)
    l_data = np.array(out["per_delta0"]["0.001"]["dyakov"]["L_data"])
    np.testing.assert_allclose(l_data[1:-1], -3.0, rtol=0.03)
    assert np.all(l_data < -1.0)
    assert not out["dyakov_stable"]
