"""Dyakov's test on the measured Hugoniot: L = j^2 dV/dP, bootstrap bands, verdicts
that can say no and that do not say yes when the band crosses a bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.dyakov import (
    DYAKOV_SIGMA,
    dyakov_curve,
    dyakov_from_fit,
    dyakov_from_v,
    hugoniot_L,
    judge,
)

U = np.geomspace(1e-5, 3e-3, 12)  # a factor 1.68 apart, as a 12-point sweep
RHO0 = 0.84
KW = {"c0": 0.1, "c0_rel_err": 0.01, "alpha": 2.5, "delta0": 1e-3, "u_star": 3.4e-5}


def hugoniot(v, rel, u=U):
    """The Hugoniot of the jump conditions for v_S(u_P): V/V0 = 1 - u/v, P = rho0 u v,
    each with a relative error ``rel`` (V/V0's on the compression 1 - V/V0)."""
    e, p = u / v, RHO0 * u * v
    return {"V_over_V0": 1.0 - e, "V_over_V0_err": rel * e, "P": p, "P_err": rel * p,
            "v_s": v, "v_s_err": rel * v, "rho0": RHO0}


def noisy(h, rel, rng):
    """One measurement of the Hugoniot ``h``: every value redrawn with its errors."""
    out = dict(h)
    for name in ("V_over_V0", "P", "v_s"):
        out[name] = h[name] + h[f"{name}_err"] * rng.normal(size=len(h[name]))
    return out


def master(u=U):
    return 0.1 * theory.master_curve(u / 3.4e-5, delta0=1e-3)


def test_dyakov_on_the_master_curve_tends_to_its_limits():
    """L = -(1 - k)/(1 + k) with k = dlog M / dlog u_P: the weak limit is acoustic
    (k -> 0, L -> -1); the strong branch M ~ u_P^(1/5) (Hertz) gives L -> -2/3.
    At u_P / u_P* = 1e-4 and 1e6 the curve is within 1e-4 of both limits."""
    dy = dyakov_from_fit(np.array([1e-4, 1e6]), 1.0, 2.5, 1e-3)
    assert dy[0] == pytest.approx(-1.0, abs=1e-4)
    assert dy[1] == pytest.approx(-2.0 / 3.0, abs=1e-4)


def test_hugoniot_L_is_the_identity_on_the_jump_conditions_and_scales_with_j2():
    """On V/V0 = 1 - u/v, P = rho0 u v the measured-Hugoniot L is -(1 - k)/(1 + k)
    with the same log-log differences of v_S (round-off), exact on a power law
    (k = 0.2, edges included); a stress 10 % above the momentum jump (P = 1.1 rho0 u v)
    divides L by 1.1 (L is j^2 over the Rayleigh slope times the shape factor)."""
    v = master()
    h = hugoniot(v, 0.0)
    np.testing.assert_allclose(hugoniot_L(U, h["V_over_V0"], h["P"], v, RHO0),
                               dyakov_from_v(U, v), rtol=1e-9)
    vp = 0.1 * (U / U[0]) ** 0.2
    hp = hugoniot(vp, 0.0)
    np.testing.assert_allclose(hugoniot_L(U, hp["V_over_V0"], hp["P"], vp, RHO0),
                               -(1 - 0.2) / (1 + 0.2), rtol=1e-9)
    np.testing.assert_allclose(hugoniot_L(U, hp["V_over_V0"], 1.1 * hp["P"], vp, RHO0),
                               -(1 - 0.2) / (1 + 0.2) / 1.1, rtol=1e-9)
    # no compression resolved (V/V0 >= 1) or no stress jump: no L
    bad = hugoniot_L(U[:3], np.array([1.0, 0.99, 0.98]), np.array([1.0, 2.0, 3.0]),
                     np.ones(3), 1.0)
    assert np.isnan(bad[0])


@pytest.mark.parametrize("k", [-0.97, -1.0, -1.03])
def test_k_near_minus_one_is_not_called_stable(k):
    """v_S ~ u_P^k with k near -1 and 1 % errors: P = rho0 u v ~ u^(1+k) changes by
    1.6 % or less between neighbours, so dP is not resolved, L's replicates run to
    +-infinity and the 3-sigma band crosses a bound at every point: not stable (the
    first build's linear errors, 2/(1 + k)^2, called k = -0.97 stable), and not
    unstable either: unresolved, margins within +-2 sigma."""
    v = 0.1 * (U / U[0]) ** k
    out = dyakov_curve(U, hugoniot(v, 0.01), **KW)
    assert not out["stable"] and out["verdict"] == "unresolved"
    lo, hi = (np.array(b) for b in out["L_band"])
    assert np.all((lo < -1.0) | (hi > np.array(out["upper"])))
    assert set(out["point_verdict"]) == {"unresolved"}
    assert np.all(np.abs(out["margin"]) < 2.0)


def test_past_the_lower_bound_splits():
    """v_S ~ u_P^(-1/2): L = -(1 - k)/(1 + k) = -3 < -1 at every point, 17 sigma
    beyond the bound inside (measured), 5.8-6.7 at the one-sided end points: unstable."""
    v = 0.1 * (U / U[0]) ** -0.5
    out = dyakov_curve(U, hugoniot(v, 0.01), **KW)
    np.testing.assert_allclose(out["L_data"], -3.0, rtol=1e-9)
    assert not out["stable"] and out["verdict"] == "unstable"
    assert out["margin_min"] < -5.0
    assert set(out["violation"]) == {"splitting"}


def test_past_the_upper_bound_corrugates():
    """v_S ~ u_P^(-3/2): k = -3/2, L = 5 > 1 + 2 M_S (M_S <= 1 here): the upper bound
    fails at every point, by more than 3 sigma (measured 3.9 at the first, ~20 inside)."""
    v = 0.1 * (U / U[0]) ** -1.5
    out = dyakov_curve(U, hugoniot(v, 0.01), **KW)
    np.testing.assert_allclose(out["L_data"], 5.0, rtol=1e-9)
    assert np.all(np.array(out["L_data"]) > np.array(out["upper"]))
    assert out["verdict"] == "unstable" and out["margin_min"] < -DYAKOV_SIGMA
    assert set(out["violation"]) == {"corrugation"}


def test_the_master_curve_is_stable_with_a_finite_margin():
    """The master curve (u_P/u_P* from 0.3 to 88) with 0.2 % errors: every point's
    band inside; the nearer bound is -1 at the weakest piston (L + 1 = 0.055 there),
    about 4.5 sigma away (measured 4.6): a finite distance, not the 43-197 sigma of
    the upper bound. With 1 % errors the same weakest point is unresolved (margin
    ~0.9): the verdict says when dv_S/du_P > 0 is not shown."""
    v = master()
    out = dyakov_curve(U, hugoniot(v, 0.002), **KW)
    assert out["stable"] and out["verdict"] == "stable" and out["stable_theory"]
    assert 3.5 < out["margin_min"] < 6.0
    assert int(np.argmin(out["margin"])) == 0
    assert np.all(np.array(out["margin_upper"]) > 20.0)
    np.testing.assert_allclose(out["L"], dyakov_from_fit(U, 3.4e-5, 2.5, 1e-3))
    for key in ("L_data", "L_data_err", "L_median", "L_vs", "mach_behind", "upper", "margin",
                "stable_points", "point_verdict", "violation"):
        assert len(out[key]) == len(U), key
    rough = dyakov_curve(U, hugoniot(v, 0.01), **KW)
    assert rough["point_verdict"][0] == "unresolved" and not rough["stable"]
    assert 0.0 < rough["margin"][0] < 2.0


def test_the_bootstrap_spread_matches_the_scatter_of_measurements():
    """200 measurements of the master curve's Hugoniot with 1 % errors: the spread of
    the measured L at the inner points matches the bootstrap's within 15 % (the
    error of a standard deviation from 200 draws is 5 %; the bootstrap spread of one
    measurement varies by a few % with the measurement)."""
    v = master()
    h = hugoniot(v, 0.01)
    rng = np.random.default_rng(3)
    meas, spread = [], []
    for _ in range(200):
        m = noisy(h, 0.01, rng)
        meas.append(hugoniot_L(U, m["V_over_V0"], m["P"], m["v_s"], RHO0))
        spread.append(dyakov_curve(U, m, **KW, n_boot=400)["L_data_err"])
    ratio = np.std(meas, axis=0)[1:-1] / np.median(spread, axis=0)[1:-1]
    assert np.all(np.abs(ratio - 1) < 0.15), ratio


def test_noise_at_the_linear_limit_is_rarely_a_violation():
    """v_S = c0 (the linear limit L = -1 at every point) measured with 1 % errors:
    noise alone puts L below -1 half the time, but with the 3-sigma rule fewer than
    5 % of 200 sweeps have a point called unstable (0.13 % a point one-sided, 12
    points), and none is called stable (every band crosses -1)."""
    rng = np.random.default_rng(1)
    h = hugoniot(np.full(len(U), 0.1), 0.01)
    verdicts = [dyakov_curve(U, noisy(h, 0.01, rng), **KW, n_boot=400)["verdict"]
                for _ in range(200)]
    assert verdicts.count("unstable") / 200 < 0.05
    assert verdicts.count("stable") == 0


def test_judge_without_errors_uses_the_bounds():
    out = judge([-1.0, -0.5, -1.2, 4.0], [math.nan, 0.0, math.nan, math.nan],
                [3.0, 3.0, 3.0, 3.0], [0.1] * 4)
    assert out["stable_points"].tolist() == [True, True, False, False]
    assert out["violation"].tolist() == ["", "", "splitting", "corrugation"]
    assert out["verdict"].tolist() == ["stable", "stable", "unstable", "unstable"]
    assert np.all(np.isnan(out["margin"]))


def test_a_point_without_L_is_unresolved_not_unstable():
    """A flat Hugoniot (no compression or no stress jump measured: an old table's
    constant rho_S, P_S) has no L at any point: unresolved, never unstable."""
    out = judge([math.nan, -0.5], [math.nan, math.nan], [3.0, 3.0], [math.nan, math.nan])
    assert out["verdict"].tolist() == ["unresolved", "stable"]
    flat = {"V_over_V0": np.full(len(U), 0.99), "V_over_V0_err": np.full(len(U), 1e-4),
            "P": np.full(len(U), 1e-4), "P_err": np.full(len(U), 1e-6),
            "v_s": np.full(len(U), 0.1), "v_s_err": np.full(len(U), 1e-3), "rho0": RHO0}
    res = dyakov_curve(U, flat, **KW, n_boot=200)
    assert res["verdict"] != "stable" and "unstable" not in res["point_verdict"]


def test_margin_is_the_distance_to_the_nearer_bound_in_errors():
    out = judge([-0.8, 2.0, -0.9], [0.1, 0.5, 0.05], [3.0, 3.0, 3.0], [0.5, 0.5, 1.0])
    assert out["margin"].tolist() == pytest.approx([2.0, 2.0, 2.0])
    assert out["margin_lower"].tolist() == pytest.approx([2.0, 6.0, 2.0])
    assert out["margin_upper"].tolist() == pytest.approx([7.6, 2.0, 3.9])
    assert out["verdict"].tolist() == ["unresolved"] * 3
