"""A static configuration as the moduli read it: contacts, forces, virials, strains.

:mod:`~granshock_cli.scenes.moduli` strains a packing, relaxes it and measures its
stress through the few operations here, on either of two kinds of grains:

* :class:`DiskGrains`: a 2D ``System``; its neighbour list and Numba kernels give
  the pairs, forces and per-grain table, so the disk moduli keep the bits they
  were fixed with (and the chain, a System on its line, too);
* :class:`ArrayGrains`: N grains in D = 2 or 3 dimensions from plain arrays
  (positions, radii, masses, the walls in x, the periods of the other
  directions and the contact law), the touching pairs from
  :func:`~granshock_cli.scenes.hessian.touching_pairs` and everything else in
  numpy: spheres, until md/ has a 3D System.

Both return the per-grain virial W (half of each pair's d (x) f plus the wall
contacts' branch from the plane to the centre times the wall force; compression
positive) [E* d^3] as columns xx, yy (, zz), then xy (, xz, yz), the diagonal
first (for disks the per-grain table's ``G_VIRIAL`` columns).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.grain_table import G_VIRIAL, G_WALL_CONTACTS, G_WXX
from granshock_cli.md.system import Box, System
from granshock_cli.scenes.hessian import (
    Contacts,
    assemble,
    assemble_terms,
    contacts,
    contacts_of,
    touching_pairs,
    wall_terms,
)
from granshock_cli.scenes.packing import contact_pairs

if TYPE_CHECKING:
    import scipy.sparse as sp


@dataclass(frozen=True)
class Observed:
    """Per-grain virial (N, D (D + 1) / 2) [E* d^3] (columns: see the module doc),
    its xx column wxx (N,), wall contacts per grain (N,), and the x force of the
    left wall on the grains f_left and of the right wall f_right [E* d^2]."""

    virial: np.ndarray
    wxx: np.ndarray
    wall_contacts: np.ndarray
    f_left: float
    f_right: float


class DiskGrains:
    """A 2D ``System`` as the moduli read it (its own kernels and neighbour list)."""

    dim = 2

    def __init__(self, system: System):
        self.system = system

    n = property(lambda self: self.system.n)
    pos = property(lambda self: self.system.pos)
    radius = property(lambda self: self.system.radius)
    mass = property(lambda self: self.system.mass)
    law = property(lambda self: self.system.law)
    walls = property(lambda self: (self.system.box.x_lo, self.system.box.x_hi))
    lx = property(lambda self: self.system.box.lx)
    cross = property(lambda self: self.system.box.ly)  # the section normal to x [d]
    volume = property(lambda self: self.system.box.area)

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        i, j, _, _ = contact_pairs(self.system)
        return i, j

    def contacts(self) -> Contacts:
        return contacts(self.system)

    def forces(self) -> np.ndarray:
        self.system.compute_forces(stats=False)
        return self.system.force.copy()

    def observe(self) -> Observed:
        table, totals = self.system.grain_observables()
        return Observed(table[:, G_VIRIAL], table[:, G_WXX], table[:, G_WALL_CONTACTS],
                        totals[0], totals[1])

    def subset(self, keep: np.ndarray) -> DiskGrains:
        s = self.system
        return DiskGrains(System(s.pos[keep], np.zeros((int(keep.sum()), 2)), s.radius[keep],
                                 s.mass[keep], s.box, s.law, skin=s.skin))

    def strained(self, strain) -> DiskGrains:
        """Under the affine strain diag(exx, eyy) about (x_lo, 0), box included.

        Scaling every y (wrapped or not) by 1 + eyy maps the periodic images
        consistently onto the new period.
        """
        exx, eyy = strain
        s = self.system
        box = s.box
        pos = s.pos.copy()
        pos[:, 0] = box.x_lo + (pos[:, 0] - box.x_lo) * (1.0 + exx)
        pos[:, 1] *= 1.0 + eyy
        new = Box(box.x_lo, box.x_lo + box.lx * (1.0 + exx), box.ly * (1.0 + eyy))
        return DiskGrains(System(pos, np.zeros_like(pos), s.radius, s.mass, new, s.law,
                                 skin=s.skin))

    def move(self, u: np.ndarray) -> None:
        self.system.pos += u

    def hessian(self) -> sp.csr_matrix:
        """The (2N, 2N) Hessian of the contact energy (moduli's term order)."""
        c = contacts(self.system)
        return assemble(self.system, c.i, c.j, c.k, c.f / c.r, c.nvec, diagonal_first=True)


def _checked(pos, radius, mass, walls, periods) -> tuple:
    pos = np.array(pos, dtype=np.float64)
    radius = np.ascontiguousarray(radius, dtype=np.float64)
    mass = np.ascontiguousarray(mass, dtype=np.float64)
    n = len(radius)
    if pos.ndim != 2 or pos.shape[1] not in (2, 3) or pos.shape[0] != n or mass.shape != (n,):
        raise ValueError(f"pos {pos.shape} must be (N, 2) or (N, 3), radius and mass (N,)")
    periods = tuple(float(p) for p in periods)
    if len(periods) != pos.shape[1] - 1 or min(periods) <= 0.0:
        raise ValueError(f"periods {periods}: one positive period per direction but x")
    if not walls[0] < walls[1]:
        raise ValueError(f"walls {walls}: need x_lo < x_hi")
    return pos, radius, mass, (float(walls[0]), float(walls[1])), periods


@dataclass
class ArrayGrains:
    """N grains in D = 2 or 3 dimensions from arrays: pos (N, D) [d], radius, mass
    (N,) [d], [rho d^3]; walls (x_lo, x_hi) [d]; periods (Ly,) or (Ly, Lz) [d] of
    the periodic directions (coordinates taken modulo them); law: the contact law
    (pairs and walls, a wall a grain of infinite radius)."""

    pos: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    walls: tuple[float, float]
    periods: tuple[float, ...]
    law: ContactLaw = field(default_factory=ContactLaw)

    def __post_init__(self):
        self.pos, self.radius, self.mass, self.walls, self.periods = _checked(
            self.pos, self.radius, self.mass, self.walls, self.periods)
        self.wall_eps = self.law.wall_eps(self.radius)

    dim = property(lambda self: self.pos.shape[1])
    n = property(lambda self: len(self.radius))
    lx = property(lambda self: self.walls[1] - self.walls[0])
    cross = property(lambda self: math.prod(self.periods))  # the section normal to x
    volume = property(lambda self: self.lx * self.cross)

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        i, j, _ = touching_pairs(self.pos, self.radius, self.periods)
        return i, j

    def contacts(self) -> Contacts:
        return contacts_of(self.pos, self.radius, self.law, self.periods)

    def wall_forces(self) -> tuple:
        """(overlap, force magnitude) on the left wall, then the right, per grain
        (0 where a grain does not touch)."""
        x = self.pos[:, 0]
        out = []
        for over in (self.radius - (x - self.walls[0]), self.radius - (self.walls[1] - x)):
            out.append((over, self.law.force(self.wall_eps, over)))
        return tuple(out)

    def forces(self) -> np.ndarray:
        """Net contact force on each grain (N, D) [E* d^2]."""
        c = self.contacts()
        out = np.zeros_like(self.pos)
        pair = c.f[:, None] * c.nvec  # on i, along d = pos_i - pos_j
        for a in range(self.dim):
            out[:, a] = (np.bincount(c.i, pair[:, a], self.n)
                         - np.bincount(c.j, pair[:, a], self.n))
        (_, f_lo), (_, f_hi) = self.wall_forces()
        out[:, 0] += f_lo - f_hi
        return out

    def observe(self) -> Observed:
        c = self.contacts()
        dim, n = self.dim, self.n
        comps = [(a, a) for a in range(dim)] + [(a, b) for a in range(dim)
                                                for b in range(a + 1, dim)]
        virial = np.zeros((n, len(comps)))
        half = 0.5 * c.f * c.r
        for col, (a, b) in enumerate(comps):
            w = half * c.nvec[:, a] * c.nvec[:, b]
            virial[:, col] = np.bincount(c.i, w, n) + np.bincount(c.j, w, n)
        x = self.pos[:, 0]
        (o_lo, f_lo), (o_hi, f_hi) = self.wall_forces()
        virial[:, 0] += f_lo * (x - self.walls[0]) + f_hi * (self.walls[1] - x)
        touching = (o_lo > 0.0).astype(float) + (o_hi > 0.0).astype(float)
        return Observed(virial, virial[:, 0], touching, float(f_lo.sum()), -float(f_hi.sum()))

    def subset(self, keep: np.ndarray) -> ArrayGrains:
        return ArrayGrains(self.pos[keep], self.radius[keep], self.mass[keep], self.walls,
                           self.periods, self.law)

    def strained(self, strain) -> ArrayGrains:
        """Under the affine strain diag(strain) about (x_lo, 0, 0), box included (every
        periodic coordinate, wrapped or not, scales with its period)."""
        pos = self.pos.copy()
        x_lo = self.walls[0]
        pos[:, 0] = x_lo + (pos[:, 0] - x_lo) * (1.0 + strain[0])
        for a in range(1, self.dim):
            pos[:, a] *= 1.0 + strain[a]
        periods = tuple(p * (1.0 + e) for p, e in zip(self.periods, strain[1:], strict=True))
        return ArrayGrains(pos, self.radius, self.mass, (x_lo, x_lo + self.lx * (1.0 + strain[0])),
                           periods, self.law)

    def move(self, u: np.ndarray) -> None:
        self.pos += u

    def hessian(self) -> sp.csr_matrix:
        """The (D N, D N) Hessian of the contact energy (DOF D i + a) [E* d]."""
        c = self.contacts()
        x = self.pos[:, 0]
        wg, wk = wall_terms(x, self.radius, self.wall_eps, self.walls, self.law.alpha)
        right = self.radius[wg] > self.walls[1] - x[wg]
        return assemble_terms(self.n, (c.i, c.j, c.k, c.f / c.r, c.nvec), (wg, wk, right),
                              diagonal_first=True)


def as_grains(grains) -> DiskGrains | ArrayGrains:
    """``grains`` as the moduli read it: a 2D System wrapped, a 3D System as its
    arrays, grains as they are."""
    if not isinstance(grains, System):
        return grains
    box = grains.box
    if box.lz is None:
        return DiskGrains(grains)
    return ArrayGrains(grains.pos, grains.radius, grains.mass, (box.x_lo, box.x_hi),
                       box.periods, grains.law)
