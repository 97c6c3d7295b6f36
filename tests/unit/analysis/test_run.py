"""The sections of analyze, each on hand-made input, and analyze on a synthetic run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.analysis import run as runmod
from granshock_cli.analysis.shape import front_model
from granshock_cli.analysis.speed import fit_front_speed

from .synthetic import STATE, ar1, ramp, synthetic_run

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


def test_speed_summary_carries_the_verdict():
    t = np.linspace(1, 400, 400)
    fit = fit_front_speed(t, 1e-3 * t**2, x_min=0.0, x_max=1e9)
    summary = runmod.speed_summary(fit, [1, 2, 3])
    assert summary["steady"] is False and summary["n_records_used"] == 3
    assert summary["speed_fit"]["slope_second"] > summary["speed_fit"]["slope_first"]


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


@pytest.mark.xfail(strict=True, reason="the asymmetry is taken from the three-term fit even "
                   "when it did not converge (its starting guess, Q = 0.34 here), while the "
                   "width falls back to the data")
def test_profile_shape_asymmetry_without_a_converged_fit():
    grid, u = sharp_front()
    shape = runmod.profile_shape(grid, u, 1e-3)
    assert shape["asymmetry_data"] == pytest.approx(1.0, rel=1e-6)
    assert shape["asymmetry"] == pytest.approx(1.0, rel=0.01)


def test_profile_shape_of_too_short_a_profile():
    grid = np.arange(3.0)
    shape = runmod.profile_shape(grid, np.array([1e-3, 5e-4, 0.0]), 1e-3)
    assert shape["fit1"] is None and shape["fit3"] is None
    assert math.isnan(shape["width"]) and math.isnan(shape["asymmetry"])
    assert math.isnan(shape["width_data"])  # 3 points: no data width either


# --- shocked state ---------------------------------------------------------------------


def test_behind_front_spans_piston_margin_to_the_front_margin():
    centres = np.arange(0.5, 60.0)
    sel = runmod.behind_front(centres, 10.0, 50.0, 5.0, 20.0)
    np.testing.assert_array_equal(centres[sel], np.arange(15.5, 30.0))
    # piston at 10, front at 30: 15 to 10 is empty, so the margin halves: 15 to 20
    sel = runmod.behind_front(centres, 10.0, 30.0, 5.0, 20.0)
    np.testing.assert_array_equal(centres[sel], [15.5, 16.5, 17.5, 18.5, 19.5])


def test_bins_state_weights():
    """Two bins: densities 1 and 3 at u 1 and 2 give u = (1 + 6) / 4 = 1.75; counts 1 and
    3 weight the per-grain overlaps 0.01 and 0.02 to (0.01 + 0.06) / 4 = 0.0175."""
    pr = {"density": np.array([1.0, 3.0]), "u_x": np.array([1.0, 2.0]),
          "count": np.array([1.0, 3.0]), "packing_fraction": np.array([0.8, 0.9]),
          "sigma_xx": np.array([1.0, 2.0]), "sigma_yy": np.array([3.0, 5.0]),
          "pressure": np.array([2.0, 3.5]), "kinetic_xx": np.array([0.0, 1.0]),
          "overlap": np.array([0.01, 0.02]), "temperature": np.array([4.0, 0.0])}
    state = runmod.bins_state(pr)
    assert tuple(state) == runmod.STATE_NAMES
    expected = {"u": 1.75, "rho": 2.0, "phi": 0.85, "sigma_xx": 1.5, "sigma_yy": 4.0,
                "pressure": 2.75, "kinetic_xx": 0.5, "overlap": 0.0175, "temperature": 1.0}
    for name, value in expected.items():
        assert state[name] == pytest.approx(value, rel=1e-12), name


PROFILE_FIELDS = ("u_x", "density", "packing_fraction", "sigma_xx", "sigma_yy", "pressure",
                  "kinetic_xx", "overlap", "temperature")


def plateau_profiles(plateau, n_bins=100, front=60.0, piston=2.0):
    """Profiles whose shocked bins hold ``plateau[field][k]`` at record k (0.5 for the
    fields not given), 99 within 5 d of the piston, a ramp of half-width 4 d at the
    front and 0.1 ahead of it. Every bin holds 10 grains."""
    n = len(next(iter(plateau.values())))
    centres = np.arange(0.5, n_bins)
    s = ramp(centres - front, 4.0)
    prof = {}
    for field in PROFILE_FIELDS:
        behind = np.asarray(plateau.get(field, np.full(n, 0.5)), float)[:, None]
        values = 0.1 + (behind - 0.1) * s[None, :]
        values[:, centres < piston + 5.0] = 99.0
        prof[field] = values
    prof["count"] = np.full((n, n_bins), 10.0)
    return centres, prof, np.full(n, piston), np.full(n, front)


def test_shocked_state_averages_the_plateau():
    """Width 2 d: the average runs from 7 (piston + 5) to 56 (front - 2 x 2 d) and
    sees neither the piston's bins nor the ramp (from 56 to 64). Records' plateaus of
    rho = 1, 2, 3, 4: mean 2.5, standard error sqrt(1.25) / sqrt(4)."""
    rho = np.array([1.0, 2.0, 3.0, 4.0])
    centres, prof, piston, front = plateau_profiles({"density": rho, "u_x": np.full(4, 2e-3)})
    mean, err = runmod.shocked_state(centres, prof, piston, front, [0, 1, 2, 3], 5.0, 2.0)
    assert mean["rho"] == pytest.approx(2.5, rel=1e-12)
    assert err["rho"] == pytest.approx(math.sqrt(1.25) / 2, rel=1e-12)
    assert mean["u"] == pytest.approx(2e-3, rel=1e-12) and err["u"] == pytest.approx(0, abs=1e-18)
    assert mean["overlap"] == pytest.approx(0.5, rel=1e-12)  # the plateau default
    # only the records in the window count
    mean, _ = runmod.shocked_state(centres, prof, piston, front, [3], 5.0, 2.0)
    assert mean["rho"] == pytest.approx(4.0, rel=1e-12)


def test_shocked_state_without_shocked_bins():
    """A front 4 d from the piston leaves no shocked bin: NaN, not a guess."""
    centres, prof, piston, front = plateau_profiles({"density": np.ones(3)}, front=6.0)
    mean, err = runmod.shocked_state(centres, prof, piston, front, [0, 1, 2], 5.0, 2.0)
    assert set(mean) == set(runmod.STATE_NAMES)
    assert all(math.isnan(v) for v in (*mean.values(), *err.values()))


def test_shocked_state_margin_without_a_width():
    """A NaN width means a 10 d margin: a ramp of half-width 8 d is still left out."""
    centres = np.arange(0.5, 100.0)
    prof = {n: np.ones((1, 100)) for n in ("count", *PROFILE_FIELDS)}
    prof["density"] = (1.0 + ramp(centres - 60.0, 8.0))[None, :]
    mean, _ = runmod.shocked_state(centres, prof, np.zeros(1), np.full(1, 60.0), [0], 5.0,
                                   math.nan)
    assert mean["rho"] == pytest.approx(2.0, rel=1e-12)


@pytest.mark.xfail(strict=True, reason="the shocked-state errors are std / sqrt(records), "
                   "as if records were independent; on real runs the per-record values have "
                   "lag-1 correlations of 0.6-0.98 and drift, so the errors are too small")
def test_shocked_state_error_is_honest_for_correlated_records():
    """200 records whose plateau density fluctuates as AR(1) (sigma 0.01, lag-1 0.9,
    the range real runs show) about 1: an honest error covers 1 within 2 sigma in
    ~95 % of 40 trials (the bound 80 % is 4 binomial spreads below); the naive error
    is sqrt((1 + r) / (1 - r)) = 4.4x too small and covers ~35 %."""
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(40):
        rho = 1.0 + ar1(200, 0.01, 0.9, rng)
        centres, prof, piston, front = plateau_profiles({"density": rho}, n_bins=70)
        mean, err = runmod.shocked_state(centres, prof, piston, front, list(range(200)), 5.0,
                                         2.0)
        hits += abs(mean["rho"] - 1.0) <= 2 * err["rho"]
    assert hits >= 32


def test_undisturbed_state_leaves_out_the_wall_layers():
    """Sparse layers (0.3) within 5 d of both walls, 0.84 in the bulk."""
    centres = np.arange(0.5, 100.0)
    density0 = np.where((centres < 5) | (centres > 95), 0.3, 0.84)
    ref = runmod.undisturbed_state(centres, density0, 0.0, 100.0, 5.0,
                                   {"pressure": 2e-5, "sigma_xx": 2.1e-5})
    assert ref == {"rho0": pytest.approx(0.84, rel=1e-12), "P0": 2e-5, "sigma_xx0": 2.1e-5}
    only_p = runmod.undisturbed_state(centres, density0, 0.0, 100.0, 5.0, {"pressure": 2e-5})
    assert only_p["sigma_xx0"] == 2e-5  # an isotropic packing: sigma_xx = P
    assert math.isnan(runmod.undisturbed_state(centres, density0, 0.0, 100.0, 5.0, {})["P0"])


def jump_state(rho_factor=1.0, stress_factor=1.0):
    """The synthetic STATE behind the front, optionally off the jump conditions."""
    s = STATE
    return {"u": s["u_p"], "rho": s["rho_s"] * rho_factor,
            "sigma_xx": s["sigma_xx0"] + stress_factor * (s["sigma_xx_s"] - s["sigma_xx0"]
                                                          + s["kinetic_xx"]) - s["kinetic_xx"],
            "kinetic_xx": s["kinetic_xx"]}


def test_jump_residuals_vanish_on_the_jump_conditions():
    jump = runmod.jump_residuals(jump_state(), STATE["v_s"], STATE["rho0"], STATE["sigma_xx0"])
    assert jump["mass_residual"] == pytest.approx(0.0, abs=1e-12)
    assert jump["momentum_residual"] == pytest.approx(0.0, abs=1e-12)
    assert jump["sigma_xx_total_S"] == pytest.approx(STATE["sigma_xx_s"] + STATE["kinetic_xx"])


def test_jump_residuals_measure_the_violation():
    """rho_S 1 % too high: the mass flux behind is 1 % too high; the stress jump 2 %
    too large: the momentum residual is 0.02."""
    off = runmod.jump_residuals(jump_state(1.01, 1.02), STATE["v_s"], STATE["rho0"],
                                STATE["sigma_xx0"])
    assert off["mass_residual"] == pytest.approx(0.01, rel=1e-9)
    assert off["momentum_residual"] == pytest.approx(0.02, rel=1e-9)
    at_rest = dict(jump_state(), u=0.0)
    assert math.isnan(runmod.jump_residuals(at_rest, 0.2, 0.84, 2.5e-5)["momentum_residual"])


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
    out = runmod.analyze(synthetic_run(), 0.25, OPTIONS, c0_source="given", c0_err=0.01)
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


def test_analyze_flags_an_accelerating_front():
    run = synthetic_run(front_of_t=lambda t: 10.0 + 0.1 * t + 2e-4 * t**2)
    out = runmod.analyze(run, 0.25, OPTIONS)
    assert out["steady"] is False and out["v_S"] > 0.1


def test_analyze_without_enough_records():
    """12 records, the front past x = 10 in only 6 of them: no fit, a warning, and the
    numbers that need the fit are absent (None), not made up."""
    out = runmod.analyze(synthetic_run(n_records=12), 0.25, OPTIONS)
    assert out["v_S"] is None and out["steady"] is False and "warning" in out
    assert "u_behind" not in out and "mach" not in out
    assert out["n_records_used"] == 0 and out["window_end_record"] == 12
