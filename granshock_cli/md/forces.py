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

from granshock_cli.md.contact import force_magnitude
from granshock_cli.md.geometry import separation
from granshock_cli.md.jit import CHUNK, inline, kernel, serial

# Columns of the per-chunk accumulator.
A_WALL_LO, A_WALL_HI, A_WXX, A_WYY, A_NCONTACT, A_FSUM, A_DISS, A_MAXDELTA = range(8)
ACC_WIDTH = 8


@inline
def row_forces(i, pos, vel, radius, start, index, eps, ly, am1, law, eta, stats, pair_force,
               force):
    """Pass 1 for the pairs of row i; returns the row's contributions.

    Returns (W_xx, W_yy, contacts, sum of |f|, dashpot power, largest overlap);
    the virial and force statistics only with ``stats``. With ``eta > 0`` a
    normal dashpot acts on every overlapping pair (velocities ``vel``). Sums
    stay in registers: accumulating into an array here would force a store
    per contact (the arrays may alias).
    """
    half = 0.5 * ly
    xi = pos[i, 0]
    yi = pos[i, 1]
    ri = radius[i]
    fx = 0.0
    fy = 0.0
    wxx = 0.0
    wyy = 0.0
    ncont = 0.0
    fsum = 0.0
    diss = 0.0
    dmax = 0.0
    for k in range(start[i], start[i + 1]):
        j = index[k]
        dx, dy = separation(xi, yi, pos, j, half, ly)
        sr = ri + radius[j]
        r2 = dx * dx + dy * dy
        if r2 < sr * sr:
            r = math.sqrt(r2)
            d = sr - r
            fm = eps[k] * force_magnitude(d, am1, law)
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
            pair_force[k, 0] = px
            pair_force[k, 1] = py
            fx += px
            fy += py
        else:
            pair_force[k, 0] = 0.0
            pair_force[k, 1] = 0.0
    force[i, 0] = fx
    force[i, 1] = fy
    return wxx, wyy, ncont, fsum, diss, dmax


@inline
def wall_forces(lo, hi, pos, vel, radius, wall_eps, x_lo, x_hi, u_lo, am1, law, eta, stats,
                force):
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
        xi = pos[i, 0]
        ri = radius[i]
        d = ri - (xi - x_lo)
        if d > 0.0:
            fm = wall_eps[i] * force_magnitude(d, am1, law)
            fw = fm
            if eta > 0.0:
                vr = vel[i, 0] - u_lo
                fw -= eta * vr
                diss += eta * vr * vr
            force[i, 0] += fw
            wlo += fw
            dmax = max(dmax, d)
            if stats:
                wxx += fw * (xi - x_lo)
                ncont += 1.0
                fsum += fm
        d = ri - (x_hi - xi)
        if d > 0.0:
            fm = wall_eps[i] * force_magnitude(d, am1, law)
            fw = fm
            if eta > 0.0:
                fw += eta * vel[i, 0]
                diss += eta * vel[i, 0] * vel[i, 0]
            force[i, 0] -= fw
            whi -= fw
            dmax = max(dmax, d)
            if stats:
                wxx += fw * (x_hi - xi)
                ncont += 1.0
                fsum += fm
    return wlo, whi, wxx, ncont, fsum, diss, dmax


@inline
def row_chunk(lo, hi, pos, vel, radius, start, index, eps, wall_eps, ly, x_lo, x_hi, u_lo,
              am1, law, eta, stats, pair_force, force, acc):
    """Pass 1 over rows [lo, hi) and their walls; totals go to the chunk's ``acc``."""
    wxx = 0.0
    wyy = 0.0
    ncont = 0.0
    fsum = 0.0
    diss = 0.0
    dmax = 0.0
    for i in range(lo, hi):
        r = row_forces(i, pos, vel, radius, start, index, eps, ly, am1, law, eta, stats,
                       pair_force, force)
        wxx += r[0]
        wyy += r[1]
        ncont += r[2]
        fsum += r[3]
        diss += r[4]
        dmax = max(dmax, r[5])
    w = wall_forces(lo, hi, pos, vel, radius, wall_eps, x_lo, x_hi, u_lo, am1, law, eta,
                    stats, force)
    acc[A_WALL_LO] = w[0]
    acc[A_WALL_HI] = w[1]
    acc[A_WXX] = wxx + w[2]
    acc[A_WYY] = wyy
    acc[A_NCONTACT] = ncont + w[3]
    acc[A_FSUM] = fsum + w[4]
    acc[A_DISS] = diss + w[5]
    acc[A_MAXDELTA] = max(dmax, w[6])


@inline
def column_forces(j, tr_start, tr_slot, pair_force, force):
    """Pass 2 for column j: subtract the reactions stored in the slots naming j."""
    fx = force[j, 0]
    fy = force[j, 1]
    for m in range(tr_start[j], tr_start[j + 1]):
        k = tr_slot[m]
        fx -= pair_force[k, 0]
        fy -= pair_force[k, 1]
    force[j, 0] = fx
    force[j, 1] = fy


def _compute_forces(pos, vel, radius, n_active, start, index, eps, tr_start, tr_slot,
                    wall_eps, ly, x_lo, x_hi, u_lo, am1, law, eta, stats, pair_force, force,
                    acc):
    n_chunks = (n_active + CHUNK - 1) // CHUNK
    for ch in numba.prange(n_chunks):
        row_chunk(ch * CHUNK, min(n_active, (ch + 1) * CHUNK), pos, vel, radius, start, index,
                  eps, wall_eps, ly, x_lo, x_hi, u_lo, am1, law, eta, stats, pair_force, force,
                  acc[ch])
    for ch in numba.prange(n_chunks):
        for j in range(ch * CHUNK, min(n_active, (ch + 1) * CHUNK)):
            column_forces(j, tr_start, tr_slot, pair_force, force)


compute_forces_kernel = kernel(_compute_forces)


@inline
def _row_observables(i, pos, radius, start, index, eps, half, ly, am1, alpha, law, out):
    """The pairs of row i into ``out``; returns (contacts, sum of |f|)."""
    xi = pos[i, 0]
    yi = pos[i, 1]
    ri = radius[i]
    n_contacts = 0
    f_sum = 0.0
    for k in range(start[i], start[i + 1]):
        j = index[k]
        dx, dy = separation(xi, yi, pos, j, half, ly)
        sr = ri + radius[j]
        r2 = dx * dx + dy * dy
        if r2 < sr * sr:
            r = math.sqrt(r2)
            d = sr - r
            fm = eps[k] * force_magnitude(d, am1, law)
            u = 0.5 * fm * d / alpha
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


@serial
def grain_observables(pos, radius, n, start, index, eps, split, start2, index2, eps2,
                      wall_eps, ly, x_lo, x_hi, alpha, law, out):
    """Per-grain contact observables (serial: called at recording times only).

    Rows ``i < split`` come from the list (start, index, eps), rows ``i >= split``
    from (start2, index2, eps2): a shock run passes its partial list and a list
    of the untouched packing, whose grains beyond the active rows have not moved.

    out ((n, 7) float64), columns: elastic energy (half of each pair's plus all
    of its wall contacts') [E* d^3]; virial W_xx, W_yy, W_xy (half of each
    pair's r_ij (x) f_ij, plus the wall contacts with the branch from the wall
    plane to the centre) [E* d^3]; grain-grain contacts; wall contacts; sum of
    grain-grain overlaps [d]. Returns (x force of the left wall on the grains,
    of the right wall, number of grain-grain contacts, sum of their |f|, sum of
    wall contact |f|).
    """
    am1 = alpha - 1.0
    half = 0.5 * ly
    for i in range(n):
        for c in range(7):
            out[i, c] = 0.0
    f_left = 0.0
    f_right = 0.0
    n_contacts = 0
    f_sum = 0.0
    fw_sum = 0.0
    for i in range(n):
        if i < split:
            nc, fs = _row_observables(i, pos, radius, start, index, eps, half, ly, am1, alpha,
                                      law, out)
        else:
            nc, fs = _row_observables(i, pos, radius, start2, index2, eps2, half, ly, am1,
                                      alpha, law, out)
        n_contacts += nc
        f_sum += fs
        xi = pos[i, 0]
        ri = radius[i]
        d = ri - (xi - x_lo)
        if d > 0.0:
            fw = wall_eps[i] * force_magnitude(d, am1, law)
            out[i, 0] += fw * d / alpha
            out[i, 1] += fw * (xi - x_lo)
            out[i, 5] += 1.0
            f_left += fw
            fw_sum += fw
        d = ri - (x_hi - xi)
        if d > 0.0:
            fw = wall_eps[i] * force_magnitude(d, am1, law)
            out[i, 0] += fw * d / alpha
            out[i, 1] += fw * (x_hi - xi)
            out[i, 5] += 1.0
            f_right -= fw
            fw_sum += fw
    return f_left, f_right, n_contacts, f_sum, fw_sum


def n_chunks(n: int) -> int:
    return max(1, (n + CHUNK - 1) // CHUNK)


def new_acc(n: int) -> np.ndarray:
    """Per-chunk accumulator for ``n`` particles."""
    return np.zeros((n_chunks(n), ACC_WIDTH))
