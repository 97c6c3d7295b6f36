"""The sections of analyze, each on hand-made input, and analyze on a synthetic run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.analysis import shock_analysis as runmod
from granshock_cli.analysis.shape import front_model
from granshock_cli.analysis.speed import fit_front_speed

from .synthetic import STATE, ramp, synthetic_run

OPTIONS = cfgmod.Analysis()  # piston_exclusion 5 d, wall_fraction 0.05, steady_tol 0.05


# --- windows ---------------------------------------------------------------------------


def test_wall_approach_starts_where_the_wall_force_rises():
    piston = np.linspace(1.0, 2.0, 100)
    wall = np.ones(100)
    wall[70:] += 0.2 * (1 + np.arange(30))
    assert runmod.wall_approach_index({"piston_force": piston, "wall_force": wall}, 0.05) == 70
    flat = {"piston_force": piston, "wall_force": np.ones(100)}
    assert runmod.wall_approach_index(flat, 0.05) == 100  # never: every record is kept


def test_wall_approach_is_measured_against_the_largest_piston_rise():
    """The piston force rises by 1 by record 10, then relaxes to a rise of 0.5. A wall
    rise of 0.04 at record 30 is below 5 % of the largest piston rise (0.05) though
    above 5 % of the current one (0.025): not the approach; 0.06 at record 60 is."""
    piston = np.concatenate([np.linspace(0.0, 1.0, 11), np.full(89, 0.5)])
    wall = np.zeros(100)
    wall[30:] = 0.04
    wall[60:] = 0.06
    assert runmod.wall_approach_index({"piston_force": piston, "wall_force": wall}, 0.05) == 60


def test_front_speed_leaves_out_the_piston_and_wall_regions_and_the_late_records():
    """Box [0, 200], exclusion 5: fronts in [10, 195] count. The front runs at 0.5 d/t
    from x = 10 (t = 20) on, slower before (within two exclusions of the piston's
    start), and is stuck from record 150 on, as at the far wall: with end = 150 the
    fit sees only the straight part and is exact; without the cut it is not."""
    t = np.arange(0.0, 200.0)
    front = np.where(t < 20, 0.25 * t**2 / 20 + 5, 10 + 0.5 * (t - 20))
    front[150:] = front[149]
    fit = runmod.front_speed(t, front, 150, 0.0, 200.0, 5.0, 0.05)
    assert fit.v_s == pytest.approx(0.5, rel=1e-12)
    assert fit.t_start == 20.0 and fit.t_end == 149.0 and fit.steady
    assert runmod.front_speed(t, front, 25, 0.0, 200.0, 5.0, 0.05) is None  # 5 records
    assert not runmod.front_speed(t, front, 200, 0.0, 200.0, 5.0, 0.05).steady


def test_steady_window_is_the_fit_window_before_the_wall():
    t = np.arange(0.0, 30.0, 2.0)
    fit = fit_front_speed(t, 3.0 * t, x_min=10.0, x_max=60.0)  # t in [4, 20]
    assert runmod.steady_window(t, len(t), fit) == [2, 3, 4, 5, 6, 7, 8, 9, 10]
    assert runmod.steady_window(t, 6, fit) == [2, 3, 4, 5]


def test_speed_summary_carries_the_verdict_and_what_it_was_judged_on():
    t = np.linspace(1, 400, 400)
    fit = fit_front_speed(t, 1e-3 * t**2, x_min=0.0, x_max=1e9)
    summary = runmod.speed_summary(fit, [1, 2, 3], 0.2, 0.05)
    assert summary["steady"] is False and summary["n_records_used"] == 3
    assert summary["speed_fit"]["slope_second"] > summary["speed_fit"]["slope_first"]
    assert summary["steady_basis"] == "v_S" and summary["steady_scale"] == fit.v_s
    assert summary["mach_excess_resolved"] is False
    assert summary["mach_excess_scale"] == pytest.approx(abs(fit.v_s - 0.2))
    assert summary["window_start_time"] == fit.t_start
    assert runmod.speed_summary(fit, [1], None, 0.05)["mach_excess_resolved"] is None


# --- steady profile and shape ----------------------------------------------------------


def test_steady_profile_is_the_front_shape_in_the_comoving_frame():
    """Fronts at integers, bin centres at half-integers: every record samples the ramp
    (half-width 2) at X = k + 1/2; linear interpolation reproduces it exactly where it
    is linear between samples (|X| <= 1.5) or constant (|X| >= 2.5). Grid step: half
    a 1 d bin."""
    edges = np.arange(0.0, 101.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    front = np.arange(30.0, 60.0)
    piston = np.zeros_like(front)
    u_x = np.stack([1e-3 * ramp(centres - f, 2.0) for f in front])
    grid, mean_u = runmod.steady_profile(edges, u_x, front, piston, list(range(30)), 100.0)
    assert np.diff(grid) == pytest.approx(0.5)
    exact = (np.abs(grid) <= 1.5) | (np.abs(grid) >= 2.5)
    ok = np.isfinite(mean_u) & exact
    assert ok.sum() > 100
    np.testing.assert_allclose(mean_u[ok], 1e-3 * ramp(grid[ok], 2.0), atol=1e-15)


def test_profile_shape_of_a_logistic_front():
    """A logistic of rate 0.5 on a 0.5 d grid: Delta = 4 / p = 8 d and Q = 1, from the
    fits (the exact model: 1e-5 relative, from their own 0.006 d evaluation grid) and
    from the data (central differences at the inflection point underestimate the
    slope by (h p)^2 / 12 = 0.5 %)."""
    grid = np.arange(-60.0, 60.0, 0.5)
    shape = runmod.profile_shape(grid, front_model(grid, 1e-3, 0.0, 0.5), 1e-3)
    assert shape["fit3"]["converged"]
    assert shape["width"] == shape["fit3"]["width"] == pytest.approx(8.0, rel=1e-4)
    assert shape["asymmetry"] == pytest.approx(1.0, rel=1e-4)
    assert shape["fit1"]["width"] == pytest.approx(8.0, rel=1e-4)
    assert shape["width_data"] == pytest.approx(8.0 * (1 + 0.25**2 / 12), rel=1e-3)
    assert shape["asymmetry_data"] == pytest.approx(1.0, rel=1e-3)
    assert shape["profile"]["X"] == grid.tolist()


def sharp_front():
    """A symmetric front (Q = 1) too sharp for the fit to start (see test_shape)."""
    grid = np.arange(-2.0, 2.0, 5e-4)
    return grid, front_model(grid, 1e-3, 0.0, 400.0)


def test_profile_shape_falls_back_to_the_data_without_a_converged_fit():
    grid, u = sharp_front()
    shape = runmod.profile_shape(grid, u, 1e-3)
    assert shape["fit3"]["converged"] is False
    assert shape["width"] == shape["width_data"] == pytest.approx(0.01, rel=0.01)
    assert shape["width_source"] == "data"


def test_profile_shape_asymmetry_without_a_converged_fit():
    """The asymmetry falls back to the data's direct integral, flagged, never to the
    failed fit's starting guess (Q = 0.337 for the three-term guess)."""
    grid, u = sharp_front()
    shape = runmod.profile_shape(grid, u, 1e-3)
    assert shape["asymmetry_data"] == pytest.approx(1.0, rel=1e-6)
    assert shape["asymmetry"] == pytest.approx(1.0, rel=0.01)
    assert shape["asymmetry_source"] == shape["width_source"] == "data"
    assert shape["fit3_status"] == "failed" and shape["fit3_reason"]


def test_profile_shape_flags_the_fits_and_their_sources():
    grid = np.arange(-60.0, 60.0, 0.5)
    shape = runmod.profile_shape(grid, front_model(grid, 1e-3, 0.0, 0.5), 1e-3)
    assert shape["fit1_status"] == shape["fit3_status"] == "converged"
    assert shape["fit1_reason"] == shape["fit3_reason"] == ""
    assert shape["width_source"] == shape["asymmetry_source"] == "fit3"
    assert shape["width_fit1"] == pytest.approx(8.0, rel=1e-4)


def test_profile_shape_without_a_front_quotes_nothing():
    """A profile at rest: both fits rejected, no data width or Q either."""
    grid = np.arange(-60.0, 60.0, 0.5)
    shape = runmod.profile_shape(grid, np.zeros_like(grid), 1e-3)
    assert shape["fit1_status"] == shape["fit3_status"] == "rejected"
    assert "no front" in shape["fit3_reason"]
    assert shape["width_source"] == shape["asymmetry_source"] == "none"
    assert all(math.isnan(shape[k]) for k in ("width", "asymmetry", "width_data",
                                               "asymmetry_data"))


def test_profile_shape_of_too_short_a_profile():
    grid = np.arange(3.0)
    shape = runmod.profile_shape(grid, np.array([1e-3, 5e-4, 0.0]), 1e-3)
    assert shape["fit1"] is None and shape["fit3"] is None
    assert math.isnan(shape["width"]) and math.isnan(shape["asymmetry"])
    assert math.isnan(shape["width_data"])  # 3 points: no data width either


# --- thermal energy, roughness, Mach number --------------------------------------------


def paper_u_thermal(ds, d0, alpha, eps):
    """Per grain, Sec. IV as printed: eps/2 (d0^(a-1) + dS^(a-1))(dS - d0) - eps/a (dS^a - d0^a)."""
    a = alpha
    return eps / 2 * (d0 ** (a - 1) + ds ** (a - 1)) * (ds - d0) - eps / a * (ds**a - d0**a)


@pytest.mark.parametrize("delta0", [0.0, 1e-3])
def test_thermal_energy_against_the_paper_formula(delta0):
    """For delta0 = 0 the formula is eps dS^a (1/2 - 1/a) = dS^2.5 / 15 (Hertz, eps 2/3)."""
    chain = (0.5, math.pi / 4, 2.0 / 3.0)
    u_th = paper_u_thermal(4e-3, delta0, 2.5, 2.0 / 3.0)
    if delta0 == 0.0:
        assert u_th == pytest.approx(4e-3**2.5 / 15, rel=1e-12)
    out = runmod.thermal_comparison(0.25 * u_th, 4e-3, delta0, chain, 2.5)
    assert out["thermal_theory_per_grain"] == pytest.approx(u_th, rel=1e-9)
    assert out["thermal_kinetic_per_grain"] == pytest.approx(0.5 * u_th)  # 2 dof x T
    assert out["thermal_ratio"] == pytest.approx(0.5, rel=1e-9)


@pytest.mark.parametrize(("delta_s", "delta0"), [(1e-3, 1e-3), (5e-4, 1e-3), (math.nan, 0.0),
                                                 (1e-3, -1.0)])
def test_thermal_energy_needs_a_compressed_state(delta_s, delta0):
    out = runmod.thermal_comparison(1e-10, delta_s, delta0, (0.5, 1.0, 2 / 3), 2.5)
    assert math.isnan(out["thermal_theory_per_grain"]) and math.isnan(out["thermal_ratio"])


def test_front_roughness_of_known_strips():
    strips = 40.0 + np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 1.0], [-2.0, 0.0, 2.0]])
    out = runmod.front_roughness(strips, [0, 1, 2])
    assert out["roughness_series"] == pytest.approx([0.0, math.sqrt(2 / 3), math.sqrt(8 / 3)])
    assert out["roughness"] == pytest.approx(math.sqrt(2 / 3) / 2 + math.sqrt(8 / 3) / 2)


def test_mach_number_and_unknown_sound_speeds():
    summary = {"c0_theory": 0.25, "v_s_theory": 0.21}
    known = runmod.mach_number(0.3, 0.25, 0.005, summary)
    assert known["mach"] == pytest.approx(1.2) and known["c0_err"] == 0.005
    assert known["c0_theory"] == 0.25 and known["v_s_theory"] == 0.21
    unknown = runmod.mach_number(0.3, None, None, {})
    assert all(math.isnan(unknown[k]) for k in ("c0", "c0_err", "mach", "c0_theory"))
    vacuum = runmod.mach_number(0.3, 0.0, None, summary)  # delta0 = 0: no sound, no Mach
    assert vacuum["c0"] == 0.0 and math.isnan(vacuum["mach"])


# --- analyze on a whole synthetic run --------------------------------------------------


def test_analyze_recovers_a_synthetic_shock():
    """A front at exactly v_S = 0.2 behind which the state satisfies the jump conditions
    (tests/unit/analysis/synthetic.py). Everything is exact to rounding except the
    fitted width: a logistic fit to a ramp of width 4 d gives ~3.2 d."""
    s = STATE
    out = runmod.analyze_shock(synthetic_run(), 0.25, OPTIONS, c0_source="given", c0_err=0.01)
    json.dumps(out, allow_nan=False)  # NaN became None, numpy scalars Python ones
    assert out["v_S"] == pytest.approx(s["v_s"], rel=1e-12) and out["steady"] is True
    assert out["window_end_record"] == 120
    assert out["n_records_used"] == 110  # the front passes x = 10 (2 exclusions) at t = 50
    assert out["u_behind"] == pytest.approx(s["u_p"], rel=1e-12)
    assert out["rho_S"] == pytest.approx(s["rho_s"], rel=1e-12)
    assert out["rho_S_err"] == pytest.approx(0.0, abs=1e-15)
    assert out["P_S"] == pytest.approx(0.5 * (s["sigma_xx_s"] + s["sigma_yy_s"]), rel=1e-12)
    assert out["delta_S"] == pytest.approx(s["delta_s"], rel=1e-12)
    assert out["temperature_S"] == pytest.approx(s["temperature"], rel=1e-12)
    assert out["rho0"] == pytest.approx(s["rho0"], rel=1e-12)
    assert out["mass_residual"] == pytest.approx(0.0, abs=1e-12)
    assert out["momentum_residual"] == pytest.approx(0.0, abs=1e-12)
    assert out["width_data"] == pytest.approx(4.0, rel=1e-9)
    assert 2.0 < out["width"] < 6.0
    assert out["roughness"] == pytest.approx(0.6 * math.sqrt(2 / 3), rel=1e-12)
    assert out["mach"] == pytest.approx(0.8, rel=1e-12) and out["c0_source"] == "given"
    assert out["thermal_theory_per_grain"] == pytest.approx(
        paper_u_thermal(s["delta_s"], s["delta0"], 2.5, 2 / 3), rel=1e-9)
    assert out["n_steps"] == 1000 and out["dt"] == 0.03
    # the Hugoniot point: measured against the same bins at record 0, and predicted
    assert out["V_over_V0"] == pytest.approx(1 - s["u_p"] / s["v_s"], rel=1e-12)
    assert out["V_over_V0_jump"] == pytest.approx(1 - s["u_p"] / s["v_s"], rel=1e-12)
    # a plateau exactly the same at every record is what centre binning with no grain
    # crossing an edge looks like: the error is then the rounding to whole grains
    assert out["density_binning"] == "centre"
    assert out["V_over_V0_err"] == pytest.approx(out["V_over_V0_resolution"], rel=1e-12)
    assert out["sigma_jump"] == pytest.approx(out["sigma_jump_rh"], rel=1e-9)
    assert out["sigma_xx0"] == pytest.approx(s["sigma_xx0"], rel=1e-12)
    assert out["P0"] == pytest.approx(0.5 * (s["sigma_xx0"] + s["sigma_yy0"]), rel=1e-12)
    assert out["rho0_bulk"] == pytest.approx(s["rho0"], rel=1e-12)
    # the momentum front of a symmetric ramp is the half-height front
    assert out["v_S_momentum"] == pytest.approx(s["v_s"], rel=1e-12)
    assert out["v_S_difference"] == pytest.approx(0.0, abs=1e-12)
    assert out["front_offset_momentum"] == pytest.approx(0.0, abs=1e-9)
    # exact, so steady and M - 1 = 0.2 resolved; fits and widths say what they are
    assert out["steady"] is True and out["mach_excess_resolved"] is True
    assert out["steady_drift"] == pytest.approx(0, abs=1e-12)
    assert out["fit1_status"] == "converged" and out["width_source"] == "fit3"
    assert out["width_verdict"] == "steady" and out["width_steady"] is True


def test_analyze_flags_an_accelerating_front():
    run = synthetic_run(front_of_t=lambda t: 10.0 + 0.1 * t + 2e-4 * t**2)
    out = runmod.analyze_shock(run, 0.25, OPTIONS)
    assert out["steady"] is False and out["v_S"] > 0.1


def test_analyze_sees_the_momentum_front_fall_behind_a_spreading_tail():
    """Two exponential tails about the half-height point f = 0.2 t: behind, u_P (1 -
    e^(X/L1) / 2) with L1 = 1 + 0.01 t growing, ahead u_P e^(-X/L2) / 2 with L2 = 1.
    The momentum front sits at f + (L2 - L1) / 2, so it moves at v_S - 0.005: the
    half-height v_S is 0.2 exactly, v_S_momentum 0.195, their difference 0.005
    (1 d bins: the midpoint rule on the tails is exact to ~(1 / L)^2 / 24, a
    slowly varying ~1e-3 d, so 1e-4 in the speeds)."""
    def shape(x, t):
        l1 = 1.0 + 0.01 * t
        with np.errstate(over="ignore"):
            return np.where(x < 0, 1 - 0.5 * np.exp(x / l1), 0.5 * np.exp(-x))

    out = runmod.analyze_shock(synthetic_run(shape=shape), 0.25, OPTIONS)
    assert out["v_S"] == pytest.approx(0.2, rel=1e-12)
    assert out["v_S_momentum"] == pytest.approx(0.195, abs=1e-4)
    assert out["V_over_V0_jump_momentum"] == pytest.approx(1 - 1e-3 / out["v_S_momentum"])
    assert out["v_S_difference"] == pytest.approx(0.005, abs=1e-4)
    assert out["v_S_difference_err"] < 1e-4
    assert out["width_verdict"] == "growing"


def test_analyze_judges_a_weak_shock_steady_but_its_excess_unresolved():
    """The accelerating front of test_analyze_flags_an_accelerating_front at a tenth of
    the acceleration: steady to 5 % of v_S whatever c0, but for c0 just below v_S
    its drift is more than 5 % of v_S - c0 (M - 1 not resolved); with c0 unknown
    that question has no answer."""
    run = synthetic_run(front_of_t=lambda t: 10.0 + 0.2 * t + 1e-5 * t**2)
    unknown = runmod.analyze_shock(run, None, OPTIONS)
    assert unknown["steady"] is True and unknown["steady_basis"] == "v_S"
    assert unknown.get("mach_excess_resolved") is None
    v = unknown["v_S"]
    weak = runmod.analyze_shock(run, v / 1.01, OPTIONS)
    assert weak["steady"] is True and weak["mach_excess_resolved"] is False
    assert abs(weak["steady_drift"]) > 0.05 * weak["mach_excess_scale"]


def test_analyze_without_enough_records():
    """12 records, the front past x = 10 in only 6 of them: no fit, a warning, and the
    numbers that need the fit are absent (None), not made up."""
    out = runmod.analyze_shock(synthetic_run(n_records=12), 0.25, OPTIONS)
    assert out["v_S"] is None and out["steady"] is False and "warning" in out
    assert "u_behind" not in out and "mach" not in out
    assert out["n_records_used"] == 0 and out["window_end_record"] == 12
