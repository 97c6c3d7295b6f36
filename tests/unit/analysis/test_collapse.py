"""collapse.json from a sweep table: the public keys, the error composition, the verdicts."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from granshock_cli import theory
from granshock_cli.analysis.collapse import collapse
from granshock_cli.summary import plain

# The public contract (docs/reference/summary.md) and the first build: these keys keep
# their names and meaning
OLD_KEYS = ("alpha", "c0_exponent", "c0_exponent_err", "c0_exponent_theory", "ustar_exponent",
            "ustar_exponent_err", "ustar_exponent_theory", "strong_exponent",
            "strong_exponent_err", "strong_exponent_theory", "strong_points",
            "collapse_residual", "dyakov_stable", "per_delta0")
OLD_GROUP_KEYS = ("delta0", "delta0_target", "c0", "c0_err", "u_star", "u_star_err",
                  "u_star_theory", "collapse_residual", "u_p", "v_s", "mach", "hugoniot")
NEW_KEYS = ("ustar_estimators", "ustar_exponent_syst", "ustar_method", "ustar_method_reason",
            "ustar_syst_rule", "ustar_syst_deviations", "ustar_window", "ustar_syst_clusters",
            "ustar_syst_split", "ustar_syst_validation", "ustar_scale_method",
            "strong_exponent_template", "strong_window", "c0_prefactor", "c0_corrected",
            "c0_corrected_free", "c0_local_slopes", "c0_weak_ratio", "c0_weak_ratio_err",
            "dyakov_margin", "dyakov_sigma", "dyakov_unstable_points", "dyakov_stable_theory",
            "dyakov_verdict", "dyakov_unresolved_points", "dyakov_method")
NEW_GROUP_KEYS = ("ustar_over_c0_delta0", "ustar_over_c0_delta0_err", "alpha_eff",
                  "alpha_eff_err", "u_star_estimator", "c0_weak_limit", "v_s_err", "n_seeds")


def sweep_table(rows_of, hugoniot_err=0.001, **extra):
    """Rows of (delta0, c0, [(u_P, v_S)]); the measured Hugoniot (V_over_V0, sigma_jump)
    is the jump conditions' for each v_S, with ``hugoniot_err`` relative errors (V/V0's
    on the compression), the Dyakov test's input."""
    rows = []
    for d0, c0, pairs in rows_of:
        for u_p, v_s in pairs:
            rows.append({"delta0_group": d0, "delta0": d0, "piston_speed": u_p, "v_S": v_s,
                         "v_S_err": 0.01 * v_s, "c0": c0, "c0_err": 0.01 * c0, "rho0": 0.84,
                         "P0": d0**1.5, "rho_S": 0.86, "P_S": 2 * d0**1.5,
                         "V_over_V0": 1 - u_p / v_s,
                         "V_over_V0_err": hugoniot_err * u_p / v_s,
                         "sigma_jump": 0.84 * u_p * v_s,
                         "sigma_jump_err": hugoniot_err * 0.84 * u_p * v_s, **extra})
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def unusual():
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
    return collapse(sweep_table(groups, hugoniot_err=0.01), 2.5)


def test_collapse_of_synthetic_sweep_with_unusual_exponents(unusual):
    out = unusual
    # four delta0 decades, 1 % noise: c0's exponent error is ~0.005; u_P*'s ~0.02 with
    # the chain's shape (c0's 1 % enters u_P* amplified 7-fold through the
    # normalisation of M), ~0.03 by the primary, which fits alpha_eff beside it
    assert out["c0_exponent"] == pytest.approx(0.3, abs=0.01)
    assert out["ustar_method"] == "template_shape"
    assert out["ustar_exponent"] == pytest.approx(1.1, abs=3 * out["ustar_exponent_err"])
    assert out["ustar_exponent_err"] < 0.045
    window = out["ustar_estimators"]["template_window"]
    assert window["exponent"] == pytest.approx(1.1, abs=3 * window["exponent_err"])
    assert window["exponent_err"] < 0.03
    assert out["strong_exponent"] == pytest.approx(out["strong_exponent_template"], abs=0.015)
    assert out["collapse_residual"] < 0.02  # the 1 % noise
    # the measured Hugoniot carries v_S's 1 % noise (its errors say so): no point beyond
    # a bound, the weakest pistons (u_P/u_P* = 0.2, L + 1 ~ 0.04) not resolved from -1
    assert out["dyakov_verdict"] == "unresolved" and out["dyakov_stable"] is False
    assert not out["dyakov_unstable_points"]
    assert {p["u_p"] for p in out["dyakov_unresolved_points"]} >= {
        g["u_p"][0] for g in out["per_delta0"].values()}
    assert set(out["per_delta0"]) == {"1e-05", "0.0001", "0.001", "0.01"}
    first = out["per_delta0"]["1e-05"]
    assert first["u_star"] == pytest.approx(0.5 * 1e-5**1.1, rel=0.03)
    # Hugoniot V/V0 = 1 - u_P / v_S, point by point
    np.testing.assert_allclose(first["hugoniot"]["V_over_V0"],
                               1 - np.array(first["u_p"]) / np.array(first["v_s"]))


def test_every_public_key_is_there_and_the_file_is_plain_json(unusual):
    for key in OLD_KEYS + NEW_KEYS:
        assert key in unusual, key
    for g in unusual["per_delta0"].values():
        for key in OLD_GROUP_KEYS + NEW_GROUP_KEYS:
            assert key in g, key
        for key in ("L", "L_data", "L_data_err", "upper", "mach_behind", "margin",
                    "stable", "stable_theory", "stable_points"):
            assert key in g["dyakov"], key
    assert unusual["ustar_method"] in unusual["ustar_estimators"]
    for e in unusual["ustar_estimators"].values():
        assert {"exponent", "exponent_err", "u_star", "u_star_err"} <= set(e)
    json.dumps(plain(unusual), allow_nan=False)


def test_the_primary_u_star_collapses_the_data(unusual):
    """u_P* / (c0 delta0 / 2R) is the estimator's u_P* over the definition's: with
    u* = 0.5 d^1.1 and c0 = 2 d^0.3 it is 0.5 d^1.1 / (2 d^1.3) = d^-0.2 / 4."""
    for g in unusual["per_delta0"].values():
        assert g["u_star_estimator"] == "template_window"
        expect = g["delta0"] ** -0.2 / 4.0
        assert g["ustar_over_c0_delta0"] == pytest.approx(
            expect, abs=3 * g["ustar_over_c0_delta0_err"])
        assert g["alpha_eff"] == pytest.approx(2.5, abs=3 * g["alpha_eff_err"] + 1e-3)
        assert g["c0_weak_limit"]["ratio"] == pytest.approx(
            g["c0_weak_limit"]["ratio_template"], abs=3 * g["c0_weak_limit"]["ratio_err"])


def test_dyakov_says_unstable_for_a_hugoniot_that_bends_back():
    """v_S ~ u_P^-1/2 and its measured Hugoniot (0.1 % errors): L = -(1 - k)/(1 + k) = -3
    < -1 (k = -1/2) at every point, each beyond the bound by many bootstrap sigma:
    unstable (splitting) at all 30. The verdict is the data's, the theory's beside it."""
    u = np.geomspace(1e-4, 1e-2, 30)
    v = 0.2 * (u / 1e-4) ** -0.5
    out = collapse(sweep_table([(1e-3, 0.2, list(zip(u, v, strict=True)))]), 2.5)
    dy = out["per_delta0"]["0.001"]["dyakov"]
    np.testing.assert_allclose(dy["L_data"], -3.0, rtol=1e-9)
    assert not dy["stable"] and dy["stable_theory"] and dy["verdict"] == "unstable"
    assert not out["dyakov_stable"] and out["dyakov_stable_theory"]
    assert out["dyakov_verdict"] == "unstable"
    assert out["dyakov_margin"] < -out["dyakov_sigma"]
    assert len(out["dyakov_unstable_points"]) == 30
    assert {p["violation"] for p in out["dyakov_unstable_points"]} == {"splitting"}


def test_dyakov_judges_the_measured_hugoniot_not_v_s():
    """The verdict is the measured Hugoniot's: v_S on the master curve with a measured
    stress jump that stays flat (P = rho0 u_P v_S at the first point, times
    (u_P/u_P,0)^0.01: dP barely resolved, 1 % errors) is not called stable, while the
    same v_S with its jump-condition Hugoniot is (0.1 % errors on everything, v_S's
    included: j^2 = (rho0 v_S)^2 multiplies L, and at the weakest piston L + 1 = 0.055)."""
    u = np.geomspace(1e-5, 1e-3, 8)
    v = 0.1 * theory.master_curve(u / 3.4e-5, delta0=1e-3)
    table = sweep_table([(1e-3, 0.1, list(zip(u, v, strict=True)))])
    table["v_S_err"] = 0.001 * table["v_S"]
    good = collapse(table, 2.5)
    assert good["dyakov_stable"] and good["dyakov_verdict"] == "stable"
    assert math.isfinite(good["dyakov_margin"]) and good["dyakov_margin"] > 3.0
    flat = sweep_table([(1e-3, 0.1, list(zip(u, v, strict=True)))], hugoniot_err=0.01)
    flat["sigma_jump"] = 0.84 * u[0] * v[0] * (u / u[0]) ** 0.01
    flat["sigma_jump_err"] = 0.01 * flat["sigma_jump"]
    out = collapse(flat, 2.5)
    assert out["dyakov_stable"] is False and out["dyakov_verdict"] != "stable"
    assert out["dyakov_unresolved_points"] or out["dyakov_unstable_points"]


def test_errors_with_seeds_come_from_the_seed_spread_and_the_fits():
    """Three seeds per point: each M's error is the larger of v_S_err/v_S/sqrt(3) and
    mach_sem/mach; c0 in the c0 law carries c0_sem (the packings' spread), c0 as the
    normalisation of M carries c0_err/sqrt(3)."""
    u = np.geomspace(1e-5, 1e-3, 6)
    v = 0.1 * theory.master_curve(u / 1e-5, delta0=1e-3)
    table = sweep_table([(1e-3, 0.1, list(zip(u, v, strict=True)))], n_seeds=3,
                        mach_sem=0.002, c0_sem=0.003, v_S_sem=0.004)
    table["mach"] = table["v_S"] / table["c0"]
    g = collapse(table, 2.5)["per_delta0"]["0.001"]
    rel = np.array(g["v_s_err"]) / np.array(g["v_s"])
    expect = np.fmax(0.01 / math.sqrt(3), 0.002 / np.array(g["mach"]))
    np.testing.assert_allclose(rel, expect)
    assert g["c0_err"] == pytest.approx(0.003)
    assert g["c0_norm_err"] == pytest.approx(0.001 / math.sqrt(3))
    assert g["n_seeds"] == 3


def test_dyakov_is_not_judged_on_two_points():
    """Two piston speeds give no second derivative: no verdict (null), not 'stable'."""
    out = collapse(sweep_table([(1e-3, 0.2, [(1e-4, 0.21), (1e-3, 0.25)])]), 2.5)
    assert out["dyakov_stable"] is None and math.isnan(out["dyakov_margin"])
    assert "dyakov" not in out["per_delta0"]["0.001"]
