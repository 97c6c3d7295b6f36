"""The strong-branch slope, measured and as the template has it on the same points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.strong import (
    strong_delta0_exponent,
    strong_delta0_template,
    strong_exponent,
    strong_exponent_template,
    template_groups,
)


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
    tmpl = strong_exponent_template(template_groups([(u, u_star, 1e-3)], 2.5))
    assert tmpl["exponent"] == pytest.approx(0.185, abs=0.005)
    assert tmpl["n"] == 5
    meas = strong_exponent([(u, 0.3 * m, u_star)])
    assert meas["exponent"] == pytest.approx(tmpl["exponent"], abs=1e-12)
    far = u_star * np.geomspace(1e4, 1e6, 5)
    far_tmpl = strong_exponent_template(template_groups([(far, u_star, 1e-3)], 2.5))
    assert far_tmpl["exponent"] == pytest.approx(
        theory.strong_shock_exponent(2.5), abs=0.003)


def _fig5_grid(delta0s=(1e-4, 1e-3, 1e-2), ratios=(0.1, 300.0, 10)):
    out = []
    for d0 in delta0s:
        us = theory.crossover_speed(d0, alpha=2.5, R=0.5)
        out.append((us * np.geomspace(*ratios), us, d0))
    return out


@pytest.mark.parametrize("h", [0.0, 0.1, 0.25])
def test_strong_delta0_exponent_recovers_a_known_dependence(h):
    """v_S = delta0^h u_P^0.2 on the strong points of three delta0 whose u_P ranges
    hardly overlap (speeds relative to u_P*, as a sweep has them): h and the slope come
    back to rounding."""
    groups = [(u, d0**h * u**0.2, us, d0) for u, us, d0 in _fig5_grid()]
    out = strong_delta0_exponent(groups)
    assert out["exponent"] == pytest.approx(h, abs=1e-9)
    assert out["slope"] == pytest.approx(0.2, abs=1e-9)
    assert out["n_delta0"] == 3


def test_weak_shocks_give_the_c0_exponent_and_one_delta0_gives_nothing():
    """The input that must say no: a branch that only follows c0 ~ delta0^(1/4) (v_S
    flat in u_P) gives h = 1/4, far from the template's; one delta0 alone has no h."""
    flat = [(u, 0.3 * d0**0.25 * np.ones_like(u), us, d0) for u, us, d0 in _fig5_grid()]
    assert strong_delta0_exponent(flat)["exponent"] == pytest.approx(0.25, abs=1e-9)
    one = strong_delta0_exponent(flat[:1])
    assert math.isnan(one["exponent"]) and one["n_delta0"] == 1


def test_template_h_is_small_on_the_grid_and_vanishes_far_out():
    """The master curve's own h on the sweep's strong points: 1/4 - (5/4) x its
    apparent slope there, 0.0145 on the fig5-3d grid (a slope of 0.188), and -> 0 as
    u_P/u_P* -> inf; data that follow the template exactly give it back."""
    grid = _fig5_grid()
    tmpl = strong_delta0_template(template_groups(grid, 2.5), 2.5)
    assert tmpl["exponent"] == pytest.approx(0.0145, abs=0.001)
    data = [(u, 0.7 * d0**0.25 * theory.master_curve(u / us, delta0=d0), us, d0)
            for u, us, d0 in grid]
    assert strong_delta0_exponent(data)["exponent"] == pytest.approx(tmpl["exponent"],
                                                                     abs=1e-12)
    far = strong_delta0_template(template_groups(_fig5_grid(ratios=(1e4, 1e6, 5)), 2.5), 2.5)
    assert abs(far["exponent"]) < 0.002


def test_strong_delta0_error_covers_noisy_data():
    """2 % noise on the template, 400 draws: the pulls (h - h_template) / err follow
    Student's t with the fit's 9 degrees of freedom (std sqrt(9/7) = 1.13, 7.6 % beyond
    2). An error too small by 1.5x would put a quarter of the draws beyond 2."""
    grid = _fig5_grid()
    tmpl = strong_delta0_template(template_groups(grid, 2.5), 2.5)["exponent"]
    exact = [(u, d0**0.25 * theory.master_curve(u / us, delta0=d0), us, d0)
             for u, us, d0 in grid]
    rng = np.random.default_rng(7)
    pulls = []
    for _ in range(400):
        data = [(u, v * (1 + 0.02 * rng.standard_normal(len(u))), us, d0)
                for u, v, us, d0 in exact]
        out = strong_delta0_exponent(data)
        pulls.append((out["exponent"] - tmpl) / out["exponent_err"])
    pulls = np.asarray(pulls)
    assert 0.95 < np.std(pulls) < 1.3
    assert 0.04 < np.mean(np.abs(pulls) > 2.0) < 0.12
