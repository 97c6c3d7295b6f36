"""The bare loop of the MD benchmark computes granshock's physics: otherwise
granshock / bare would compare two different calculations."""

from __future__ import annotations

import numpy as np

from benchmarks import bare
from tests.conftest import random_system
from tests.naive import forces_energy_virial, pairs_within

FAR = 1e9  # the bare loop has no walls


def renumbered(seed):
    s = random_system(n=150, seed=seed)
    order = bare.cell_order(s.pos, s.radius, 0.1, s.box.ly)
    pos = np.ascontiguousarray(s.pos[order])
    radius = np.ascontiguousarray(s.radius[order])
    return s, order, pos, radius


def cells_in_order(pos, radius, ly, skin=0.1):
    """Whether the grains come column by column of cells (2 R_max + skin wide in
    x, the last column taking the remainder), row by row within a column."""
    rc = 2.0 * radius.max() + skin
    ncy = int(ly / rc)
    ncx = int((pos[:, 0].max() - pos[:, 0].min()) / rc)
    cx = np.minimum(np.floor((pos[:, 0] - pos[:, 0].min()) / rc), ncx - 1)
    cy = np.minimum(np.floor(np.mod(pos[:, 1], ly) / (ly / ncy)), ncy - 1)
    key = cx * ncy + cy
    return bool(np.all(np.diff(key) >= 0))


def test_cell_order_is_a_permutation_in_cell_order():
    s, order, pos, radius = renumbered(0)
    assert np.array_equal(np.sort(order), np.arange(s.n))
    assert cells_in_order(pos, radius, s.box.ly)
    assert not cells_in_order(s.pos, s.radius, s.box.ly)  # the random order is not


def test_half_list_holds_the_pairs_within_the_cutoff():
    s, _, pos, radius = renumbered(1)
    start, index, _ = bare.half_list(pos, radius, 0.1, s.box.ly, s.law.pair_eps)
    got = {(i, int(j)) for i in range(len(radius)) for j in index[start[i]:start[i + 1]]}
    assert got == pairs_within(pos, radius, s.box.ly, 0.1)
    assert len(got) > 100


def test_forces_match_naive_and_a_step_keeps_momentum():
    """The bare loop's forces are the naive O(N^2) ones without walls (a
    missed reaction or a pair counted twice misses by a whole contact force),
    and velocity Verlet without walls conserves momentum to round-off."""
    s, order, pos, radius = renumbered(2)
    pos[:, 1] = np.mod(pos[:, 1], s.box.ly)
    start, index, eps = bare.half_list(pos, radius, 0.1, s.box.ly, s.law.pair_eps)
    force = np.zeros_like(pos)
    bare.prime(pos, radius, force, start, index, eps, s.box.ly)
    f, _, _ = forces_energy_virial(pos, radius, s.box.ly, -FAR, FAR, s.law.alpha,
                                   s.law.prefactor)
    scale = np.abs(f).max()
    assert scale > 0
    np.testing.assert_allclose(force, f, rtol=0, atol=1e-13 * scale)
    mass = s.mass[order]
    vel = np.zeros_like(pos)
    bare.run_steps(pos, vel, force, radius, 1.0 / mass, start, index, eps, s.box.ly, 0.01, 50)
    p = (mass[:, None] * vel).sum(axis=0)
    assert np.abs(vel).max() > 0
    assert np.abs(p).max() < 1e-12 * np.abs(mass[:, None] * vel).sum()
