"""c0 in full: the fits across delta0 and the weak-piston cross-check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.c0 import c0_fits, weak_limit

FIG5_Y = np.geomspace(0.1, 300.0, 12)


def test_c0_fits_hold_each_law():
    """Noise-free c0 = 0.7 d^(1/4) (1 + 1.5 d^(1/2)): the corrected fit returns B and C,
    the free one the leading 1/4, the pure law an apparent exponent above 1/4."""
    d = np.geomspace(1e-5, 1e-2, 5)
    c = 0.7 * d**0.25 * (1 + 1.5 * np.sqrt(d))
    out = c0_fits(d, c, 0.01 * c, 2.5)
    assert out["corrected"]["B"] == pytest.approx(0.7, rel=1e-6)
    assert out["corrected"]["C"] == pytest.approx(1.5, rel=1e-5)
    assert out["corrected"]["leading_exponent"] == theory.sound_speed_exponent(2.5)
    assert out["corrected_free"]["exponent"] == pytest.approx(0.25, abs=1e-6)
    assert 0.26 < out["power_law"]["exponent"] < 0.28
    assert len(out["local_slopes"]) == 4


def test_c0_fits_for_another_alpha_use_its_leading_exponent():
    d = np.geomspace(1e-5, 1e-2, 5)
    c = 0.5 * d**0.5 * (1 - 0.8 * np.sqrt(d))  # alpha = 3: c0 ~ delta0^(1/2)
    out = c0_fits(d, c, 0.01 * c, 3.0)
    assert out["corrected"]["leading_exponent"] == 0.5
    assert out["corrected"]["C"] == pytest.approx(-0.8, rel=1e-5)


def weak_data(rng, u_star=1e-4, c0=0.1, noise=0.01):
    u = u_star * FIG5_Y
    v = c0 * theory.master_curve(FIG5_Y, delta0=1e-3) * (1 + noise * rng.normal(size=12))
    return u, v, noise * v


def test_weak_limit_extrapolates_to_c0_with_an_honest_error():
    """The master curve with 1 % noise and a c0 known to 1 %: the straight line through
    the 5 points with u_P/u_P* <= 2 meets u_P = 0 at c0 times the line's own bias on
    the template (ratio_template, 1.009 here); ratio / ratio_template is 1 within
    2 sigma in >= 90 % of 300 seeds (normal: 95 %)."""
    z = []
    for seed in range(300):
        u, v, e = weak_data(np.random.default_rng(seed))
        out = weak_limit(u, v, e, c0=0.1, c0_rel_err=0.01, u_star=1e-4, alpha=2.5,
                         delta0=1e-3)
        z.append((out["ratio"] / out["ratio_template"] - 1) / out["ratio_err"])
    assert out["n_points"] == 5 and out["reason"] is None
    assert out["ratio_template"] == pytest.approx(1.009, abs=0.002)
    assert np.mean(np.abs(z) < 2) >= 0.9
    assert abs(np.median(z)) < 0.2


def test_weak_limit_sees_a_c0_that_is_off():
    """A weak-piston c0 5 % low against a sweep measured to 0.1 %: the ratio says 1.05."""
    u, v, e = weak_data(np.random.default_rng(0), noise=0.001)
    out = weak_limit(u, v, e, c0=0.095, c0_rel_err=0.001, u_star=1e-4, alpha=2.5, delta0=1e-3)
    assert out["ratio"] / out["ratio_template"] == pytest.approx(0.1 / 0.095, rel=0.003)
    assert (out["ratio"] / out["ratio_template"] - 1) / out["ratio_err"] > 10


def test_weak_limit_with_no_weak_points_takes_the_two_weakest_and_says_so():
    u = 1e-4 * np.array([3.0, 10.0, 30.0])
    v = 0.1 * theory.master_curve(u / 1e-4, delta0=1e-3)
    out = weak_limit(u, v, 0.01 * v, c0=0.1, c0_rel_err=0.01, u_star=1e-4, alpha=2.5,
                     delta0=1e-3)
    assert out["n_points"] == 2 and "two weakest" in out["reason"]
    assert out["y_max_used"] == pytest.approx(10.0)
    # far from linear there: the template's own line is well above 1, and says so
    assert out["ratio_template"] > 1.05
    none = weak_limit(u[:1], v[:1], v[:1], c0=0.1, c0_rel_err=0.01, u_star=1e-4, alpha=2.5,
                      delta0=1e-3)
    assert math.isnan(none["ratio"]) and none["reason"] == "1 points"
