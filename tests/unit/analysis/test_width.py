"""The width against time: sub-windows, the growth law and its verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis import width as wd

from .synthetic import logistic, synthetic_run

U_P = 1e-3


def test_subwindows_are_consecutive_parts_of_enough_records():
    window = list(range(10, 110))
    parts = wd.subwindows(window)
    assert len(parts) == 8 and [k for p in parts for k in p] == window
    assert min(len(p) for p in parts) >= wd.MIN_RECORDS
    assert len(wd.subwindows(list(range(20)))) == 2  # 20 records: two parts of 10
    assert wd.subwindows(list(range(7))) == []


def test_growth_law_of_a_power_law():
    """w = 3 (t / 100)^0.4 exactly: g = 0.4, error 0, and w_ref at the geometric mean
    time; with two points there is no scatter to give an error."""
    t = np.array([50.0, 100.0, 200.0, 400.0])
    law = wd.growth_law(t, 3.0 * (t / 100.0) ** 0.4)
    assert law["exponent"] == pytest.approx(0.4, rel=1e-12)
    assert law["exponent_err"] == pytest.approx(0.0, abs=1e-12)
    assert law["t_ref"] == pytest.approx(math.sqrt(50 * 400), rel=1e-12)
    assert law["width_ref"] == pytest.approx(3.0 * (law["t_ref"] / 100.0) ** 0.4, rel=1e-12)
    assert math.isnan(wd.growth_law(t[:2], t[:2])["exponent_err"])


def test_growth_law_error_from_the_scatter():
    """Log widths scattered by s = 0.05 about a constant over 6 points spread as
    log t: the exponent's standard error is s / sqrt(sum (log t - mean)^2); over 400
    trials its scatter matches the mean quoted error within 15 % (t with 4 dof: the
    estimated error is itself ~35 % uncertain per trial, ~2 % averaged)."""
    rng = np.random.default_rng(2)
    t = np.linspace(100.0, 400.0, 6)
    g = np.array([[v["exponent"], v["exponent_err"]] for v in
                  (wd.growth_law(t, 10.0 * np.exp(rng.normal(scale=0.05, size=6)))
                   for _ in range(400))])
    lt = np.log(t)
    expected = 0.05 / math.sqrt(np.sum((lt - lt.mean()) ** 2))
    assert g[:, 0].std() == pytest.approx(expected, rel=0.1)
    assert g[:, 0].std() / g[:, 1].mean() == pytest.approx(1.0, abs=0.15)


@pytest.mark.parametrize(("g", "err", "verdict"), [
    (0.0, 0.01, "steady"), (0.5, 0.05, "growing"), (-0.3, 0.05, "shrinking"),
    (0.05, 0.04, "steady"), (0.0, 0.2, "unresolved"), (math.nan, 0.1, "unmeasured")])
def test_width_verdict(g, err, verdict):
    """Over t = 100 .. 400 (ln 4 = 1.39): 'unresolved' once 2 err ln 4 > ln 1.5, i.e.
    err > 0.146; growth must be beyond 2 err to count."""
    law = {"exponent": g, "exponent_err": err}
    assert wd.width_verdict(law, 100.0, 400.0, 6) == verdict
    assert wd.width_verdict(law, 100.0, 400.0, 3) == "unmeasured"  # too few sub-windows


def spreading_run(exponent, w0=6.0, t0=100.0, n_records=160):
    """A logistic front at v_S = 0.2 on 0.5 d bins whose width is w0 (t / t0)^exponent."""
    def shape(x, t):
        return logistic(x, w0 * (max(t, 1.0) / t0) ** exponent)
    return synthetic_run(n_records=n_records, record_dt=2.5, x_hi=120.0, shape=shape,
                         bin_width=0.5)


def series_of(run, window):
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    return wd.subwindow_widths(centres, run.profiles["u_x"], run.series["front"],
                               run.series["piston_position"], run.series["time"], window,
                               run.box.x_hi, U_P, 0.25)


def test_a_steady_width_is_steady():
    """A logistic of constant width 6 d: every sub-window's one-term fit gives 6 d
    to the bias of sampling it: linear interpolation between 0.5 d bin samples flattens
    it by up to h^2 / 8 max|u''| = 1.4e-3 u_P (measured: 0.3-0.4 % wider, the same in
    every sub-window to 0.1 %, so the exponent is ~1e-3)."""
    run = spreading_run(0.0)
    series = series_of(run, list(range(40, 150)))
    assert series["status"] == ["converged"] * 8
    np.testing.assert_allclose(series["width"], 6.0, rtol=6e-3)
    out = wd.width_evolution(series)
    assert out["width_verdict"] == "steady" and out["width_steady"] is True
    assert out["width_plateau"] == pytest.approx(6.0, rel=6e-3)
    assert out["width_plateau_err"] < 0.01
    assert out["width_growth_exponent"] == pytest.approx(0.0, abs=2e-3)
    assert out["width_series"]["t"] == series["t"]


def test_a_spreading_width_says_no_and_gives_its_law():
    """Width 6 (t / 100)^0.5 d: the sub-window widths follow it (each a co-moving
    average over its records, so within ~1 % of the width at its mean time), g = 0.5
    to 0.02, the verdict is growing, and no plateau is quoted. The reference width
    is the law's at the geometric-mean time, the front there at 0.2 t."""
    run = spreading_run(0.5)
    series = series_of(run, list(range(40, 150)))
    t = np.asarray(series["t"])
    np.testing.assert_allclose(series["width"], 6.0 * np.sqrt(t / 100.0), rtol=0.01)
    out = wd.width_evolution(series)
    assert out["width_verdict"] == "growing" and out["width_steady"] is False
    assert out["width_growth_exponent"] == pytest.approx(0.5, abs=0.02)
    assert out["width_growth_exponent_err"] < 0.02
    assert math.isnan(out["width_plateau"]) and math.isnan(out["width_plateau_err"])
    assert out["width_ref"] == pytest.approx(6.0 * math.sqrt(out["width_ref_time"] / 100.0),
                                             rel=0.01)
    assert out["width_ref_front"] == pytest.approx(0.2 * out["width_ref_time"], rel=1e-9)
    assert out["width_late"] == series["width"][-1]
    assert out["width_late_front"] == pytest.approx(series["front"][-1])


def test_too_short_a_window_is_unmeasured():
    run = spreading_run(0.0)
    out = wd.width_evolution(series_of(run, list(range(40, 65))))  # 3 sub-windows
    assert out["width_verdict"] == "unmeasured" and out["width_steady"] is False
    empty = wd.width_evolution({"t": [], "front": [], "width": [], "status": []})
    assert empty["width_verdict"] == "unmeasured" and math.isnan(empty["width_late"])
