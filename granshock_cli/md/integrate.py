"""Velocity Verlet, fused with the force passes.

One call of the kernel advances many steps. The column pass of step n (which
completes the forces) also finishes step n (second half kick) and starts
step n+1 (first half kick and drift); the row pass of step n+1 follows. The
kernel returns early when a grain has moved far enough that the neighbour
list must be rebuilt; the state is then *mid-step* (drifted, half-kicked,
rows stale), the caller rebuilds and re-enters with ``start_mid``.

Pseudocode of one call (h = dt / 2)::

    if not start_mid:                       # state (x_n, v_n, F_n)
        v += h F/m; x += dt v               # -> (x_n+1, v_n+1/2)
        if moved > skin/2: return mid-step
    rows: pair forces at x_n+1, piston at (step+1) dt
    repeat n_steps:
        accumulate piston work and dissipation (trapezoid in time)
        if overlap > delta_limit: return diverged
        columns: complete F_n+1; v += h F/m        -> (x_n+1, v_n+1, F_n+1)
        if more steps: v += h F/m; x += dt v; rows at the new x
        if moved > skin/2: return mid-step

Serially (``fused``) the columns and rows are one sweep over chunks taken
from the last to the first: a chunk's rows need the new positions of larger
indices only (the list is a half list, j > i), which are already drifted, and
its columns read only slots of smaller rows, which are not yet overwritten.
In parallel they are two passes. Either way every value is computed by the
same operations in the same order, so results do not depend on the thread
count. The two half kicks are applied as two additions (never as one ``dt``
kick), so stopping and restarting at any step gives bit-identical runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from granshock_cli.md.forces import (
    A_DISS,
    A_MAXDELTA,
    A_WALL_LO,
    column_forces,
    n_chunks,
    row_chunk,
)
from granshock_cli.md.jit import CHUNK, inline, kernel
from granshock_cli.md.system import Box

STATUS_DONE, STATUS_REBUILD, STATUS_DIVERGED = 0, 1, 2

# Layout of the (in/out) running totals array of the kernel.
T_WORK, T_DISS, T_FLO, T_PDISS, T_MAXDELTA = range(5)
TOTALS_WIDTH = 5


@inline
def _columns_and_drift(lo, hi, tr_start, tr_slot, pair_force, force, vel, pos, inv_mass,
                       ref_pos, rebuild_d2, h, dt, more):
    """Complete the forces of grains [lo, hi), finish the step, start the next.
    Returns 1 if a grain moved far enough to need a new neighbour list."""
    flag = 0
    for j in range(lo, hi):
        column_forces(j, tr_start, tr_slot, pair_force, force)
        ax = force[j, 0] * inv_mass[j]
        ay = force[j, 1] * inv_mass[j]
        vel[j, 0] += h * ax
        vel[j, 1] += h * ay
        if more:
            vel[j, 0] += h * ax
            vel[j, 1] += h * ay
            pos[j, 0] += dt * vel[j, 0]
            pos[j, 1] += dt * vel[j, 1]
            dx = pos[j, 0] - ref_pos[j, 0]
            dy = pos[j, 1] - ref_pos[j, 1]
            if dx * dx + dy * dy >= rebuild_d2:
                flag = 1
    return flag


def _verlet(pos, vel, force, inv_mass, radius, wall_eps, n_active, start, index, eps,
            tr_start, tr_slot, ref_pos, rebuild_d2, ly, x_lo0, u_lo, x_hi, step0, dt,
            n_steps, start_mid, am1, law, eta, delta_limit, pair_force, acc, flags,
            totals, fused):
    h = 0.5 * dt
    nch = (n_active + CHUNK - 1) // CHUNK
    if not start_mid:
        for ch in numba.prange(nch):
            flags[ch] = 0
            for j in range(ch * CHUNK, min(n_active, (ch + 1) * CHUNK)):
                ax = force[j, 0] * inv_mass[j]  # same rounding as the fused kick
                ay = force[j, 1] * inv_mass[j]
                vel[j, 0] += h * ax
                vel[j, 1] += h * ay
                pos[j, 0] += dt * vel[j, 0]
                pos[j, 1] += dt * vel[j, 1]
                dx = pos[j, 0] - ref_pos[j, 0]
                dy = pos[j, 1] - ref_pos[j, 1]
                if dx * dx + dy * dy >= rebuild_d2:
                    flags[ch] = 1
        for ch in range(nch):
            if flags[ch] != 0:
                return 0, STATUS_REBUILD
    x_lo = x_lo0 + u_lo * ((step0 + 1) * dt)
    for ch in numba.prange(nch):
        row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pos, vel, radius, start, index,
                  eps, wall_eps, ly, x_lo, x_hi, u_lo, am1, law, eta, False, pair_force, force,
                  acc[ch])
    for s in range(n_steps):
        f_lo = 0.0
        p_diss = 0.0
        dmax = 0.0
        for ch in range(nch):  # chunk order: independent of the thread count
            f_lo += acc[ch, A_WALL_LO]
            p_diss += acc[ch, A_DISS]
            dmax = max(dmax, acc[ch, A_MAXDELTA])
        totals[T_WORK] += u_lo * h * (totals[T_FLO] + f_lo)
        totals[T_DISS] += h * (totals[T_PDISS] + p_diss)
        totals[T_FLO] = f_lo
        totals[T_PDISS] = p_diss
        totals[T_MAXDELTA] = max(totals[T_MAXDELTA], dmax)
        if dmax > delta_limit:
            return s, STATUS_DIVERGED
        more = s < n_steps - 1
        x_lo = x_lo0 + u_lo * ((step0 + s + 2) * dt)
        if fused:
            for c in range(nch):
                ch = nch - 1 - c
                lo = ch * CHUNK
                hi = min(n_active, lo + CHUNK)
                flags[ch] = _columns_and_drift(lo, hi, tr_start, tr_slot, pair_force, force,
                                               vel, pos, inv_mass, ref_pos, rebuild_d2, h, dt,
                                               more)
                if more:
                    row_chunk(lo, hi, pos, vel, radius, start, index, eps, wall_eps, ly, x_lo,
                              x_hi, u_lo, am1, law, eta, False, pair_force, force, acc[ch])
        else:
            for ch in numba.prange(nch):
                lo = ch * CHUNK
                flags[ch] = _columns_and_drift(lo, min(n_active, lo + CHUNK), tr_start,
                                               tr_slot, pair_force, force, vel, pos,
                                               inv_mass, ref_pos, rebuild_d2, h, dt, more)
            if more:
                for ch in numba.prange(nch):
                    row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pos, vel, radius,
                              start, index, eps, wall_eps, ly, x_lo, x_hi, u_lo, am1, law, eta,
                              False, pair_force, force, acc[ch])
        if more:
            for ch in range(nch):
                if flags[ch] != 0:
                    return s + 1, STATUS_REBUILD
    return n_steps, STATUS_DONE


verlet_kernel = kernel(_verlet)


class Diverged(RuntimeError):
    """An overlap exceeded the configured limit: the time step or the piston is
    too violent for the contact law."""


@dataclass
class Piston:
    """Left wall x_lo(t) = x0 + speed * t; right wall fixed (box.x_hi)."""

    x0: float
    speed: float = 0.0


class VelocityVerlet:
    """Drives :data:`verlet_kernel` on a :class:`~granshock_cli.md.system.System`.

    Keeps the global step counter (times are ``step * dt``, never accumulated),
    the piston work and the dashpot dissipation (trapezoid rule in time).
    """

    def __init__(self, system, dt: float, piston: Piston | None = None, eta: float = 0.0,
                 delta_limit: float = np.inf, step: int = 0):
        self.sys = system
        self.dt = float(dt)
        self.piston = piston or Piston(system.box.x_lo, 0.0)
        self.eta = float(eta)
        self.delta_limit = float(delta_limit)
        self.step = int(step)
        self.totals = np.zeros(TOTALS_WIDTH)
        self.flags = np.zeros(n_chunks(system.n), dtype=np.int64)
        self.n_active = system.n
        self.n_rows = system.n  # neighbour-list rows to build (>= n_active)
        self.mid_step = False

    def piston_position(self, step: int | None = None) -> float:
        step = self.step if step is None else step
        return self.piston.x0 + self.piston.speed * (step * self.dt)

    def prime(self) -> None:
        """Forces at the current state (call once before the first run)."""
        s = self.sys
        s.box = Box(self.piston_position(), s.box.x_hi, s.box.ly)
        summ = s.compute_forces(self.eta, self.piston.speed, stats=False, n_active=s.n)
        self.totals[T_FLO] = summ.wall_lo
        self.totals[T_PDISS] = summ.dissipation

    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps; the state ends canonical (x, v, F at one time)."""
        s = self.sys
        remaining = int(n_steps)
        while remaining > 0:
            if s.nl.n_rows < self.n_active or s.nl.n_builds == 0:
                self._rebuild()
            nl = s.nl
            fn = verlet_kernel.for_size(self.n_active)
            done, status = fn(
                s.pos, s.vel, s.force, s.inv_mass, s.radius, s.wall_eps, self.n_active,
                nl.start, nl.index, nl.eps, nl.tr_start, nl.tr_slot, nl.ref_pos,
                (0.5 * nl.skin) ** 2, s.box.ly, self.piston.x0, self.piston.speed,
                s.box.x_hi, self.step, self.dt, remaining, self.mid_step,
                s.law.alpha - 1.0, s.law.law, self.eta, self.delta_limit, s.pair_force,
                s.acc, self.flags, self.totals, fn is verlet_kernel.serial,
            )
            self.step += done
            remaining -= done
            if status == STATUS_DIVERGED:
                raise Diverged(
                    f"overlap {self.totals[T_MAXDELTA]:.4g} d exceeded the limit "
                    f"{self.delta_limit:.4g} d at step {self.step}"
                )
            self.mid_step = status == STATUS_REBUILD
            if self.mid_step:
                self._rebuild()
        s.box = Box(self.piston_position(), s.box.x_hi, s.box.ly)

    def _rebuild(self) -> None:
        self.sys.rebuild(min(self.sys.n, max(self.n_active, self.n_rows)))

    @property
    def work(self) -> float:
        """Work done by the piston on the grains since step 0 [E* d^3]."""
        return float(self.totals[T_WORK])

    @property
    def dissipated(self) -> float:
        """Energy removed by the dashpots since step 0 [E* d^3]."""
        return float(self.totals[T_DISS])

    @property
    def max_overlap(self) -> float:
        """Largest overlap any contact has had since step 0 [d]."""
        return float(self.totals[T_MAXDELTA])
