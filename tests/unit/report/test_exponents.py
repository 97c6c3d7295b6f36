"""The exponents section from a hand-written collapse.json: u_P* as value +- stat +- syst
with its method, every estimator side by side, the strong branch against the
template, c0 in full and c_longitudinal where the packings have it."""

from __future__ import annotations

from types import SimpleNamespace

from granshock_cli.report import exponents
from granshock_cli.report.document import Para, Table

COLLAPSE = {
    "alpha": 2.5,
    "c0_exponent": 0.2607, "c0_exponent_err": 0.0056, "c0_exponent_theory": 0.25,
    "c0_prefactor": 0.765, "c0_prefactor_err": 0.032,
    "c0_corrected": {"B": 0.6919, "B_err": 0.009, "C": 0.77, "C_err": 0.43, "chi2_dof": 0.507,
                     "dof": 1},
    "c0_corrected_free": {"B": 0.82, "B_err": 0.19, "C": -0.5, "C_err": 1.8, "exponent": 0.268,
                          "exponent_err": 0.025, "chi2_dof": None, "dof": 0},
    "c0_local_slopes": [{"delta0_lo": 1e-4, "delta0_hi": 4.47e-4, "slope": 0.264,
                         "slope_err": 0.012}],
    "c0_weak_ratio": 0.9957, "c0_weak_ratio_err": 0.0099,
    "ustar_exponent": 1.159, "ustar_exponent_err": 0.063, "ustar_exponent_syst": 0.269,
    "ustar_exponent_theory": 1.25, "ustar_method": "template_window",
    "ustar_method_reason": "template_window: the paper's definition", "ustar_syst_rule": "the rule",
    "ustar_syst_farthest": "template_shape",
    "ustar_syst_deviations": {"template_shape": {"deviation": 0.311, "excess": 0.269,
                                                 "exponent_err": 0.156}},
    "ustar_estimators": {
        "template_window": {"exponent": 1.159, "exponent_err": 0.063, "n": 3,
                            "description": "the window fit", "reasons": {}},
        "template_shape": {"exponent": 1.47, "exponent_err": 0.156, "n": 3,
                           "description": "shape free", "reasons": {}},
        "crossing": {"exponent": None, "exponent_err": None, "n": 1,
                     "exponent_reason": "u_P* measured at 1 delta0, needs 2",
                     "reasons": {"0.002": "M never reaches 1.2"}}},
    "strong_exponent": 0.2266, "strong_exponent_err": 0.0096, "strong_exponent_template": 0.1801,
    "strong_exponent_theory": 0.2, "strong_points": 6, "strong_window": [14.9, 79.1],
    "per_delta0": {
        "0.0001": {"delta0": 1e-4, "c0": 0.069, "c0_err": 0.0011,
                   "c0_weak_limit": {"c0_extrapolated": 0.0697, "c0_extrapolated_err": 0.0014,
                                     "ratio": 1.009, "ratio_err": 0.026, "reason": None}},
        "0.002": {"delta0": 2e-3, "c0": 0.1512, "c0_err": 0.0013,
                  "c0_weak_limit": {"ratio": None, "reason": "1 points"}}},
}


def test_the_summary_table_puts_u_star_syst_beside_its_stat():
    rows = exponents.summary_rows(COLLAPSE)
    assert rows[0] == ["c0 ~ delta0^a", "0.2607 +- 0.0056", "0.250", "+1.9"]
    # (1.159 - 1.25) / hypot(0.063, 0.269) = -0.33
    assert rows[1] == ["u_P* ~ delta0^b", "1.159 +- 0.063 +- 0.269", "1.250",
                       "-0.3 (stat, syst combined)"]
    assert rows[2] == ["v_S ~ u_P^s (strong shocks)", "0.2266 +- 0.0096",
                       "0.180 (template on the window)", "+4.8"]
    assert rows[3] == ["", "", "0.200 (asymptote)", "+2.8"]


def test_the_u_star_line_names_value_stat_syst_and_method():
    (text,) = exponents.ustar_line(COLLAPSE).text
    assert text.startswith("u_P* ~ delta0^b: b = 1.159 +- 0.063 (stat) +- 0.269 (syst) by "
                           "template_window (paper: 1.25). The systematic error is 0.269, set "
                           "by template_shape: the rule.")
    # the rule of issue 22: the other clusters beside the value, the validated bound named
    split = exponents.ustar_line({
        **COLLAPSE, "ustar_method": "template_shape", "ustar_syst_farthest": None,
        "ustar_exponent_syst": 0.023, "ustar_syst_validation": 0.023,
        "ustar_syst_clusters": [{"estimators": ["template_shape"], "exponents": [1.255]},
                                {"estimators": ["crossing", "template_window"],
                                 "exponents": [1.186, 1.2]}]}).text[0]
    assert "0.023, set by the validated bound on template_shape's bias (0.023)" in split
    assert "not folded into the error: crossing 1.186, template_window 1.200" in split
    assert "None" not in split
    no_syst = exponents.ustar_line({**COLLAPSE, "ustar_exponent_syst": None})
    assert "No systematic error" in no_syst.text[0]
    assert exponents.ustar_line({}) is None


def test_every_estimator_side_by_side_the_primary_first():
    rows = exponents.estimator_rows(COLLAPSE)
    assert [r[0] for r in rows] == ["template_window", "crossing", "template_shape"]
    assert rows[0][1:5] == ["1.159 +- 0.063", "3", "primary", ""]
    assert rows[1][1] == "none"
    assert rows[1][5] == "u_P* measured at 1 delta0, needs 2 (delta0 0.002: M never reaches 1.2)"
    assert rows[2][1:5] == ["1.47 +- 0.16", "3", "+0.311", "0.269"]
    other = {**COLLAPSE, "ustar_syst_deviations": {"template_shape": {
        "deviation": 0.311, "excess": 0.2, "exponent_err": 0.156, "cluster": "other",
        "sigma": 4.2}}}
    assert exponents.estimator_rows(other)[2][4] == "other cluster (4.2 sigma_d), not in the syst"


def test_strong_and_c0_lines():
    (strong,) = exponents.strong_line(COLLAPSE).text
    assert "s = 0.2266 +- 0.0096 from 6 points with u_P/u_P* from 14.9 to 79.1" in strong
    assert "apparent slope 0.180 (+4.8 sigma)" in strong and "asymptote 0.2 (+2.8 sigma)" in strong
    (c0,) = exponents.c0_line(COLLAPSE).text
    assert "B = 0.6919 +- 0.0090, C = 0.77 +- 0.43 (chi2/dof = 0.507)" in c0
    assert "a = 0.268 +- 0.025, B = 0.82 +- 0.19, C = -0.5 +- 1.8 (0 degrees of freedom" in c0
    assert "0.0001 to 0.000447: 0.264 +- 0.012" in c0 and c0.endswith("0.9957 +- 0.0099.")


def test_c0_table_has_c_longitudinal_where_the_packing_has_it(make_run, make_data):
    runs = []
    for d0, diag in ((1e-4, {"c_longitudinal": 0.07}), (2e-3, {})):
        r = make_run(f"r{d0}", delta0=d0, piston_speed=1.0, packing=f"p{d0}.h5")
        r.data = SimpleNamespace(packing_diagnostics=diag)
        runs.append(r)
    data = make_data(runs, COLLAPSE)
    assert exponents.c_longitudinal(data) == {1e-4: 0.07}
    rows = exponents.c0_rows(COLLAPSE, exponents.c_longitudinal(data))
    assert rows[0] == ["0.0001", "0.0690 +- 0.0011", "0.0697 +- 0.0014", "1.009 +- 0.026",
                       "0.07", "1.014 +- 0.016"]
    assert rows[1] == ["0.002", "0.1512 +- 0.0013", "n/a", "n/a (1 points)",
                       "not in the packing", ""]


def test_the_section_in_order_and_none_without_a_collapse(make_data):
    (sec,) = exponents.section(make_data(collapse=COLLAPSE))
    kinds = [type(b) for b in sec.blocks]
    assert kinds == [Table, Para, Para, Table, Para, Para, Table]
    assert exponents.section(make_data()) == []
