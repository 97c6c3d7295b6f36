"""The dynamical state of a run and the one-call force evaluation.

Parameters (:class:`Box`, :class:`~granshock_cli.md.contact.ContactLaw`) are
frozen; the arrays of :class:`System` are mutated in place by the kernels,
because copying (N, D) arrays every step would cost more than the step.
Disks in 2D and spheres in 3D: the box's ``lz`` (None in 2D) says which.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Protocol, runtime_checkable

import numpy as np

from granshock_cli.md import neighbors
from granshock_cli.md.bundles import Grains, PairList, Walls, law_terms
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.forces import (
    A_DISS,
    A_FSUM,
    A_MAXDELTA,
    A_NCONTACT,
    A_WALL_HI,
    A_WALL_LO,
    A_WXX,
    A_WYY,
    A_WZZ,
    compute_forces_kernel,
    grain_observables,
    n_chunks,
    new_acc,
    scatter_forces_kernel,
)
from granshock_cli.md.grain_table import width

DEFAULT_SKIN = 0.1


@dataclass(frozen=True)
class Box:
    """Walls at x = x_lo (piston) and x = x_hi; periodic in y with period ly [d] and,
    for spheres (D = 3), in z with period lz [d] (None: disks, D = 2)."""

    x_lo: float
    x_hi: float
    ly: float
    lz: float | None = None

    @property
    def dim(self) -> int:
        """D: 2 for disks, 3 for spheres."""
        return 2 if self.lz is None else 3

    @property
    def lx(self) -> float:
        return self.x_hi - self.x_lo

    @property
    def area(self) -> float:
        """The 2D box's area [d^2] (a 3D box has a :attr:`volume`)."""
        if self.lz is not None:
            raise ValueError("a 3D box has a volume, not an area")
        return self.lx * self.ly

    @property
    def volume(self) -> float:
        """The box's D-dimensional measure: lx ly [d^2] in 2D, lx ly lz [d^3] in 3D."""
        return self.area if self.lz is None else self.lx * self.ly * self.lz

    @property
    def periods(self) -> tuple[float, ...]:
        """The periodic lengths [d]: (ly,) in 2D, (ly, lz) in 3D."""
        return (self.ly,) if self.lz is None else (self.ly, self.lz)

    @property
    def lengths(self) -> tuple[float, ...]:
        """The box's D lengths [d]: (lx, ly) or (lx, ly, lz), x first."""
        return (self.lx, *self.periods)

    @property
    def section(self) -> float:
        """The measure of a wall, what a wall force is divided by for a pressure:
        ly [d] in 2D, ly lz [d^2] in 3D."""
        return self.ly if self.lz is None else self.ly * self.lz


@dataclass(frozen=True)
class ForceSummary:
    """Totals of one force evaluation (see :meth:`System.compute_forces`)."""

    wall_lo: float  # x force of the left wall on the grains [E* d^2]
    wall_hi: float  # x force of the right wall on the grains
    virial_xx: float  # contact virial sum (pairs + walls) [E* d^3]
    virial_yy: float
    n_contacts: int  # grain-grain plus grain-wall
    force_sum: float  # sum of contact force magnitudes
    dissipation: float  # dashpot power [E* d^3 / t]
    max_overlap: float  # [d]
    virial_zz: float = 0.0  # 3D only


@runtime_checkable
class GrainSystem(Protocol):
    """What the run loop, the recorder and the packers use of a system of grains:
    :class:`System` (disks in 2D) and :class:`granshock_cli.md.chain.ChainSystem`
    (the 1D chain) both provide it. Arrays as in :class:`System`."""

    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    force: np.ndarray
    box: Box
    law: ContactLaw

    @property
    def n(self) -> int: ...

    def walls(self, u_lo: float = 0.0) -> Walls: ...

    def compute_forces(self, eta: float = 0.0, u_lo: float = 0.0, stats: bool = True,
                       n_active: int | None = None) -> ForceSummary: ...

    def grain_observables(self, static=None) -> tuple[np.ndarray, tuple]: ...

    def copy(self) -> GrainSystem: ...


def grain_arrays(state, order: str) -> int:
    """Make ``state``'s pos, vel (N, D) in ``order`` ("C": a row per grain, as the
    kernels read them; "F": a column per coordinate, as the chain's) and radius, mass
    (N,) float64 arrays, and check their shapes, D = ``state.box.dim``; returns N.
    Both systems use it."""
    n = len(state.radius)
    d = state.box.dim
    state.pos = np.asarray(state.pos, dtype=np.float64, order=order)
    state.vel = np.asarray(state.vel, dtype=np.float64, order=order)
    state.radius = np.ascontiguousarray(state.radius, dtype=np.float64)
    state.mass = np.ascontiguousarray(state.mass, dtype=np.float64)
    if state.pos.shape != (n, d) or state.vel.shape != (n, d) or state.mass.shape != (n,):
        raise ValueError(f"pos, vel must be (N, {d}) in a {d}D box and radius, mass (N,)")
    return n


@dataclass
class System:
    """Positions, velocities, forces and the neighbour list of N disks (a 2D box) or
    spheres (a 3D box, ``box.lz`` set), D = ``box.dim``.

    pos ((N, D) float64): positions [d]; y (and z) kept in [0, ly) (and [0, lz))
        up to the skin.
    vel ((N, D) float64): velocities [d / t].
    force ((N, D) float64): force on each grain at ``pos`` [E* d^2].
    radius ((N,) float64): radii [d]. mass ((N,) float64): masses [rho d^3].
    """

    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    box: Box
    law: ContactLaw
    skin: float = DEFAULT_SKIN
    force: np.ndarray = field(default=None)
    nl: neighbors.NeighborList = field(default=None)

    def __post_init__(self):
        n = grain_arrays(self, "C")
        if self.force is None:
            self.force = np.zeros((n, self.box.dim))
        self.inv_mass = 1.0 / self.mass
        self.wall_eps = np.ascontiguousarray(self.law.wall_eps(self.radius))
        self.acc = new_acc(n)
        if self.nl is None:
            self.nl = neighbors.empty_list(n, self.skin, self.box.dim)
        self.pair_force = np.zeros((0, self.box.dim))  # allocated by the first gather

    @property
    def n(self) -> int:
        return len(self.radius)

    def grains(self) -> Grains:
        """The grain arrays as the kernels take them (views, not copies)."""
        return Grains(pos=self.pos, vel=self.vel, force=self.force, radius=self.radius,
                      inv_mass=self.inv_mass, wall_eps=self.wall_eps)

    def pair_list(self, nl: neighbors.NeighborList | None = None,
                  gather: bool = False) -> PairList:
        """The neighbour list ``nl`` (default: the system's) with the pair-force slots.

        gather: for a kernel with a column pass (the parallel forces and Verlet
        step, FIRE), which reads the slots and the transposed index: they are
        made here, on first use (the serial passes read neither, so a
        one-thread system holds none: capacity x (3 D + 1) x 8 bytes).
        """
        nl = self.nl if nl is None else nl
        if gather:
            neighbors.transpose(nl)
            if len(self.pair_force) < len(nl.index):
                self.pair_force = np.zeros((len(nl.index), self.box.dim))
        return PairList(start=nl.start, index=nl.index, eps=nl.eps, tr_start=nl.tr_start,
                        tr_slot=nl.tr_slot, pair_force=self.pair_force, ref_pos=nl.ref_pos)

    def walls(self, u_lo: float = 0.0) -> Walls:
        """The box as the kernels take it, the piston moving at ``u_lo`` [d / t]."""
        lz = None if self.box.lz is None else float(self.box.lz)
        return Walls(x_lo=float(self.box.x_lo), x_hi=float(self.box.x_hi), u_lo=float(u_lo),
                     ly=float(self.box.ly), lz=lz)

    def wrap(self) -> None:
        """Bring y into [0, ly) (and z into [0, lz)): done only at list builds, so it
        is deterministic."""
        wrap_positions(self.pos, self.box)

    def set_skin(self, skin: float) -> None:
        """Change the neighbour skin (the list is exact for any skin; only the
        balance between list builds and listed pairs changes). The packing
        protocol widens it for the push-off from random positions."""
        self.skin = float(skin)
        self.nl.skin = float(skin)
        if self.nl.n_builds > 0:  # the current list was made for the old skin
            self.rebuild(self.nl.n_rows)

    def reorder(self, order: np.ndarray) -> None:
        """Renumber the grains: grain k becomes the old ``order[k]``. The list is
        dropped (the next force evaluation builds one for the new numbering).
        The packing protocol sorts large systems by x so that a grain's
        neighbours sit near it in memory (scenes/disordered.py)."""
        order = np.asarray(order, dtype=np.int64)
        if order.shape != (self.n,):
            raise ValueError("order must be a permutation of the grains")
        for name in ("pos", "vel", "force", "radius", "mass", "inv_mass", "wall_eps"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        self.nl = neighbors.empty_list(self.n, self.skin, self.box.dim)

    def rebuild(self, n_rows: int | None = None) -> None:
        self.wrap()
        neighbors.build(self.nl, self.pos, self.radius, self.box.ly, self.law, n_rows,
                        self.box.lz)

    def rebuild_from_reference(self) -> None:
        """Rebuild the list exactly as it was last built (for bit-identical resume)."""
        ref = self.nl.ref_pos.copy()
        neighbors.build(self.nl, ref, self.radius, self.nl.ref_ly, self.law, self.nl.n_rows,
                        self.nl.ref_lz)

    def ensure_list(self, n_rows: int | None = None) -> None:
        n_rows = self.n if n_rows is None else n_rows
        if (
            self.nl.n_builds == 0
            or self.nl.n_rows < n_rows
            or neighbors.needs_rebuild(self.nl, self.pos, self.box.ly, self.box.lz)
        ):
            self.rebuild(n_rows)

    def compute_forces(self, eta: float = 0.0, u_lo: float = 0.0, stats: bool = True,
                       n_active: int | None = None) -> ForceSummary:
        """Evaluate ``self.force`` for grains ``[0, n_active)`` (default all): on one
        thread by the scatter pass, in parallel by rows and columns (the same bits,
        md/forces.py)."""
        n_active = self.n if n_active is None else int(n_active)
        self.ensure_list(n_active)
        law = law_terms(self.law, eta)
        fn = compute_forces_kernel.for_size(n_active)
        serial = fn is compute_forces_kernel.serial
        fn = scatter_forces_kernel if serial else fn
        fn(self.grains(), self.pair_list(gather=not serial), n_active, self.walls(u_lo),
           law.normal, law.damping, bool(stats), self.acc)
        return summarize(self.acc[: n_chunks(n_active)])

    def grain_observables(
        self, static: neighbors.NeighborList | None = None
    ) -> tuple[np.ndarray, tuple]:
        """Per-grain (N, width(D)) table (md/grain_table.py) and totals, see
        :func:`forces.grain_observables`.

        static: a full list of the starting configuration, for a run whose grains
        beyond the current list's rows have never moved (the activation front):
        their rows come from it, and the current list is not rebuilt in full.
        """
        if static is not None and self.nl.n_builds > 0 and self.nl.n_rows < self.n:
            self.ensure_list(self.nl.n_rows)
            tail = static
        else:
            self.ensure_list()
            tail = self.nl
        out = np.empty((self.n, width(self.box.dim)))
        totals = grain_observables(
            self.grains(), self.pair_list(), self.pair_list(tail), self.nl.n_rows, self.walls(),
            law_terms(self.law), out,
        )
        return out, totals

    def copy(self) -> System:
        return replace(
            self,
            pos=self.pos.copy(),
            vel=self.vel.copy(),
            force=self.force.copy(),
            nl=None,
        )


def wrap_positions(pos: np.ndarray, box: Box) -> None:
    """Bring ``pos``'s y into [0, ly) (and z into [0, lz)), in place."""
    for axis, length in ((1, box.ly), (2, box.lz)):
        if length is not None:
            c = pos[:, axis]
            np.subtract(c, length * np.floor(c / length), out=c)


def frozen_list(pos: np.ndarray, radius: np.ndarray, box: Box, law: ContactLaw,
                skin: float) -> neighbors.NeighborList:
    """The frozen list (:func:`neighbors.frozen`) of grains at ``pos`` as a
    :class:`System` there would build it (its positions wrapped first), without
    the System's arrays: what a resumed run rebuilds for its untouched packing."""
    pos = np.array(pos, dtype=np.float64)
    wrap_positions(pos, box)
    nl = neighbors.empty_list(len(radius), skin, box.dim)
    neighbors.build(nl, pos, radius, box.ly, law, None, box.lz)
    return neighbors.frozen(nl)


def summarize(acc: np.ndarray) -> ForceSummary:
    """Add the per-chunk accumulators in chunk order."""
    tot = np.zeros(acc.shape[1])
    for row in acc:  # fixed order: the result must not depend on threads
        tot += row
    return ForceSummary(
        wall_lo=float(tot[A_WALL_LO]),
        wall_hi=float(tot[A_WALL_HI]),
        virial_xx=float(tot[A_WXX]),
        virial_yy=float(tot[A_WYY]),
        n_contacts=round(tot[A_NCONTACT]),
        force_sum=float(tot[A_FSUM]),
        dissipation=float(tot[A_DISS]),
        max_overlap=float(acc[:, A_MAXDELTA].max()),
        virial_zz=float(tot[A_WZZ]),
    )
