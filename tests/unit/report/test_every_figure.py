"""Every figure of the report, drawn from realistic data: data in every panel, axes
labelled, the caption's panel letters those drawn, insets clear of the data, log
axes readable (tests/unit/report/figcheck.py); and the regressions one by one."""

from __future__ import annotations

import copy
import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.report import exponent_figures as ef
from granshock_cli.report import figures, style
from granshock_cli.report import sweep_figures as sf
from granshock_cli.report.figures import SPECS, Skip, render, resolve

from .figcheck import as_number, log_problems, panels, problems, tick_texts
from .realistic import realistic_data


def drawn(spec, data):
    variant, chosen = resolve(spec, data)
    assert not isinstance(chosen, Skip), (spec.name, chosen)
    return render(variant, chosen)


@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_every_figure_from_a_sweep_shows_its_data_as_its_caption_says(spec, realistic,
                                                                      grain_velocities):
    fig, caption = drawn(spec, realistic)
    try:
        assert problems(fig, caption) == []
    finally:
        plt.close(fig)


def spec(name):
    return next(s for s in SPECS if s.name == name)


def without(data, **collapse_changes):
    """A copy of ``data`` whose collapse has per-delta0 keys set to the values given."""
    c = copy.deepcopy(data.collapse)
    for g in c["per_delta0"].values():
        g.update(collapse_changes)
    return dataclasses.replace(data, collapse=c)


# ---- the checker itself fails on the defects it is there for ----

def test_the_check_fails_on_a_caption_naming_other_panels(realistic):
    # fig7 was drawn (b), (c) under a caption of (a), (b)
    old = dataclasses.replace(spec("fig7"), caption="(a) Shock width and (b) asymmetry Q.")
    fig, caption = drawn(old, realistic)
    assert problems(fig, caption) == ["panel letters drawn ['b', 'c'], caption names ['a', 'b']"]
    plt.close(fig)
    fig, caption = drawn(spec("fig7"), realistic)
    assert caption.startswith("(b) Shock width") and "and (c) asymmetry Q" in caption
    assert problems(fig, caption) == []
    plt.close(fig)


def test_ustar_without_alpha_eff_is_one_panel_that_says_why(realistic):
    data = without(realistic, alpha_eff=None, alpha_eff_err=None)
    fig, caption = drawn(spec("ustar"), data)
    assert len(fig.axes) == 1 and "(b)" not in caption and "(a)" not in caption
    assert "No alpha_eff is drawn: " in caption
    assert problems(fig, caption) == []
    plt.close(fig)
    # the two panels it had, the second a text box, fail the check
    old = dataclasses.replace(spec("ustar"), ncols=2, letters="ab",
                              draw=lambda c, ax: (ef.plot_ustar_ratio(c, ax[0]),
                                                  ef.plot_alpha_eff(c, ax[1])),
                              size=(11.0, 4.2))
    fig, caption = drawn(old, data)
    assert "panel 2: no data drawn (only text or reference lines)" in problems(fig, caption)
    plt.close(fig)


def test_fig5_insets_cover_no_curve_where_the_old_place_did(realistic, monkeypatch):
    fig, caption = drawn(spec("fig5"), realistic)
    assert problems(fig, caption) == []
    assert all(len(ax.child_axes) == 1 for ax in panels(fig))
    plt.close(fig)
    # the inset's old place, lower right of the panel: on the master curve of (b)
    monkeypatch.setattr(sf, "INSET_PLACES", ((0.62, 0.1, 0.34, 0.34),))
    monkeypatch.setattr(sf, "INSET_ROOM", None)
    fig, caption = drawn(spec("fig5"), realistic)
    assert any(p.startswith("panel 2: the inset covers") for p in problems(fig, caption))
    plt.close(fig)


def test_a_short_log_axis_is_labelled_in_plain_numbers():
    fig, ax = plt.subplots()
    ax.loglog([1.0, 1.8], [1.0, 1.8], "o-")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.canvas.draw()
    before = log_problems(ax, "p")  # matplotlib's own labels: 1.2x10^0 and the like
    assert any("is a times-ten-to-the-zero" in p for p in before)
    style.readable_log_ticks(fig)
    fig.canvas.draw()
    assert log_problems(ax, "p") == []
    values = [as_number(t) for t in tick_texts(ax.yaxis)]
    assert len(values) >= 3 and all(1.0 <= v <= 1.8 for v in values)
    # over three decades the powers of ten stay
    ax.set_ylim(1e-4, 1e-1)
    fig.canvas.draw()
    assert "10^{-3}" in "".join(tick_texts(ax.yaxis))
    plt.close(fig)


# ---- figs 11 and 12: the theory at the runs' conditions ----

def curves(ax):
    return [ln for ln in ax.lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 100]


def test_fig11_is_the_chain_potential_at_the_runs_delta0_and_mach_numbers(realistic):
    pick = figures.select_potential(realistic)
    run = figures.typical(realistic)
    d0 = run.get("delta0")
    same = [r for r in figures.analysed(realistic) if abs(r.get("delta0") / d0 - 1) < 1e-3]
    assert not pick.default and pick.run is run
    assert [c.mach for c in pick.conditions] == sorted(r.get("mach") for r in same)
    assert all(c.delta0 == d0 for c in pick.conditions)
    fig, caption = render(spec("fig11"), pick)
    (ax,) = panels(fig)
    lines = curves(ax)
    assert len(lines) == len(same)
    c0 = float(theory.sound_speed(d0))
    for line, c in zip(lines, pick.conditions, strict=True):
        x, w = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        # v_S > c0: W has a maximum W = 0 at delta0 ...
        near = (x > 0.8) & (x < 1.25)
        assert np.all(w[near] <= 1e-12) and w[near].max() > -2e-3
        # ... and its minimum, -1 after the normalisation, at the shocked state of
        # Sec. IV for v_S = M c0 (to the log grid's step, 1.1 %, in x; its square in W)
        d_s = float(theory.overlap_from_shock_speed(c.mach * c0, d0)) / d0
        right = x > 1.0  # (left of delta0, W falls without bound: no tension there)
        assert x[right][np.argmin(w[right])] == pytest.approx(d_s, rel=0.012)
        assert w[right].min() == pytest.approx(-1.0, abs=2e-3)
        # where W' = 0 (App. B): delta_S is the theory's, not a fit to the plotted curve
        assert float(theory.effective_potential_derivative(d_s * d0, c.mach * c0, d0)) == \
            pytest.approx(0.0, abs=1e-9 * c0**2 / d0)
    assert f"delta0 = {d0:.3g}" in caption and "default" not in caption
    assert problems(fig, caption) == []
    plt.close(fig)


def test_fig11_and_fig12_change_with_the_data_and_say_when_they_cannot(realistic, make_data):
    other = realistic_data(seed=1, delta0s=(3e-4, 3e-3), ratios=(0.5, 3.0, 20.0, 50.0),
                           crystal=False)
    a, b = figures.select_potential(realistic), figures.select_potential(other)
    assert a.conditions[0].delta0 != b.conditions[0].delta0
    assert figures.fig11_caption(a) != figures.fig11_caption(b)
    for name in ("fig11", "fig12"):
        s = spec(name)
        pick = resolve(s, make_data())[1]
        assert pick.default and pick.run is None
        fig, caption = render(s, pick)
        assert "so the theory is drawn at a default: delta0 = 0.001" in caption
        assert problems(fig, caption) == []
        plt.close(fig)


def test_fig12_puts_the_measured_profile_beside_the_steady_shock(realistic):
    pick = figures.select_steady(realistic)
    run = figures.typical(realistic)
    assert pick.run is run and pick.eta == 0.0  # no dashpot: eta_c is drawn
    (c,) = pick.conditions
    assert (c.delta0, c.mach) == (run.get("delta0"), run.get("mach"))
    fig, caption = render(spec("fig12"), pick)
    _, b = panels(fig)
    assert problems(fig, caption) == []
    assert "eta = eta_c: the run has no dashpot" in caption
    (theory_line,) = [ln for ln in b.lines if ln.get_label().startswith("chain theory")]
    x, u = np.asarray(theory_line.get_xdata()), np.asarray(theory_line.get_ydata())
    # critically damped: monotonic, from rest ahead (X > 0) to u_S behind, half at X = 0
    order = np.argsort(x)
    assert np.all(np.diff(u[order]) <= 1e-9)
    assert u[order][0] == pytest.approx(1.0, abs=1e-3) and u[order][-1] < 1e-3
    assert np.interp(0.0, x[order], u[order]) == pytest.approx(0.5, abs=0.02)
    # the measured points are the run's co-moving profile over u_P
    (data_line,) = [ln for ln in b.lines if ln.get_marker() == "."]
    prof = run.data.analysis["profile"]
    np.testing.assert_allclose(data_line.get_xdata(), prof["X"])
    plt.close(fig)


# ---- captions from what is drawn ----

def test_fig10_caption_counts_the_shocks_drawn(realistic):
    runs = figures.select_roughness(realistic)
    text = figures.fig10_caption(runs)
    machs = sorted(r.get("mach") for r in runs)
    assert f"for {len(runs)} shocks at delta0 = " in text
    assert f"(M = {machs[0]:.2f} to {machs[-1]:.2f})" in text
    one = figures.fig10_caption(runs[:1])
    assert "for 1 shock at delta0" in one and " to " not in one.split("(M = ")[1]


def test_the_snapshot_shows_its_time(realistic, grain_velocities):
    fig, caption = drawn(spec("snapshot"), realistic)
    t = figures.typical(realistic).data.frames_time[-1]
    assert f"at t = {t:.0f} (time unit d sqrt(rho/E*))" in caption
    (ax,) = panels(fig)
    assert f"t = {t:.0f}" in ax.get_title(loc="left")
    plt.close(fig)


def test_the_theory_is_drawn_at_a_supersonic_run_when_the_fig2_one_is_not(make_run,
                                                                          make_data):
    def run(name, d0, mach):
        return make_run(name, delta0=d0, piston_speed=1e-4, mach=mach, v_S=mach * 0.1)

    runs = [run("fast", 1e-4, 1.3), run("sonic", 1e-3, 1.0005), run("sonic2", 1e-2, 1.0002)]
    data = make_data(runs)
    assert figures.typical(data).path.stem == "sonic"  # the Fig. 2 run: v_S ~ c0
    chosen, whose = figures.theory_run(data)
    assert chosen.path.stem == "fast" and whose == "a supersonic run's"
    assert figures.theory_run(make_data(runs[1:])) == (None, "")
