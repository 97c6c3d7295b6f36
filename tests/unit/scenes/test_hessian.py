"""The Hessian core (scenes.hessian) that Newton and the moduli both assemble with.

References, each independent of the code under test:
* tests/naive.py's O(N^2) contacts for the contact geometry;
* central finite differences of tests/naive.py's forces (and second differences
  of its energy for the box block) for the matrix, with the box lengths as
  degrees of freedom and without.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box, System
from granshock_cli.scenes.hessian import assemble, contacts
from tests.naive import contacts as naive_contacts
from tests.naive import forces_energy_virial

SPACING = 0.96  # [d] centre distance of the lattice: overlaps 2e-2 to 8e-2 d
PRESSURE = 1e-3  # [E*] the enthalpy's P on (Lx, Ly)
LAWS = [(2.5, "hertz"), (2.7, "paper")]  # the fast path and the general exponent


def few_grains(alpha: float, prefactor: str) -> System:
    """Nine jittered grains, three rows of three, each row shifted by a third of
    the spacing: the top row touches the bottom one through the periodic image
    in y, and the end grains touch both walls."""
    rng = np.random.default_rng(11)
    rise = math.sqrt(SPACING**2 - (SPACING / 3.0) ** 2)  # row to row, a neighbour at a/3
    pos = np.array([[0.48 + SPACING * (c + r / 3.0), 0.1 + rise * r]
                    for r in range(3) for c in range(3)])
    pos += rng.normal(scale=3e-3, size=pos.shape)
    radius = 0.5 * rng.uniform(0.99, 1.03, len(pos))
    box = Box(0.0, 3.53, 3.0 * rise)
    return System(pos, np.zeros_like(pos), radius, np.pi * radius**2, box,
                  ContactLaw(alpha, prefactor), skin=0.1)


def naive(system: System, q: np.ndarray, alpha: float, prefactor: str):
    """(forces (N, 2), energy) at q = (x_0, y_0, ..., Lx, Ly), left wall at 0."""
    n = system.n
    f, e, _ = forces_energy_virial(q[: 2 * n].reshape(n, 2), system.radius, q[2 * n + 1],
                                   0.0, q[2 * n], alpha, prefactor)
    return f.ravel(), e


def fd_hessian(system: System, alpha: float, prefactor: str, step: float) -> np.ndarray:
    """d^2 (U + P Lx Ly) / dq^2 by central differences: the grains' rows from
    their forces, the box block from the energy."""
    n = system.n
    q0 = np.concatenate([system.pos.ravel(), [system.box.lx, system.box.ly]])
    m = 2 * n + 2
    h = np.zeros((m, m))
    for col in range(m):
        dq = np.zeros(m)
        dq[col] = step
        fp, _ = naive(system, q0 + dq, alpha, prefactor)
        fm, _ = naive(system, q0 - dq, alpha, prefactor)
        h[: 2 * n, col] = -(fp - fm) / (2.0 * step)

    def enthalpy(q):
        return naive(system, q, alpha, prefactor)[1] + PRESSURE * q[-2] * q[-1]

    for a in (2 * n, 2 * n + 1):
        for b in (2 * n, 2 * n + 1):
            ea, eb = np.eye(m)[a] * step, np.eye(m)[b] * step
            h[a, b] = (enthalpy(q0 + ea + eb) - enthalpy(q0 + ea - eb)
                       - enthalpy(q0 - ea + eb) + enthalpy(q0 - ea - eb)) / (4.0 * step**2)
    return h


@pytest.mark.parametrize(("alpha", "prefactor"), LAWS)
def test_contact_geometry_is_the_naive_one(alpha, prefactor):
    s = few_grains(alpha, prefactor)
    c = contacts(s)
    want = {(min(i, j), max(i, j)): (r if i < j else -r, f if i < j else -f)
            for i, j, r, f in naive_contacts(s.pos, s.radius, s.box.ly, s.box.x_lo,
                                             s.box.x_hi, alpha, prefactor) if j >= 0}
    assert len(c.i) == len(want) == 14  # 6 in the rows, 3 + 3 between them, 2 through y
    # the image shift undoes the minimum image: d = pos_i - pos_j - s Ly e_y
    assert c.s.shape == (len(c.i), 1) and np.count_nonzero(c.s) == 2
    for m in range(len(c.i)):
        i, j = int(c.i[m]), int(c.j[m])
        sign = 1.0 if i < j else -1.0
        r, f = want[(min(i, j), max(i, j))]
        d = s.pos[i] - s.pos[j] - np.array([0.0, c.s[m, 0] * s.box.ly])
        # rounding of a few operations on O(1) numbers: 1e-14 leaves room
        np.testing.assert_allclose(c.r[m] * c.nvec[m], sign * r, rtol=0, atol=1e-14)
        np.testing.assert_allclose(d, sign * r, rtol=0, atol=1e-14)
        assert c.f[m] == pytest.approx(np.hypot(*f), rel=1e-13)
        assert c.delta[m] == pytest.approx(s.radius[i] + s.radius[j] - c.r[m], rel=1e-12)
        assert c.k[m] == pytest.approx((alpha - 1.0) * c.f[m] / c.delta[m], rel=1e-14)


@pytest.mark.parametrize(("alpha", "prefactor"), LAWS)
def test_assembled_hessian_is_the_second_derivative_of_the_naive_energy(alpha, prefactor):
    """Step 1e-5 d against overlaps > 1e-2 d: truncation below (step / delta)^2 =
    1e-6 of the stiffness, rounding ~ 1e-16 |f| / step ~ 1e-12 (the energy's
    second differences ~ 1e-16 U / step^2 ~ 1e-9). Measured 1.7e-8 of the
    largest entry; the tension term alone is 3.5e-2 of it, the image shift's
    box column 0.7."""
    s = few_grains(alpha, prefactor)
    c = contacts(s)
    x = s.pos[:, 0]
    walls = np.concatenate([s.radius - x, s.radius - (s.box.x_hi - x)])
    assert np.count_nonzero(walls > 0.0) == 2  # one grain on each wall
    assert min(c.delta.min(), walls[walls > 0.0].min()) > 1e-2
    fd = fd_hessian(s, alpha, prefactor, 1e-5)
    n2 = 2 * s.n
    t = c.f / c.r
    with_box = assemble(s, c.i, c.j, c.k, t, c.nvec, (c.s, PRESSURE)).toarray()
    scale = np.abs(fd).max()
    # the grains' rows and the box block; the box's rows then by symmetry
    assert np.abs(with_box[:n2] - fd[:n2]).max() < 1e-6 * scale
    assert np.abs(with_box[n2:, n2:] - fd[n2:, n2:]).max() < 1e-6 * scale
    assert np.abs(with_box - with_box.T).max() <= 1e-15 * scale
    # the box couples: the right wall to Lx, the periodic image to Ly, P to both
    assert np.abs(with_box[:n2, n2]).max() > 1e-3 * scale
    assert np.abs(with_box[:n2, n2 + 1]).max() > 1e-3 * scale
    assert with_box[n2, n2 + 1] == PRESSURE
    # on the grains alone, in either term order: the same matrix to rounding
    for diagonal_first in (False, True):
        grains = assemble(s, c.i, c.j, c.k, t, c.nvec, diagonal_first=diagonal_first)
        assert grains.shape == (n2, n2)
        assert np.abs(grains.toarray() - fd[:n2, :n2]).max() < 1e-6 * scale
        assert np.abs(grains.toarray() - with_box[:n2, :n2]).max() <= 1e-15 * scale


def test_diagonal_first_is_for_the_grains_alone():
    s = few_grains(2.5, "hertz")
    c = contacts(s)
    with pytest.raises(ValueError, match="grain terms only"):
        assemble(s, c.i, c.j, c.k, c.f / c.r, c.nvec, (c.s, PRESSURE), diagonal_first=True)
