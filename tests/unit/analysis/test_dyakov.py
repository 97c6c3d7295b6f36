"""Dyakov's test on the data: L with propagated errors, verdicts that can say no."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.dyakov import (
    DYAKOV_SIGMA,
    dyakov_curve,
    dyakov_data,
    dyakov_from_fit,
    judge,
)

U = np.geomspace(1e-5, 3e-3, 12)  # a factor 1.68 apart, as a 12-point sweep


def curve_kw(v):
    return {"c0": float(v[0]), "c0_rel_err": 0.01, "alpha": 2.5, "delta0": 1e-3,
            "u_star": 3.4e-5}


def test_dyakov_on_the_master_curve_tends_to_its_limits():
    """L = -(1 - k)/(1 + k) with k = dlog M / dlog u_P: the weak limit is acoustic
    (k -> 0, L -> -1); the strong branch M ~ u_P^(1/5) (Hertz) gives L -> -2/3.
    At u_P / u_P* = 1e-4 and 1e6 the curve is within 1e-4 of both limits."""
    dy = dyakov_from_fit(np.array([1e-4, 1e6]), 1.0, 2.5, 1e-3)
    assert dy[0] == pytest.approx(-1.0, abs=1e-4)
    assert dy[1] == pytest.approx(-2.0 / 3.0, abs=1e-4)


def test_data_L_is_exact_on_a_power_law_and_the_theory_identity():
    """v_S ~ u_P^0.2 on a factor-1.68 grid: k = 0.2 exactly in log-log, so
    L = -(1 - 0.2)/(1 + 0.2) at every point, edges included; on a fine grid it is
    theory.dyakov_parameter's L (which differentiates in u_P, exact for a line)."""
    v = 0.1 * (U / 1e-5) ** 0.2
    lpar, err = dyakov_data(U, v, 0.01 * v)
    np.testing.assert_allclose(lpar, -(1 - 0.2) / (1 + 0.2), rtol=1e-12)
    assert np.all(err > 0)
    fine = np.geomspace(1e-5, 3e-3, 400)
    vf = 0.1 * theory.master_curve(fine / 3.4e-5, delta0=1e-3)
    np.testing.assert_allclose(dyakov_data(fine, vf, 0.01 * vf)[0][5:-5],
                               theory.dyakov_parameter(fine, vf)[5:-5], atol=1e-4)


def test_error_propagation_matches_the_scatter():
    """The master curve with 1 % independent noise on v_S, 2000 seeds: at every
    point the spread of L matches the propagated error within 8 % (the error of a
    standard deviation from 2000 draws is 1.6 %; first-order propagation misses a
    little at the edge points, where the one-sided differences amplify the noise)."""
    v = 0.1 * theory.master_curve(U / 3.4e-5, delta0=1e-3)
    draws, errs = [], []
    rng = np.random.default_rng(0)
    for _ in range(2000):
        noisy = v * (1 + 0.01 * rng.normal(size=len(U)))
        lpar, err = dyakov_data(U, noisy, 0.01 * noisy)
        draws.append(lpar)
        errs.append(err)
    ratio = np.std(draws, axis=0) / np.mean(errs, axis=0)
    assert np.all(np.abs(ratio - 1) < 0.08), ratio


def test_a_hugoniot_with_v_falling_gently_splits():
    """v_S ~ u_P^(-1/2): L = -(1 - k)/(1 + k) = -3 < -1 at every point (splitting),
    tens of errors beyond the bound: unstable, margin < 0."""
    v = 0.1 * (U / U[0]) ** -0.5
    out = dyakov_curve(U, v, 0.01 * v, **curve_kw(v))
    np.testing.assert_allclose(out["L_data"], -3.0, rtol=1e-12)
    assert not out["stable"]
    assert out["margin_min"] < -DYAKOV_SIGMA
    assert set(out["violation"]) == {"splitting"}


def test_a_hugoniot_with_v_falling_steeply_corrugates():
    """v_S ~ u_P^(-3/2): k = -3/2, L = -(1 - k)/(1 + k) = 5 > 1 + 2 M_S (M_S ~ 1):
    the upper bound fails (corrugation)."""
    v = 0.1 * (U / U[0]) ** -1.5
    out = dyakov_curve(U, v, 0.01 * v, **curve_kw(v))
    np.testing.assert_allclose(out["L_data"], 5.0, rtol=1e-12)
    assert np.all(np.array(out["L_data"]) > np.array(out["upper"]))
    assert not out["stable"] and out["margin_min"] < -DYAKOV_SIGMA
    assert "corrugation" in out["violation"]


def test_a_real_master_curve_is_stable_and_its_theory_L_is_kept():
    v = 0.1 * theory.master_curve(U / 3.4e-5, delta0=1e-3)
    out = dyakov_curve(U, v, 0.01 * v, **curve_kw(v))
    assert out["stable"] and out["stable_theory"]
    np.testing.assert_allclose(out["L"], dyakov_from_fit(U, 3.4e-5, 2.5, 1e-3))
    for key in ("L_data", "L_data_err", "mach_behind", "upper", "upper_err", "margin",
                "stable_points", "violation"):
        assert len(out[key]) == len(U), key


def test_noise_at_the_linear_limit_is_not_a_violation():
    """v_S = c0 (1 + 1 % noise): the Hugoniot is the linear limit L = -1 at every
    point, so noise alone puts L below -1 half the time. (L + 1)/sigma is then a
    standard normal (spread 1 within 8 %), and with the 3-sigma rule fewer than
    3 % of 500 such sweeps are called unstable (12 points each; 0.13 % a point)."""
    rng = np.random.default_rng(1)
    z, unstable = [], 0
    for _ in range(500):
        v = 0.1 * (1 + 0.01 * rng.normal(size=len(U)))
        out = dyakov_curve(U, v, 0.01 * v, **curve_kw(v))
        z.extend((np.array(out["L_data"]) + 1) / np.array(out["L_data_err"]))
        unstable += not out["stable"]
    assert np.std(z) == pytest.approx(1.0, abs=0.08)
    assert abs(np.mean(z)) < 0.1
    assert unstable / 500 < 0.03
    # without the errors (judged on the bounds alone) most would fail
    lpar, _ = dyakov_data(U, v, 0.01 * v)
    assert np.mean(lpar < -1) > 0.2


def test_judge_without_errors_uses_the_bounds():
    out = judge([-1.0, -0.5, -1.2, 4.0], [math.nan, 0.0, math.nan, math.nan],
                [3.0, 3.0, 3.0, 3.0], [0.1] * 4)
    assert out["stable_points"].tolist() == [True, True, False, False]
    assert out["violation"].tolist() == ["", "", "splitting", "corrugation"]
    assert np.all(np.isnan(out["margin"]))


def test_margin_is_the_distance_to_the_nearer_bound_in_errors():
    out = judge([-0.8, 2.0], [0.1, 0.5], [3.0, 3.0], [0.0, 0.0])
    assert out["margin"].tolist() == pytest.approx([2.0, 2.0])
