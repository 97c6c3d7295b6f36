"""The shocked state: bins behind the front, paired with the same bins at record 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis import state as st
from granshock_cli.analysis.profiles import profiles as binned_profiles
from granshock_cli.scenes import build
from tests.conftest import pack_config

from .synthetic import STATE, ar1, ramp

# --- shocked state ---------------------------------------------------------------------


def test_behind_front_spans_piston_margin_to_the_front_margin():
    centres = np.arange(0.5, 60.0)
    sel = st.behind_front(centres, 10.0, 50.0, 5.0, 20.0)
    np.testing.assert_array_equal(centres[sel], np.arange(15.5, 30.0))
    # piston at 10, front at 30: 15 to 10 is empty, so the margin halves: 15 to 20
    sel = st.behind_front(centres, 10.0, 30.0, 5.0, 20.0)
    np.testing.assert_array_equal(centres[sel], [15.5, 16.5, 17.5, 18.5, 19.5])


def test_bins_state_weights():
    """Two bins: densities 1 and 3 at u 1 and 2 give u = (1 + 6) / 4 = 1.75; counts 1 and
    3 weight the per-grain overlaps 0.01 and 0.02 to (0.01 + 0.06) / 4 = 0.0175."""
    pr = {"density": np.array([1.0, 3.0]), "u_x": np.array([1.0, 2.0]),
          "count": np.array([1.0, 3.0]), "packing_fraction": np.array([0.8, 0.9]),
          "sigma_xx": np.array([1.0, 2.0]), "sigma_yy": np.array([3.0, 5.0]),
          "pressure": np.array([2.0, 3.5]), "kinetic_xx": np.array([0.0, 1.0]),
          "overlap": np.array([0.01, 0.02]), "temperature": np.array([4.0, 0.0])}
    state = st.bins_state(pr)
    assert tuple(state) == st.STATE_NAMES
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
    rho = 1, 2, 3, 4: mean 2.5; a steady rise is as correlated as four records can
    show, so the correlation time takes its cap n / 2 = 2 and the error is
    sqrt(s^2 tau / (n - tau)) = sqrt(1.25), twice the naive sqrt(1.25) / sqrt(4)."""
    rho = np.array([1.0, 2.0, 3.0, 4.0])
    centres, prof, piston, front = plateau_profiles({"density": rho, "u_x": np.full(4, 2e-3)})
    mean, err = st.shocked_state(centres, prof, piston, front, [0, 1, 2, 3], 5.0, 2.0)
    assert mean["rho"] == pytest.approx(2.5, rel=1e-12)
    assert err["rho"] == pytest.approx(math.sqrt(1.25), rel=1e-12)
    assert mean["u"] == pytest.approx(2e-3, rel=1e-12) and err["u"] == pytest.approx(0, abs=1e-18)
    assert mean["overlap"] == pytest.approx(0.5, rel=1e-12)  # the plateau default
    # only the records in the window count
    mean, _ = st.shocked_state(centres, prof, piston, front, [3], 5.0, 2.0)
    assert mean["rho"] == pytest.approx(4.0, rel=1e-12)


def test_records_count_by_the_size_of_their_shocked_region():
    """Record 1 has 4 shocked bins (front at 18: centres 5.5 .. 8.5, below 18 - 2 x 4.5)
    at density 2, record 2 has 38 (front at 52) at density 1: the state is the
    bin-weighted mean (4 x 2 + 38 x 1) / 42, not the records' 1.5."""
    centres = np.arange(0.5, 100.0)
    prof = {name: np.ones((3, 100)) for name in PROFILE_FIELDS}
    prof["count"] = np.full((3, 100), 10.0)
    prof["density"][1] = 2.0
    mean, _ = st.shocked_state(centres, prof, np.zeros(3), np.array([0.0, 18.0, 52.0]),
                               [1, 2], 5.0, 4.5)
    assert mean["rho"] == pytest.approx(46.0 / 42.0, rel=1e-12)


def test_shocked_state_without_shocked_bins():
    """A front 4 d from the piston leaves no shocked bin: NaN, not a guess."""
    centres, prof, piston, front = plateau_profiles({"density": np.ones(3)}, front=6.0)
    mean, err = st.shocked_state(centres, prof, piston, front, [0, 1, 2], 5.0, 2.0)
    assert set(mean) == {*st.STATE_NAMES, *st.PAIRED_NAMES, "n_state_records",
                         "tau_volume_ratio", "density_binning", "grain_resolution"}
    assert mean["n_state_records"] == 0 and mean["density_binning"] == ""
    assert all(math.isnan(v) for k, v in (*mean.items(), *err.items())
               if k not in ("n_state_records", "density_binning"))


def test_shocked_state_margin_without_a_width():
    """A NaN width means a 10 d margin: a ramp of half-width 8 d is still left out."""
    centres = np.arange(0.5, 100.0)
    prof = {n: np.ones((1, 100)) for n in ("count", *PROFILE_FIELDS)}
    prof["density"] = (1.0 + ramp(centres - 60.0, 8.0))[None, :]
    mean, _ = st.shocked_state(centres, prof, np.zeros(1), np.full(1, 60.0), [0], 5.0,
                                   math.nan)
    assert mean["rho"] == pytest.approx(2.0, rel=1e-12)


def test_shocked_state_error_is_honest_for_correlated_records():
    """200 records whose plateau density fluctuates as AR(1) (sigma 0.01, lag-1 0.9,
    the range real runs show) about 1: an honest error covers 1 within 2 sigma in
    ~95 % of 40 trials (the bound 80 % is 4 binomial spreads below); the naive error
    is sqrt((1 + r) / (1 - r)) = 4.4x too small and covers ~35 %. The correlated error
    (analysis.stats) covers 93 % on such series in 2000 trials (test_stats.py)."""
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(40):
        rho = 1.0 + ar1(200, 0.01, 0.9, rng)
        centres, prof, piston, front = plateau_profiles({"density": rho}, n_bins=70)
        mean, err = st.shocked_state(centres, prof, piston, front, list(range(200)), 5.0,
                                         2.0)
        hits += abs(mean["rho"] - 1.0) <= 2 * err["rho"]
    assert hits >= 32


def test_undisturbed_state_leaves_out_the_wall_layers():
    """Sparse layers (0.3) within 5 d of both walls, 0.84 in the bulk."""
    centres = np.arange(0.5, 100.0)
    density0 = np.where((centres < 5) | (centres > 95), 0.3, 0.84)
    ref = st.undisturbed_state(centres, density0, 0.0, 100.0, 5.0,
                                   {"pressure": 2e-5, "sigma_xx": 2.1e-5})
    assert ref == {"rho0": pytest.approx(0.84, rel=1e-12), "P0": 2e-5, "sigma_xx0": 2.1e-5}
    only_p = st.undisturbed_state(centres, density0, 0.0, 100.0, 5.0, {"pressure": 2e-5})
    assert only_p["sigma_xx0"] == 2e-5  # an isotropic packing: sigma_xx = P
    assert math.isnan(st.undisturbed_state(centres, density0, 0.0, 100.0, 5.0, {})["P0"])




# --- pairing with record 0 -------------------------------------------------------------


def test_pairing_cancels_the_structure_of_the_packing():
    """Record 0: bin densities scattered by 1 % about 0.84 with a gradient of 0.1 %
    across the box (the structure). Record 1: every bin exactly 1 / 0.997 denser than
    itself at record 0 (a uniform 0.3 % compression). The paired V/V0 is 0.997 to
    rounding whatever the structure; the ratio against the bulk mean of record 0 is
    off by the gradient: the shocked bins (x = 5.5 .. 69.5) are 2.5e-4 below it."""
    rng = np.random.default_rng(4)
    n_bins = 100
    centres = np.arange(0.5, n_bins)
    rho0 = 0.84 * (1.0 + 0.01 * rng.normal(size=n_bins) + 1e-3 * (centres - 50.0) / 50.0)
    prof = {name: np.ones((2, n_bins)) for name in PROFILE_FIELDS}
    prof["count"] = np.full((2, n_bins), 10.0)
    prof["density"] = np.stack([rho0, rho0 / 0.997])
    prof["sigma_xx"] = np.stack([np.full(n_bins, 2e-5), np.full(n_bins, 3e-5)])
    prof["kinetic_xx"] = np.stack([np.zeros(n_bins), np.full(n_bins, 1e-7)])
    prof["pressure"] = np.stack([np.full(n_bins, 2e-5), np.full(n_bins, 2.5e-5)])
    sel = st.behind_front(centres, 0.0, 80.0, 5.0, 10.0)
    paired = st.paired_state(prof, 1, sel)
    assert paired["volume_ratio"] == pytest.approx(0.997, rel=1e-14)
    assert paired["rho_ref"] == pytest.approx(rho0[sel].mean(), rel=1e-14)
    assert paired["sigma_jump"] == pytest.approx(1e-5 + 1e-7, rel=1e-12)
    assert paired["pressure_jump"] == pytest.approx(5e-6, rel=1e-12)
    bulk = rho0.mean() / paired["rho"]
    assert abs(bulk - 0.997) > 1e-4  # what the pairing removes


def crystal_records(ratio, front, bin_width):
    """A hexagonal crystal (scenes.build, 2000 grains, 4 rows, columns 0.865 d apart
    at delta0 = 1e-3)
    and the same crystal with the grains behind ``front`` compressed affinely by
    ``ratio`` towards it, as a piston at (1 - ratio) front leaves them: x -> x_p +
    ratio x. Returns the bin edges, the two records' profiles and the crystal."""
    packing = build(pack_config(scene__kind="hexagonal", scene__n_particles=2000,
                                scene__aspect_ratio=100.0, scene__polydispersity=0.0,
                                target__delta0=1e-3))
    pos0 = packing.pos.copy()
    x_p = (1.0 - ratio) * front
    pos1 = pos0.copy()
    behind = pos0[:, 0] < front
    pos1[behind, 0] = x_p + ratio * pos0[behind, 0]
    edges = np.arange(0.0, packing.box.x_hi, bin_width)
    n = len(pos0)
    recs = [binned_profiles(p, np.zeros((n, 2)), packing.radius, packing.mass,
                            np.zeros((n, 7)), edges, packing.box.ly) for p in (pos0, pos1)]
    prof = {k: np.stack([r[k] for r in recs]) for k in recs[0]}
    return edges, prof, packing, x_p


@pytest.mark.parametrize(("m", "n"), [(9, 10), (399, 400)])
def test_density_measurement_on_a_compressed_crystal(m, n):
    """V/V0 = ratio = m / n exactly (the closed form of an affine compression) for the
    strong (0.9) and a weak (0.9975, the compression of a shock at 0.3 u_P*) case.

    The area density of the crystal is periodic in x with the column spacing c, so
    its integral over any window of a whole number of periods is exact whatever the
    window's phase. Bins of ratio x c / 2 make a region of 2 n bins span m periods of
    the crystal at record 0 and n periods of the compressed one at record 1; the
    region is set by the exclusion and the width margin. A tolerance of 1e-12 is
    rounding (800 bins of 1e-16 error each)."""
    ratio = m / n
    front = 420.0
    col = (1.0 - 1e-3) * math.sqrt(3.0) / 2.0  # column spacing at delta0 = 1e-3
    edges, prof, packing, x_p = crystal_records(ratio, front, 0.5 * ratio * col)
    assert np.diff(np.unique(packing.pos[:, 0])) == pytest.approx(col, rel=1e-12)
    centres = 0.5 * (edges[1:] + edges[:-1])
    j = int(np.searchsorted(edges, x_p + 3.0))  # the region starts at edge j
    lo, hi = edges[j], edges[j + 2 * n]
    assert hi < front - 2.0  # inside the compressed zone, its grains whole
    mean, _ = st.shocked_state(centres, prof, np.array([0.0, x_p]), np.array([0.0, front]),
                                 [1], lo - x_p, 0.5 * (front - hi))
    assert mean["n_state_records"] == 1
    assert mean["volume_ratio"] == pytest.approx(ratio, rel=1e-12)
    assert mean["rho"] == pytest.approx(mean["rho_ref"] / ratio, rel=1e-12)
    # the density itself: a column of unit-density disks of radius 1/2 per period c
    rows = packing.n // len(np.unique(np.round(packing.pos[:, 0], 9)))
    assert mean["rho_ref"] == pytest.approx(rows * math.pi / 4 / (col * packing.box.ly),
                                            rel=1e-12)


def test_centre_binned_density_is_recognised_and_its_rounding_counted():
    """Grains binned by centre: a bin's mass changes only when a centre crosses an edge.
    Two records of the same region: 10 grains of mass 1 per 1 d x 10 d bin at record
    0 and 1; at record 2 one grain has left the last shocked bin. Most bins did not
    change, so the binning is centre and V/V0's error holds sqrt(1/6) / N, N the
    region's grains at record 0; with the area split (every bin changes a little)
    there is no such term."""
    n_bins = 100
    centres = np.arange(0.5, n_bins)
    prof = {name: np.ones((3, n_bins)) for name in PROFILE_FIELDS}
    prof["count"] = np.full((3, n_bins), 10.0)
    prof["density"] = np.full((3, n_bins), 1.0)
    prof["density"][2, 50] = 0.9
    piston, front = np.zeros(3), np.full(3, 70.0)
    mean, err = st.shocked_state(centres, prof, piston, front, [1, 2], 5.0, 5.0)
    n_grains = 10.0 * 55  # bins centred 5.5 .. 59.5
    assert mean["density_binning"] == "centre"
    assert mean["grain_resolution"] == pytest.approx(math.sqrt(1 / 6) / n_grains, rel=1e-12)
    assert err["volume_ratio"] >= mean["grain_resolution"]
    rng = np.random.default_rng(1)
    prof["density"] = 1.0 + 1e-4 * rng.normal(size=(3, n_bins))  # every bin moves
    mean, err = st.shocked_state(centres, prof, piston, front, [1, 2], 5.0, 5.0)
    assert mean["density_binning"] == "area" and mean["grain_resolution"] == 0.0


def test_grains_crossing_together_round_in_bigger_steps():
    """A crystal's column (here 4 grains) crosses an edge at once: the bin counts change
    by 4, so the rounding is 4 times a single grain's."""
    n_bins = 100
    centres = np.arange(0.5, n_bins)
    prof = {name: np.ones((3, n_bins)) for name in PROFILE_FIELDS}
    prof["count"] = np.full((3, n_bins), 10.0)
    prof["density"] = np.full((3, n_bins), 1.0)
    prof["density"][2, 50], prof["count"][2, 50] = 0.6, 6.0
    prof["density"][2, 51], prof["count"][2, 51] = 1.4, 14.0
    mean, _ = st.shocked_state(centres, prof, np.zeros(3), np.full(3, 70.0), [1, 2], 5.0, 5.0)
    assert mean["grain_resolution"] == pytest.approx(4 * math.sqrt(1 / 6) / 550, rel=1e-12)


# --- the Hugoniot point ------------------------------------------------------------------


def jump_means(vr_factor=1.0, stress_factor=1.0):
    """Paired means of the synthetic STATE, optionally off the jump conditions."""
    s = STATE
    jump = s["rho0"] * s["v_s"] * s["u_p"]
    mean = {"u": s["u_p"], "rho_ref": s["rho0"], "volume_ratio": vr_factor * s["rho0"] / s["rho_s"],
            "sigma_jump": stress_factor * jump, "pressure_jump": 0.5 * jump,
            "n_state_records": 10, "tau_volume_ratio": 1.0, "density_binning": "area",
            "grain_resolution": 0.0}
    err = {"u": 1e-6, "volume_ratio": 1e-5, "sigma_jump": 0.01 * jump, "pressure_jump": 0.0}
    return mean, err


def test_hugoniot_point_on_the_jump_conditions():
    s = STATE
    mean, err = jump_means()
    h = st.hugoniot_point(mean, err, s["u_p"], s["v_s"], 1e-3)
    assert h["V_over_V0"] == pytest.approx(1 - s["u_p"] / s["v_s"], rel=1e-12)
    assert h["V_over_V0_jump"] == pytest.approx(1 - s["u_p"] / s["v_s"], rel=1e-12)
    assert h["V_over_V0_jump_err"] == pytest.approx(s["u_p"] * 1e-3 / s["v_s"] ** 2, rel=1e-12)
    assert h["sigma_jump_rh"] == pytest.approx(s["rho0"] * s["u_p"] * s["v_s"], rel=1e-12)
    assert h["sigma_jump_rh_err"] == pytest.approx(h["sigma_jump_rh"] * 1e-3 / 0.2, rel=1e-12)
    assert h["mass_residual"] == pytest.approx(0.0, abs=1e-12)
    assert h["momentum_residual"] == pytest.approx(0.0, abs=1e-12)
    # momentum: relative errors 1 % (stress), 0.1 % (u), 0.5 % (v_S) in quadrature
    assert h["momentum_residual_err"] == pytest.approx(math.sqrt(1e-4 + 1e-6 + 2.5e-5),
                                                       rel=1e-9)


def test_hugoniot_point_measures_the_violation():
    """V/V0 0.1 % too small (rho_S 0.1 % too high): the mass flux behind is 0.1 % too
    high; the stress jump 2 % too large: the momentum residual is 0.02."""
    mean, err = jump_means(1 / 1.001, 1.02)
    h = st.hugoniot_point(mean, err, STATE["u_p"], STATE["v_s"], 1e-3)
    assert h["mass_residual"] == pytest.approx(0.001, rel=1e-9)
    assert h["momentum_residual"] == pytest.approx(0.02, rel=1e-9)
    at_rest = dict(mean, u=0.0)
    assert math.isnan(st.hugoniot_point(at_rest, err, 1e-3, 0.2, 1e-3)["momentum_residual"])
    no_speed = st.hugoniot_point(mean, err, 1e-3, 0.0, 1e-3)
    assert math.isnan(no_speed["V_over_V0_jump"]) and math.isnan(no_speed["mass_residual"])


def test_shocked_summary_takes_the_reference_from_the_same_bins():
    """rho0, P0 and sigma_xx0 are the paired reference; the whole packing's values are
    beside them, and stand in when no record has shocked bins."""
    centres, prof, piston, front = plateau_profiles({"density": np.full(3, 0.9)})
    prof["density"][0] = 0.8  # the undisturbed record
    prof["pressure"][0] = 0.3
    mean, err = st.shocked_state(centres, prof, piston, front, [1, 2], 5.0, 2.0)
    bulk = {"rho0": 0.7, "P0": 0.2, "sigma_xx0": 0.25}
    out = st.shocked_summary(mean, err, bulk, 1e-3, 0.2, 1e-3)
    assert out["rho0"] == pytest.approx(0.8) and out["P0"] == pytest.approx(0.3)
    assert out["V_over_V0"] == pytest.approx(0.8 / 0.9, rel=1e-12)
    assert out["rho0_bulk"] == 0.7 and out["P0_packing"] == 0.2
    assert out["sigma_xx0_packing"] == 0.25
    empty = st.shocked_state(centres, prof, piston, np.full(3, 6.0), [1, 2], 5.0, 2.0)
    out = st.shocked_summary(*empty, bulk, 1e-3, 0.2, 1e-3)
    assert out["rho0"] == 0.7 and math.isnan(out["V_over_V0"])
