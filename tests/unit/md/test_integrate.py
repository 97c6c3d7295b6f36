"""Velocity Verlet: second-order energy error, restarts, moving walls."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.integrate import Diverged, Piston, VelocityVerlet
from tests.naive import forces_energy_virial, pairs_within


def total_energy(s):
    obs, _ = s.grain_observables()
    return obs[:, 0].sum() + 0.5 * np.sum(s.mass[:, None] * s.vel**2)


def nve_drift(packing, dt, t_end, seed=0):
    s = packing.system()
    rng = np.random.default_rng(seed)
    s.vel[:] = rng.normal(scale=2e-4, size=s.vel.shape)
    vv = VelocityVerlet(s, dt)
    vv.prime()
    e0 = total_energy(s)
    errs = []
    steps = round(t_end / dt)
    for _ in range(10):
        vv.run(steps // 10)
        errs.append(abs(total_energy(s) - e0))
    return max(errs) / e0


def test_energy_error_is_second_order(jammed):
    """Max |E - E0| over a run scales as dt^2 (velocity Verlet is 2nd order)."""
    e1 = nve_drift(jammed, 0.04, 40.0)
    e2 = nve_drift(jammed, 0.02, 40.0)
    assert e1 < 1e-3
    ratio = e1 / e2
    # dt^2 predicts 4; allow for the O(dt^4) terms and sampling at 10 times
    assert 3.0 < ratio < 5.0, ratio


def test_split_runs_are_bit_identical(jammed):
    """Running 300 steps at once or as 7 + 93 + 200 gives the same bits."""
    out = []
    for chunks in ([300], [7, 93, 200]):
        s = jammed.system()
        s.vel[:] = np.random.default_rng(1).normal(scale=1e-3, size=s.vel.shape)
        vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 1e-3))
        vv.prime()
        for c in chunks:
            vv.run(c)
        out.append((s.pos.copy(), s.vel.copy(), vv.work, vv.step))
    assert np.array_equal(out[0][0], out[1][0])
    assert np.array_equal(out[0][1], out[1][1])
    assert out[0][2:] == out[1][2:]


def test_overlap_limit_raises(jammed):
    s = jammed.system()
    vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 0.5), delta_limit=0.05)
    vv.prime()
    with pytest.raises(Diverged, match="exceeded its bound, the divergence limit"):
        vv.run(2000)


def test_verlet_is_thread_independent(jammed):
    """The serial build takes each pair once and scatters its reaction, the
    parallel one runs rows and then columns: every value must still come out
    bit for bit the same (it does not if the column pass adds in another
    order, checked)."""
    import numba

    from granshock_cli.md.jit import set_threads

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    out = []
    for threads in (1, 2):
        set_threads(threads)
        s = jammed.system()
        s.vel[:] = np.random.default_rng(5).normal(scale=1e-3, size=s.vel.shape)
        vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 2e-3), eta=0.01)
        vv.prime()
        vv.run(400)
        out.append((s.pos.copy(), s.vel.copy(), s.force.copy(), vv.totals.copy(),
                    s.nl.n_builds))
    set_threads(1)
    for a, b in zip(out[0], out[1], strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("threads", [1, 2])
def test_verlet_forces_of_an_active_prefix_match_naive(jammed, threads):
    """After a run of the prefix [0, k) with the piston pushed in, the kernel's
    forces on the prefix are the naive O(N^2) forces at the final positions
    (pairs with the grains at rest beyond k included, walls at the piston's
    position), and the forces on the grains at rest are untouched, bit for bit:
    the serial pass scatters reactions only into the prefix (drop its guard
    and the last check fails; scatter a pair twice, or miss one, and the first).
    """
    from granshock_cli.md.jit import set_threads

    set_threads(threads)
    s = jammed.system()
    s.vel[:] = np.random.default_rng(3).normal(scale=1e-3, size=s.vel.shape)
    vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 5e-3))
    vv.prime()
    k = 2 * s.n // 3
    rest = s.force[k:].copy()
    vv.n_active = k
    vv.run(120)
    set_threads(1)
    f, _, _ = forces_energy_virial(s.pos, s.radius, s.box.ly, vv.piston_position(), s.box.x_hi,
                                   s.law.alpha, s.law.prefactor)
    scale = np.abs(f[:k]).max()
    np.testing.assert_allclose(s.force[:k], f[:k], rtol=0, atol=1e-13 * scale)
    wall = f[:k][s.pos[:k, 0] - s.radius[:k] < vv.piston_position()]
    assert len(wall) > 0  # the piston touches the prefix: its force is in the check
    assert np.array_equal(s.force[k:], rest)


def test_piston_work_balances_energy_and_dissipation(jammed):
    """W_piston = dE + D: the running totals are the work and the dissipation (a
    swap of the two, or a missing half of the trapezoid, breaks the balance)."""
    s = jammed.system()
    vv = VelocityVerlet(s, 0.02, piston=Piston(0.0, 5e-3), eta=0.05)
    vv.prime()
    e0 = total_energy(s)
    vv.run(1500)
    de = total_energy(s) - e0
    assert vv.dissipated > 0.05 * vv.work > 0.0  # both terms matter
    # velocity Verlet and the trapezoid rule: O(dt^2 omega^2) ~ 1e-4 relative
    assert de + vv.dissipated == pytest.approx(vv.work, rel=2e-3)


def test_max_overlap_is_tracked(jammed):
    s = jammed.system()
    vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 2e-2))
    vv.prime()
    vv.run(300)
    pairs = pairs_within(s.pos, s.radius, s.box.ly, 0.0)
    now = max(s.radius[i] + s.radius[j] - np.hypot(*(s.pos[i] - s.pos[j])) for i, j in pairs
              if abs(s.pos[i, 1] - s.pos[j, 1]) < s.box.ly / 2)
    assert vv.max_overlap >= now > 0.0


@pytest.mark.parametrize("threads", [1, 2])
def test_a_grain_moving_farther_than_the_skin_between_builds_stops_the_run(jammed, threads):
    """A grain given an absurd velocity (5 d per step against a skin of 0.1 d):
    the first drift flags it, in the serial and the parallel kernel alike."""
    from granshock_cli.md.integrate import RanAway
    from granshock_cli.md.jit import set_threads

    set_threads(threads)
    s = jammed.system()
    vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 1e-3))
    vv.prime()
    vv.run(10)
    s.vel[123] = (100.0, 0.0)
    with pytest.raises(RanAway, match=r"grain 123 moved 5(\.\d+)? d since the neighbour list "
                                      r"was built, farther than its bound, the neighbour skin "
                                      r"0\.1 d, at step 10"):
        vv.run(10)


@pytest.mark.parametrize(("step", "stops"), [(0.09, False), (0.11, True)])
def test_the_bound_is_the_skin_itself(jammed, step, stops):
    """A grain moving ``step`` d a step along y (through the periodic box, away
    from everything it touches only briefly): 0.09 d is past skin/2, a rebuild
    every step and no stop; 0.11 d is past the skin at the first drift."""
    from granshock_cli.md.integrate import RanAway

    s = jammed.system()
    vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 1e-3))
    vv.prime()
    s.vel[123] = (0.0, step / 0.05)
    builds = s.nl.n_builds
    if stops:
        with pytest.raises(RanAway, match=r"grain 123 moved 0\.11 d"):
            vv.run(3)
        assert vv.step == 0
    else:
        vv.run(3)
        assert vv.step == 3 and s.nl.n_builds >= builds + 3
