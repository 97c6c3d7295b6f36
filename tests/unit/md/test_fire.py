"""FIRE 2.0: reaches its tolerances, reports failure, relaxes the box to a pressure."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.fire import FireParams, minimize
from granshock_cli.md.law_scales import time_unit
from granshock_cli.scenes.packing import contact_pairs, find_rattlers
from tests.conftest import random_system
from tests.naive import forces_energy_virial


def test_fixed_box_reaches_force_tolerance():
    s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
    unit = time_unit(s.law, 1e-2)
    res = minimize(s, FireParams(force_tol=1e-10), unit)
    assert res.converged
    s.compute_forces()
    fmax = np.abs(np.hypot(*s.force.T)).max()
    assert fmax <= 1e-10 * res.mean_contact_force * (1 + 1e-9)
    assert res.force_residual <= 1e-10
    assert np.all(s.vel == 0.0)


def test_not_converged_is_reported():
    s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
    res = minimize(s, FireParams(force_tol=1e-12, max_iter=50), time_unit(s.law, 1e-2))
    assert not res.converged
    assert res.status == "max_iter"
    assert res.iterations == 50


@pytest.mark.parametrize("box_mode", ["independent", "isotropic"])
def test_box_relaxation_hits_pressure(box_mode):
    s = random_system(n=300, seed=4, lx=17.0, ly=14.0, overlap_scale=1.1)
    lx0, ly0 = s.box.x_hi, s.box.ly
    p_target = 2e-4
    res = minimize(s, FireParams(force_tol=1e-9, pressure_tol=1e-5), time_unit(s.law, 5e-3),
                   target_pressure=p_target, box_mode=box_mode)
    assert res.converged
    assert res.pressure == pytest.approx(p_target, rel=1e-5)
    if box_mode == "independent":
        assert res.sigma_xx == pytest.approx(p_target, rel=1e-5)
        assert res.sigma_yy == pytest.approx(p_target, rel=1e-5)
    else:  # one scale factor: the aspect ratio is kept
        assert s.box.x_hi / s.box.ly == pytest.approx(lx0 / ly0, rel=1e-12)
    assert s.box.x_lo == 0.0


def test_reported_stress_is_the_naive_virial():
    """sigma_aa of the result is the contact virial over the area (naive code)."""
    s = random_system(n=200, seed=5, lx=15.0, ly=12.0, overlap_scale=1.1)
    res = minimize(s, FireParams(force_tol=1e-8, pressure_tol=1e-4), time_unit(s.law, 5e-3),
                   target_pressure=3e-4)
    assert res.converged
    _, _, w = forces_energy_virial(s.pos, s.radius, s.box.ly, 0.0, s.box.x_hi, 2.5, "hertz")
    area = s.box.x_hi * s.box.ly
    # the virial sums the same terms in another order: ulps
    assert res.sigma_xx == pytest.approx(w[0, 0] / area, rel=1e-12)
    assert res.sigma_yy == pytest.approx(w[1, 1] / area, rel=1e-12)
    assert res.n_builds == s.nl.n_builds >= 1


def test_progress_is_reported_every_k_iterations():
    s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
    seen = []
    res = minimize(s, FireParams(force_tol=1e-13, max_iter=350), time_unit(s.law, 1e-2),
                   progress=lambda it, r: seen.append((it, r.iterations)), report_every=100)
    assert seen == [(100, 100), (200, 200), (300, 300)]
    assert res.iterations == 350 and res.status == "max_iter"


# ---- the stall detector ----
# A tolerance far below what float64 positions resolve (1e-17 of the mean contact
# force; the floor of this system is ~1e-14) cannot be reached: FIRE must stall.

def _stalling(n_restarts, window=1000, near=1e6):
    s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
    prm = FireParams(force_tol=1e-17, max_iter=500_000, stall_window=window,
                     max_restarts=n_restarts, stall_near=near)
    return s, minimize(s, prm, time_unit(s.law, 1e-2))


def test_a_stall_is_detected_and_restarted_a_bounded_number_of_times():
    s, res = _stalling(2)
    assert not res.converged and res.status == "no_progress"
    assert res.restarts == 2
    # detected long before max_iter: each of the 3 attempts ends after a few windows
    assert res.iterations < 100_000
    # it stalled at the float64 floor, far above the tolerance: that is what the
    # caller judges (the packer's stall_accept_factor)
    assert 1e2 < res.best_excess <= res.excess < 1e5
    assert res.force_residual == pytest.approx(res.excess * 1e-17, rel=1e-12)
    assert np.all(s.vel == 0.0)


def test_a_restart_continues_from_the_stalled_state():
    """Without restarts the run stops at the first stall; with one, it goes on from
    there (more iterations) and ends no farther from the tolerance than that
    first stall's best."""
    _, first = _stalling(0)
    _, again = _stalling(1)
    assert first.restarts == 0 and again.restarts == 1
    assert again.iterations > first.iterations
    assert again.best_excess <= first.best_excess


def test_the_detector_does_not_change_a_run_that_converges():
    """Bit-identical positions, iterations and residual with the detector on (a
    window short enough to be checked hundreds of times) and off."""
    out = []
    for window in (0, 200):
        s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
        res = minimize(s, FireParams(force_tol=1e-10, stall_window=window),
                       time_unit(s.law, 1e-2))
        out.append((s.pos.copy(), res))
    (pos_off, off), (pos_on, on) = out
    assert on.converged and off.converged and on.restarts == 0
    assert on.iterations == off.iterations > 2000
    assert np.array_equal(pos_on, pos_off)
    assert on.force_residual == off.force_residual
    assert on.excess <= 1.0


def test_a_plateau_farther_than_stall_near_is_not_judged():
    """The same stall (at 1e2 to 1e5 x the tolerance) with windows judged only
    within 10 x of it: no restart, FIRE runs to its iteration cap as it always did."""
    s = random_system(n=200, seed=3, lx=15.0, ly=12.0, overlap_scale=1.05)
    prm = FireParams(force_tol=1e-17, max_iter=20_000, stall_window=1000, stall_near=10.0)
    res = minimize(s, prm, time_unit(s.law, 1e-2))
    assert res.status == "max_iter" and res.iterations == 20_000 and res.restarts == 0
    assert res.best_excess > 10.0


def _perturbed(jammed, scale, seed=0):
    """The stored packing with every grain moved by up to ``scale`` x delta0."""
    s = jammed.system()
    rng = np.random.default_rng(seed)
    s.pos[:] += rng.uniform(-1.0, 1.0, s.pos.shape) * scale * jammed.diagnostics["delta0"]
    return s


def test_abc_fire_reaches_the_minimum_plain_fire_reaches(jammed):
    """ABC-FIRE (FireParams.abc) from a disturbed jammed packing, at its pressure
    with the box free, ends where plain FIRE ends: the same box, the same
    contacts and the same positions (up to a y translation, which the period
    leaves free) up to rounding, rattlers aside (they are free to sit anywhere in their cages)."""
    d = jammed.diagnostics
    unit = time_unit(jammed.law, d["delta0"])
    out = {}
    for abc in (False, True):
        s = _perturbed(jammed, 0.3)
        prm = FireParams(force_tol=1e-10, pressure_tol=1e-7, abc=abc)
        res = minimize(s, prm, unit, target_pressure=d["pressure"], box_mode="independent")
        assert res.converged, (abc, res.status)
        s.compute_forces()
        i, j, _, _ = contact_pairs(s)
        table, _ = s.grain_observables()
        rattler = find_rattlers(s.n, i, j, table[:, 5].astype(np.int64))
        keep = ~(rattler[i] | rattler[j])
        out[abc] = (s, set(zip(i[keep].tolist(), j[keep].tolist(), strict=True)), rattler)
    (s0, c0, r0), (s1, c1, r1) = out[False], out[True]
    assert np.array_equal(r0, r1)
    assert c1 == c0
    assert s1.box.x_hi == pytest.approx(s0.box.x_hi, rel=1e-9)
    assert s1.box.ly == pytest.approx(s0.box.ly, rel=1e-9)
    dp = s1.pos - s0.pos
    dp[:, 1] -= s0.box.ly * np.round(dp[:, 1] / s0.box.ly)
    dp[:, 1] -= np.median(dp[~r0, 1])  # a y translation (periodic: free) is the same minimum
    assert np.abs(dp[~r0]).max() <= 1e-6 * d["delta0"]
