"""Packing diagnostics on configurations whose answers are known by hand."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box, System
from granshock_cli.scenes.packing import contact_pairs, diagnose, find_rattlers, masses
from tests.naive import forces_energy_virial


def test_rattlers_are_removed_iteratively():
    """A triangle (each grain 2 contacts) hangs off a well-connected square with a
    diagonal: a grain with < 3 contacts is a rattler, and removing it can strand its
    neighbours. 0-1-2-3 square with diagonal 0-2 (degrees 3, 2, 3, 2), so 1 and 3
    rattle; then 0 and 2 keep one contact each and rattle too; 4 has two wall
    contacts and one bond to 0: it survives only while 0 does."""
    i = np.array([0, 1, 2, 3, 0, 4])
    j = np.array([1, 2, 3, 0, 2, 0])
    walls = np.array([0, 0, 0, 0, 2])
    assert find_rattlers(5, i, j, walls).tolist() == [True] * 5
    # three wall contacts (a corner) keep grain 4 stable on its own
    walls = np.array([0, 0, 0, 0, 3])
    assert find_rattlers(5, i, j, walls).tolist() == [True, True, True, True, False]
    # on a line two contacts suffice
    assert not find_rattlers(5, i, j, walls, min_contacts=2).any()


def two_grains(gap: float):
    """Two disks of radius 1/2 on a horizontal line, centre distance 1 - gap."""
    pos = np.array([[3.0, 2.5], [4.0 - gap, 2.5]])
    radius = np.array([0.5, 0.5])
    return System(pos, np.zeros((2, 2)), radius, masses(radius, "disk"), Box(0.0, 8.0, 6.0),
                  ContactLaw())


def test_contact_pairs_sees_overlaps_only():
    i, j, delta, f = contact_pairs(two_grains(1e-3))
    assert (i.tolist(), j.tolist()) == ([0], [1])
    assert delta[0] == pytest.approx(1e-3, rel=1e-12)
    assert f[0] == pytest.approx(4.0 / 3.0 * np.sqrt(0.25) * 1e-3**1.5, rel=1e-9)
    assert len(contact_pairs(two_grains(-1e-3))[0]) == 0  # apart: no contact


def test_diagnose_against_the_naive_reference(make_system):
    s = make_system(n=150, seed=7)
    d = diagnose(s)
    f, _, w = forces_energy_virial(s.pos, s.radius, s.box.ly, s.box.x_lo, s.box.x_hi, 2.5,
                                   "hertz")
    area = s.box.area
    assert d["sigma_xx"] == pytest.approx(w[0, 0] / area, rel=1e-12)
    assert d["sigma_yy"] == pytest.approx(w[1, 1] / area, rel=1e-12)
    assert d["max_net_force"] == pytest.approx(np.hypot(f[:, 0], f[:, 1]).max(), rel=1e-12)
    # contacts counted by hand from the naive pair distances
    dd = s.pos[:, None] - s.pos[None]
    dd[..., 1] -= s.box.ly * np.round(dd[..., 1] / s.box.ly)
    touch = np.hypot(dd[..., 0], dd[..., 1]) < s.radius[:, None] + s.radius[None]
    n_pairs = (np.triu(touch, 1)).sum()
    n_wall = ((s.pos[:, 0] < s.radius) | (s.pos[:, 0] > s.box.x_hi - s.radius)).sum()
    assert d["n_contacts"] == n_pairs and d["n_wall_contacts"] == n_wall
    assert d["contact_number"] == pytest.approx((2 * n_pairs + n_wall) / s.n)
    phi = np.pi * np.sum(s.radius**2) / area
    assert d["packing_fraction"] == pytest.approx(phi, rel=1e-14)


def test_masses_of_the_two_models():
    r = np.array([0.4, 0.5, 0.6])
    assert np.allclose(masses(r, "disk"), np.pi * r**2, rtol=1e-15)
    assert np.allclose(masses(r, "sphere"), 4.0 / 3.0 * np.pi * r**3, rtol=1e-15)
    with pytest.raises(ValueError, match="mass model"):
        masses(r, "cube")
