"""The bare loop: the speed limit of a velocity-Verlet step on this machine.

A plain Numba velocity Verlet over a *static* half list of a packing whose
grains are renumbered in cell order (cells of side 2 R_max + skin, column by
column in x, row by row in y within a column): no walls, no piston, no list
rebuild or rebuild check, no per-chunk bookkeeping, no thread-independence
machinery (the reactions are scattered into ``force[j]``). It is the same
Hertz law (eps_ij delta^1.5 as delta * sqrt(delta), eps_ij per listed pair)
with the minimum image in y, and the same dt and skin as the MD benchmark, so
``granshock / bare`` says how close granshock's step is to the limit of the
arithmetic and the memory traffic on the CPU it runs on.

It is a timing reference, not a simulation: without walls the outermost
grains drift off, which the static list tolerates for the benchmark's few
thousand steps (the worker reports the largest displacement against the skin).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.spatial import cKDTree

_JIT = {"cache": True, "fastmath": False, "nogil": True, "error_model": "numpy"}


def cell_order(pos: np.ndarray, radius: np.ndarray, skin: float, ly: float) -> np.ndarray:
    """The permutation that sorts the grains by cell (x column, then y row)."""
    rc = 2.0 * float(radius.max()) + skin
    x0 = float(pos[:, 0].min())
    ncx = max(1, int((float(pos[:, 0].max()) - x0) / rc))
    ncy = max(1, int(ly / rc))
    cx = np.minimum(((pos[:, 0] - x0) / rc).astype(np.int64), ncx - 1)
    cy = np.minimum((np.mod(pos[:, 1], ly) / (ly / ncy)).astype(np.int64), ncy - 1)
    return np.lexsort((pos[:, 0], cy, cx))


def half_list(pos: np.ndarray, radius: np.ndarray, skin: float, ly: float, eps_of):
    """CSR half list (j > i) of the pairs closer than R_i + R_j + skin, periodic in y.

    Returns (start, index, eps). Built with scipy's cKDTree on the y-periodic
    box, so it shares no code with granshock's neighbour list.
    """
    n = len(radius)
    y = np.mod(pos[:, 1], ly)
    lo = float(pos[:, 0].min()) - 1.0
    hi = float(pos[:, 0].max()) + 1.0
    p = np.column_stack([pos[:, 0] - lo, y])
    tree = cKDTree(p, boxsize=[2.0 * (hi - lo), ly])
    cut = 2.0 * float(radius.max()) + skin
    pairs = tree.query_pairs(cut, output_type="ndarray")
    i, j = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    dx = p[i, 0] - p[j, 0]
    dy = p[i, 1] - p[j, 1]
    dy -= ly * np.round(dy / ly)
    keep = np.hypot(dx, dy) < radius[i] + radius[j] + skin
    i, j = i[keep], j[keep]
    order = np.lexsort((j, i))
    i, j = i[order], j[order]
    start = np.zeros(n + 1, dtype=np.int64)
    np.add.at(start, i + 1, 1)
    np.cumsum(start, out=start)
    return start, j.astype(np.int64), eps_of(radius[i], radius[j])


@numba.njit(**_JIT)
def _forces(pos, radius, force, start, index, eps, ly):
    n = radius.shape[0]
    half = 0.5 * ly
    for i in range(n):
        force[i, 0] = 0.0
        force[i, 1] = 0.0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        fx = 0.0
        fy = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = xi - pos[j, 0]
            dy = yi - pos[j, 1]
            if dy > half:
                dy -= ly
            elif dy < -half:
                dy += ly
            r2 = dx * dx + dy * dy
            s = ri + radius[j]
            if r2 < s * s:
                r = math.sqrt(r2)
                d = s - r
                f = eps[k] * (d * math.sqrt(d)) / r
                fx += f * dx
                fy += f * dy
                force[j, 0] -= f * dx
                force[j, 1] -= f * dy
        force[i, 0] += fx
        force[i, 1] += fy


@numba.njit(**_JIT)
def run_steps(pos, vel, force, radius, inv_mass, start, index, eps, ly, dt, n_steps):
    """``n_steps`` velocity-Verlet steps; ``force`` must hold the forces at ``pos``."""
    n = radius.shape[0]
    h = 0.5 * dt
    for _ in range(n_steps):
        for i in range(n):
            vel[i, 0] += h * force[i, 0] * inv_mass[i]
            vel[i, 1] += h * force[i, 1] * inv_mass[i]
            pos[i, 0] += dt * vel[i, 0]
            pos[i, 1] += dt * vel[i, 1]
        _forces(pos, radius, force, start, index, eps, ly)
        for i in range(n):
            vel[i, 0] += h * force[i, 0] * inv_mass[i]
            vel[i, 1] += h * force[i, 1] * inv_mass[i]


@numba.njit(**_JIT)
def prime(pos, radius, force, start, index, eps, ly):
    _forces(pos, radius, force, start, index, eps, ly)
