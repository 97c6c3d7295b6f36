"""The paper's statements against constructed data: each verdict on inputs that agree
and on inputs that do not, with the numbers written out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis import paper, verdicts
from granshock_cli.analysis.paper import common, exponents, front, thermal
from granshock_cli.analysis.paper import crystal as crystal_mod
from granshock_cli.analysis.verdicts import bound, fmt_pm, interval, pool, two_sided

CHAIN = (0.5, math.pi / 4, 2.0 / 3.0)  # the mean-grain chain of a Hertz run (theory defaults)


# ---- formatting ----

@pytest.mark.parametrize(("args", "kw", "text"), [
    ((1.15904, 0.0627789, 0.268796), {}, "1.159 +- 0.063 +- 0.269"),
    ((1.15904, 0.0627789, 0.268796), {"labels": True}, "1.159 +- 0.063 (stat) +- 0.269 (syst)"),
    ((0.26073, 0.0055665), {}, "0.2607 +- 0.0056"),
    ((21.41, 0.6), {}, "21.41 +- 0.60"),
    ((3.2687e-6, 1.673e-7), {}, "(3.27 +- 0.17)e-06"),
    ((-2.0e-6, 2.9e-6), {}, "(-2.0 +- 2.9)e-06"),
    ((0.6748, None), {}, "0.6748"),
    ((0.6748, math.nan, 0.1), {}, "0.67 +- 0.10"),
    ((math.nan, 0.1), {}, "n/a"),
    ((None,), {}, "n/a"),
    ((12345.0, 250.0), {}, "(1.234 +- 0.025)e+04"),
])
def test_fmt_pm_rounds_the_value_to_its_smallest_error(args, kw, text):
    assert fmt_pm(*args, **kw) == text


# ---- verdicts ----

def test_two_sided_agrees_within_two_sigma_and_says_how_far_otherwise():
    v = two_sided(0.26, 0.01, 0.25)
    assert (v.agrees, v.text, v.sigma) == (True, "agrees", pytest.approx(1.0))
    v = two_sided(0.30, 0.01, 0.25)
    assert (v.agrees, v.text) == (False, "differs by 5.0 sigma")
    # the paper's own allowance counts in quadrature: hypot(0.03, 0.04) = 0.05
    assert two_sided(1.1, 0.03, 1.0, 0.04).sigma == pytest.approx(2.0)
    assert two_sided(math.nan, 0.1, 1.0).agrees is None


def test_without_an_error_only_an_exact_match_or_a_kept_bound_agrees():
    assert two_sided(0.25, math.nan, 0.25).text == "agrees (no error estimate)"
    assert two_sided(0.26, 0.0, 0.25).text == "differs (no error estimate)"
    assert bound(3.0, math.nan, 6.0, "upper").agrees is True
    assert bound(7.0, None, 6.0, "upper").text == "differs (no error estimate)"


def test_bounds_differ_only_beyond_two_errors():
    assert bound(0.6, 0.1, 1.0, "upper").agrees is True
    assert bound(1.1, 0.1, 1.0, "upper").agrees is True  # 1 sigma beyond: not shown wrong
    assert bound(1.5, 0.1, 1.0, "upper").text == "differs by 5.0 sigma"
    assert bound(0.5, 0.1, 1.0, "lower").text == "differs by 5.0 sigma"
    assert interval(0.7, 0.1, 0.5, 1.0).agrees is True
    assert interval(2.4, 0.2, 0.5, 1.0).text == "differs by 7.0 sigma"
    assert interval(0.1, 0.1, 0.5, 1.0).text == "differs by 4.0 sigma"


def test_pool_weights_by_errors_and_scales_for_scatter():
    # equal errors, values 1 and 3: mean 2, error 1/sqrt(2) scaled by sqrt(chi2/dof) = sqrt(2)
    assert pool([1.0, 3.0], [1.0, 1.0]) == pytest.approx((2.0, 1.0))
    # consistent values keep the plain weighted error
    assert pool([1.0, 1.0], [1.0, 1.0]) == pytest.approx((1.0, 1 / math.sqrt(2)))
    # without errors: mean and standard error of the scatter
    assert pool([1.0, 3.0]) == pytest.approx((2.0, 1.0))
    assert pool([5.0])[0] == 5.0 and math.isnan(pool([5.0])[1])
    assert all(math.isnan(x) for x in pool([]))


def test_consistency_of_every_run_on_the_k_sigma_scale():
    # one run: chi2 = k^2 exactly
    assert verdicts.consistency([1.3], [0.1], 1.0)[2] == pytest.approx(3.0)
    # runs scattered to both sides average to the expected value but are not consistent
    # with it: chi2 = 4 x 9 = 36 for 4 runs, p = 2.9e-7, 5.1 sigma
    chi2, n, k = verdicts.consistency([1.3, 0.7, 1.3, 0.7], [0.1] * 4, 1.0)
    assert (chi2, n) == (pytest.approx(36.0), 4) and k == pytest.approx(5.13, abs=0.01)
    assert verdicts.consistency([1.0], [math.nan], 1.0)[1] == 0


def test_chi2_tail_beyond_scipys_floats():
    # one degree of freedom: P(chi2_1 > k^2) = P(|z| > k), so the chain must give k back
    for k in (3.0, 50.0, 200.0):
        log_p = verdicts.chi2_log_sf(k * k, 1)
        assert verdicts.sigma_from_log_p(log_p) == pytest.approx(k, rel=1e-3)


@pytest.mark.parametrize("k", [1.0, 3.0, 10.0, 37.0, 40.0, 100.0])
def test_sigma_from_log_p_inverts_the_normal_tail_far_beyond_floats(k):
    from scipy import stats

    log_p = math.log(2.0) + float(stats.norm.logsf(k))
    assert verdicts.sigma_from_log_p(log_p) == pytest.approx(k, rel=1e-3)


def test_scattered_runs_cannot_average_into_agreement():
    runs = [run(1e-3, u_behind=u, u_behind_err=1e-5) for u in (0.97e-3, 1.03e-3)]
    c = front.behind_claim(runs)
    assert c.measured == "1.000 +- 0.030"  # the mean is right on u_P ...
    # ... but chi2 = 18 for 2 runs is not: p = exp(-9) = 1.2e-4, 3.8 sigma
    assert c.verdict.text == "differs by 3.8 sigma"


# ---- the exponents ----

def collapse(**kw):
    base = {"c0_exponent": 0.26, "c0_exponent_err": 0.01, "c0_exponent_theory": 0.25,
            "ustar_exponent": 1.16, "ustar_exponent_err": 0.06, "ustar_exponent_syst": 0.27,
            "ustar_exponent_theory": 1.25, "ustar_method": "template_window",
            "strong_exponent": 0.185, "strong_exponent_err": 0.01,
            "strong_exponent_template": 0.18, "strong_exponent_theory": 0.2,
            "strong_points": 6, "strong_window": [15.0, 80.0], "dyakov_stable": True,
            "dyakov_margin": 0.5, "dyakov_sigma": 3.0, "dyakov_unstable_points": [],
            "dyakov_stable_theory": True, "per_delta0": {}}
    return {**base, **kw}


def test_c0_exponent_agrees_and_differs():
    assert exponents.c0_claim(collapse()).verdict.text == "agrees"
    assert exponents.c0_claim(collapse(c0_exponent=0.30)).verdict.text == "differs by 5.0 sigma"
    assert exponents.c0_claim(collapse(c0_exponent=None)).verdict.agrees is None


def test_ustar_exponent_judged_on_stat_and_syst_combined():
    # 1.16 against 1.25: 1.5 stat errors, 0.33 of hypot(0.06, 0.27)
    c = exponents.ustar_claim(collapse())
    assert c.verdict.agrees is True
    assert c.verdict.sigma == pytest.approx(0.09 / math.hypot(0.06, 0.27))
    assert c.measured == "1.160 +- 0.060 (stat) +- 0.270 (syst)"
    assert "template_window" in c.note and "quadrature" in c.note
    # with a small syst the same stat error cannot hide a distance of 0.3
    far = exponents.ustar_claim(collapse(ustar_exponent=0.95, ustar_exponent_syst=0.05))
    assert far.verdict.text == f"differs by {0.3 / math.hypot(0.06, 0.05):.1f} sigma"


def test_strong_exponent_against_the_template_and_the_asymptote():
    tmpl, asym = exponents.strong_claims(collapse())
    assert tmpl.verdict.text == "agrees" and asym.verdict.text == "agrees"  # 0.5 and 1.5 sigma
    tmpl, asym = exponents.strong_claims(collapse(strong_exponent=0.2266,
                                                  strong_exponent_err=0.0096))
    assert tmpl.verdict.text == "differs by 4.9 sigma"  # (0.2266 - 0.18) / 0.0096
    assert asym.verdict.text == "differs by 2.8 sigma"
    assert "15 to 80" in tmpl.note
    (none,) = exponents.strong_claims(collapse(strong_exponent=None, strong_points=1))
    assert none.verdict.agrees is None


def test_strong_delta0_against_the_template_and_the_weak_branch():
    """h near the template's agrees; a weak-like 1/4 differs; an error so large that the
    template's h and 1/4 are within 2 errors of each other decides nothing."""
    base = collapse(strong_delta0_exponent=0.02, strong_delta0_exponent_err=0.03,
                    strong_delta0_template=0.015, strong_delta0_groups=2)
    c = exponents.strong_delta0_claim(base)
    assert c.verdict.text == "agrees" and c.expected == "0.015 (template)"
    assert "7.7 sigma" in c.note  # (0.25 - 0.02) / 0.03 from the weak branch
    weak = exponents.strong_delta0_claim({**base, "strong_delta0_exponent": 0.25})
    assert weak.verdict.text == "differs by 7.8 sigma"  # (0.25 - 0.015) / 0.03
    vague = exponents.strong_delta0_claim({**base, "strong_delta0_exponent_err": 0.2})
    assert vague.verdict.agrees is None and "cannot tell" in vague.verdict.text
    none = exponents.strong_delta0_claim({**base, "strong_delta0_exponent": None,
                                          "strong_delta0_groups": 1})
    assert none.verdict.agrees is None and "at 1 delta0" in none.verdict.text


def test_dyakov_stable_unstable_and_unjudged():
    assert exponents.dyakov_claim(collapse()).verdict.text == "agrees"
    bad = collapse(dyakov_stable=False, dyakov_margin=-12.0,
                   dyakov_unstable_points=[{"violation": "splitting"}])
    c = exponents.dyakov_claim(bad)
    assert c.verdict.text == "differs (splitting)" and c.measured == "1 unstable point"
    assert exponents.dyakov_claim(collapse(dyakov_stable=None)).verdict.agrees is None


# ---- per-run statements ----

def run(u_p, u_star=1.0, **kw):
    return {"delta0": 1e-3, "piston_speed": u_p, "u_star": u_star, **kw}


def test_regime_uses_the_measured_u_star_of_the_runs_delta0():
    runs = [run(0.5), run(2.0), run(20.0)]
    assert [r["piston_speed"] for r in common.regime(runs, None, "weak")] == [0.5]
    # a measured u_P* three times the theory's moves u_P = 2 into the weak regime
    per = {"g": {"delta0": 1.001e-3, "u_star": 3.0}}
    assert [r["piston_speed"] for r in common.regime(runs, per, "weak")] == [0.5, 2.0]
    assert [r["piston_speed"] for r in common.regime(runs, per, "strong")] == []


def test_steady_widths_agree_or_differ_with_the_stated_band():
    steady = [run(0.5, width_steady=True, width_plateau=w, width_plateau_err=1.0)
              for w in (48.0, 52.0)]
    c = front.width_claim(steady, None, "weak", 50.0)
    assert c.verdict.agrees is True and c.measured.endswith("d (steady)")
    assert "band +-20%" in c.note
    narrow = [run(0.5, width_steady=True, width_plateau=15.0, width_plateau_err=1.0)]
    # 15 is 25 below the band's edge 40, in errors of 1
    assert front.width_claim(narrow, None, "weak", 50.0).verdict.text == "differs by 25.0 sigma"
    # 35 +- 1 is outside 40-60 by 5 errors: the old rule (0.2 x 50 in quadrature,
    # then 2 sigma) passed everything from 30 to 70
    just_out = [run(0.5, width_steady=True, width_plateau=35.0, width_plateau_err=1.0)]
    assert front.width_claim(just_out, None, "weak", 50.0).verdict.text == "differs by 5.0 sigma"


def test_approximately_is_the_band_it_states():
    """~50 read as 40-60: with no error 39 differs and 41 agrees; with an error of 1,
    61.9 is 1.9 errors beyond the edge (agrees) and 62.1 is 2.1 (differs)."""
    assert verdicts.approximately(41.0, 0.0, 50.0).agrees is True
    assert verdicts.approximately(39.0, 0.0, 50.0).text == "differs (no error estimate)"
    assert verdicts.approximately(61.0, None, 50.0).agrees is False
    assert verdicts.approximately(61.9, 1.0, 50.0).agrees is True
    assert verdicts.approximately(62.1, 1.0, 50.0).text == "differs by 2.1 sigma"
    assert verdicts.approximately(0.5, 0.01, 1.0).agrees is False  # Q ~ 1: 0.8-1.2
    assert verdicts.approximately(math.nan, 0.01, 1.0).agrees is None


def test_a_growing_width_is_a_lower_bound():
    grow = [run(20.0, width_verdict="growing", width_late=w, width_growth_exponent=0.3)
            for w in (10.0, 11.0)]
    c = front.width_claim(grow, None, "strong", 10.0)
    assert c.verdict.text == "not measured: still growing (g = 0.30)"
    assert "lower bound" in c.note
    # already 30 d and growing: the steady width cannot be ~10 d
    wide = [run(20.0, width_verdict="growing", width_late=w, width_growth_exponent=0.3)
            for w in (29.0, 31.0)]
    assert front.width_claim(wide, None, "strong", 10.0).verdict.agrees is False
    assert front.width_claim([], None, "strong", 10.0).verdict.text.startswith("not measured")


def test_unresolved_widths_use_the_window_average():
    runs = [run(0.5, width_verdict="unresolved", width=w, width_data=w + 2.0)
            for w in (45.0, 55.0)]
    c = front.width_claim(runs, None, "weak", 50.0)
    assert c.measured == "50.0 +- 5.0 +- 2.0 d" and c.verdict.agrees is True
    # 21 +- 1 +- 2 is 19 below the band's edge 40 in hypot(1, 2) = 2.24: differs
    narrow = [run(0.5, width_verdict="unresolved", width=w, width_data=w + 2.0)
              for w in (20.0, 22.0)]
    assert front.width_claim(narrow, None, "weak", 50.0).verdict.text == \
        f"differs by {19.0 / math.hypot(1.0, 2.0):.1f} sigma"


def test_a_shrinking_width_is_an_upper_bound():
    """Still shrinking at 3.1 d: the steady width is below that, so it cannot be ~10 d
    (band 8-12): differs by (8 - 3.1) / 0.1; at 11 d it is not measured."""
    small = [run(20.0, width_verdict="shrinking", width_late=w, width_growth_exponent=-0.2)
             for w in (3.0, 3.2)]
    c = front.width_claim(small, None, "strong", 10.0)
    assert c.verdict.text == "differs by 49.0 sigma" and "upper bound" in c.note
    wide = [run(20.0, width_verdict="shrinking", width_late=w, width_growth_exponent=-0.2)
            for w in (10.9, 11.1)]
    assert front.width_claim(wide, None, "strong", 10.0).verdict.agrees is None


def test_asymmetry_weak_near_one_and_strong_below_one():
    weak = [run(0.5, asymmetry=q, asymmetry_data=q, asymmetry_source="fit3") for q in (0.98, 1.02)]
    strong = [run(20.0, asymmetry=q, asymmetry_data=q + 0.05, asymmetry_source="fit3")
              for q in (0.5, 0.6)]
    w, s = front.asymmetry_claims(weak + strong, None)
    assert (w.verdict.agrees, s.verdict.agrees) == (True, True)
    lopsided = [run(0.5, asymmetry=q, asymmetry_source="data") for q in (0.40, 0.42)]
    symmetric = [run(20.0, asymmetry=q, asymmetry_source="data") for q in (1.30, 1.32)]
    w, s = front.asymmetry_claims(lopsided + symmetric, None)
    assert w.verdict.agrees is False and s.verdict.agrees is False
    # Q = 0.75 +- 0.01 is outside the band 0.8-1.2 by 5 errors (the old rule, 0.2 in
    # quadrature and 2 sigma, let it agree at 1.25 sigma)
    mild = [run(0.5, asymmetry=q, asymmetry_source="data") for q in (0.74, 0.76)]
    (w, _) = front.asymmetry_claims(mild, None)
    assert w.verdict.text == "differs by 5.0 sigma"


def test_roughness_below_six_grains():
    c = front.roughness_claim([run(1.0, roughness=0.6, roughness_err=0.05, mach=1.1),
                               run(2.0, roughness=0.4, roughness_err=0.05, mach=2.0)])
    assert c.verdict.text == "agrees" and "less rough than the weakest at 1 of 1" in c.note
    c = front.roughness_claim([run(1.0, roughness=9.0, roughness_err=0.5)])
    assert c.verdict.text == "differs by 6.0 sigma"


def test_roughness_of_single_strip_fronts_is_not_a_measurement():
    """One strip (or one y-z column) gives a roughness of 0 by construction: it must not
    agree with the bound; rough runs beside it are still judged."""
    one = [run(1.0, roughness=0.0, roughness_err=0.0), run(2.0, roughness=0.0)]
    c = front.roughness_claim(one)
    assert c.verdict.agrees is None and "single strip or column" in c.verdict.text
    c = front.roughness_claim([*one, run(3.0, roughness=9.0, roughness_err=0.5)])
    assert c.verdict.text == "differs by 6.0 sigma" and "of 1 run" in c.note


def test_roughness_plateau_error_from_the_late_half_of_the_window():
    t = np.arange(100.0)
    series = np.where(t < 50, 0.0, 1.0)  # the late half of [20, 99] is constant
    assert front.plateau_error(series, t, 20.0, 99.0) == 0.0
    assert math.isnan(front.plateau_error(series, t, 98.5, 99.0))


def test_grains_behind_move_at_u_p_or_not():
    good = [run(1e-3, u_behind=u, u_behind_err=1e-5) for u in (0.99e-3, 1.01e-3)]
    assert front.behind_claim(good).verdict.agrees is True
    slow = [run(1e-3, u_behind=0.9e-3, u_behind_err=1e-5)]
    assert front.behind_claim(slow).verdict.text == "differs by 10.0 sigma"
    # no run with an error: the runs' mean in their spread, 0.905 +- 0.005, differs
    bare = [run(1e-3, u_behind=u) for u in (0.90e-3, 0.91e-3)]
    c = front.behind_claim(bare)
    assert c.verdict.text == "differs by 19.0 sigma" and "the mean is judged" in c.note


def test_jump_residuals_zero_or_not():
    ok = [run(1.0, mass_residual=1e-5, mass_residual_err=1e-5, momentum_residual=0.01,
              momentum_residual_err=0.02)]
    mass, mom = front.jump_claims(ok)
    assert mass.verdict.agrees and mom.verdict.agrees
    bad = [run(1.0, mass_residual=0.05, mass_residual_err=0.001, momentum_residual=-0.3,
               momentum_residual_err=0.02)]
    mass, mom = front.jump_claims(bad)
    assert mass.verdict.text == "differs by 50.0 sigma"
    assert mom.verdict.text == "differs by 15.0 sigma"
    assert "farthest run 15.0 sigma" in mom.note


def test_steady_front_drift_relative_to_v_s():
    ok = [run(1.0, v_S=0.1, steady_drift=0.0005, steady_drift_err=0.001, steady=False)]
    assert front.steady_claim(ok).verdict.agrees is True
    accel = [run(1.0, v_S=0.1, steady_drift=0.01, steady_drift_err=0.001, steady=False)]
    assert front.steady_claim(accel).verdict.text == "differs by 10.0 sigma"


def thermal_run(ratio, u_p=20.0):
    return run(u_p, thermal_ratio=ratio, temperature_S=1e-8, temperature_S_err=1e-10,
               delta_S=2e-3, delta_S_err=1e-6, delta0=1e-3)


def test_thermal_ratio_between_half_and_one_for_a_chain():
    chain = [{**thermal_run(0.7), "chain": True}]
    assert thermal.thermal_claim(chain, None, 2.5).verdict.agrees is True
    c = thermal.thermal_claim([{**thermal_run(2.4), "chain": True}, thermal_run(0.3, u_p=0.5)],
                            None, 2.5)
    assert c.verdict.agrees is False and "weak shocks" in c.note
    low = thermal.thermal_claim([{**thermal_run(0.2), "chain": True}], None, 2.5)
    assert low.verdict.agrees is False
    assert thermal.thermal_claim([thermal_run(0.7, u_p=0.5)], None, 2.5).verdict.agrees is None


def test_thermal_ratio_of_2d_runs_has_no_theory_to_agree_with():
    """Disordered runs: the chain's one-contact U_thermal is not a 2D theory, so a
    ratio inside [1/2, 1] does not agree and one outside does not differ."""
    for ratio in (0.7, 2.4):
        c = thermal.thermal_claim([thermal_run(ratio)], None, 2.5)
        assert c.verdict.agrees is None and c.verdict.text.startswith("no 2D theory")
        assert c.measured != "n/a" and "z/2 = 2" in c.note


def test_thermal_ratio_of_sphere_runs_says_3d():
    c = thermal.thermal_claim([{**thermal_run(0.7), "dimension": 3}], None, 2.5)
    assert c.verdict.agrees is None and c.verdict.text.startswith("no 3D theory")
    assert "z/2 = 3" in c.note


def test_thermal_ratio_error_propagates_the_overlap_jump():
    # a small jump: U_thermal ~ (delta_S - delta0)^3, so its relative error is
    # 3 delta_S_err / (delta_S - delta0) = 3e-3 here, beside 1 % from T
    r = thermal_run(1.0)
    assert thermal.thermal_ratio_error(r, 2.5) == pytest.approx(math.hypot(0.01, 3e-3), rel=0.05)
    # a jump inside its own error leaves U_thermal unknown
    assert math.isnan(thermal.thermal_ratio_error({**r, "delta_S_err": 2e-3}, 2.5))


# ---- the crystal ----

def crystal(eta, shape):
    x = np.linspace(-100.0, 40.0, 561)
    behind = np.clip(-x, 0.0, None)
    if shape == "ringing":
        u = np.where(x < 0, 1.0 - np.exp(-behind / 20.0) * np.cos(behind / 3.0), 0.0)
    else:
        u = 1.0 / (1.0 + np.exp(x / 3.0))
    u_p = 1e-3
    return {"eta": eta, "piston_speed": u_p, "delta0": 0.0, "u_behind": u_p, "chain": CHAIN,
            "X": x, "u": u * u_p, "name": shape}


def test_critical_dashpot_of_the_config_comment():
    # configs/sweep_crystal.yaml: eta_c ~ 0.075 at u_P = 1e-3 in the sonic vacuum
    assert crystal_mod.critical_dashpot(1e-3, 0.0, CHAIN) == pytest.approx(0.0754, abs=5e-4)


def test_profile_crossings_count_the_ringing_and_not_a_monotonic_rise():
    ring = crystal(0.0, "ringing")
    n, band = crystal_mod.profile_crossings(ring["X"], ring["u"], 1e-3, 1.0)
    assert n >= 4 and band == crystal_mod.OVERSHOOT_TOL
    mono = crystal(0.25, "monotonic")
    assert crystal_mod.profile_crossings(mono["X"], mono["u"], 1e-3, 1.0)[0] == 0


@pytest.mark.parametrize(("eta", "shape", "agrees"), [
    (0.0, "ringing", True), (0.02, "ringing", True), (0.25, "monotonic", True),
    (0.0, "monotonic", False), (0.25, "ringing", False)])
def test_crystal_verdicts(eta, shape, agrees):
    c = crystal_mod.crystal_claim(crystal(eta, shape))
    assert c.verdict.agrees is agrees
    if not agrees:
        assert c.verdict.text.startswith("differs: ")


def test_a_crystal_without_a_profile_is_not_measured():
    c = crystal_mod.crystal_claim({**crystal(0.0, "ringing"), "X": None})
    assert c.verdict.agrees is None


# ---- all of them ----

def test_claims_without_a_sweep_say_what_they_need():
    rows = paper.claims(None, [run(1.0, v_S=0.1)])
    by_key = {c.key: c for c in rows}
    for key in ("c0_exponent", "ustar_exponent", "strong_exponent", "dyakov"):
        assert by_key[key].verdict.text.startswith("not measured: needs a sweep"), key
    assert len({c.key for c in rows}) == len(rows)
    assert all(len(c.row()) == len(verdicts.HEAD) for c in rows)


def test_claims_keep_the_papers_order_and_every_crystal_run():
    rows = paper.claims(collapse(), [run(1.0, v_S=0.1)],
                        [crystal(0.25, "monotonic"), crystal(0.0, "ringing")])
    keys = [c.key for c in rows]
    assert keys.index("steady_front") < keys.index("c0_exponent") < keys.index("width_weak")
    assert [k for k in keys if k.startswith("crystal")] == ["crystal_0", "crystal_0.25"]
    assert keys[-1] == "dyakov"
