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

On one thread the force evaluation and the velocity-Verlet step
(:mod:`granshock_cli.md.integrate`) take a third form:
:func:`scatter_chunk` takes each pair once and subtracts its
reaction from ``force[j]`` at once, with no slot stores and no gather (the
two passes cost 1.3x a scatter loop on the same list, N = 10^4); in parallel,
rows and then :func:`column_first`, which adds in the scatter's order (the
reactions first), so the bits do not depend on the thread count. FIRE
always takes the two passes (its column pass also forms FIRE's sums), in the
same order: one order everywhere. Per-chunk
accumulators (``acc``, one row of :data:`ACC_WIDTH` per chunk of
:data:`~granshock_cli.md.jit.CHUNK` particles) carry wall forces and
statistics, and are added in chunk order by the caller.

The contact test and force of a pair (:func:`pair_contact`) and of a wall
(:func:`wall_contact`) are written once and used by the force kernel and by
the per-grain observables kernel alike. Kernels take the named bundles of
:mod:`granshock_cli.md.bundles`.

Walls are the planes x = x_lo (the piston, moving at ``u_lo``) and x = x_hi;
y is periodic with period ``ly``, and in 3D z with period ``lz``. The kernels are
compiled per dimension from this one source: the walls' ``lz`` (None in 2D)
picks the geometry part (:func:`granshock_cli.md.geometry.period`), and every
vector is a D-tuple (md/geometry.py). Units: lengths [d], forces [E* d^2],
energies [E* d^3].
"""

from __future__ import annotations

import math

import numba
import numpy as np

from granshock_cli.md.bundles import Law
from granshock_cli.md.geometry import (
    add,
    add_at,
    diag,
    norm2,
    period,
    put,
    rel_dot,
    row,
    scale,
    separation,
    sub,
    sub_at,
    with_x,
    zero,
)
from granshock_cli.md.grain_table import (
    G_CONTACTS,
    G_ENERGY,
    G_OVERLAP,
    G_WALL_CONTACTS,
    G_WXX,
    G_WXY,
    G_WXZ,
    G_WYY,
    G_WYZ,
    G_WZZ,
)
from granshock_cli.md.jit import CHUNK, inline, kernel, loop_body, serial, slot, tuple_length
from granshock_cli.md.parts import (
    dissipates,
    line_damping,
    normal_energy,
    normal_force,
    pair_damping,
    pair_eps,
)

# Columns of the per-chunk accumulator (A_WZZ: 3D only, 0 in 2D).
A_WALL_LO, A_WALL_HI, A_WXX, A_WYY, A_NCONTACT, A_FSUM, A_DISS, A_MAXDELTA, A_WZZ = range(9)
ACC_WIDTH = 9

# The two walls; the left one is the piston. Loops over ``side`` in range(2)
# are unrolled by LLVM.
LEFT, RIGHT = 0, 1


@inline
def pair_contact(gi, pos, radius, j, eps, k, geo, law):
    """The contact of grain i, ``gi`` = (centre p_i as a D-tuple, radius ri), with
    grain j, list slot k, in the geometry ``geo`` (md/geometry.py).

    Returns (touching, dr, r2, r, delta, fm): the separation x_i - x_j (a
    D-tuple) with the minimum image in the periodic directions [d], its square
    and length, the overlap R_i + R_j - r [d] and the force magnitude
    eps_k delta^(alpha-1) [E* d^2]; r, delta and fm are 0 for grains apart. The
    test is r^2 < (R_i + R_j)^2, so no square root is taken for the listed
    pairs that do not touch. Grain i's scalars come as one tuple, read once per
    row, not once per pair.
    """
    p, ri = gi
    dr = separation(geo, p, pos, j)
    sr = ri + radius[j]
    r2 = norm2(dr)
    touch = r2 < sr * sr
    r = d = fm = 0.0
    if touch:
        r = math.sqrt(r2)
        d = sr - r
        fm = normal_force(law.normal, eps[k], d)
    return touch, dr, r2, r, d, fm


@inline
def wall_plane(walls, side):
    """(x of the plane, inward normal) of the wall on ``side`` (LEFT or RIGHT)."""
    if side == LEFT:
        return walls.x_lo, 1.0
    return walls.x_hi, -1.0


@inline
def wall_contact(x, r, eps, plane, normal, law):
    """The contact of a grain (centre x, radius r, wall prefactor eps) with the wall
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
    contacts, sum of |f|, dashpot power, largest overlap), the form of one wall
    contact (:func:`wall_force`) and of the chain (md/chain.py)."""
    return (tot[0] + r[0], tot[1] + r[1], tot[2] + r[2], tot[3] + r[3], tot[4] + r[4],
            max(tot[5], r[5]))


@inline
def add_dterms(tot, r):
    """Add the contact terms ``r`` to the running ``tot`` of grains in D dimensions:
    both are (the virial's diagonal (W_xx, W_yy[, W_zz]) as a D-tuple, contacts,
    sum of |f|, dashpot power, largest overlap)."""
    return add(tot[0], r[0]), tot[1] + r[1], tot[2] + r[2], tot[3] + r[3], max(tot[4], r[4])


@inline
def no_dterms(geo):
    """The terms of :func:`add_dterms` before the first contact."""
    return zero(geo), 0.0, 0.0, 0.0, 0.0


@inline
def wall_dterms(geo, t):
    """A wall contact's terms (:func:`add_terms`' form) in :func:`add_dterms`' form:
    the walls are normal to x, so their virial is W_xx alone."""
    return with_x(zero(geo), t[0]), t[2], t[3], t[4], t[5]


@inline
def row_forces(i, g, pl, n_active, geo, law, stats, scatter):
    """The pairs of row i; returns (the force of the row's pairs on i as a D-tuple,
    the terms of :func:`add_dterms`) (the virial and force statistics only with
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
    gi = (row(geo, pos, i), radius[i])
    damping = law.damping
    fi = zero(geo)
    w = zero(geo)
    ncont = fsum = diss = dmax = 0.0
    # the list's int32 widened on load: int32 loop and index arithmetic measured 5 %
    # slower on the serial Verlet step (benchmarks/NOTES.md)
    for k in range(np.int64(start[i]), np.int64(start[i + 1])):
        j = np.int64(index[k])
        touch, dr, r2, r, d, fm = pair_contact(gi, pos, radius, j, eps, k, geo, law)
        if touch:
            # dissipates: a constant of the part's type; unguarded, the unused relative
            # velocity was measured to cost the eta = 0 step up to 4 % (0.7 % guarded)
            vn = rel_dot(vel, i, j, dr) if dissipates(damping) else 0.0
            f, diss = pair_damping(damping, fm / r, diss, vn, r2)
            dmax = max(dmax, d)
            if stats:
                w = add(w, diag(f, dr))
                ncont += 1.0
                fsum += fm
            p = scale(f, dr)
            if scatter:
                if j < n_active:
                    sub_at(force, j, p)
            else:
                put(pair_force, k, p)
            fi = add(fi, p)
        elif not scatter:
            put(pair_force, k, zero(geo))
    return fi, (w, ncont, fsum, diss, dmax)


@inline
def wall_force(x, v, r, eps, wall, law, stats):
    """The force of one wall, ``wall`` = (plane, inward normal, speed u_wall), on a
    grain (centre x, velocity v along x, radius r, wall prefactor eps).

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
    """Both walls on one grain, ``disk`` = (centre x, x velocity v, radius r, wall
    prefactor eps): returns (touching either, fx plus the left then the right wall's
    force, the walls' running x forces wlo and whi, the running terms ``tot``
    of :func:`add_dterms`). Scalars in, scalars out (see :func:`wall_force`);
    shared by :func:`wall_forces` and :func:`scatter_chunk`, so the walls add
    in the same order in both."""
    x, v, r, eps = disk
    geo = period(walls.ly, walls.lz)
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
            tot = add_dterms(tot, wall_dterms(geo, terms))
    return hit, fx, wlo, whi, tot


@inline
def wall_forces(lo, hi, g, walls, law, stats):
    """Add the wall forces on grains [lo, hi) to ``g.force``.

    A separate loop from the pairs: with the two wall tests inside the row
    loop, LLVM generated a pair loop 1.5x slower (measured, N = 4096).
    Returns (left wall x force, right wall x force, the terms of
    :func:`add_dterms`).
    """
    pos, vel, radius, wall_eps, force = g.pos, g.vel, g.radius, g.wall_eps, g.force
    wlo = whi = 0.0
    tot = no_dterms(period(walls.ly, walls.lz))
    for i in range(lo, hi):
        disk = (pos[i, 0], vel[i, 0], radius[i], wall_eps[i])
        hit, fx, wlo, whi, tot = grain_walls(disk, force[i, 0], wlo, whi, tot, walls, law, stats)
        if hit:  # rare: the store off the path of the grains away from walls
            force[i, 0] = fx
    return wlo, whi, tot


def _put_totals2(acc, rows, walls):
    w_rows, w_walls = rows[0], walls[0]
    acc[A_WXX] = w_rows[0] + w_walls[0]
    acc[A_WYY] = w_rows[1]
    acc[A_NCONTACT] = rows[1] + walls[1]
    acc[A_FSUM] = rows[2] + walls[2]
    acc[A_DISS] = rows[3] + walls[3]
    acc[A_MAXDELTA] = max(rows[4], walls[4])


def _put_totals3(acc, rows, walls):
    w_rows, w_walls = rows[0], walls[0]
    acc[A_WXX] = w_rows[0] + w_walls[0]
    acc[A_WYY] = w_rows[1]
    acc[A_WZZ] = w_rows[2]
    acc[A_NCONTACT] = rows[1] + walls[1]
    acc[A_FSUM] = rows[2] + walls[2]
    acc[A_DISS] = rows[3] + walls[3]
    acc[A_MAXDELTA] = max(rows[4], walls[4])


def _pair_virial2(out, g, f, dr):
    out[g, G_WXX] += f * dr[0] * dr[0]
    out[g, G_WYY] += f * dr[1] * dr[1]
    out[g, G_WXY] += f * dr[0] * dr[1]


def _pair_virial3(out, g, f, dr):
    out[g, G_WXX] += f * dr[0] * dr[0]
    out[g, G_WYY] += f * dr[1] * dr[1]
    out[g, G_WXY] += f * dr[0] * dr[1]
    out[g, G_WZZ] += f * dr[2] * dr[2]
    out[g, G_WXZ] += f * dr[0] * dr[2]
    out[g, G_WYZ] += f * dr[1] * dr[2]


# Compiled for the dimension of their D-tuple, as md/geometry.py's helpers.

put_totals = slot("put_totals", {2: _put_totals2, 3: _put_totals3}, """\
Write a chunk's totals into its accumulator row ``acc``: ``rows`` and
``walls``, the terms of :func:`add_dterms` of its pairs and of its walls
(the walls are normal to x: they add to W_xx only; A_WZZ in 3D only).""",
                  tuple_length(1, item=0), "a virial tuple of length")

add_pair_virial = slot("add_pair_virial", {2: _pair_virial2, 3: _pair_virial3}, """\
Add f dr (x) dr to grain g's virial columns of the per-grain table ``out``
(W_xx, W_yy, W_xy; in 3D also W_zz, W_xz, W_yz).""", tuple_length(3), "a tuple of length")


@loop_body
def row_chunk(lo, hi, g, pl, walls, law, stats, acc):
    """Pass 1 over rows [lo, hi) and their walls; totals go to the chunk's ``acc``.

    The inlined helpers take the bundles apart before their loops: the pair
    loop sees arrays and numbers only.
    """
    force = g.force
    geo = period(walls.ly, walls.lz)
    rows = no_dterms(geo)
    for i in range(lo, hi):
        fi, terms = row_forces(i, g, pl, 0, geo, law, stats, False)
        put(force, i, fi)
        rows = add_dterms(rows, terms)
    wlo, whi, w = wall_forces(lo, hi, g, walls, law, stats)
    acc[A_WALL_LO] = wlo
    acc[A_WALL_HI] = whi
    put_totals(acc, rows, w)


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
    geo = period(walls.ly, walls.lz)
    rows = no_dterms(geo)
    w = no_dterms(geo)
    wlo = whi = 0.0
    for i in range(lo, hi):
        fi, terms = row_forces(i, g, pl, n_active, geo, law, stats, True)
        rows = add_dterms(rows, terms)
        disk = (pos[i, 0], vel[i, 0], radius[i], wall_eps[i])
        _, fx, wlo, whi, w = grain_walls(disk, fi[0], wlo, whi, w, walls, law, stats)
        add_at(force, i, with_x(fi, fx))
    acc[A_WALL_LO] = wlo
    acc[A_WALL_HI] = whi
    put_totals(acc, rows, w)


@loop_body
def clear_forces(n, g, geo):
    """Zero ``g.force[:n]`` (before the chunks of :func:`scatter_chunk`)."""
    force = g.force
    for j in range(n):
        put(force, j, zero(geo))


@inline
def column_first(j, tr_start, tr_slot, pair_force, force, geo):
    """The column pass for column j: its reactions, in slot order, subtracted
    from 0, then added to the row's forces in ``force[j]``.

    The order of :func:`scatter_chunk`, so that every force evaluation (the
    packing's, FIRE's, the Verlet step's, serial or parallel) adds in one order.
    """
    c = zero(geo)
    for m in range(np.int64(tr_start[j]), np.int64(tr_start[j + 1])):
        c = sub(c, row(geo, pair_force, np.int64(tr_slot[m])))
    put(force, j, add(c, row(geo, force, j)))


@loop_body
def column_chunk(lo, hi, pl, force, geo):
    """Pass 2 for the columns [lo, hi)."""
    tr_start, tr_slot, pair_force = pl.tr_start, pl.tr_slot, pl.pair_force
    for j in range(lo, hi):
        column_first(j, tr_start, tr_slot, pair_force, force, geo)


def _compute_forces(g, pl, n_active, walls, normal, damping, stats, acc):
    """Forces on grains [0, n_active) into ``g.force``; per-chunk totals into
    ``acc`` ((n_chunks, ACC_WIDTH) float64); statistics only with ``stats``.

    The law comes as its two parts (normal, damping), put together inside the
    parallel loop: a ``prange`` loop takes a namedtuple of numbers (Numba passes
    its fields), not a namedtuple of namedtuples. The geometry part too is built
    inside the loop: a namedtuple made before it fails the parfor lowering
    (NameError on its class, numba 0.68)."""
    n_chunks = (n_active + CHUNK - 1) // CHUNK
    for ch in numba.prange(n_chunks):
        row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), g, pl, walls,
                  Law(normal=normal, damping=damping), stats, acc[ch])
    for ch in numba.prange(n_chunks):
        column_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pl, g.force,
                     period(walls.ly, walls.lz))


compute_forces_kernel = kernel(_compute_forces)


@serial
def scatter_forces_kernel(g, pl, n_active, walls, normal, damping, stats, acc):
    """:func:`_compute_forces` on one thread: each pair once, its reaction
    scattered (:func:`scatter_chunk`), in chunk order. The same bits as the two
    passes (scatter_chunk's docstring), and it reads neither the pair-force
    slots nor the transposed index, so a one-thread system never allocates them."""
    n_chunks = (n_active + CHUNK - 1) // CHUNK
    law = Law(normal=normal, damping=damping)
    clear_forces(n_active, g, period(walls.ly, walls.lz))
    for ch in range(n_chunks):
        lo = ch * CHUNK
        scatter_chunk((lo, min(n_active, lo + CHUNK), n_active), g, pl, walls, law, stats,
                      acc[ch])


@inline
def record_slot(eps, k, one, law, radius, i, j):
    """(array, slot) holding eps_ij of list slot k (pair i, j) for :func:`pair_contact`:
    the list's own, or for a list that keeps no prefactors (``eps`` empty: a
    frozen list, :func:`granshock_cli.md.neighbors.frozen`) the scratch ``one``
    ((1,) float64) with eps_ij derived from the radii as the list's scan stores
    it (:func:`~granshock_cli.md.parts.pair_eps`: the same bits). Record kernels only."""
    if k < eps.shape[0]:
        return eps, k
    one[0] = pair_eps(law.normal, radius[i], radius[j])
    return one, 0


@inline
def _row_observables(i, grains, pl, geo, law, out, one):
    """The pairs of row i (of the list ``pl``) into ``out``; returns (contacts,
    sum of |f|). Serial, at recording times: the bundles are read per row.

    one ((1,) float64): scratch for a list that keeps no prefactors (see
    :func:`record_slot`).
    """
    pos, radius = grains.pos, grains.radius
    start, index, eps = pl.start, pl.index, pl.eps
    gi = (row(geo, pos, i), radius[i])
    n_contacts = 0
    f_sum = 0.0
    for k in range(np.int64(start[i]), np.int64(start[i + 1])):
        j = np.int64(index[k])  # the list's int32, widened: (i, j) is iterated below
        arr, slot_k = record_slot(eps, k, one, law, radius, i, j)
        touch, dr, _, r, d, fm = pair_contact(gi, pos, radius, j, arr, slot_k, geo, law)
        if touch:
            u = normal_energy(law.normal, 0.5 * fm, d)  # half to each grain
            f = 0.5 * fm / r
            for g in (i, j):
                out[g, G_ENERGY] += u
                add_pair_virial(out, g, f, dr)
                out[g, G_CONTACTS] += 1.0
                out[g, G_OVERLAP] += d
            n_contacts += 1
            f_sum += fm
    return n_contacts, f_sum


@inline
def wall_observables(x, r, eps, plane, normal, law):
    """One wall contact of a grain (scalars in and out, see :func:`wall_force`).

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
    packing, whose grains beyond the active rows have not moved. A ``tail``
    without prefactors (a frozen list: ``eps`` empty) has them derived from the
    radii.

    out ((N, WIDTH) float64 in 2D, (N, WIDTH_3D) in 3D): the per-grain table, its
    columns named in :mod:`granshock_cli.md.grain_table`. Returns (x force of the
    left wall on the grains, of the right wall, number of grain-grain contacts,
    sum of their |f|, sum of wall contact |f|).
    """
    pos, radius, wall_eps = g.pos, g.radius, g.wall_eps  # once: see row_chunk
    n = radius.shape[0]
    out[:, :] = 0.0
    f_left = 0.0
    f_right = 0.0
    n_contacts = 0
    f_sum = 0.0
    fw_sum = 0.0
    geo = period(walls.ly, walls.lz)
    one = np.empty(1)
    for i in range(n):
        if i < split:
            nc, fs = _row_observables(i, g, rows, geo, law, out, one)
        else:
            nc, fs = _row_observables(i, g, tail, geo, law, out, one)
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
