"""The cell list and the half Verlet list against the naive all-pairs search."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md import material, neighbors
from tests.conftest import random_system
from tests.naive import pairs_within, prefactor


def listed_pairs(nl, n_rows):
    return {(i, int(j)) for i in range(n_rows) for j in nl.index[nl.start[i] : nl.start[i + 1]]}


@pytest.mark.parametrize(("skin", "ly"), [(0.05, 12.0), (0.3, 12.0), (0.1, 3.0)])
def test_neighbour_list_matches_naive(skin, ly):
    """ly = 3 leaves fewer than 3 cell rows: the one-row scan must still find the
    pairs through the periodic boundary."""
    s = random_system(n=250 if ly > 3 else 60, seed=5, skin=skin, ly=ly)
    s.rebuild()
    nl = s.nl
    want = pairs_within(s.pos, s.radius, s.box.ly, skin)
    assert listed_pairs(nl, s.n) == want
    assert any(abs(s.pos[i, 1] - s.pos[j, 1]) > ly / 2 for i, j in want)  # images in play
    # transposed index: for each j, exactly the slots naming j, in slot order
    assert nl.tr_slot.size == 0  # made on first use only
    neighbors.transpose(nl)
    for j in range(s.n):
        slots = nl.tr_slot[nl.tr_start[j] : nl.tr_start[j + 1]]
        assert np.all(nl.index[slots] == j)
        assert np.all(np.diff(slots) > 0)
    assert nl.tr_start[-1] == nl.n_pairs


@pytest.mark.parametrize("kind", ["hertz", "paper", "constant"])
def test_slot_prefactor_is_the_pair_prefactor(kind):
    """eps of every slot is eps_ij of its two radii (naive closed form)."""
    from granshock_cli.md.contact import ContactLaw

    s = random_system(n=80, seed=6, law=ContactLaw(2.5, kind, 0.6))
    s.rebuild()
    nl = s.nl
    for i in range(s.n):
        for k in range(nl.start[i], nl.start[i + 1]):
            j = nl.index[k]
            # same formula, another order of operations: an ulp or two
            assert nl.eps[k] == pytest.approx(prefactor(kind, s.radius[i], s.radius[j], 0.6),
                                              rel=1e-15)
    assert material.prefactor_code(kind) == s.law.prefactor_code


def test_partial_rows_are_complete_rows():
    """A list of the first k rows holds every pair (i < k, j > i) within the cutoff."""
    s = random_system(n=200, seed=8)
    order = np.argsort(s.pos[:, 0])
    s.pos[:] = s.pos[order]
    k = 70
    s.rebuild(k)
    assert s.nl.n_rows == k
    want = {(i, j) for i, j in pairs_within(s.pos, s.radius, s.box.ly, s.skin) if i < k}
    assert listed_pairs(s.nl, k) == want
    assert np.all(s.nl.start[k:] == s.nl.n_pairs)  # rows beyond k are empty


def test_list_grows_instead_of_truncating():
    s = random_system(n=120, seed=1)
    s.nl = neighbors.empty_list(s.n, s.skin)
    s.nl.index = np.empty(3, dtype=neighbors.INDEX)  # far too small on purpose
    s.nl.eps = np.empty(3)
    s.nl.tr_slot = np.empty(3, dtype=neighbors.INDEX)
    s.rebuild()
    want = pairs_within(s.pos, s.radius, s.box.ly, s.skin)
    assert s.nl.n_pairs == len(want) > 3
    assert len(s.nl.index) >= s.nl.n_pairs
    assert listed_pairs(s.nl, s.n) == want
    neighbors.transpose(s.nl)  # its slots grow with the list
    assert len(s.nl.tr_slot) >= s.nl.n_pairs
    assert sorted(s.nl.tr_slot[: s.nl.n_pairs]) == list(range(s.nl.n_pairs))


def test_rebuild_criterion():
    s = random_system(n=100, seed=2, skin=0.2)
    s.rebuild()
    assert not neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)
    s.pos[7, 0] += 0.099  # 2 * 0.099 < skin
    assert not neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)
    s.pos[7, 0] += 0.002
    assert neighbors.needs_rebuild(s.nl, s.pos, s.box.ly)


def test_rebuild_criterion_counts_the_box():
    """A change of the period eats the skin too (FIRE strains the box)."""
    s = random_system(n=100, seed=2, skin=0.2)
    s.rebuild()
    s.pos[7, 0] += 0.05  # uses 0.1 of the skin
    assert not neighbors.needs_rebuild(s.nl, s.pos, s.box.ly + 0.099)
    assert neighbors.needs_rebuild(s.nl, s.pos, s.box.ly + 0.101)


def test_narrow_box_is_refused():
    with pytest.raises(ValueError, match="twice the contact cutoff"):
        random_system(n=10, ly=2.0).rebuild()
