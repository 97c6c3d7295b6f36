"""u_P* across delta0: the common window, the estimators on the fig5 grid, the systematic.

Two synthetic families (tests/unit/analysis/sweep_synthetic.py), both with the
true u_P* ~ delta0^(5/4):
* the chain's master curve exactly, c0 ~ delta0^(1/4): every estimator must
  find 5/4 and its errors must be honest;
* 2D-like: c0 with the delta0^(1/2) correction and the curve's alpha drifting
  as 2.5 + 2 delta0^(1/2): the estimators must disagree, and the systematic
  error must cover the truth.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.analysis.collapse import collapse
from granshock_cli.analysis.ustar import Curve
from granshock_cli.analysis.ustar_estimators import (
    ESTIMATORS,
    PRIMARY,
    common_window,
    estimate,
    systematic,
)
from tests.unit.analysis.sweep_synthetic import c0_2d, sweep_table


def curve(key, u_p, u_star, delta0=1e-3, alpha=2.5):
    u_p = np.asarray(u_p, float)
    m = theory.master_curve(u_p / u_star, alpha=alpha, delta0=delta0)
    return Curve(key, delta0, u_p, m, np.full(len(u_p), 0.01), 0.1, 0.0, math.nan, 0.01)


def template_fit(c, mask):
    from granshock_cli.analysis.ustar import fit_ustar

    return fit_ustar(c.u_p[mask], c.mach[mask], 2.5, c.delta0)


def test_common_window_is_the_range_every_delta0_covers():
    """Two delta0 covering u_P/u_P* 0.1..100 and 1..1000 (noise-free): the window is
    [1, 100], each keeps its points inside, and both u_P* come back exactly."""
    a = curve("a", 1e-4 * np.geomspace(0.1, 100, 7), 1e-4)
    b = curve("b", 1e-3 * np.geomspace(1, 1000, 7), 1e-3)
    win = common_window([a, b], template_fit, {"a": 2e-4, "b": 5e-4}, 2)
    assert win.converged and not win.cycle
    assert (win.lo, win.hi) == (pytest.approx(1.0), pytest.approx(100.0))
    assert win.masks["a"].tolist() == [False, False, True, True, True, True, True]
    assert win.masks["b"].tolist() == [True, True, True, True, True, False, False]
    assert win.fits["a"]["u_star"] == pytest.approx(1e-4, rel=1e-6)
    assert win.fits["b"]["u_star"] == pytest.approx(1e-3, rel=1e-6)


def test_common_window_drops_a_delta0_that_barely_overlaps():
    """A third delta0 reaching only u_P/u_P* = 1..1.5 has one point in the window:
    it is the one that limits the window, so it is dropped with a reason, and the
    others are fitted on their own common range."""
    a = curve("a", 1e-4 * np.geomspace(0.1, 100, 7), 1e-4)
    b = curve("b", 1e-3 * np.geomspace(0.1, 30, 7), 1e-3)
    c = curve("c", 1e-2 * np.array([1.0, 1.5]), 1e-2)
    win = common_window([a, b, c], template_fit, {"a": 1e-4, "b": 1e-3, "c": 1e-2}, 2)
    assert set(win.fits) == {"a", "b"}
    assert "limits the common window" in win.reasons["c"]
    assert win.hi == pytest.approx(30.0)


def test_common_window_without_a_common_range():
    a = curve("a", 1e-4 * np.geomspace(0.1, 1, 4), 1e-4)
    b = curve("b", 1e-3 * np.geomspace(10, 100, 4), 1e-3)
    win = common_window([a, b], template_fit, {"a": 1e-4, "b": 1e-3}, 2)
    assert win.fits == {}
    assert all("no u_P/u_P* range in common" in r for r in win.reasons.values())


def test_common_window_settles_a_cycle_on_the_points_that_always_stay():
    """A fit whose answer depends on the point set so that an edge point goes in and
    out for ever (as on the 5-point smoke grid): a is fitted at u* = 1.5 on all four
    points, 1.0 on three, which moves the window back and forth. The cycle is found,
    each delta0 keeps the points inside in both states, and converged is False."""
    u = np.array([1.0, 2.0, 4.0, 8.0])
    a, b = (Curve(k, 1e-3, u, np.ones(4), np.ones(4), 0.1, 0.0, 0.0, 0.0) for k in "ab")

    def fit(c, mask):
        return {"u_star": 1.5 if (c.key == "a" and mask.all()) else 1.0}

    win = common_window([a, b], fit, {"a": 1.0, "b": 1.0}, 2)
    assert win.cycle and not win.converged
    assert win.masks["a"].tolist() == [False, True, True, True]
    assert win.masks["b"].tolist() == [True, True, True, False]
    assert win.fits["a"]["u_star"] == 1.0


def test_every_estimator_is_exact_on_noise_free_chain_data():
    """Noise-free master-curve data on the fig5 grid with its refusals: every
    estimator returns 5/4 (to 1e-3: the crossing's log interpolation is the only
    approximation, the same factor at every delta0) and c0 1/4."""
    out = collapse(sweep_table(np.random.default_rng(0), noise=0.0, c0_noise=0.0), 2.5)
    for name in ESTIMATORS:
        assert out["ustar_estimators"][name]["exponent"] == pytest.approx(1.25, abs=1e-3), name
    assert out["c0_exponent"] == pytest.approx(0.25, abs=1e-9)
    assert out["ustar_exponent"] == out["ustar_estimators"][PRIMARY]["exponent"]
    assert out["ustar_exponent_syst"] < 1e-3
    assert out["ustar_window"]["converged"]


@pytest.fixture(scope="module")
def chain_runs():
    """16 seeds of 1 % noise on every v_S and 1 % on every c0 (the fig5 grid)."""
    return [collapse(sweep_table(np.random.default_rng(100 + s)), 2.5) for s in range(16)]


def test_every_estimator_finds_five_quarters_on_the_chain_curve(chain_runs):
    """1 % noise on v_S and on c0, 16 seeds. What 1 % allows per seed (measured over
    60 seeds, 300 for crossing; spread / mean quoted error): definition 0.0017 /
    0.0020, template_all 0.016 / 0.017, template_window 0.022 / 0.024, crossing
    0.024 / 0.025, template_shape 0.12 / 0.13: c0's 1 % moves u_P* by 7-20 %
    through the normalisation of M, so 1.25 +- 0.01 on every seed is more than 1 %
    noise allows. What is asked: the mean over seeds is 1.25 within 0.01 or three
    standard errors of the mean, whichever is larger (no bias), and the quoted
    errors hold the truth within 2 sigma in >= 75 % of the seeds (normal: 95 %;
    16 seeds leave room for the binomial spread)."""
    for name in ESTIMATORS:
        b = np.array([o["ustar_estimators"][name]["exponent"] for o in chain_runs])
        err = np.array([o["ustar_estimators"][name]["exponent_err"] for o in chain_runs])
        tol = max(0.01, 3.0 * np.mean(err) / math.sqrt(len(b)))
        assert abs(np.mean(b) - 1.25) < tol, (name, np.mean(b), tol)
        assert np.mean(np.abs(b - 1.25) < 2.0 * err) >= 0.75, name


def test_c0_exponent_on_every_seed(chain_runs):
    """c0 with 1 % noise on 5 delta0 over 3 decades: 0.0017 per seed, so 0.250 +- 0.005."""
    for o in chain_runs:
        assert o["c0_exponent"] == pytest.approx(0.25, abs=0.005)
        assert o["c0_corrected_free"]["exponent"] == pytest.approx(0.25, abs=0.015)


def test_the_systematic_of_chain_data_is_the_noise_of_the_imprecise_estimators(chain_runs):
    """On chain data there is no systematic to find: the excess over the statistical
    errors is small (mean 0.03 over 60 seeds, from template_shape's 0.12 scatter)."""
    syst = np.array([o["ustar_exponent_syst"] for o in chain_runs])
    assert np.mean(syst) < 0.06


@pytest.fixture(scope="module")
def runs_2d():
    kw = {"c0_of": c0_2d, "alpha_of": lambda d0: 2.5 + 2.0 * np.sqrt(d0)}
    return [collapse(sweep_table(np.random.default_rng(200 + s), **kw), 2.5) for s in range(8)]


def test_2d_like_data_split_the_estimators(runs_2d):
    """c0's correction lifts 'definition' to 1 + 0.268 (measured 1.2687 +- 0.0017 over
    40 seeds); the chain template with the wrong shape pulls template_all,
    template_window and crossing down to ~1.18 (the same direction and size as our
    fig5 data, 1.186); only template_shape, whose alpha_eff follows the drift, finds
    ~1.25, with a large error. The split is beyond 2 sigma of the statistical errors
    on every seed."""
    for o in runs_2d:
        est = o["ustar_estimators"]
        split = est["definition"]["exponent"] - est["template_window"]["exponent"]
        assert split > 0.05
        assert split > 2.0 * math.hypot(est["definition"]["exponent_err"],
                                        est["template_window"]["exponent_err"])
        assert est["definition"]["exponent"] == pytest.approx(1.269, abs=0.01)
    mean_b = {k: np.mean([o["ustar_estimators"][k]["exponent"] for o in runs_2d])
              for k in ESTIMATORS}
    assert mean_b["template_window"] < 1.22 and mean_b["crossing"] < 1.22
    assert mean_b["template_shape"] == pytest.approx(1.25, abs=0.07)


def test_2d_like_systematic_covers_the_truth(runs_2d):
    """ustar_exponent +- syst (with 2 sigma of stat) holds 5/4 on every seed, while
    the statistical error alone does not."""
    for o in runs_2d:
        b, stat, syst = o["ustar_exponent"], o["ustar_exponent_err"], o["ustar_exponent_syst"]
        assert abs(b - 1.25) <= syst + 2.0 * stat
        assert abs(b - 1.25) > 2.0 * stat
        assert syst > 0.04


def test_shape_fit_sees_the_drift_of_alpha():
    """At 0.1 % noise the shape-free fit resolves alpha(delta0) = 2.5 + 2 delta0^(1/2)
    (2.51 .. 2.70): within 3 sigma at every delta0, and rising overall."""
    kw = {"c0_of": c0_2d, "alpha_of": lambda d0: 2.5 + 2.0 * np.sqrt(d0)}
    out = collapse(sweep_table(np.random.default_rng(7), noise=1e-3, c0_noise=1e-3, **kw), 2.5)
    a_eff = []
    for g in out["per_delta0"].values():
        truth = 2.5 + 2.0 * math.sqrt(g["delta0"])
        assert abs(g["alpha_eff"] - truth) < 3.0 * g["alpha_eff_err"] + 0.01
        a_eff.append(g["alpha_eff"])
    assert a_eff[-1] - a_eff[0] > 0.1


def test_an_estimator_the_data_do_not_constrain_says_why():
    """A delta0 whose strongest piston stays below M = 1.2: crossing has no u_P* there
    (null and a reason) and its exponent comes from the others."""
    table = sweep_table(np.random.default_rng(3), noise=0.0, c0_noise=0.0)
    d0_max = table["delta0"].max()
    weak = (table["delta0"] == d0_max) & (table["v_S"] / table["c0"] > 1.15)
    out = collapse(table[~weak], 2.5)
    key = f"{d0_max:.6g}"
    cross = out["ustar_estimators"]["crossing"]
    assert math.isnan(cross["u_star"][key])
    assert "never reaches 1.2" in cross["reasons"][key]
    assert cross["n"] == 4
    assert cross["exponent"] == pytest.approx(1.25, abs=2e-3)


def test_systematic_takes_the_excess_over_the_statistical_error():
    est = {"template_window": {"exponent": 1.20, "exponent_err": 0.01},
           "definition": {"exponent": 1.27, "exponent_err": 0.005},
           "template_shape": {"exponent": 1.40, "exponent_err": 0.25},
           "crossing": {"exponent": math.nan, "exponent_err": math.nan}}
    s = systematic(est)
    # definition: sqrt(0.07^2 - 0.005^2); template_shape: 0.2 < 0.25, no excess
    assert s["syst"] == pytest.approx(math.sqrt(0.07**2 - 0.005**2))
    assert s["farthest"] == "definition"
    assert s["deviations"]["template_shape"]["excess"] == 0.0
    assert "crossing" not in s["deviations"]


def test_estimate_runs_on_curves_directly():
    """The estimators work on Curve objects without a table (two delta0 suffice)."""
    curves = [curve(f"{d:.3g}", 1.3 * float(theory.crossover_speed(d))
                    * np.geomspace(0.1, 30, 8), 1.3 * float(theory.crossover_speed(d)), d)
              for d in (1e-4, 1e-3)]
    out = estimate(curves, 2.5)
    assert out["estimators"]["template_window"]["exponent"] == pytest.approx(1.25, abs=1e-4)
