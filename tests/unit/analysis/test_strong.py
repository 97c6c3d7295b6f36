"""The strong-branch slope, measured and as the template has it on the same points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.strong import strong_exponent, strong_exponent_template


def test_strong_exponent_with_separate_intercepts():
    groups = []
    for a, us in ((1.0, 1e-4), (2.0, 1e-3)):
        u = us * np.geomspace(10, 1000, 6)
        groups.append((u, a * u**0.2, us))
    out = strong_exponent(groups)
    assert out["exponent"] == pytest.approx(0.2, abs=1e-9)
    assert (out["y_min"], out["y_max"]) == (pytest.approx(10.0), pytest.approx(1000.0))


def test_strong_exponent_ignores_weak_points():
    """Points below 10 u_P* follow another law; with only those there is no fit."""
    u = 1e-4 * np.geomspace(0.1, 1000, 9)
    v = np.where(u / 1e-4 >= 10, 0.7 * u**0.2, 5.0 * u**0.9)
    assert strong_exponent([(u, v, 1e-4)])["exponent"] == pytest.approx(0.2, abs=1e-9)
    weak = u[u < 1e-3]
    assert math.isnan(strong_exponent([(weak, 0.7 * weak**0.2, 1e-4)])["exponent"])


def test_template_slope_on_the_fig5_strong_points_is_below_one_fifth():
    """u_P/u_P* = 10..300 (the fig5 grid's strong end): the master curve's own slope
    over those points is ~0.185, not its asymptote 1/5; data that follow the template
    exactly give the same number, so that is what a measured slope is to be held to."""
    u_star = 1e-4
    u = u_star * np.geomspace(0.1, 300, 12)
    m = theory.master_curve(u / u_star, delta0=1e-3)
    tmpl = strong_exponent_template([(u, u_star, 1e-3)], 2.5)
    assert tmpl["exponent"] == pytest.approx(0.185, abs=0.005)
    assert tmpl["n"] == 5
    meas = strong_exponent([(u, 0.3 * m, u_star)])
    assert meas["exponent"] == pytest.approx(tmpl["exponent"], abs=1e-12)
    far = u_star * np.geomspace(1e4, 1e6, 5)
    assert strong_exponent_template([(far, u_star, 1e-3)], 2.5)["exponent"] == pytest.approx(
        theory.strong_shock_exponent(2.5), abs=0.003)
