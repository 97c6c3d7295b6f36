"""The chain as a one-dimensional system: grains on a line, nearest-neighbour contacts.

The ``chain`` scene is N grains on the line y = const, at rest, between two
walls normal to x. Every contact force of such a state lies along the line, so
the y velocities stay exactly 0 and the 2D equations of motion are the x
equations alone. Grains on a line keep their order: for grain i to reach grain
i + 2 the two overlaps between them would have to add up to a diameter, far
beyond the divergence guard of a run (``Plan.delta_limit`` = 0.45 d). So grain
i touches only i - 1 and i + 1, the piston only grain 0 and the far wall only
grain N - 1: no neighbour list, no cell grid, no y arithmetic.

The contact parts (md/parts.py), the wall contacts, the piston work and dissipation
(:func:`~granshock_cli.md.integrate.close_totals`), the divergence guard and
the two half kicks of a step are those of the 2D kernels
(:mod:`granshock_cli.md.forces`, :mod:`granshock_cli.md.integrate`), so the
two integrate the same equations; what differs is the rounding of the pair
force (``-eps delta^(alpha-1)`` here, ``(f / r) dx`` there) and the order of
the dissipation sum. Grains [0, n_active) are integrated, the rest stay at rest
(the activation front of a shock run).

One step is one sweep from the piston to the far wall: grain i + 1 is kicked
and drifted, the bond (i, i + 1) is evaluated at the new positions, and grain
i, whose two bonds are then known, gets its force and its second half kick.
Every kernel call starts and ends at a whole step (x, v, F at one time), so a
run split into calls, or stopped and resumed, is bit-identical. Under the
Hertz law (and any normal part :func:`~granshock_cli.md.parts.sweeps` admits)
the sweep is vectorized (~1 ns a grain-step against ~20 ns for the
2D kernels on the same chain; benchmarks/bench_scenes.py), with a dashpot too:
there the scalar sweep cost 3.2x the vectorized elastic one (13.7 against 4.3
ns, CPU time on a loaded AMD EPYC), the vectorized damped one 1.3x (5.5 ns).

Units: lengths [d], times [d sqrt(rho / E*)], forces [E* d^2].
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from granshock_cli.md.bundles import Line, Walls, law_terms
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.forces import add_terms, wall_force, wall_observables
from granshock_cli.md.grain_table import (
    G_CONTACTS,
    G_ENERGY,
    G_OVERLAP,
    G_WALL_CONTACTS,
    G_WXX,
    WIDTH,
)
from granshock_cli.md.integrate import (
    STATUS_DIVERGED,
    STATUS_DONE,
    TOTALS,
    PistonVerlet,
    Steps,
    close_totals,
)
from granshock_cli.md.jit import inline, serial
from granshock_cli.md.parts import (
    dissipates,
    lean_pull,
    line_damping,
    normal_energy,
    normal_force,
    sweeps,
)
from granshock_cli.md.system import Box, ForceSummary, grain_arrays


@inline
def bond_force(xi, vi, xj, vj, sr, eps, law):
    """The contact of grain i with its right neighbour j (x_j > x_i); ``sr`` = R_i + R_j.

    Returns (x force of j on i [E* d^2], dissipated power [E* d^3 / t], overlap
    [d]), all 0 unless the grains overlap. The law's damping part acts along
    the line, as in :func:`forces.row_forces`.
    """
    d = sr - (xj - xi)
    if d > 0.0:
        f, p = line_damping(law.damping, -normal_force(law.normal, eps, d), vi - vj)
        return f, p, d
    return 0.0, 0.0, 0.0


@inline
def _end_walls(i, n_all, grain, walls, x_lo, law, f):
    """Add the walls' forces on grain i, ``grain`` = (centre x, velocity v, radius
    r, wall prefactor eps), to ``f``: the piston (the plane ``x_lo`` now) acts on
    grain 0, the far wall on grain n_all - 1 (a line keeps its order). Returns (f,
    x force of the piston, dashpot power, largest overlap); the piston's force is
    added first, then the far wall's, as :func:`forces.wall_forces` adds them."""
    x, v, r, eps = grain
    f_lo = p = dmax = 0.0
    if i == 0:
        touch, fw, t = wall_force(x, v, r, eps, (x_lo, 1.0, walls.u_lo), law, False)
        if touch:
            f += fw
            f_lo = fw
            p += t[4]
            dmax = t[5]
    if i == n_all - 1:
        touch, fw, t = wall_force(x, v, r, eps, (walls.x_hi, -1.0, 0.0), law, False)
        if touch:
            f += fw
            p += t[4]
            dmax = max(dmax, t[5])
    return f, f_lo, p, dmax


@inline
def _grain(i, n, state, line, walls, x_lo, law, step):
    """Grain i of the sweep (any grain: the general, scalar path); ``state`` =
    (xi, vi, carry), ``step`` = (h, dt).

    Grain i is drifted (centre xi, velocity vi); grain i + 1 is kicked and
    drifted if active (the same arithmetic as integrate._kick_drift), the bond
    (i, i + 1) and the walls are evaluated, and grain i gets its force (the bond
    to its right, the walls, minus ``carry``: the force of grain i on grain
    i - 1) and its second half kick. Returns (x and v of grain i + 1, the bond's
    force on grain i, x force of the piston, dashpot power, largest overlap).

    Every array access is unconditional (the neighbour's index clamped to the
    last grain, its drift a select on scalars, its position written back even
    when unchanged): with array reads and writes inside the branches, Numba
    left an atomic incref/decref of each array per call (measured: 80 ns per
    grain, twice a step).
    """
    xi, vi, carry = state
    h, dt = step
    x, v, f, radius, inv_mass = line.x, line.v, line.f, line.radius, line.inv_mass
    n_all = radius.shape[0]
    j = i + 1
    k = min(j, n_all - 1)  # grain i + 1, or grain i itself past the last grain
    xk, vk = x[k], v[k]
    kick = vk + h * (f[k] * inv_mass[k])
    moves = j < n  # the neighbour is active (else at rest beyond the prefix)
    vj = kick if moves else vk
    xj = xk + dt * vj if moves else xk
    x[k] = xj
    sr = radius[i] + radius[k]
    eps = line.bond_eps[min(i, n_all - 2)]
    bond = p = d = 0.0
    if j < n_all:
        bond, p, d = bond_force(xi, vi, xj, vj, sr, eps, law)
    fi, f_lo, pw, dw = _end_walls(i, n_all, (xi, vi, radius[i], line.wall_eps[i]), walls, x_lo,
                                  law, bond)
    fi -= carry
    f[i] = fi
    v[i] = vi + h * (fi * inv_mass[i])
    return xj, vj, bond, f_lo, p + pw, max(d, dw)


@inline
def _sweep(lo, hi, state, line, law, step):
    """Grains [lo, hi) of the sweep, for grains that touch no wall and whose right
    neighbour is active, under a normal part with a branch-free force
    (:func:`parts.sweeps`); ``state`` = (x, v of grain lo, carry), ``step`` =
    (h, dt, delta_limit). Returns diverged.

    The arithmetic of :func:`_grain`, written so that LLVM vectorizes it: no
    branch (max(delta, 0) gives the same force, 0 apart; the damping takes the
    relative velocity only while the grains overlap, as a select), the largest
    overlap kept per bond in ``bond_max`` (a floating-point max reduction would
    not vectorize without fastmath) and the divergence test as an integer OR.
    Two things of the scalar sweep cannot stay in such a loop: the in-order sum
    of the dissipated power (a floating-point reduction) and the half-kicked
    velocity of grain hi - 1, which the sweep overwrites; so with a damping that
    dissipates, each bond's power and force go to ``bond_p`` and ``bond_f``
    (summed by :func:`_lane_sum`, read back by :func:`_resume`); without, the
    stores are not compiled. Called with ``lo`` = 1, a literal: with a runtime
    start LLVM could not bound the indices (the negative-index wraparound) and
    left it scalar.
    """
    xi, vi, carry = state
    h, dt, limit = step
    x, v, f, radius, inv_mass = line.x, line.v, line.f, line.radius, line.inv_mass
    bond_eps, bond_max, bond_f, bond_p = line.bond_eps, line.bond_max, line.bond_f, line.bond_p
    normal, damping = law.normal, law.damping
    keep = dissipates(damping)
    over = 0
    for i in range(lo, hi):
        vj = v[i + 1] + h * (f[i + 1] * inv_mass[i + 1])
        xj = x[i + 1] + dt * vj
        x[i + 1] = xj
        d = radius[i] + radius[i + 1] - (xj - xi)
        dp = max(d, 0.0)
        dv = vi - vj if d > 0.0 else 0.0
        bond, p = line_damping(damping, lean_pull(normal, bond_eps[i], dp), dv)
        if keep:
            bond_f[i] = bond
            bond_p[i] = p
        bond_max[i] = max(bond_max[i], dp)
        over |= d > limit
        fi = bond - carry
        f[i] = fi
        v[i] = vi + h * (fi * inv_mass[i])
        carry = bond
        xi = xj
        vi = vj
    return over != 0


@inline
def _resume(lo, hi, state, line, law, h):
    """(x, half-kicked v of grain hi, force of grain hi on grain hi - 1) after
    :func:`_sweep` over [lo, hi); the sweep's ``state`` as given if [lo, hi) was
    empty. Read back from memory, not carried out of the loop, so that the
    vectorized loop has no live-out recurrence: the bond is recomputed with the
    loop's arithmetic, or, with a damping that dissipates (its force took a
    velocity the sweep has since overwritten), read from ``bond_f``."""
    xi, vi, carry = state
    x, v, f, radius, inv_mass = line.x, line.v, line.f, line.radius, line.inv_mass
    bond_eps, bond_f = line.bond_eps, line.bond_f
    j = min(hi, x.shape[0] - 1)
    i = max(hi - 1, 0)
    xj = x[j]
    vj = v[j] + h * (f[j] * inv_mass[j])
    if dissipates(law.damping):
        bond = bond_f[i]
    else:
        dp = max(radius[i] + radius[j] - (xj - x[i]), 0.0)
        bond = lean_pull(law.normal, bond_eps[i], dp)
    swept = hi > lo
    return xj if swept else xi, vj if swept else vi, bond if swept else carry


@inline
def _lane_sum(a, lo, hi):
    """sum(a[lo:hi]) in 8 interleaved partial sums, added pairwise at the end.

    Not the sweep's left-to-right order (so not its bits): an in-order sum is a
    chain of dependent additions, ~4 cycles a bond, near the cost of the rest
    of the damped sweep; eight independent chains overlap (measured 0.35 ns a
    bond of the sweep's 5.5, scalar adds: LLVM did not pack them). Only the
    dissipated energy is summed here, nothing of the trajectory."""
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    i = lo
    while i + 8 <= hi:
        s0 += a[i]
        s1 += a[i + 1]
        s2 += a[i + 2]
        s3 += a[i + 3]
        s4 += a[i + 4]
        s5 += a[i + 5]
        s6 += a[i + 6]
        s7 += a[i + 7]
        i += 8
    while i < hi:
        s0 += a[i]
        i += 1
    return ((s0 + s4) + (s1 + s5)) + ((s2 + s6) + (s3 + s7))


@inline
def _fold_bond_max(tot, bond_max):
    """Fold the per-bond overlaps of a call into the running largest overlap (a
    max, exact in any order) and clear them for the next call."""
    m = tot.max_overlap
    for i in range(bond_max.shape[0]):
        m = max(m, bond_max[i])
        bond_max[i] = 0.0
    tot.max_overlap = m


@serial
def chain_verlet(line, walls, law, steps, totals):
    """Advance grains [0, steps.n_active) by ``steps.n_steps`` steps: the sweep of
    the module docstring, step after step.

    line (Line); walls (Walls): ``x_lo`` is the piston at step 0; law (Law: its
    parts decide the sweep); steps (Steps: ``start_mid``, ``rebuild_d2`` and ``runaway_d2`` are
    not used, there is no list); totals ((1,) TOTALS): updated in place, as by the 2D
    kernel (the overlaps of the vectorized bonds are folded in at the end of
    the call; the largest overlap is a max, so the value is the same). Returns
    (steps done, STATUS_DONE or STATUS_DIVERGED).

    Each step: grain 0 (the piston) in [0, head), the interior [1, last)
    (vectorized where the normal part allows it, :func:`parts.sweeps`, with or
    without damping, else :func:`_grain`), the last active grain (a neighbour at
    rest, or the far wall) in [last, n); every range may be empty, and the
    helpers that take arrays are called in loops, never under a branch of their
    own: so placed, Numba counts no references
    (with branches and early returns it left an atomic incref/decref per array
    and call, measured 85-170 ns a step). The helpers take the Line bundle and
    read its fields before their own loops: inlined, that compiled to the same
    machine code, instruction for instruction, as the arrays passed one by one.
    """
    x, v, f, inv_mass = line.x, line.v, line.f, line.inv_mass
    bond_max, bond_p = line.bond_max, line.bond_p
    n = steps.n_active
    dt = steps.dt
    h = 0.5 * dt
    tot = totals[0]
    sweep = sweeps(law.normal)
    head = min(n, 1)
    last = max(1, n - 1)
    done = 0
    status = STATUS_DONE
    while done < steps.n_steps and status == STATUS_DONE:
        x_lo = walls.x_lo + walls.u_lo * ((steps.step0 + done + 1) * dt)  # integrate._walls_at
        xi = vi = carry = f_lo = p_diss = dmax = 0.0
        over = False
        for i in range(head):  # grain 0 starts the step: first half kick and drift
            vi = v[i] + h * (f[i] * inv_mass[i])
            xi = x[i] + dt * vi
            x[i] = xi
        for i in range(head):
            xi, vi, carry, f_lo, p_diss, dmax = _grain(i, n, (xi, vi, carry), line, walls, x_lo,
                                                       law, (h, dt))
        if sweep:
            over = _sweep(1, last, (xi, vi, carry), line, law, (h, dt, steps.delta_limit))
            if dissipates(law.damping):
                p_diss += _lane_sum(bond_p, 1, last)
            xi, vi, carry = _resume(1, last, (xi, vi, carry), line, law, h)
        else:
            for i in range(1, last):
                xi, vi, carry, _, p, d = _grain(i, n, (xi, vi, carry), line, walls, x_lo, law,
                                                (h, dt))
                p_diss += p
                dmax = max(dmax, d)
        for i in range(last, n):
            xi, vi, carry, fw, p, d = _grain(i, n, (xi, vi, carry), line, walls, x_lo, law,
                                             (h, dt))
            f_lo += fw
            p_diss += p
            dmax = max(dmax, d)
        close_totals(tot, f_lo, p_diss, dmax, walls.u_lo, h)
        if over or dmax > steps.delta_limit:
            status = STATUS_DIVERGED
        else:
            done += 1
    _fold_bond_max(tot, bond_max)
    return done, status


@inline
def _add_wall(i, grain, wall, law, stats, f, tot):
    """The force of one wall, ``wall`` = (plane, normal, u_wall), on grain i,
    ``grain`` = (x, v, r, eps), into ``f``; returns (its x force, ``tot`` with its
    terms, see :func:`forces.add_terms`)."""
    x, v, r, eps = grain
    touch, fw, t = wall_force(x, v, r, eps, wall, law, stats)
    if touch:
        f[i] += fw
        return fw, add_terms(tot, t)
    return 0.0, tot


@serial
def chain_forces(line, n_active, walls, law, stats):
    """Forces on grains [0, n_active) at the current positions, into ``line.f``.

    Returns (x force of the piston on the grains, of the far wall, the terms of
    :func:`forces.add_terms`: W_xx, W_yy (0), contacts, sum of |f|, dashpot
    power, largest overlap), the statistics only with ``stats``.
    """
    x, v, f, radius, wall_eps, bond_eps = (line.x, line.v, line.f, line.radius, line.wall_eps,
                                           line.bond_eps)
    n_all = radius.shape[0]
    tot = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    carry = 0.0
    for i in range(n_active):
        bond = 0.0
        if i + 1 < n_all:
            bond, p, d = bond_force(x[i], v[i], x[i + 1], v[i + 1], radius[i] + radius[i + 1],
                                    bond_eps[i], law)
            if stats and d > 0.0:
                fm = normal_force(law.normal, bond_eps[i], d)
                tot = add_terms(tot, (bond * (x[i] - x[i + 1]), 0.0, 1.0, fm, p, d))
            else:
                tot = add_terms(tot, (0.0, 0.0, 0.0, 0.0, p, d))
        f[i] = bond - carry
        carry = bond
    f_lo = f_hi = 0.0
    if n_active > 0:  # the walls touch only the end grains (a line keeps its order)
        f_lo, tot = _add_wall(0, (x[0], v[0], radius[0], wall_eps[0]),
                              (walls.x_lo, 1.0, walls.u_lo), law, stats, f, tot)
    if n_active == n_all:
        k = n_all - 1
        f_hi, tot = _add_wall(k, (x[k], v[k], radius[k], wall_eps[k]), (walls.x_hi, -1.0, 0.0),
                              law, stats, f, tot)
    return f_lo, f_hi, tot


@inline
def _wall_row(i, x, radius, wall_eps, plane, normal, law, out):
    """A wall's contact with grain i into row i of ``out``; returns (its x force, |f|)."""
    touch, fw, fm, u, w = wall_observables(x[i], radius[i], wall_eps[i], plane, normal, law)
    if touch:
        out[i, G_ENERGY] += u
        out[i, G_WXX] += w
        out[i, G_WALL_CONTACTS] += 1.0
        return fw, fm
    return 0.0, 0.0


@serial
def chain_observables(line, walls, law, out):
    """Per-grain contact observables of all N grains, as :func:`forces.grain_observables`.

    out ((N, WIDTH) float64): the per-grain table (md/grain_table.py): on a line W_yy
    and W_xy are 0, the virial W_xx is half of each bond's r f plus the wall's
    branch from its plane. Returns (x force of the piston on the grains, of
    the far wall, bond contacts, sum of bond |f|, sum of wall |f|).
    """
    x, radius, wall_eps, bond_eps = line.x, line.radius, line.wall_eps, line.bond_eps
    n = radius.shape[0]
    for i in range(n):
        for c in range(WIDTH):
            out[i, c] = 0.0
    n_contacts = 0
    f_sum = 0.0
    for i in range(n - 1):
        r = x[i + 1] - x[i]
        d = radius[i] + radius[i + 1] - r
        if d > 0.0:
            fm = normal_force(law.normal, bond_eps[i], d)
            u = normal_energy(law.normal, 0.5 * fm, d)  # half to each grain
            w = 0.5 * fm * r
            for k in (i, i + 1):
                out[k, G_ENERGY] += u
                out[k, G_WXX] += w
                out[k, G_CONTACTS] += 1.0
                out[k, G_OVERLAP] += d
            n_contacts += 1
            f_sum += fm
    f_left, fm_left = _wall_row(0, x, radius, wall_eps, walls.x_lo, 1.0, law, out)
    f_right, fm_right = _wall_row(n - 1, x, radius, wall_eps, walls.x_hi, -1.0, law, out)
    return f_left, f_right, n_contacts, f_sum, fm_left + fm_right


@dataclass
class ChainSystem:
    """N grains on the line y = pos[0, 1], sorted by x, with the interface of
    :class:`~granshock_cli.md.system.System` that the run loop and the recorder use.

    pos, vel, force ((N, 2) float64): as in System, stored column-major so that
    the x columns the kernels read are contiguous (see :class:`Line`); the y
    columns stay as given (positions) and 0 (velocities, forces).
    radius, mass ((N,) float64) [d], [rho d^3].
    """

    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    box: Box
    law: ContactLaw
    force: np.ndarray = field(default=None)

    def __post_init__(self):
        n = grain_arrays(self, "F")
        why = not_a_line(self.pos, self.vel, self.radius)
        if why:
            raise ValueError(why)
        self.force = np.zeros((n, 2), order="F") if self.force is None else np.asfortranarray(
            self.force, dtype=np.float64)
        self.inv_mass = 1.0 / self.mass
        self.wall_eps = np.ascontiguousarray(self.law.wall_eps(self.radius))
        self.bond_eps = np.ascontiguousarray(self.law.pair_eps(self.radius[:-1],
                                                               self.radius[1:]))
        self.bond_max = np.zeros(n - 1)
        self.bond_f = np.zeros(n - 1)
        self.bond_p = np.zeros(n - 1)

    @property
    def n(self) -> int:
        return len(self.radius)

    def line(self) -> Line:
        """The arrays as the kernels take them (views of the x columns, not copies)."""
        return Line(x=self.pos[:, 0], v=self.vel[:, 0], f=self.force[:, 0], radius=self.radius,
                    inv_mass=self.inv_mass, wall_eps=self.wall_eps, bond_eps=self.bond_eps,
                    bond_max=self.bond_max, bond_f=self.bond_f, bond_p=self.bond_p)

    def walls(self, u_lo: float = 0.0) -> Walls:
        """The box as the kernels take it, the piston moving at ``u_lo`` [d / t]."""
        return Walls(x_lo=float(self.box.x_lo), x_hi=float(self.box.x_hi), u_lo=float(u_lo),
                     ly=float(self.box.ly))

    def compute_forces(self, eta: float = 0.0, u_lo: float = 0.0, stats: bool = True,
                       n_active: int | None = None) -> ForceSummary:
        """Evaluate ``self.force`` for grains ``[0, n_active)`` (default all)."""
        n_active = self.n if n_active is None else int(n_active)
        f_lo, f_hi, t = chain_forces(self.line(), n_active, self.walls(u_lo),
                                     law_terms(self.law, eta), bool(stats))
        return ForceSummary(wall_lo=float(f_lo), wall_hi=float(f_hi), virial_xx=float(t[0]),
                            virial_yy=float(t[1]), n_contacts=round(t[2]),
                            force_sum=float(t[3]), dissipation=float(t[4]),
                            max_overlap=float(t[5]))

    def grain_observables(self, static=None) -> tuple[np.ndarray, tuple]:
        """Per-grain (N, WIDTH) table (md/grain_table.py) and totals, see :func:`chain_observables`.

        static: not used (the 2D system takes the rows of grains at rest from a
        list of the packing; a chain's bonds are all computed directly, ~20 us at
        N = 2000).
        """
        out = np.empty((self.n, WIDTH))
        totals = chain_observables(self.line(), self.walls(), law_terms(self.law), out)
        return out, totals

    def copy(self) -> ChainSystem:
        return replace(self, pos=self.pos.copy(order="F"), vel=self.vel.copy(order="F"),
                       force=self.force.copy(order="F"))


def not_a_line(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray) -> str | None:
    """Why grains are not a chain the 1D model integrates exactly (None if they are):
    at least two grains, one y for all, no y velocity, sorted by x."""
    if len(radius) < 2:
        return "a chain needs at least 2 grains"
    if np.any(pos[:, 1] != pos[0, 1]):
        return "the grains are not on one line y = const"
    if np.any(vel[:, 1] != 0.0):
        return "the grains have y velocities"
    if np.any(np.diff(pos[:, 0]) <= 0.0):
        return "the grains are not sorted by x"
    return None


class ChainVerlet(PistonVerlet):
    """Drives :func:`chain_verlet` on a :class:`ChainSystem`; the bookkeeping
    (steps, piston, totals, checkpoint state) is :class:`PistonVerlet`'s."""

    def run(self, n_steps: int) -> None:
        s = self.sys
        if n_steps > 0:
            steps = Steps(step0=self.step, dt=self.dt, n_steps=int(n_steps),
                          n_active=self.n_active, start_mid=False,
                          delta_limit=self.delta_limit, rebuild_d2=np.inf, runaway_d2=np.inf)
            done, status = chain_verlet(s.line(), self._walls(), law_terms(s.law, self.eta),
                                        steps, self.totals.view(TOTALS))
            self.step += done
            if status == STATUS_DIVERGED:
                raise self._diverged()
        s.box = Box(self.piston_position(), s.box.x_hi, s.box.ly)

    def rows_cover(self, n_active: int) -> bool:
        """Always: a chain's contacts are the bonds (i, i + 1), there is no list."""
        return True

    def set_rows(self, n_rows: int) -> None:
        """Nothing to build: a chain's contacts are the bonds (i, i + 1)."""
