"""Contact forces, energies and per-grain virials.

The force evaluation is two conflict-free passes over the half list:

1. rows: for each i, the force of every listed pair on i is stored in the
   pair's slot (``pair_force[k]``) and summed into ``force[i]``, together with
   the wall forces on i;
2. columns: for each j, the stored pair forces of the slots that name j (the
   transposed index) are subtracted, in slot order.

Each pass writes only its own rows, so it can run in parallel; every sum is
formed in an order that does not depend on the thread count. Per-chunk
accumulators (``acc``, one row of :data:`ACC_WIDTH` per chunk of
:data:`~granshock_cli.md.jit.CHUNK` particles) carry wall forces and
statistics, and are added in chunk order by the caller.

Walls are the planes x = x_lo (the piston, moving at ``u_lo``) and x = x_hi;
y is periodic with period ``ly``. Units: lengths [d], forces [E* d^2],
energies [E* d^3].
"""

from __future__ import annotations

import math

import numba
import numpy as np

from granshock_cli.md.bundles import Grains, Law, PairList, Walls
from granshock_cli.md.contact import force_magnitude
from granshock_cli.md.geometry import separation
from granshock_cli.md.jit import CHUNK, inline, kernel, loop_body, serial

__all__ = ["Grains", "Law", "PairList", "Walls"]

# Columns of the per-chunk accumulator.
A_WALL_LO, A_WALL_HI, A_WXX, A_WYY, A_NCONTACT, A_FSUM, A_DISS, A_MAXDELTA = range(8)
ACC_WIDTH = 8

# The two walls; the left one is the piston. Loops over ``side`` in range(2)
# are unrolled by LLVM.
LEFT, RIGHT = 0, 1


@inline
def pair_contact(xi, yi, ri, pos, radius, j, eps, k, half, ly, law):
    """The contact of grain i (centre xi, yi, radius ri) with grain j, list slot k.

    Returns (touching, dx, dy, r2, r, delta, fm): the separation x_i - x_j with
    the minimum image in y [d], its square and length, the overlap
    R_i + R_j - r [d] and the force magnitude eps_k delta^(alpha-1) [E* d^2];
    r, delta and fm are 0 for grains apart. The test is r^2 < (R_i + R_j)^2,
    so no square root is taken for the listed pairs that do not touch.
    """
    dx, dy = separation(xi, yi, pos, j, half, ly)
    sr = ri + radius[j]
    r2 = dx * dx + dy * dy
    if r2 < sr * sr:
        r = math.sqrt(r2)
        d = sr - r
        return True, dx, dy, r2, r, d, eps[k] * force_magnitude(d, law.am1, law.exponent_code)
    return False, dx, dy, r2, 0.0, 0.0, 0.0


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
        return d, eps * force_magnitude(d, law.am1, law.exponent_code)
    return d, 0.0


@inline
def row_forces(i, g, pl, ly, law, stats):
    """Pass 1 for the pairs of row i; returns the row's contributions.

    Returns (W_xx, W_yy, contacts, sum of |f|, dashpot power, largest overlap);
    the virial and force statistics only with ``stats``. With ``eta > 0`` a
    normal dashpot acts on every overlapping pair. Sums stay in registers:
    accumulating into an array here would force a store per contact (the
    arrays may alias).
    """
    half = 0.5 * ly
    pos = g.pos
    vel = g.vel
    xi = pos[i, 0]
    yi = pos[i, 1]
    ri = g.radius[i]
    eta = law.eta
    fx = 0.0
    fy = 0.0
    wxx = 0.0
    wyy = 0.0
    ncont = 0.0
    fsum = 0.0
    diss = 0.0
    dmax = 0.0
    for k in range(pl.start[i], pl.start[i + 1]):
        j = pl.index[k]
        touch, dx, dy, r2, r, d, fm = pair_contact(xi, yi, ri, pos, g.radius, j, pl.eps, k,
                                                   half, ly, law)
        if touch:
            f = fm / r
            if eta > 0.0:
                vn = (vel[i, 0] - vel[j, 0]) * dx + (vel[i, 1] - vel[j, 1]) * dy
                f -= eta * vn / r2
                diss += eta * vn * vn / r2
            dmax = max(dmax, d)
            if stats:
                wxx += f * dx * dx
                wyy += f * dy * dy
                ncont += 1.0
                fsum += fm
            px = f * dx
            py = f * dy
            pl.pair_force[k, 0] = px
            pl.pair_force[k, 1] = py
            fx += px
            fy += py
        else:
            pl.pair_force[k, 0] = 0.0
            pl.pair_force[k, 1] = 0.0
    g.force[i, 0] = fx
    g.force[i, 1] = fy
    return wxx, wyy, ncont, fsum, diss, dmax


@inline
def wall_force(i, g, plane, normal, u_wall, law, stats):
    """Add the force of one wall (plane, inward normal, speed u_wall) to grain i.

    Returns (x force, W_xx, contacts, |f|, dashpot power, overlap), all 0
    without contact; W_xx, contacts and |f| only with ``stats``.
    """
    xi = g.pos[i, 0]
    d, fm = wall_contact(xi, g.radius[i], g.wall_eps[i], plane, normal, law)
    if d > 0.0:
        fw = normal * fm
        diss = 0.0
        if law.eta > 0.0:
            vr = g.vel[i, 0] - u_wall
            fw -= law.eta * vr
            diss = law.eta * vr * vr
        g.force[i, 0] += fw
        if stats:
            return fw, fw * (xi - plane), 1.0, fm, diss, d
        return fw, 0.0, 0.0, 0.0, diss, d
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@inline
def wall_forces(lo, hi, g, walls, law, stats):
    """Add the wall forces on grains [lo, hi) to ``force``.

    A separate loop from the pairs: with the two wall tests inside the row
    loop, LLVM generated a pair loop 1.5x slower (measured, N = 4096).
    Returns (left wall x force, right wall x force, W_xx, contacts, sum |f|,
    dashpot power, largest overlap).
    """
    wlo = 0.0
    whi = 0.0
    wxx = 0.0
    ncont = 0.0
    fsum = 0.0
    diss = 0.0
    dmax = 0.0
    for i in range(lo, hi):
        for side in range(2):
            plane, normal = wall_plane(walls, side)
            u_wall = walls.u_lo if side == LEFT else 0.0
            w = wall_force(i, g, plane, normal, u_wall, law, stats)
            if side == LEFT:
                wlo += w[0]
            else:
                whi += w[0]
            wxx += w[1]
            ncont += w[2]
            fsum += w[3]
            diss += w[4]
            dmax = max(dmax, w[5])
    return wlo, whi, wxx, ncont, fsum, diss, dmax


@loop_body
def row_chunk(lo, hi, g, pl, walls, law, stats, acc):
    """Pass 1 over rows [lo, hi) and their walls; totals go to the chunk's ``acc``."""
    wxx = 0.0
    wyy = 0.0
    ncont = 0.0
    fsum = 0.0
    diss = 0.0
    dmax = 0.0
    for i in range(lo, hi):
        r = row_forces(i, g, pl, walls.ly, law, stats)
        wxx += r[0]
        wyy += r[1]
        ncont += r[2]
        fsum += r[3]
        diss += r[4]
        dmax = max(dmax, r[5])
    w = wall_forces(lo, hi, g, walls, law, stats)
    acc[A_WALL_LO] = w[0]
    acc[A_WALL_HI] = w[1]
    acc[A_WXX] = wxx + w[2]
    acc[A_WYY] = wyy
    acc[A_NCONTACT] = ncont + w[3]
    acc[A_FSUM] = fsum + w[4]
    acc[A_DISS] = diss + w[5]
    acc[A_MAXDELTA] = max(dmax, w[6])


@inline
def column_forces(j, pl, force):
    """Pass 2 for column j: subtract the reactions stored in the slots naming j."""
    fx = force[j, 0]
    fy = force[j, 1]
    for m in range(pl.tr_start[j], pl.tr_start[j + 1]):
        k = pl.tr_slot[m]
        fx -= pl.pair_force[k, 0]
        fy -= pl.pair_force[k, 1]
    force[j, 0] = fx
    force[j, 1] = fy


@loop_body
def column_chunk(lo, hi, pl, force):
    """Pass 2 for the columns [lo, hi)."""
    for j in range(lo, hi):
        column_forces(j, pl, force)


def _compute_forces(g, pl, n_active, walls, law, stats, acc):
    n_chunks = (n_active + CHUNK - 1) // CHUNK
    for ch in numba.prange(n_chunks):
        row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), g, pl, walls, law, stats,
                  acc[ch])
    for ch in numba.prange(n_chunks):
        column_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pl, g.force)


compute_forces_kernel = kernel(_compute_forces)


@inline
def _row_observables(i, pos, radius, pl, half, ly, law, out):
    """The pairs of row i into ``out``; returns (contacts, sum of |f|)."""
    xi = pos[i, 0]
    yi = pos[i, 1]
    ri = radius[i]
    n_contacts = 0
    f_sum = 0.0
    for k in range(pl.start[i], pl.start[i + 1]):
        j = pl.index[k]
        touch, dx, dy, _, r, d, fm = pair_contact(xi, yi, ri, pos, radius, j, pl.eps, k, half,
                                                  ly, law)
        if touch:
            u = 0.5 * fm * d / law.alpha
            f = 0.5 * fm / r
            for g in (i, j):
                out[g, 0] += u
                out[g, 1] += f * dx * dx
                out[g, 2] += f * dy * dy
                out[g, 3] += f * dx * dy
                out[g, 4] += 1.0
                out[g, 6] += d
            n_contacts += 1
            f_sum += fm
    return n_contacts, f_sum


@inline
def _wall_observables(i, g, plane, normal, law, out):
    """Grain i's contact with one wall into ``out``; returns (x force on i, |f|)."""
    xi = g.pos[i, 0]
    d, fm = wall_contact(xi, g.radius[i], g.wall_eps[i], plane, normal, law)
    if d > 0.0:
        fw = normal * fm
        out[i, 0] += fm * d / law.alpha
        out[i, 1] += fw * (xi - plane)
        out[i, 5] += 1.0
        return fw, fm
    return 0.0, 0.0


@serial
def grain_observables(g, rows, tail, split, walls, law, out):
    """Per-grain contact observables (serial: called at recording times only).

    Rows ``i < split`` come from the list ``rows``, rows ``i >= split`` from
    ``tail``: a shock run passes its partial list and a list of the untouched
    packing, whose grains beyond the active rows have not moved.

    out ((N, 7) float64), columns: elastic energy (half of each pair's plus all
    of its wall contacts') [E* d^3]; virial W_xx, W_yy, W_xy (half of each
    pair's r_ij (x) f_ij, plus the wall contacts with the branch from the wall
    plane to the centre) [E* d^3]; grain-grain contacts; wall contacts; sum of
    grain-grain overlaps [d]. Returns (x force of the left wall on the grains,
    of the right wall, number of grain-grain contacts, sum of their |f|, sum of
    wall contact |f|).
    """
    n = g.radius.shape[0]
    half = 0.5 * walls.ly
    for i in range(n):
        for c in range(7):
            out[i, c] = 0.0
    f_left = 0.0
    f_right = 0.0
    n_contacts = 0
    f_sum = 0.0
    fw_sum = 0.0
    for i in range(n):
        pl = rows if i < split else tail
        nc, fs = _row_observables(i, g.pos, g.radius, pl, half, walls.ly, law, out)
        n_contacts += nc
        f_sum += fs
        for side in range(2):
            plane, normal = wall_plane(walls, side)
            fw, fm = _wall_observables(i, g, plane, normal, law, out)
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
