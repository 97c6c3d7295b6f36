"""Velocity Verlet, fused with the force passes.

One call of the kernel advances many steps. The pass that completes the
forces of step n also finishes step n (second half kick) and starts step n+1
(first half kick and drift); the force pass of step n+1 follows. The kernel
returns early when a grain has moved far enough that the neighbour list must
be rebuilt; the state is then *mid-step* (drifted, half-kicked, forces
stale), the caller rebuilds and re-enters with ``start_mid``.

Pseudocode of one call (h = dt / 2)::

    if not start_mid:                       # state (x_n, v_n, F_n)
        v += h F/m; x += dt v               # -> (x_n+1, v_n+1/2)
        if moved > skin/2: return mid-step  (moved > skin: return runaway)
    forces at x_n+1, piston at (step+1) dt
    repeat n_steps:
        accumulate piston work and dissipation (trapezoid in time)
        if overlap > delta_limit: return diverged
        (parallel: columns complete F_n+1); v += h F/m  -> (x_n+1, v_n+1, F_n+1)
        if more steps: v += h F/m; x += dt v; forces at the new x
        if moved > skin/2: return mid-step  (moved > skin: return runaway)

"moved" is the displacement since the list was built. Checked after every
drift, it reaches the skin only in a step longer than skin/2: a grain that fast
crosses a contact's whole range of overlaps (1e-3 d typical) in one step, so
its forces are not resolved; the run stops instead of writing numbers.

The force pass differs with the thread count, the arithmetic does not.
Serially (``serial``) it takes each pair of the half list once and subtracts
its reaction from ``force[j]`` at once (:func:`forces.scatter_chunk`). In
parallel the rows store each pair's force in its slot and the columns gather
the reactions of each grain through the transposed index
(:func:`forces.column_first`), because two threads may not write one grain.
Both end with, for grain i, (its reactions in slot order, subtracted from 0)
+ ((its row's sum + its left wall) + its right wall): the same operations in
the same order, so results do not depend on the thread count; the force
evaluation of a packing and FIRE add in the same order (one column pass,
:func:`forces.column_first`). The two half kicks are applied as two additions (never as one ``dt``
kick), so stopping and restarting at any step gives bit-identical runs.

One source for disks and spheres: the walls' ``lz`` (None in 2D) picks the
geometry part (md/geometry.py) when Numba compiles the kernel, and the
per-grain updates go through its D-tuple helpers.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from typing import NamedTuple

import numba
import numpy as np

from granshock_cli.md.bundles import Law, Walls, law_terms
from granshock_cli.md.forces import (
    A_DISS,
    A_MAXDELTA,
    A_WALL_LO,
    any_set,
    clear_forces,
    column_first,
    n_chunks,
    row_chunk,
    scatter_chunk,
)
from granshock_cli.md.geometry import add_at, norm2, period, row, sub, times
from granshock_cli.md.jit import CHUNK, inline, kernel, loop_body

STATUS_DONE, STATUS_REBUILD, STATUS_DIVERGED, STATUS_RUNAWAY = 0, 1, 2, 3
# Per-chunk flags of a drift: a grain needs a list rebuild; a grain moved farther
# since the list was built than the bound ``Steps.runaway_d2`` allows (the run stops).
FLAG_REBUILD, FLAG_RUNAWAY = 1, 2

TOTALS = np.dtype([
    ("work", np.float64),  # piston work since step 0 [E* d^3]
    ("dissipated", np.float64),  # dashpot dissipation since step 0 [E* d^3]
    ("f_lo", np.float64),  # x force of the piston on the grains at the last step [E* d^2]
    ("p_diss", np.float64),  # dashpot power at the last step [E* d^3 / t]
    ("max_overlap", np.float64),  # largest overlap since step 0 [d]
])
"""The running totals, one record; :attr:`VelocityVerlet.totals` is its (5,)
float64 image, the form checkpoints store."""
TOTALS_WIDTH = len(TOTALS.names)


class Steps(NamedTuple):
    """What one kernel call is asked to do.

    step0 (int): global index of the step the state is at (times are step * dt).
    dt (float): time step [t].
    n_steps (int): steps to advance at most.
    n_active (int): the grains [0, n_active) are integrated, the rest stay at rest.
    start_mid (bool): the state is mid-step (drifted, half-kicked, rows stale).
    delta_limit (float): overlap above which the run has diverged [d].
    rebuild_d2 (float): squared displacement since the list build that calls
        for a rebuild, (skin / 2)^2 [d^2].
    runaway_d2 (float): squared displacement since the list build beyond which
        the run has run away, skin^2 [d^2] (module docstring).
    """

    step0: int
    dt: float
    n_steps: int
    n_active: int
    start_mid: bool
    delta_limit: float
    rebuild_d2: float
    runaway_d2: float


@inline
def _kick_drift(j, accel, vel, pos, ref_pos, kick, geo):
    """Half kick and drift of grain j at acceleration ``accel`` (a D-tuple);
    ``kick`` = (h, dt, rebuild_d2, runaway_d2), see :class:`Steps`. Returns
    FLAG_REBUILD if the grain is far enough from the list's reference for a
    rebuild, FLAG_RUNAWAY if farther than sqrt(runaway_d2), else 0."""
    h, dt, rebuild_d2, runaway_d2 = kick
    add_at(vel, j, times(accel, h))
    add_at(pos, j, times(row(geo, vel, j), dt))
    d2 = norm2(sub(row(geo, pos, j), row(geo, ref_pos, j)))
    if d2 < rebuild_d2:
        return 0
    return FLAG_RUNAWAY if d2 > runaway_d2 else FLAG_REBUILD


@loop_body
def _start_step(lo, hi, g, ref_pos, kick, geo):
    """First half kick and drift of grains [lo, hi) (``kick`` as in
    :func:`_kick_drift`; ``geo``: the geometry, md/geometry.py); returns the
    largest flag of :func:`_kick_drift` over them.

    Bundles are taken apart once, outside the loop (see forces.row_chunk).
    """
    pos, vel, force, inv_mass = g.pos, g.vel, g.force, g.inv_mass
    flag = 0
    for j in range(lo, hi):
        accel = times(row(geo, force, j), inv_mass[j])  # same rounding as the fused kick
        flag = max(flag, _kick_drift(j, accel, vel, pos, ref_pos, kick, geo))
    return flag


@loop_body
def _columns_and_drift(lo, hi, g, pl, kick, more, gather, geo):
    """Complete the forces of grains [lo, hi) (with ``gather``: the column pass;
    the serial pass leaves them complete), finish the step, start the next
    (``kick`` as in :func:`_kick_drift`). Returns the largest flag of
    :func:`_kick_drift` over them (0 if not ``more``)."""
    h = kick[0]
    pos, vel, force, inv_mass = g.pos, g.vel, g.force, g.inv_mass
    tr_start, tr_slot, pair_force, ref_pos = pl.tr_start, pl.tr_slot, pl.pair_force, pl.ref_pos
    flag = 0
    for j in range(lo, hi):
        if gather:
            column_first(j, tr_start, tr_slot, pair_force, force, geo)
        accel = times(row(geo, force, j), inv_mass[j])
        add_at(vel, j, times(accel, h))
        if more:
            flag = max(flag, _kick_drift(j, accel, vel, pos, ref_pos, kick, geo))
    return flag


@inline
def _close_step(acc, nch, tot, u_lo, h):
    """Add the chunks' wall force, dashpot power and overlap (in chunk order: the
    totals do not depend on the thread count) into the running totals; returns
    the step's largest overlap."""
    f_lo = 0.0
    p_diss = 0.0
    dmax = 0.0
    for ch in range(nch):
        f_lo += acc[ch, A_WALL_LO]
        p_diss += acc[ch, A_DISS]
        dmax = max(dmax, acc[ch, A_MAXDELTA])
    close_totals(tot, f_lo, p_diss, dmax, u_lo, h)
    return dmax


@inline
def close_totals(tot, f_lo, p_diss, dmax, u_lo, h):
    """Add one step to the running totals ``tot`` (a TOTALS record): the piston
    work and the dashpot dissipation by the trapezoid rule in time (the step's
    piston force ``f_lo`` and dashpot power ``p_diss`` against the previous
    step's), and the largest overlap ``dmax``. Every driver closes its steps
    here, so the bookkeeping is written once."""
    tot.work += u_lo * h * (tot.f_lo + f_lo)
    tot.dissipated += h * (tot.p_diss + p_diss)
    tot.f_lo = f_lo
    tot.p_diss = p_diss
    tot.max_overlap = max(tot.max_overlap, dmax)


@inline
def _walls_at(walls, steps, k):
    """The walls at step step0 + k; ``walls.x_lo`` is the piston at step 0."""
    x_lo = walls.x_lo + walls.u_lo * ((steps.step0 + k) * steps.dt)
    return Walls(x_lo=x_lo, x_hi=walls.x_hi, u_lo=walls.u_lo, ly=walls.ly, lz=walls.lz)


@inline
def _drift_status(flags, nch):
    """STATUS_RUNAWAY if a chunk flagged a runaway grain, else STATUS_REBUILD."""
    for ch in range(nch):
        if flags[ch] == FLAG_RUNAWAY:
            return STATUS_RUNAWAY
    return STATUS_REBUILD


@inline
def _scatter_pass(n_active, nch, g, pl, w, law, acc):
    """The serial force pass: every pair once, reactions scattered (see
    forces.scatter_chunk), chunk by chunk in increasing order."""
    clear_forces(n_active, g, period(w.ly, w.lz))
    for ch in range(nch):
        lo = ch * CHUNK
        scatter_chunk((lo, min(n_active, lo + CHUNK), n_active), g, pl, w, law, False, acc[ch])


def _verlet(g, pl, walls, normal, damping, steps, scratch, serial):
    """The loop of the module docstring for grains [0, steps.n_active).

    g (Grains), pl (PairList): see :mod:`granshock_cli.md.bundles`; normal,
    damping: the law's parts (md/parts.py), apart, as forces._compute_forces
    takes them, for the parallel loops;
    walls (Walls): ``x_lo`` is the piston at step 0; steps (Steps); scratch =
    (acc, flags, totals): per-chunk scratch ((n_chunks, ACC_WIDTH) float64,
    (n_chunks,) int64) and the running totals ((1,) TOTALS, updated in place);
    serial: the one-thread force pass (reactions scattered). Returns (steps
    done, STATUS_*).
    """
    acc, flags, totals = scratch
    n_active = steps.n_active
    h = 0.5 * steps.dt
    kick = (h, steps.dt, steps.rebuild_d2, steps.runaway_d2)
    nch = (n_active + CHUNK - 1) // CHUNK
    tot = totals[0]
    law = Law(normal=normal, damping=damping)
    if not steps.start_mid:
        for ch in numba.prange(nch):
            lo = ch * CHUNK
            flags[ch] = _start_step(lo, min(n_active, lo + CHUNK), g, pl.ref_pos, kick,
                                    period(walls.ly, walls.lz))
        if any_set(flags, nch):
            return 0, _drift_status(flags, nch)
    w = _walls_at(walls, steps, 1)
    if serial:
        _scatter_pass(n_active, nch, g, pl, w, law, acc)
    else:
        for ch in numba.prange(nch):
            row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), g, pl, w,
                      Law(normal=normal, damping=damping), False, acc[ch])
    for s in range(steps.n_steps):
        if _close_step(acc, nch, tot, walls.u_lo, h) > steps.delta_limit:
            return s, STATUS_DIVERGED
        more = s < steps.n_steps - 1
        w = _walls_at(walls, steps, s + 2)
        if serial:
            for ch in range(nch):
                lo = ch * CHUNK
                flags[ch] = _columns_and_drift(lo, min(n_active, lo + CHUNK), g, pl, kick, more,
                                               False, period(walls.ly, walls.lz))
            if more:
                _scatter_pass(n_active, nch, g, pl, w, law, acc)
        else:
            for ch in numba.prange(nch):
                lo = ch * CHUNK
                flags[ch] = _columns_and_drift(lo, min(n_active, lo + CHUNK), g, pl, kick, more,
                                               True, period(walls.ly, walls.lz))
            if more:
                for ch in numba.prange(nch):
                    row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), g, pl, w,
                              Law(normal=normal, damping=damping), False, acc[ch])
        if more and any_set(flags, nch):
            return s + 1, _drift_status(flags, nch)
    return steps.n_steps, STATUS_DONE


verlet_kernel = kernel(_verlet)


class Diverged(RuntimeError):
    """An overlap exceeded the configured limit: the time step or the piston is
    too violent for the contact law."""


class RanAway(Diverged):
    """A grain moved farther than the neighbour skin between two list builds: a
    step longer than skin/2, far too long to resolve its contacts."""


@dataclass
class Piston:
    """Left wall x_lo(t) = x0 + speed * t; right wall fixed (box.x_hi)."""

    x0: float
    speed: float = 0.0


class PistonVerlet(ABC):
    """What every velocity-Verlet driver of a piston run keeps, whatever its kernel.

    The global step counter (times are ``step * dt``, never accumulated), the
    piston, the running :data:`TOTALS` (piston work and dashpot dissipation by
    the trapezoid rule in time, largest overlap) and the active prefix
    ``n_active``. A driver adds ``run(n_steps)`` and, for the run loop,
    :meth:`rows_cover` / :meth:`set_rows` (its neighbour structure) and the
    checkpoint state. ``system`` must offer ``box``, ``n``, ``pos``, ``vel``,
    ``force`` and ``compute_forces(eta, u_lo, stats, n_active)``.
    """

    def __init__(self, system, dt: float, piston: Piston | None = None, eta: float = 0.0,
                 delta_limit: float = np.inf, step: int = 0):
        self.sys = system
        self.dt = float(dt)
        self.piston = piston or Piston(system.box.x_lo, 0.0)
        self.eta = float(eta)
        self.delta_limit = float(delta_limit)
        self.step = int(step)
        self.totals = np.zeros(TOTALS_WIDTH)  # (5,) float64 image of one TOTALS record
        self.n_active = system.n

    def piston_position(self, step: int | None = None) -> float:
        step = self.step if step is None else step
        return self.piston.x0 + self.piston.speed * (step * self.dt)

    def prime(self) -> None:
        """Forces at the current state (call once before the first run)."""
        s = self.sys
        s.box = replace(s.box, x_lo=self.piston_position())
        summ = s.compute_forces(self.eta, self.piston.speed, stats=False, n_active=s.n)
        tot = self._totals()
        tot["f_lo"] = summ.wall_lo
        tot["p_diss"] = summ.dissipation

    def _walls(self) -> Walls:
        """The walls as the kernels take them: ``x_lo`` is the piston at step 0."""
        s = self.sys
        lz = None if s.box.lz is None else float(s.box.lz)
        return Walls(x_lo=float(self.piston.x0), x_hi=float(s.box.x_hi),
                     u_lo=float(self.piston.speed), ly=float(s.box.ly), lz=lz)

    def _diverged(self) -> Diverged:
        return Diverged(f"the largest overlap {self.max_overlap:.4g} d exceeded its bound, the "
                        f"divergence limit of {self.delta_limit:.4g} d (most of a radius), at "
                        f"step {self.step}")

    def _totals(self) -> np.void:
        """The running totals as one TOTALS record (a view of :attr:`totals`)."""
        return self.totals.view(TOTALS)[0]

    @abstractmethod
    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps; the state ends canonical (x, v, F at one time)."""

    @abstractmethod
    def rows_cover(self, n_active: int) -> bool:
        """Whether the neighbour structure covers the grains [0, n_active)."""

    @abstractmethod
    def set_rows(self, n_rows: int) -> None:
        """Build the neighbour structure for the grains [0, n_rows)."""

    def checkpoint_state(self) -> tuple[dict, dict]:
        """(arrays, attributes) from which :meth:`restore_state` resumes bit for bit."""
        s = self.sys
        arrays = {"pos": s.pos, "vel": s.vel, "force": s.force, "totals": self.totals}
        attrs = {"step": self.step, "n_active": self.n_active, "box_x_lo": s.box.x_lo}
        return arrays, attrs

    def restore_state(self, arrays: dict, attrs: dict) -> None:
        s = self.sys
        s.pos[:] = arrays["pos"]
        s.vel[:] = arrays["vel"]
        s.force[:] = arrays["force"]
        self.totals[:] = arrays["totals"]
        self.step = int(attrs["step"])
        self.n_active = int(attrs["n_active"])
        s.box = replace(s.box, x_lo=float(attrs["box_x_lo"]))

    @property
    def work(self) -> float:
        """Work done by the piston on the grains since step 0 [E* d^3]."""
        return float(self._totals()["work"])

    @property
    def dissipated(self) -> float:
        """Energy removed by the dashpots since step 0 [E* d^3]."""
        return float(self._totals()["dissipated"])

    @property
    def max_overlap(self) -> float:
        """Largest overlap any contact has had since step 0 [d]."""
        return float(self._totals()["max_overlap"])


class VelocityVerlet(PistonVerlet):
    """Drives :data:`verlet_kernel` on a :class:`~granshock_cli.md.system.System`."""

    def __init__(self, system, dt: float, piston: Piston | None = None, eta: float = 0.0,
                 delta_limit: float = np.inf, step: int = 0):
        super().__init__(system, dt, piston, eta, delta_limit, step)
        self.flags = np.zeros(n_chunks(system.n), dtype=np.int64)
        self.n_rows = system.n  # neighbour-list rows to build (>= n_active)
        self.mid_step = False

    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps; the state ends canonical (x, v, F at one time)."""
        s = self.sys
        remaining = int(n_steps)
        while remaining > 0:
            if s.nl.n_rows < self.n_active or s.nl.n_builds == 0:
                self._rebuild()
            fn = verlet_kernel.for_size(self.n_active)
            steps = Steps(step0=self.step, dt=self.dt, n_steps=remaining,
                          n_active=self.n_active, start_mid=self.mid_step,
                          delta_limit=self.delta_limit, rebuild_d2=(0.5 * s.nl.skin) ** 2,
                          runaway_d2=s.nl.skin ** 2)
            law = law_terms(s.law, self.eta)
            serial = fn is verlet_kernel.serial
            done, status = fn(
                s.grains(), s.pair_list(gather=not serial), self._walls(), law.normal,
                law.damping, steps, (s.acc, self.flags, self.totals.view(TOTALS)), serial,
            )
            self.step += done
            remaining -= done
            if status == STATUS_DIVERGED:
                raise self._diverged()
            if status == STATUS_RUNAWAY:
                raise self._ran_away()
            self.mid_step = bool(status == STATUS_REBUILD)
            if self.mid_step:
                self._rebuild()
        s.box = replace(s.box, x_lo=self.piston_position())

    def _rebuild(self) -> None:
        self.sys.rebuild(min(self.sys.n, max(self.n_active, self.n_rows)))

    def _ran_away(self) -> RanAway:
        """The state is mid-step: drifted, with the list of the last build."""
        n = self.n_active
        s = self.sys
        moved = s.pos[:n] - s.nl.ref_pos[:n]
        dist = np.sqrt(np.einsum("ij,ij->i", moved, moved))
        j = int(np.argmax(dist))
        return RanAway(f"grain {j} moved {dist[j]:.4g} d since the neighbour list was built, "
                       f"farther than its bound, the neighbour skin {s.nl.skin:.4g} d, at step "
                       f"{self.step} (a rebuild follows any grain that moves skin/2, so its "
                       f"last step alone was longer than skin/2; speed "
                       f"{float(np.linalg.norm(s.vel[j])):.4g} d/t): a step this long does not "
                       "resolve a contact")

    def rows_cover(self, n_active: int) -> bool:
        return self.sys.nl.n_rows >= n_active

    def set_rows(self, n_rows: int) -> None:
        self.n_rows = int(n_rows)
        self.sys.rebuild(self.n_rows)

    def checkpoint_state(self) -> tuple[dict, dict]:
        """The base state plus the list's reference positions and rows: a resumed
        run rebuilds the list exactly as it was (:meth:`System.rebuild_from_reference`)."""
        arrays, attrs = super().checkpoint_state()
        nl = self.sys.nl
        arrays["nl_ref_pos"] = nl.ref_pos
        attrs.update({"nl_n_rows": nl.n_rows, "nl_ref_ly": nl.ref_ly, "vv_n_rows": self.n_rows})
        if nl.ref_lz is not None:  # 3D only: a 2D checkpoint keeps its attributes
            attrs["nl_ref_lz"] = nl.ref_lz
        return arrays, attrs

    def restore_state(self, arrays: dict, attrs: dict) -> None:
        super().restore_state(arrays, attrs)
        nl = self.sys.nl
        self.n_rows = int(attrs["vv_n_rows"])
        nl.ref_pos[:] = arrays["nl_ref_pos"]
        nl.ref_ly = float(attrs["nl_ref_ly"])
        nl.ref_lz = float(attrs["nl_ref_lz"]) if "nl_ref_lz" in attrs else None
        nl.n_rows = int(attrs["nl_n_rows"])
        self.sys.rebuild_from_reference()
