"""Stability at the extremes, fast: a few points of the extremes grid through the
command line (a refusal, the sonic vacuum both ways, near jamming, an extreme
aspect ratio; in 3D a section too thin and the fcc crystal's sonic vacuum), and the
grid's own verdicts shown to say no when they must.
The whole grid is tests/validation/test_extremes.py (``make validate``)."""

from __future__ import annotations

import json
import math
import shutil

import h5py
import numpy as np
import pytest

from granshock_cli import theory
from tests.validation import extremes as ex


@pytest.fixture(scope="module")
def dirs(tmp_path_factory):
    work = tmp_path_factory.mktemp("extremes")
    (work / "runs").mkdir()
    return work / "runs", work / "cache"


SUBSET = {p.name: p for p in ex.grid() if p.name in ex.FAST_SUBSET}


def test_the_subset_is_in_the_grid():
    assert sorted(SUBSET) == sorted(ex.FAST_SUBSET)


@pytest.mark.parametrize("name", ex.FAST_SUBSET)
def test_a_point_finishes_cleanly_or_is_refused(name, dirs):
    """Ran: no NaN recorded, energy within the preset's tolerance (1e-4 for default),
    v_S within its bounds; refused: exit 2, no file, the limit's keys named."""
    point = SUBSET[name]
    row = ex.run_point(point, *dirs)
    assert row["ok"], row
    if point.expect == "refuse":
        assert row["exit_code"] == 2 and not row["written"]
        assert all(text in row["message"] for text in point.match)
    else:
        assert row["exit_code"] == 0 and row["checks"]["non_finite"] == []
        assert row["energy_balance_error"] <= 1e-4
        lo, hi = row["v_S_bounds"]
        assert lo <= row["v_S"] <= hi


def test_the_sonic_vacuum_front_is_the_strong_shock_theory(dirs):
    """delta0 = 0, chain, alpha 2.5, u_P = 0.01: no sound speed to compare with, so
    the 1D theory's strong shock (its own system) is the reference: measured 3.8 %
    above it at N = 100 (the discrete chain's front carries a solitary-wave-like
    leading pulse); within 6 %."""
    row = ex.run_point(SUBSET["vacuum_chain_a2.5"], *dirs)
    assert row["c_longitudinal"] == 0.0
    assert row["v_S"] == pytest.approx(row["v_s_theory"], rel=0.06)


def test_a_near_jamming_weak_front_moves_at_the_packing_sound_speed(dirs):
    """delta0 = 1e-6, u_P = 1e-3 u_P*: the front is a sound wave; measured v_S / c_L =
    0.983 with a fit error of 3 %: within three fit errors and the 3 % systematic."""
    row = ex.run_point(SUBSET["weak_a2.5_d1e-06"], *dirs)
    tol = ex.SOUND_SYST + 3.0 * row["v_S_err"] / row["v_S"]
    assert row["v_S"] / row["c_longitudinal"] == pytest.approx(1.0, abs=tol)


def test_the_energy_tolerance_follows_the_preset_step():
    assert ex.energy_tol("default") == 1e-4
    assert ex.energy_tol("fast") == pytest.approx(1.6e-3)
    assert ex.energy_tol("precise") == pytest.approx(6.25e-6)


def test_the_speed_bounds_refuse_what_no_compressive_shock_can_do():
    """Constructed: a front slower than sound, one slower than the piston (V/V0 < 0),
    one far above the strong-shock theory, a strong shock's front at twice the sound
    speed (far below its theory); each is outside the bounds, a front at the theory
    inside."""
    u_p, d0, c = 1e-3, 1e-5, 0.0434
    theory_v = ex.speed_bounds(u_p, d0, 2.5, 0.0)[1] / ex.SCALE_MAX
    lo, hi = ex.speed_bounds(u_p, d0, 2.5, c)
    assert lo <= theory_v <= hi
    assert not lo <= 0.9 * c  # subsonic by 10 %
    assert ex.speed_bounds(0.5, 0.0, 2.5, 0.0)[0] == 0.5  # the sonic vacuum: at least u_P
    assert not 1.6 * theory_v <= hi
    # a strong piston: sound is no bound there, the 1D strong-shock theory's speed is.
    # The band admits the spread measured on the grid (0.58-1.11 x the theory, see
    # extremes.py) and refuses a front at 0.3 x or at 1.6 x the theory, and one at 2 c
    strong = 0.05
    v_th = float(theory.shock_speed(strong, d0, **ex.chain_params(2.5)))
    lo_s, hi_s = ex.speed_bounds(strong, d0, 2.5, c)
    assert lo_s <= 0.58 * v_th and 1.11 * v_th <= hi_s
    assert not lo_s <= 0.3 * v_th and not 1.6 * v_th <= hi_s
    assert 2.0 * c < lo_s
    lo_err, hi_err = ex.speed_bounds(u_p, d0, 2.5, c, v_s_err=0.002)
    assert lo_err == pytest.approx(lo - 0.006) and hi_err == pytest.approx(hi + 0.006)


def test_the_verdicts_say_no(dirs, tmp_path):
    """A refused point that was to run, a point that runs but was to be refused, a
    refusal whose message lacks the key, and a NaN in a run file: each is not ok."""
    n2 = SUBSET["chain_N2"]
    assert not ex.run_point(ex.Point("n2_run", n2.config), *dirs)["ok"]
    assert not ex.run_point(ex.Point("n2_key", n2.config, "refuse", ("no.such_key",)),
                            *dirs)["ok"]
    vacuum = SUBSET["vacuum_chain_a2.5"]
    row = ex.run_point(ex.Point("vacuum_refuse", vacuum.config, "refuse"), *dirs)
    assert row["outcome"] == "ran" and not row["ok"]
    run = dirs[0] / "vacuum_refuse.h5"
    broken = tmp_path / "broken.h5"
    shutil.copy(run, broken)
    with h5py.File(broken, "a") as f:
        name = next(k for k in ("observables/kinetic_energy/value",
                                "observables/kinetic_energy") if k in f)
        data = f[name]
        values = np.array(data[()])
        values[len(values) // 2] = np.nan
        data[...] = values
    assert ex.non_finite_series(run) == []
    assert "kinetic_energy" in ex.non_finite_series(broken)


def test_a_sphere_point_is_judged_with_sphere_masses_and_says_no(dirs, tmp_path):
    """The fcc crystal's sonic vacuum (500 spheres, 62 (100) layers, alpha 2.5, u_P =
    0.01) finishes cleanly, and its verdict fails a NaN in its file, a v_S just outside
    either bound and an energy error above the tolerance.

    Reference: the [100] layers are a 1D chain of spacing r / sqrt 2 whose per-sphere
    force is 4 cos^alpha(45 deg) eps Delta^(alpha - 1) (four contacts at 45 degrees),
    and a sonic-vacuum chain's v_S scales as spacing x (eps / m)^(1/alpha), so the
    front runs at 2^(2/alpha - 1) = 0.8706 x the chain of sphere masses'. Measured
    +2.0 % above that (the 2D chain's discrete front: +3.8 %); within 4 %. The chain's
    own speed is 13 % off and the disks' chain 21 % off: both fail."""
    point = next(p for p in ex.grid() if p.name == "fcc_vacuum_a2.5")
    out = dirs[0] / "fcc_vacuum_judged.h5"
    code, stdout, stderr, crash = ex.invoke(point.config, out, dirs[1])
    assert code == 0 and crash is None, stderr
    summary = json.loads(stdout)
    row = ex.judge_run(point, summary, out)
    assert row["ok"] and row["c_longitudinal"] == 0.0, row
    lattice = 2.0 ** (2.0 / 2.5 - 1.0) * row["v_s_theory"]
    assert row["v_S"] == pytest.approx(lattice, rel=0.04)
    assert row["v_S"] != pytest.approx(row["v_s_theory"], rel=0.04)
    disks = float(theory.shock_speed(0.01, 0.0, **ex.chain_params(2.5))) * 2.0 ** -0.2
    assert row["v_S"] != pytest.approx(disks, rel=0.04)
    lo, hi = row["v_S_bounds"]
    for v_s in (math.nan, 0.999 * lo, 1.001 * hi):
        assert not ex.judge_run(point, {**summary, "v_S": v_s}, out)["ok"]
    assert not ex.judge_run(point, {**summary, "energy_balance_error": 1.01e-4}, out)["ok"]
    broken = tmp_path / "broken3d.h5"
    shutil.copy(out, broken)
    with h5py.File(broken, "a") as f:
        data = f["observables/kinetic_energy/value"]
        values = np.array(data[()])
        values[len(values) // 2] = np.inf
        data[...] = values
    judged = ex.judge_run(point, summary, broken)
    assert not judged["ok"] and "kinetic_energy" in judged["checks"]["non_finite"]


def test_the_sphere_bounds_scale_with_the_sphere_chain():
    """Dimensional analysis: the chain's v_S(u_P) is c(m) f(u_P / c(m)) with c ~ m^(-1/2),
    so the sphere chain's upper bound at u_P is the disk chain's at u_P / s, times s,
    with s = sqrt(m_disk / m_sphere) = sqrt(3/2) (disk bounds on a sphere front would be
    s x too low); the lower edge is SCALE_MIN_3D's, not 2D's."""
    s = math.sqrt(1.5)
    for u_p in (1e-4, 1e-2):
        disk = ex.speed_bounds(u_p / s, 1e-5, 2.5, 0.0)
        sphere = ex.speed_bounds(u_p, 1e-5, 2.5, 0.0, dim=3)
        assert sphere[1] == pytest.approx(s * disk[1], rel=1e-12)
        assert sphere[0] == pytest.approx(s * disk[0] * ex.SCALE_MIN_3D / ex.SCALE_MIN,
                                          rel=1e-12)
    assert ex.u_star(1e-5, 2.5, "sphere") == pytest.approx(s * ex.u_star(1e-5, 2.5), rel=1e-12)
    assert ex.mass_of(SUBSET["sphere_aspect50_N500"].config) == "sphere"
    assert ex.dimension_of({"scene": {"kind": "fcc"}}) == 3
    assert ex.mass_of(SUBSET["aspect50_N300"].config) == "disk"
