"""Jamming references: the isostatic count against the packing's own (scenes.moduli, 1D
and 2D), against the rank of the compatibility matrix of generic contact networks
walled in x and periodic otherwise (the counted degrees of freedom, D = 2 and 3), a
chain counted by hand, and the exponents against the 1D theory and c_L."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory as th
from granshock_cli.scenes.moduli import isostatic_contacts as packing_isostatic


def test_the_count_is_the_packings_for_chains_and_disks():
    for n in (1, 7, 300, 4096):
        for n_box in (0, 1, 2):
            assert th.isostatic_contact_count(n, 1, n_box) == packing_isostatic(n, n_box, True)
            assert th.isostatic_contact_count(n, 2, n_box) == packing_isostatic(n, n_box, False)
    assert th.isostatic_contact_count(100, 3, 2) == 300 - 2 + 2
    with pytest.raises(ValueError, match="dimension 4"):
        th.isostatic_contact_count(10, 4)


def test_a_chain_counted_by_hand():
    """N grains in a line between two walls: N - 1 pair contacts and 2 wall contacts,
    N + 1 in all (isostatic: one self-stress, the chain's pressure), and each grain
    touches two: Z = 2 = 2 D, the walls' share 2 / N cancelled by the self-stress."""
    for n in (1, 2, 5, 40):
        assert (n - 1) + 2 == th.isostatic_contact_count(n, 1, n_box=1)
        z = (2 * (n - 1) + 2) / n
        assert th.isostatic_contact_number(n, 2, 1, n_box=1) == pytest.approx(z, rel=1e-15)
        assert z == 2.0


def compatibility_row(d, n, i, j=None, normal=None):
    """One contact's row of the compatibility matrix (the overlap change per
    displacement): a pair i, j along ``normal``, or a flat wall's (x only) at i."""
    row = np.zeros(d * n)
    if j is None:
        row[d * i] = 1.0
        return row
    row[d * i:d * i + d] = normal
    row[d * j:d * j + d] = -normal
    return row


def independent_network(d, n, rng, normals):
    """Contacts kept in a random order while each adds to the rank: pairs (normal from
    ``normals(i, j)``) and wall contacts; returns (rows, number of wall contacts)."""
    cands = [(i, j) for i in range(n) for j in range(i + 1, n)] + [(i, None) for i in range(n)]
    rows, n_wall = [], 0
    for k in rng.permutation(len(cands)):
        i, j = cands[k]
        row = compatibility_row(d, n, i, j, None if j is None else normals(i, j))
        if np.linalg.matrix_rank(np.array([*rows, row])) > len(rows):
            rows.append(row)
            n_wall += j is None
    return np.array(rows), n_wall


@pytest.mark.parametrize("d", [2, 3])
def test_a_generic_periodic_network_has_d_minus_1_zero_modes(d):
    """Contact normals in general position (a periodic packing's, whose images break
    every rotation): the independent contacts saturate at D N - (D - 1), the null space
    being the uniform translations along the periodic axes; one more contact, the
    self-stress of a positive pressure, makes the isostatic count with n_box = 1, and
    the counted Z = (2 N_gg + N_w) / N is Z_iso."""
    rng = np.random.default_rng(40 + d)
    n = 9

    def normal(i, j):
        v = rng.normal(size=d)
        return v / np.linalg.norm(v)

    rows, n_wall = independent_network(d, n, rng, normal)
    assert len(rows) == d * n - (d - 1)
    for axis in range(1, d):
        shift = np.zeros((n, d))
        shift[:, axis] = 1.0
        np.testing.assert_allclose(rows @ shift.ravel(), 0.0, atol=1e-12)
    n_c = len(rows) + 1  # one pair contact more: the self-stress
    assert n_c == th.isostatic_contact_count(n, d, n_box=1)
    z = (2 * (n_c - n_wall) + n_wall) / n
    assert th.isostatic_contact_number(n, n_wall, d, n_box=1) == pytest.approx(z, rel=1e-14)
    assert z == pytest.approx(2 * d - n_wall / n + 2 * (2 - d) / n, rel=1e-14)
    assert n_wall > 0  # the walls' share was exercised


def test_without_periodic_images_a_rotation_about_x_is_a_zero_mode_in_3d():
    """A finite cluster's normals along r_i - r_j: a rotation about x moves no grain in x
    (the walls hold) and no pair apart, so the rank stops one short of 3N - 2. The
    count's - (D - 1) holds for periodic boxes, whose images forbid that rotation."""
    rng = np.random.default_rng(8)
    n = 9
    pos = rng.uniform(0, 3, size=(n, 3))

    def normal(i, j):
        v = pos[i] - pos[j]
        return v / np.linalg.norm(v)

    rows, _ = independent_network(3, n, rng, normal)
    assert len(rows) == 3 * n - 3
    rotation = np.cross([1.0, 0.0, 0.0], pos)
    np.testing.assert_allclose(rows @ rotation.ravel(), 0.0, atol=1e-12)


def c_l_slope(delta, ex, h=1.01):
    """d ln c_L / d ln delta0 (3D) with B and G the power laws of ``ex``, prefactors 1."""
    c = [th.longitudinal_sound_speed(x ** ex["bulk_modulus"], x ** ex["shear_modulus"], 1.0, 3)
         for x in (delta, h * delta)]
    return math.log(c[1] / c[0]) / math.log(h)


def test_the_exponents_against_the_1d_theory_and_the_sound_speed():
    """P ~ delta0^(alpha - 1) is the slope of the chain's contact force; the sound speed
    exponent is the 1D theory's c0 ~ delta0^((alpha - 2) / 2); and c_L of B = delta0^(
    alpha - 2), G = delta0^(alpha - 3/2) has that slope as delta0 -> 0 (G / B = 1e-4 at
    delta0 = 1e-8 moves it by G / 3B = 3e-5), not at delta0 = 1e-2 (by 0.03)."""
    for alpha in (2.0, 2.5, 3.0):
        ex = th.jamming_exponents(alpha)
        d = np.array([1e-6, 1e-3])
        p = th.contact_force(d, alpha=alpha)
        assert math.log(p[1] / p[0]) / math.log(d[1] / d[0]) == pytest.approx(ex["pressure"],
                                                                           rel=1e-12)
        assert ex["sound_speed"] == pytest.approx(th.sound_speed_exponent(alpha), rel=1e-15)
        assert ex["excess_contact_number"] == 0.5
        assert ex["shear_modulus"] - ex["bulk_modulus"] == 0.5

        assert c_l_slope(1e-8, ex) == pytest.approx(ex["sound_speed"], abs=1e-4)
        assert abs(c_l_slope(1e-2, ex) - ex["sound_speed"]) > 0.01
    assert th.jamming_exponents(2.5) == {"pressure": 1.5, "excess_contact_number": 0.5,
                                         "bulk_modulus": 0.5, "shear_modulus": 1.0,
                                         "sound_speed": 0.25}
