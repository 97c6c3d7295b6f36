"""Contact forces, energies and per-grain virials.

The force evaluation is two conflict-free passes over the half list:

1. rows: for each i, the force of every listed pair on i is stored in the
   pair's slot (``pair_force[k]``) and summed into ``force[i]``, together with
   the wall forces on i;
2. columns: for each j, the stored pair forces of the slots that name j (the
   transposed index) are subtracted from 0, in slot order, and the row's
   force is added (:func:`column_first`).

Each pass writes only its own rows, so it can run in parallel; every sum is
formed in an order that does not depend on the thread count.

The velocity-Verlet step has a third form (:mod:`granshock_cli.md.integrate`):
on one thread, :func:`scatter_chunk` takes each pair once and subtracts its
reaction from ``force[j]`` at once, with no slot stores and no gather (the
two passes cost 1.3x a scatter loop on the same list, N = 10^4); in parallel,
rows and then :func:`column_first`, which adds in the scatter's order (the
reactions first), so the step's bits do not depend on the thread count. The
force evaluation of a packing and FIRE use the same column pass: one order
everywhere. Per-chunk
accumulators (``acc``, one row of :data:`ACC_WIDTH` per chunk of
:data:`~granshock_cli.md.jit.CHUNK` particles) carry wall forces and
statistics, and are added in chunk order by the caller.

The contact test and force of a pair (:func:`pair_contact`) and of a wall
(:func:`wall_contact`) are written once and used by the force kernel and by
the per-grain observables kernel alike. Kernels take the named bundles of
:mod:`granshock_cli.md.bundles`.

Walls are the planes x = x_lo (the piston, moving at ``u_lo``) and x = x_hi;
y is periodic with period ``ly``. Units: lengths [d], forces [E* d^2],
energies [E* d^3].
"""

from __future__ import annotations

import math

import numba
import numpy as np

from granshock_cli.md.bundles import Law
from granshock_cli.md.geometry import separation
from granshock_cli.md.grain_table import (
    G_CONTACTS,
    G_ENERGY,
    G_OVERLAP,
    G_WALL_CONTACTS,
    G_WXX,
    G_WXY,
    G_WYY,
    WIDTH,
)
from granshock_cli.md.jit import CHUNK, inline, kernel, loop_body, serial
from granshock_cli.md.parts import line_damping, normal_energy, normal_force, pair_damping

# Columns of the per-chunk accumulator.
A_WALL_LO, A_WALL_HI, A_WXX, A_WYY, A_NCONTACT, A_FSUM, A_DISS, A_MAXDELTA = range(8)
ACC_WIDTH = 8

# The two walls; the left one is the piston. Loops over ``side`` in range(2)
# are unrolled by LLVM.
LEFT, RIGHT = 0, 1


@inline
def pair_contact(gi, pos, radius, j, eps, k, period, law):
    """The contact of grain i, ``gi`` = (centre xi, yi, radius ri), with grain j,
    list slot k; ``period`` = (half, ly), the period in y and its half [d].

    Returns (touching, dx, dy, r2, r, delta, fm): the separation x_i - x_j with
    the minimum image in y [d], its square and length, the overlap
    R_i + R_j - r [d] and the force magnitude eps_k delta^(alpha-1) [E* d^2];
    r, delta and fm are 0 for grains apart. The test is r^2 < (R_i + R_j)^2,
    so no square root is taken for the listed pairs that do not touch. Grain
    i's scalars come as one tuple, read once per row, not once per pair.
    """
    xi, yi, ri = gi
    half, ly = period
    dx, dy = separation(xi, yi, pos, j, half, ly)
    sr = ri + radius[j]
    r2 = dx * dx + dy * dy
    touch = r2 < sr * sr
    r = d = fm = 0.0
    if touch:
        r = math.sqrt(r2)
        d = sr - r
        fm = normal_force(law.normal, eps[k], d)
    return touch, dx, dy, r2, r, d, fm


@inline
def wall_plane(walls, side):
    """(x of the plane, inward normal) of the wall on ``side`` (LEFT or RIGHT)."""
    if side == LEFT:
        return walls.x_lo, 1.0
    return walls.x_hi, -1.0


@inline
def wall_contact(x, r, eps, plane, normal, law):
    """The contact of a disk (centre x, radius r, wall prefactor eps) with the wall
    x = plane whose inward normal is ``normal`` (+1 left, -1 right).

    Returns (delta, fm): the overlap r - normal (x - plane) [d] and the force
    magnitude [E* d^2], 0 unless delta > 0.
    """
    d = r - normal * (x - plane)
    if d > 0.0:
        return d, normal_force(law.normal, eps, d)
    return d, 0.0


@inline
def add_terms(tot, r):
    """Add the contact terms ``r`` to the running ``tot``: both are (W_xx, W_yy,
    contacts, sum of |f|, dashpot power, largest overlap)."""
    return (tot[0] + r[0], tot[1] + r[1], tot[2] + r[2], tot[3] + r[3], tot[4] + r[4],
            max(tot[5], r[5]))


@inline
def row_forces(i, g, pl, n_active, ly, law, stats, scatter):
    """The pairs of row i; returns (x force, y force) of the row's pairs on i and
    the terms of :func:`add_terms` (the virial and force statistics only with
    ``stats``).

    g (Grains) and pl (PairList) are taken apart here, once per row before the
    pair loop, never inside it (see :mod:`granshock_cli.md.bundles`). The
    reaction of each pair on its j goes to its slot ``pair_force[k]`` (the
    column pass gathers it), or with ``scatter`` (a literal: the other branch
    is compiled out) is subtracted from ``force[j]`` at once if j < n_active
    (the serial Verlet pass, :func:`scatter_chunk`). The law's damping part
    acts on every overlapping pair. The row's sums stay in registers:
    accumulating into ``force[i]`` here would force a store per contact (the
    arrays may alias).
    """
    pos, vel, radius, force = g.pos, g.vel, g.radius, g.force
    start, index, eps, pair_force = pl.start, pl.index, pl.eps, pl.pair_force
    period = (0.5 * ly, ly)
    gi = (pos[i, 0], pos[i, 1], radius[i])
    damping = law.damping
    fx = fy = 0.0
    wxx = wyy = ncont = fsum = diss = dmax = 0.0
    for k in range(start[i], start[i + 1]):
        j = index[k]
        touch, dx, dy, r2, r, d, fm = pair_contact(gi, pos, radius, j, eps, k, period, law)
        if touch:
            # unused, and so not compiled, without damping
            vn = (vel[i, 0] - vel[j, 0]) * dx + (vel[i, 1] - vel[j, 1]) * dy
            f, diss = pair_damping(damping, fm / r, diss, vn, r2)
            dmax = max(dmax, d)
            if stats:
                wxx += f * dx * dx
                wyy += f * dy * dy
                ncont += 1.0
                fsum += fm
            px = f * dx
            py = f * dy
            if scatter:
                if j < n_active:
                    force[j, 0] -= px
                    force[j, 1] -= py
            else:
                pair_force[k, 0] = px
                pair_force[k, 1] = py
            fx += px
            fy += py
        elif not scatter:
            pair_force[k, 0] = 0.0
            pair_force[k, 1] = 0.0
    return fx, fy, (wxx, wyy, ncont, fsum, diss, dmax)


@inline
def wall_force(x, v, r, eps, wall, law, stats):
    """The force of one wall, ``wall`` = (plane, inward normal, speed u_wall), on a
    disk (centre x, velocity v along x, radius r, wall prefactor eps).

    Returns (touching, x force, the terms of :func:`add_terms`), all 0 without
    contact; W_xx, contacts and |f| only with ``stats``. Scalars in, scalars
    out: an inlined helper that reads or writes an array only inside a branch
    left an atomic incref/decref of that array per call, which Numba's
    reference-count pruning does not pair (measured at N = 10^4: the serial
    force pass took 765 us instead of 315).
    """
    plane, normal, u_wall = wall
    d, fm = wall_contact(x, r, eps, plane, normal, law)
    touch = d > 0.0
    fw = wxx = ncont = diss = overlap = 0.0
    if touch:
        fw, diss = line_damping(law.damping, normal * fm, v - u_wall)
        overlap = d
        if stats:
            wxx = fw * (x - plane)
            ncont = 1.0
    if not (touch and stats):
        fm = 0.0
    return touch, fw, (wxx, 0.0, ncont, fm, diss, overlap)


@inline
def grain_walls(disk, fx, wlo, whi, tot, walls, law, stats):
    """Both walls on one disk, ``disk`` = (centre x, x velocity v, radius r, wall
    prefactor eps): returns (touching either, fx plus the left then the right wall's
    force, the walls' running x forces wlo and whi, the running terms ``tot``
    of :func:`add_terms`). Scalars in, scalars out (see :func:`wall_force`);
    shared by :func:`wall_forces` and :func:`scatter_chunk`, so the walls add
    in the same order in both."""
    x, v, r, eps = disk
    hit = False
    for side in range(2):
        plane, normal = wall_plane(walls, side)
        u_wall = walls.u_lo if side == LEFT else 0.0
        touch, fw, terms = wall_force(x, v, r, eps, (plane, normal, u_wall), law, stats)
        if touch:
            hit = True
            fx += fw
            if side == LEFT:
                wlo += fw
            else:
                whi += fw
            tot = add_terms(tot, terms)
    return hit, fx, wlo, whi, tot


@inline
def wall_forces(lo, hi, g, walls, law, stats):
    """Add the wall forces on grains [lo, hi) to ``g.force``.

    A separate loop from the pairs: with the two wall tests inside the row
    loop, LLVM generated a pair loop 1.5x slower (measured, N = 4096).
    Returns (left wall x force, right wall x force, the terms of
    :func:`add_terms`).
    """
    pos, vel, radius, wall_eps, force = g.pos, g.vel, g.radius, g.wall_eps, g.force
    wlo = whi = 0.0
    tot = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for i in range(lo, hi):
        disk = (pos[i, 0], vel[i, 0], radius[i], wall_eps[i])
        hit, fx, wlo, whi, tot = grain_walls(disk, force[i, 0], wlo, whi, tot, walls, law, stats)
        if hit:  # rare: the store off the path of the grains away from walls
            force[i, 0] = fx
    return wlo, whi, tot


@loop_body
def row_chunk(lo, hi, g, pl, walls, law, stats, acc):
    """Pass 1 over rows [lo, hi) and their walls; totals go to the chunk's ``acc``.

    The inlined helpers take the bundles apart before their loops: the pair
    loop sees arrays and numbers only.
    """
    force = g.force
    rows = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for i in range(lo, hi):
        fx, fy, terms = row_forces(i, g, pl, 0, walls.ly, law, stats, False)
        force[i, 0] = fx
        force[i, 1] = fy
        rows = add_terms(rows, terms)
    wlo, whi, w = wall_forces(lo, hi, g, walls, law, stats)
    acc[A_WALL_LO] = wlo
    acc[A_WALL_HI] = whi
    acc[A_WXX] = rows[0] + w[0]
    acc[A_WYY] = rows[1]  # the walls are normal to x
    acc[A_NCONTACT] = rows[2] + w[2]
    acc[A_FSUM] = rows[3] + w[3]
    acc[A_DISS] = rows[4] + w[4]
    acc[A_MAXDELTA] = max(rows[5], w[5])


@loop_body
def scatter_chunk(span, g, pl, walls, law, stats, acc):
    """The serial force pass over rows [lo, hi), ``span`` = (lo, hi, n_active):
    each pair once, its reaction subtracted from ``force[j]`` at once if
    j < n_active (no pair-force slots, no column pass).

    ``force[:n_active]`` must be zero before the first chunk, and the chunks
    taken in increasing order. Grain i then ends with (its reactions, in slot
    order, subtracted from 0) + ((its row's sum + its left wall) + its right
    wall): the same operations in the same order as :func:`row_chunk` followed
    by :func:`column_first`, so the serial and the parallel Verlet step give
    the same bits. The chunk's totals go to ``acc`` as in :func:`row_chunk`.
    """
    lo, hi, n_active = span
    pos, vel, radius, wall_eps, force = g.pos, g.vel, g.radius, g.wall_eps, g.force
    rows = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    w = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    wlo = whi = 0.0
    for i in range(lo, hi):
        fx, fy, terms = row_forces(i, g, pl, n_active, walls.ly, law, stats, True)
        rows = add_terms(rows, terms)
        disk = (pos[i, 0], vel[i, 0], radius[i], wall_eps[i])
        _, fx, wlo, whi, w = grain_walls(disk, fx, wlo, whi, w, walls, law, stats)
        force[i, 0] += fx
        force[i, 1] += fy
    acc[A_WALL_LO] = wlo
    acc[A_WALL_HI] = whi
    acc[A_WXX] = rows[0] + w[0]
    acc[A_WYY] = rows[1]
    acc[A_NCONTACT] = rows[2] + w[2]
    acc[A_FSUM] = rows[3] + w[3]
    acc[A_DISS] = rows[4] + w[4]
    acc[A_MAXDELTA] = max(rows[5], w[5])


@loop_body
def clear_forces(n, g):
    """Zero ``g.force[:n]`` (before the chunks of :func:`scatter_chunk`)."""
    force = g.force
    for j in range(n):
        force[j, 0] = 0.0
        force[j, 1] = 0.0


@inline
def column_first(j, tr_start, tr_slot, pair_force, force):
    """The column pass for column j: its reactions, in slot order, subtracted
    from 0, then added to the row's forces in ``force[j]``.

    The order of :func:`scatter_chunk`, so that every force evaluation (the
    packing's, FIRE's, the Verlet step's, serial or parallel) adds in one order.
    """
    cx = 0.0
    cy = 0.0
    for m in range(tr_start[j], tr_start[j + 1]):
        k = tr_slot[m]
        cx -= pair_force[k, 0]
        cy -= pair_force[k, 1]
    force[j, 0] = cx + force[j, 0]
    force[j, 1] = cy + force[j, 1]


@loop_body
def column_chunk(lo, hi, pl, force):
    """Pass 2 for the columns [lo, hi)."""
    tr_start, tr_slot, pair_force = pl.tr_start, pl.tr_slot, pl.pair_force
    for j in range(lo, hi):
        column_first(j, tr_start, tr_slot, pair_force, force)


def _compute_forces(g, pl, n_active, walls, normal, damping, stats, acc):
    """Forces on grains [0, n_active) into ``g.force``; per-chunk totals into
    ``acc`` ((n_chunks, ACC_WIDTH) float64); statistics only with ``stats``.

    The law comes as its two parts (normal, damping), put together inside the
    parallel loop: a ``prange`` loop takes a namedtuple of numbers (Numba passes
    its fields), not a namedtuple of namedtuples."""
    n_chunks = (n_active + CHUNK - 1) // CHUNK
    for ch in numba.prange(n_chunks):
        row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), g, pl, walls,
                  Law(normal=normal, damping=damping), stats, acc[ch])
    for ch in numba.prange(n_chunks):
        column_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pl, g.force)


compute_forces_kernel = kernel(_compute_forces)


@inline
def _row_observables(i, grains, pl, period, law, out):
    """The pairs of row i (of the list ``pl``) into ``out``; returns (contacts,
    sum of |f|). Serial, at recording times: the bundles are read per row."""
    pos, radius = grains.pos, grains.radius
    start, index, eps = pl.start, pl.index, pl.eps
    gi = (pos[i, 0], pos[i, 1], radius[i])
    n_contacts = 0
    f_sum = 0.0
    for k in range(start[i], start[i + 1]):
        j = index[k]
        touch, dx, dy, _, r, d, fm = pair_contact(gi, pos, radius, j, eps, k, period, law)
        if touch:
            u = normal_energy(law.normal, 0.5 * fm, d)  # half to each grain
            f = 0.5 * fm / r
            for g in (i, j):
                out[g, G_ENERGY] += u
                out[g, G_WXX] += f * dx * dx
                out[g, G_WYY] += f * dy * dy
                out[g, G_WXY] += f * dx * dy
                out[g, G_CONTACTS] += 1.0
                out[g, G_OVERLAP] += d
            n_contacts += 1
            f_sum += fm
    return n_contacts, f_sum


@inline
def wall_observables(x, r, eps, plane, normal, law):
    """One wall contact of a disk (scalars in and out, see :func:`wall_force`).

    Returns (touching, x force of the wall, |f|, energy, W_xx).
    """
    d, fm = wall_contact(x, r, eps, plane, normal, law)
    fw = normal * fm
    return d > 0.0, fw, fm, normal_energy(law.normal, fm, d), fw * (x - plane)


@serial
def grain_observables(g, rows, tail, split, walls, law, out):
    """Per-grain contact observables (serial: called at recording times only).

    Rows ``i < split`` come from the list ``rows``, rows ``i >= split`` from
    ``tail``: a shock run passes its partial list and a list of the untouched
    packing, whose grains beyond the active rows have not moved.

    out ((N, WIDTH) float64): the per-grain table, its columns named in
    :mod:`granshock_cli.md.grain_table`. Returns (x force of the left wall on the grains,
    of the right wall, number of grain-grain contacts, sum of their |f|, sum of
    wall contact |f|).
    """
    pos, radius, wall_eps = g.pos, g.radius, g.wall_eps  # once: see row_chunk
    n = radius.shape[0]
    half = 0.5 * walls.ly
    for i in range(n):
        for c in range(WIDTH):
            out[i, c] = 0.0
    f_left = 0.0
    f_right = 0.0
    n_contacts = 0
    f_sum = 0.0
    fw_sum = 0.0
    period = (half, walls.ly)
    for i in range(n):
        if i < split:
            nc, fs = _row_observables(i, g, rows, period, law, out)
        else:
            nc, fs = _row_observables(i, g, tail, period, law, out)
        n_contacts += nc
        f_sum += fs
        for side in range(2):
            plane, normal = wall_plane(walls, side)
            touch, fw, fm, u, w = wall_observables(pos[i, 0], radius[i], wall_eps[i], plane,
                                                    normal, law)
            if touch:
                out[i, G_ENERGY] += u
                out[i, G_WXX] += w
                out[i, G_WALL_CONTACTS] += 1.0
                if side == LEFT:
                    f_left += fw
                else:
                    f_right += fw
                fw_sum += fm
    return f_left, f_right, n_contacts, f_sum, fw_sum


@inline
def any_set(flags, n):
    """True if one of ``flags[:n]`` is non-zero (a chunk asks for a list rebuild)."""
    for ch in range(n):  # noqa: SIM110 (any() of a generator does not compile in numba)
        if flags[ch] != 0:
            return True
    return False


def n_chunks(n: int) -> int:
    return max(1, (n + CHUNK - 1) // CHUNK)


def new_acc(n: int) -> np.ndarray:
    """Per-chunk accumulator for ``n`` particles."""
    return np.zeros((n_chunks(n), ACC_WIDTH))
