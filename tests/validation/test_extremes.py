"""Stability at the extremes, the whole grid (``make validate``; about 4 minutes on one
core for the 2D points, 3 for the 3D ones): every point of
:func:`tests.validation.extremes.grid` finishes cleanly (no NaN or inf recorded, energy
balance within its preset's tolerance, v_S within its physical bounds) or is refused
with exit 2, no run file and a message naming the limit.

The bounds and tolerances, and why, are in :mod:`tests.validation.extremes`:
:func:`~tests.validation.extremes.energy_tol` (default 1e-4, the issue's target, scaled by
dt_factor^2 for the other presets) and :func:`~tests.validation.extremes.speed_bounds`
(at least u_P, c_L less 3 % and 0.4 x the 1D strong-shock theory, 0.33 x for spheres
against the chain of sphere masses; at most 1.5 x that theory; the last three widened
by three fit errors).
"""

from __future__ import annotations

import pytest

from tests.validation.extremes import damping_dt_points, grid, run_point


@pytest.fixture(scope="module")
def dirs(tmp_path_factory):
    work = tmp_path_factory.mktemp("extremes")
    (work / "runs").mkdir()
    return work / "runs", work / "cache"


def check(row: dict, expect: str, match: tuple[str, ...]) -> None:
    want = "ran" if expect == "run" else "refused"
    assert row["outcome"] == want, (row["exit_code"], row["message"], row.get("crash"))
    if want == "refused":
        assert row["exit_code"] == 2 and not row["written"]
        for text in match:
            assert text in row["message"], (text, row["message"])
        return
    assert row["checks"]["non_finite"] == []
    assert row["energy_balance_error"] <= row["energy_tol"]
    lo, hi = row["v_S_bounds"]
    assert lo <= row["v_S"] <= hi
    assert row["ok"]


@pytest.mark.slow
@pytest.mark.parametrize("point", grid(), ids=lambda p: p.name)
def test_every_point_finishes_cleanly_or_is_refused(point, dirs):
    check(run_point(point, *dirs), point.expect, point.match)


@pytest.mark.slow
def test_the_dashpot_energy_error_is_first_order_in_dt(dirs):
    """At 10 eta_c (disordered, N = 1000) the energy balance error halves with dt
    (measured 1.5e-4 -> 7.4e-5): first order, from the dashpot force's jump at a
    contact's onset, where eta = 0 runs converge as dt^2. So the default step
    exceeds 1e-4 there and the grid, like the README, halves dt_factor. Ratio 2
    within 15 % (a second-order error would give 4)."""
    coarse, fine = (run_point(p, *dirs) for p in damping_dt_points())
    ratio = coarse["energy_balance_error"] / fine["energy_balance_error"]
    assert 1.7 < ratio < 2.3
    assert coarse["energy_balance_error"] > 1e-4 > fine["energy_balance_error"]
    assert abs(coarse["v_S"] / fine["v_S"] - 1.0) < 3.0 * fine["v_S_err"] / fine["v_S"]
