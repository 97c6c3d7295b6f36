"""The figures across runs drawn from hand-built summaries and collapse.json: what
each point is made of (Fig. 7, 8), the unstable points marked (Fig. 9), the c0 and
u_P* figures, and the selectors and captions that choose them."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import pytest

from granshock_cli.report import exponent_figures as ef
from granshock_cli.report import figures
from granshock_cli.report import sweep_figures as sf
from granshock_cli.report.figures import Skip

PER = {
    "0.0001": {"delta0": 1e-4, "c0": 0.069, "c0_err": 0.001, "ustar_over_c0_delta0": 2.2,
               "ustar_over_c0_delta0_err": 0.3, "alpha_eff": 2.46, "alpha_eff_err": 0.09,
               "c0_weak_limit": {"c0_extrapolated": 0.0697, "c0_extrapolated_err": 0.0014},
               "dyakov": {"mach_behind": [0.9, 0.8, 0.7], "L": [-0.95, -0.8, -0.7],
                          "L_data": [-1.4, -0.8, -0.7], "L_data_err": [0.05, 0.02, 0.02],
                          "stable_points": [False, True, True], "stable": False}},
    "0.002": {"delta0": 2e-3, "c0": 0.151, "c0_err": 0.001, "ustar_over_c0_delta0": None,
              "alpha_eff": None, "c0_weak_limit": {}},
}
COLLAPSE = {
    "alpha": 2.5, "c0_exponent": 0.26, "c0_exponent_theory": 0.25, "c0_prefactor": 0.76,
    "c0_corrected": {"B": 0.69, "C": 0.77, "leading_exponent": 0.25, "correction_exponent": 0.5},
    "c0_local_slopes": [{"delta0_lo": 1e-4, "delta0_hi": 2e-3, "slope": 0.26,
                         "slope_err": 0.01}],
    "ustar_method": "template_window",
    "ustar_estimators": {"definition": {"u_star": {"0.0001": 1e-5, "0.002": 3e-4}},
                         "crossing": {"u_star": {"0.0001": 2e-5, "0.002": None}},
                         "template_window": {"u_star": {"0.0001": 2.2e-5}}},
    "dyakov_stable": False, "dyakov_margin": -8.0, "dyakov_sigma": 3.0, "per_delta0": PER,
}


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_fig7_points_say_how_they_were_measured(make_run):
    steady = make_run(width=12.0, width_steady=True, width_plateau=11.0, width_plateau_err=0.5,
                      width_source="fit3", asymmetry=0.8, asymmetry_data=0.7,
                      asymmetry_source="fit3")
    growing = make_run(width=15.0, width_steady=False, width_source="data", asymmetry=0.9,
                       asymmetry_data=0.5, asymmetry_source="data")
    assert sf.shape_point(steady, "width") == (11.0, 0.5, "fit3", True)
    y, err, source, ok = sf.shape_point(growing, "width")
    assert (y, source, ok) == (15.0, "data", False) and math.isnan(err)
    assert sf.shape_point(steady, "asymmetry") == (0.8, pytest.approx(0.1), "fit3", True)
    assert math.isnan(sf.shape_point(growing, "asymmetry")[1])  # Q from the data itself


def test_fig7_draws_filled_and_open_symbols(make_run, ax):
    runs = [make_run(f"r{i}", delta0=1e-3, piston_speed=i, mach=1 + i, width=10.0 / i,
                     width_steady=i == 1, width_plateau=10.0, width_plateau_err=1.0,
                     width_source="fit3") for i in (1, 2)]
    sf.plot_shape_vs_mach(runs, "width", ax)
    faces = [line.get_markerfacecolor() for line in ax.lines if len(line.get_xdata())]
    assert "none" in faces and any(f != "none" for f in faces)


def hugoniot_run(make_run, **kw):
    return make_run(delta0=1e-3, piston_speed=1e-3, v_S=0.1, sigma_xx0=1e-4, P0=1e-4,
                    rho0=0.85, rho_S=0.86, sigma_xx_S=1.9e-4, kinetic_xx_S=0.0, **kw)


def test_fig8_measured_points_from_v_over_v0_and_the_stress_jump(make_run):
    r = hugoniot_run(make_run, V_over_V0=0.989, V_over_V0_err=1e-4, V_over_V0_jump=0.99,
                     V_over_V0_jump_err=2e-4, sigma_jump=8.4e-5, sigma_jump_err=1e-6,
                     sigma_jump_rh=8.5e-5, sigma_jump_rh_err=5e-7)
    h = sf.hugoniot_points([r])
    assert h["v_meas"][0] == 0.989 and h["v_meas_err"][0] == 1e-4
    assert h["p0"][0] + h["dp_meas"][0] == pytest.approx(1.84e-4)
    assert h["dp_jump"][0] == 8.5e-5 and h["dp_jump_err"][0] == 5e-7


def test_fig8_caption_says_which_runs_are_measured_otherwise(make_run):
    new = hugoniot_run(make_run, V_over_V0=0.99, density_binning="area")
    centre = hugoniot_run(make_run, V_over_V0=0.99, density_binning="centre")
    assert "grain centres" not in figures.fig8_caption([new])
    assert "1 run with a density binned by grain centres" in figures.fig8_caption([new, centre])
    assert "1 run without the paired V/V0" in figures.fig8_caption([hugoniot_run(make_run)])


def test_fig8_an_older_run_file_falls_back_to_its_densities(make_run, ax):
    h = sf.hugoniot_points([hugoniot_run(make_run)])
    assert h["v_meas"][0] == pytest.approx(0.85 / 0.86)
    assert h["v_jump"][0] == pytest.approx(0.99)  # 1 - u_P / v_S
    assert h["dp_meas"][0] == pytest.approx(9e-5) and math.isnan(h["dp_meas_err"][0])
    assert sf.plot_hugoniot([hugoniot_run(make_run)], ax, compression=True) is ax


def test_fig9_marks_the_unstable_points_and_says_so(ax):
    sf.plot_dyakov(COLLAPSE, ax)
    red = [line for line in ax.lines if line.get_markeredgecolor() == "red"]
    assert len(red) == 1 and list(red[0].get_ydata()) == [-1.4]
    assert ax.child_axes  # the zoom on the data with its error bars
    assert figures.fig9_caption(COLLAPSE).endswith(
        "3-sigma rule: unstable points circled in red, smallest margin -8.00 sigma.")
    unresolved = {**COLLAPSE, "dyakov_verdict": "unresolved"}
    assert "no point unstable; the points circled in grey" in figures.fig9_caption(unresolved)
    stable = {**COLLAPSE, "dyakov_stable": True, "dyakov_margin": 0.4}
    assert "every point stable, smallest margin +0.40 sigma" in figures.fig9_caption(stable)


def test_c0_and_ustar_figures_draw_what_they_have(ax):
    assert ef.plot_c0(COLLAPSE, {1e-4: 0.07}, ax) is ax
    assert len(ax.lines) >= 2  # the two laws
    for plot in (ef.plot_c0_slopes, ef.plot_ustar_ratio, ef.plot_alpha_eff):
        fig, other = plt.subplots()
        assert plot(COLLAPSE, ax=other) is other
        plt.close(fig)


def test_exponent_figures_without_any_alpha_eff_say_why(ax):
    # a small sweep: template_shape needs 3 points in the common window at every delta0
    bare = {**COLLAPSE, "per_delta0": {k: {**g, "alpha_eff": None, "ustar_over_c0_delta0": None}
                                       for k, g in PER.items()},
            "ustar_estimators": {"template_shape": {"reasons": {"0.0001": "too few points"}}}}
    ef.plot_alpha_eff(bare, ax)
    assert [t.get_text() for t in ax.texts] == ["no alpha_eff: too few points"]
    ax.figure.canvas.draw()  # the log axis has limits without data
    fig, other = plt.subplots()
    ef.plot_ustar_ratio(bare, other)
    fig.canvas.draw()
    plt.close(fig)


def test_ustar_ratio_of_an_estimator_is_its_u_star_over_the_definitions(ax):
    ef.plot_ustar_ratio(COLLAPSE, ax)
    crossing = next(line for line in ax.lines if line.get_label() == "crossing")
    assert crossing.get_ydata()[0] == pytest.approx(2.0)
    assert math.isnan(crossing.get_ydata()[1])


def test_selectors_of_the_c0_and_ustar_figures(make_data):
    chosen = figures.select_c0(make_data(collapse=COLLAPSE))
    assert chosen == (COLLAPSE, {})
    one = {"per_delta0": {"a": PER["0.0001"]}}
    assert isinstance(figures.select_c0(make_data(collapse=one)), Skip)
    assert figures.select_ustar(make_data(collapse=COLLAPSE)) is COLLAPSE
    bare = {"per_delta0": {"a": {"delta0": 1e-3, "c0": 0.1}}}
    assert isinstance(figures.select_ustar(make_data(collapse=bare)), Skip)

