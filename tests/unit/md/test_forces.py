"""Forces, energy, virial and the neighbour list against naive O(N^2) references."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from granshock_cli.md import neighbors
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.jit import set_threads
from tests.conftest import random_system
from tests.naive import forces_energy_virial, pairs_within

CASES = [(2.0, "hertz"), (2.5, "hertz"), (2.5, "paper"), (3.0, "constant"), (2.7, "hertz")]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(("alpha", "kind"), CASES)
def test_forces_energy_virial_match_naive(seed, alpha, kind):
    law = ContactLaw(alpha, kind, 0.8)
    s = random_system(n=150, seed=seed, law=law)
    summ = s.compute_forces()
    f, e, w = forces_energy_virial(s.pos, s.radius, s.box.ly, 0.0, s.box.x_hi, alpha, kind, 0.8)
    obs, _ = s.grain_observables()
    scale = np.abs(f).max()
    # the two codes sum the same contact forces in different orders: a few ulps
    np.testing.assert_allclose(s.force, f, rtol=0, atol=1e-13 * scale)
    assert obs[:, 0].sum() == pytest.approx(e, rel=1e-13)
    assert summ.virial_xx == pytest.approx(w[0, 0], rel=1e-13)
    assert summ.virial_yy == pytest.approx(w[1, 1], rel=1e-13)
    assert obs[:, 1].sum() == pytest.approx(w[0, 0], rel=1e-13)
    assert obs[:, 3].sum() == pytest.approx(w[0, 1], abs=1e-13 * abs(w).max())
    assert w[0, 1] == pytest.approx(w[1, 0], abs=1e-13 * abs(w).max())


@pytest.mark.parametrize("skin", [0.05, 0.3])
def test_neighbour_list_matches_naive(skin):
    s = random_system(n=250, seed=5, skin=skin)
    s.rebuild()
    nl = s.nl
    got = {(i, int(j)) for i in range(s.n) for j in nl.index[nl.start[i] : nl.start[i + 1]]}
    want = pairs_within(s.pos, s.radius, s.box.ly, skin)
    assert got == want
    # transposed index: for each j, exactly the slots naming j, in slot order
    for j in range(s.n):
        slots = nl.tr_slot[nl.tr_start[j] : nl.tr_start[j + 1]]
        assert np.all(nl.index[slots] == j)
        assert np.all(np.diff(slots) > 0)
    assert nl.tr_start[-1] == nl.n_pairs


def test_list_grows_instead_of_truncating():
    s = random_system(n=120, seed=1)
    s.nl = neighbors.empty_list(s.n, s.skin)
    s.nl.index = np.empty(3, dtype=np.int64)  # far too small on purpose
    s.nl.eps = np.empty(3)
    s.nl.tr_slot = np.empty(3, dtype=np.int64)
    s.rebuild()
    want = pairs_within(s.pos, s.radius, s.box.ly, s.skin)
    assert s.nl.n_pairs == len(want) > 3
    assert len(s.nl.index) >= s.nl.n_pairs


def test_rebuild_criterion():
    s = random_system(n=100, seed=2, skin=0.2)
    s.rebuild()
    assert not neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)
    s.pos[7, 0] += 0.099  # 2 * 0.099 < skin
    assert not neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)
    s.pos[7, 0] += 0.002
    assert neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)


def test_narrow_box_is_refused():
    with pytest.raises(ValueError, match="twice the contact cutoff"):
        random_system(n=10, ly=2.0).rebuild()


def test_periodic_images_in_y():
    """A pair across the y boundary interacts through the minimum image."""
    law = ContactLaw()
    from granshock_cli.md.system import Box, System

    pos = np.array([[3.0, 0.1], [3.0, 9.15]])  # distance 0.95 through the boundary
    s = System(pos, np.zeros((2, 2)), np.array([0.5, 0.5]), np.ones(2), Box(0, 6, 10.0), law)
    s.compute_forces()
    f = float(law.pair_eps(0.5, 0.5)) * 0.05**1.5
    assert s.force[0, 1] == pytest.approx(f, rel=1e-10)
    assert s.force[1, 1] == pytest.approx(-f, rel=1e-10)


def test_finite_difference_force_is_minus_gradient():
    """F = -dU/dx by central differences, on grains with walls and images in play."""
    law = ContactLaw(2.5, "hertz")
    s = random_system(n=60, seed=4, law=law, lx=8.0, ly=7.0)
    s.compute_forces()
    force = s.force.copy()

    def energy(pos):
        from tests.naive import forces_energy_virial

        return forces_energy_virial(pos, s.radius, s.box.ly, 0.0, s.box.x_hi, 2.5, "hertz")[1]

    h = 1e-6
    rng = np.random.default_rng(0)
    for i in rng.choice(s.n, 12, replace=False):
        for a in range(2):
            p = s.pos.copy()
            p[i, a] += h
            up = energy(p)
            p[i, a] -= 2 * h
            down = energy(p)
            fd = -(up - down) / (2 * h)
            # central difference error ~ h^2 U''' plus rounding U * 1e-16 / h
            assert fd == pytest.approx(force[i, a], abs=1e-7 * max(1.0, abs(force).max()))


def test_results_do_not_depend_on_thread_count():
    """Bitwise identical forces, virial and energies for 1 and 2 threads."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    out = []
    for threads in (1, 2):
        set_threads(threads)
        s = random_system(n=3000, seed=9, lx=60.0, ly=45.0)
        summ = s.compute_forces()
        out.append((s.force.copy(), summ.virial_xx, summ.virial_yy, summ.wall_lo))
    set_threads(1)
    assert np.array_equal(out[0][0], out[1][0])
    assert out[0][1:] == out[1][1:]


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
