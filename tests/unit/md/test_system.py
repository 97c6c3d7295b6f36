"""System: input checks, the kernel bundles, partial evaluations and observables."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md import neighbors
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.contact_table import contact_table
from granshock_cli.md.system import Box, System
from tests.conftest import random_system
from tests.naive import forces_energy_virial, pairs_within


def test_shapes_are_checked():
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        System(np.zeros((3, 3)), np.zeros((3, 2)), np.ones(3), np.ones(3), Box(0, 5, 5),
               ContactLaw())


def test_bundles_are_views_of_the_system():
    """The kernels must write into the system's own arrays, not copies."""
    s = random_system(n=20)
    g = s.grains()
    for name in ("pos", "vel", "force", "radius", "inv_mass", "wall_eps"):
        assert getattr(g, name) is getattr(s, name)
    s.rebuild()
    pl = s.pair_list()
    assert pl.index is s.nl.index and pl.pair_force is s.pair_force
    w = s.walls(0.25)
    assert (w.x_lo, w.x_hi, w.u_lo, w.ly) == (0.0, s.box.x_hi, 0.25, s.box.ly)


def test_wall_prefactor_per_grain():
    s = random_system(n=30, law=ContactLaw(2.5, "paper"))
    np.testing.assert_allclose(s.wall_eps, 4.0 / 3.0 * s.radius, rtol=1e-15)


def test_wrap_brings_y_into_the_period():
    s = random_system(n=50)
    s.pos[:10, 1] += 3.5 * s.box.ly
    s.pos[10:20, 1] -= 2.2 * s.box.ly
    s.wrap()
    assert np.all((s.pos[:, 1] >= 0.0) & (s.pos[:, 1] < s.box.ly))


def test_summary_counts_against_naive():
    s = random_system(n=150, seed=11)
    summ = s.compute_forces()
    _, _, w = forces_energy_virial(s.pos, s.radius, s.box.ly, 0.0, s.box.x_hi, 2.5, "hertz")
    obs, totals = s.grain_observables()
    n_pairs = len(pairs_within(s.pos, s.radius, s.box.ly, 0.0))
    x, r = s.pos[:, 0], s.radius
    n_wall = int(np.sum(x - r < 0.0) + np.sum(x + r > s.box.x_hi))
    assert summ.n_contacts == n_pairs + n_wall
    assert totals[2] == n_pairs
    assert obs[:, 4].sum() == 2 * n_pairs and obs[:, 5].sum() == n_wall
    assert n_pairs > 50 and n_wall > 0
    # wall forces: the naive wall terms of the grains touching each wall
    near = s.pos[:, 0] < 0.5 * s.box.x_hi
    assert summ.wall_lo == pytest.approx(totals[0], rel=1e-13)
    assert summ.wall_hi == pytest.approx(totals[1], rel=1e-13)
    fw = np.array([forces_energy_virial(s.pos[[i]], s.radius[[i]], s.box.ly, 0.0, s.box.x_hi,
                                        2.5, "hertz")[0][0, 0] for i in range(s.n)])
    assert summ.wall_lo == pytest.approx(fw[near].sum(), rel=1e-13)
    assert summ.wall_hi == pytest.approx(fw[~near].sum(), rel=1e-13)
    assert summ.virial_xx == pytest.approx(w[0, 0], rel=1e-13)


def test_partial_evaluation_equals_the_full_one_on_its_grains():
    """compute_forces(n_active=k) gives the first k grains the forces of a full
    evaluation, to the bit (same terms, same order), and leaves the rest alone."""
    s = random_system(n=300, seed=12)
    order = np.argsort(s.pos[:, 0])
    s.pos[:] = s.pos[order]
    full = s.copy()
    full.compute_forces()
    k = 130
    s.force[:] = 7.0
    s.compute_forces(n_active=k)
    assert np.array_equal(s.force[:k], full.force[:k])
    assert np.all(s.force[k:] == 7.0)


def test_observables_from_a_partial_list_and_a_static_one():
    """A shock run with the activation front keeps a list of the first rows only;
    its records take the rows beyond from a list of the starting configuration,
    whose grains have not moved. Sorted by x, grains 0..k-1 are displaced; the
    table must equal the one from a full list (sums in another order: ulps)."""
    s = random_system(n=300, seed=3, skin=0.2)
    order = np.argsort(s.pos[:, 0])
    s.pos[:] = s.pos[order]
    s.rebuild()
    static = s.nl
    s.nl = neighbors.empty_list(s.n, s.skin)
    k = 120
    rng = np.random.default_rng(4)
    # beyond skin/2: the static list is wrong for these rows, so it must not be used
    s.pos[:k] += rng.uniform(-0.3, 0.3, (k, 2))
    s.wrap()
    s.rebuild(k + 20)
    assert s.nl.n_rows == k + 20
    got, got_tot = s.grain_observables(static)
    assert s.nl.n_rows == k + 20  # no full rebuild behind the caller's back
    full = random_system(n=300, seed=3, skin=0.2)
    full.pos[:] = s.pos
    want, want_tot = full.grain_observables()
    scale = np.abs(want).max(axis=0)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * scale.max())
    np.testing.assert_allclose(got_tot, want_tot, rtol=1e-13)
    assert got[:, 4].sum() > 0.5 * s.n  # the system has contacts to compare
    # the frozen copy (what a run keeps) holds its pairs only, no prefactors (the
    # records derive them from the radii), and gives the same bits
    ice = neighbors.frozen(static)
    assert len(ice.index) == static.n_pairs < len(static.index) and ice.eps.size == 0
    assert ice.ref_pos.size == 0 and ice.tr_slot.size == 0
    assert all(np.array_equal(a, b) for a, b in zip(s.grain_observables(ice),
                                                    s.grain_observables(static), strict=True))
    assert np.array_equal(contact_table(s, ice), contact_table(s, static))
    # the comparison sees a tail whose prefactors are 1 ulp off
    off = neighbors.frozen(static)
    off.eps = np.nextafter(static.eps[: static.n_pairs], np.inf)
    assert not np.array_equal(s.grain_observables(off)[0], got)
    assert not np.array_equal(contact_table(s, off), contact_table(s, static))


def test_a_frozen_list_derives_the_prefactors_of_the_systems_law():
    """The derived eps_ij follow the law's rule: under 'paper' (4/3 R_ij, not 4/3
    sqrt(R_ij)) the frozen tail gives the paper law's table, not Hertz's."""
    tables = {}
    for rule in ("hertz", "paper"):
        s = random_system(n=300, seed=3, skin=0.2, law=ContactLaw(2.5, rule))
        s.rebuild()
        want = s.grain_observables()[0]
        static = s.nl
        s.nl = neighbors.empty_list(s.n, s.skin)
        s.rebuild(100)
        tables[rule] = s.grain_observables(neighbors.frozen(static))[0]
        assert np.array_equal(tables[rule], want) and want[:, 4].sum() > 0.5 * s.n
    assert not np.allclose(tables["hertz"], tables["paper"], rtol=0.05, atol=0)


def test_rebuild_from_reference_reproduces_the_list():
    s = random_system(n=200, seed=13)
    s.rebuild(150)
    before = (s.nl.start.copy(), s.nl.index[: s.nl.n_pairs].copy(), s.nl.eps[: s.nl.n_pairs].copy())
    s.pos += np.random.default_rng(0).uniform(-0.04, 0.04, s.pos.shape)
    drifted = s.copy()
    drifted.rebuild(150)
    assert not np.array_equal(drifted.nl.start, before[0])  # a list of the new positions differs
    s.rebuild_from_reference()
    assert np.array_equal(s.nl.start, before[0])
    assert np.array_equal(s.nl.index[: s.nl.n_pairs], before[1])
    assert np.array_equal(s.nl.eps[: s.nl.n_pairs], before[2])


def test_copy_is_independent():
    s = random_system(n=40)
    c = s.copy()
    c.pos += 1.0
    c.vel += 1.0
    assert not np.shares_memory(c.pos, s.pos) and not np.shares_memory(c.force, s.force)
    assert c.nl is not s.nl


def test_reorder_renumbers_every_grain_array():
    """Forces after a renumbering are the old forces renumbered (to rounding: the
    sums run in another order); a permutation applied to some arrays only (here the
    radii left behind) changes them."""
    s = random_system(300, seed=5)
    s.vel[:] = np.random.default_rng(1).normal(size=s.vel.shape)
    s.compute_forces()
    before = s.force.copy()
    order = np.random.default_rng(2).permutation(s.n)
    moved = s.copy()
    moved.reorder(order)
    moved.compute_forces()
    scale = np.abs(before).max()
    np.testing.assert_allclose(moved.force, before[order], rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(moved.vel, s.vel[order])
    np.testing.assert_array_equal(moved.wall_eps, s.wall_eps[order])
    wrong = s.copy()
    wrong.reorder(order)
    wrong.radius = np.ascontiguousarray(s.radius)  # not renumbered
    wrong.rebuild()
    wrong.compute_forces()
    assert np.abs(wrong.force - before[order]).max() > 1e-3 * scale
    with pytest.raises(ValueError):
        s.reorder(order[:-1])


def _gathered_forces(s, eager: bool):
    """Forces, per-chunk totals and slots of the two-pass kernel (rows, then columns
    through the transposed index) on ``s``, its slots made before the list
    (``eager``, as every System did) or by the first gather after it."""
    from granshock_cli.md.bundles import law_terms
    from granshock_cli.md.forces import compute_forces_kernel, new_acc

    s.nl = neighbors.empty_list(s.n, s.skin, s.box.dim)
    if eager:
        s.pair_list(gather=True)
    s.rebuild()
    terms = law_terms(s.law, 0.3)
    acc = new_acc(s.n)
    compute_forces_kernel.serial(s.grains(), s.pair_list(gather=True), s.n, s.walls(0.01),
                                 terms.normal, terms.damping, True, acc)
    return s.force.copy(), acc


def _systems():
    from tests.unit.md.test_dimension3 import random_spheres

    return {"2D": random_system(n=150, seed=3), "3D": random_spheres(n=160, seed=4)}


@pytest.mark.parametrize("dim", ["2D", "3D"])
def test_a_one_thread_system_holds_no_pair_force_slots(dim):
    """Forces, a Verlet run with list rebuilds and the observables on one thread
    allocate neither the pair-force slots nor the transposed index; the gather
    path (2 threads) allocates both, to the list's capacity, so the check can fail."""
    from granshock_cli.md import jit
    from granshock_cli.md.integrate import Piston, VelocityVerlet

    s = _systems()[dim]
    vv = VelocityVerlet(s, 0.02, piston=Piston(0.0, 0.05), eta=0.1)
    vv.prime()
    vv.run(300)
    s.grain_observables()
    assert s.nl.n_builds > 1
    assert s.pair_force.size == 0 and s.nl.tr_slot.size == 0 and s.nl.tr_start.size == 0
    jit.set_threads(2)
    assert s.n >= jit.PARALLEL_MIN  # conftest lowers the threshold: the parallel build runs
    vv.run(10)
    assert s.pair_force.shape == (len(s.nl.index), s.box.dim)
    assert len(s.nl.tr_slot) == len(s.nl.index) and len(s.nl.tr_start) == s.n + 1


@pytest.mark.parametrize("dim", ["2D", "3D"])
def test_lazy_slots_give_the_eager_forces(dim):
    """The two-pass kernel with slots made on first use, with slots made before
    the list, and the one-thread scatter pass of compute_forces: the same forces
    and totals bit for bit (a dashpot and the piston moving). A transposed index
    of an earlier build, taken as current, gives other forces: the comparison
    sees a stale index."""
    s = _systems()[dim]
    lazy, acc_lazy = _gathered_forces(s, eager=False)
    eager, acc_eager = _gathered_forces(s, eager=True)
    s.nl = neighbors.empty_list(s.n, s.skin, s.box.dim)
    s.pair_force = s.pair_force[:0]
    s.compute_forces(eta=0.3, u_lo=0.01)
    assert s.pair_force.size == 0
    assert np.array_equal(lazy, eager) and np.array_equal(acc_lazy, acc_eager)
    assert np.array_equal(s.force, lazy)
    assert np.array_equal(s.acc, acc_lazy)
    # stale: move the grains, rebuild, and mark the old transposed index current
    neighbors.transpose(s.nl)
    s.pos[:, 0] = s.pos[::-1, 0]
    s.rebuild()
    s.nl.tr_build = s.nl.n_builds
    from granshock_cli.md.bundles import law_terms
    from granshock_cli.md.forces import compute_forces_kernel, new_acc

    terms = law_terms(s.law)
    compute_forces_kernel.serial(s.grains(), s.pair_list(gather=True), s.n, s.walls(),
                                 terms.normal, terms.damping, False, new_acc(s.n))
    stale = s.force.copy()
    s.compute_forces()
    assert not np.array_equal(stale, s.force)
