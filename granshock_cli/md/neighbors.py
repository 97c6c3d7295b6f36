"""Cell list and Verlet neighbour list with a skin.

The list is a *half* list in CSR form: row ``i`` holds the ``j > i`` with
``|x_i - x_j| < R_i + R_j + skin`` (minimum image in y, and in z in 3D: the
cells are then boxes in x, y and z, the geometry part of md/geometry.py picked
by the period ``lz``, None in 2D), together with the pair
prefactor eps_ij, so the force loop never recomputes it. A transposed index
(for each ``j``, the slots ``k`` with ``index[k] == j``, in increasing ``k``)
lets the parallel force kernels gather the reaction forces without write
conflicts, which is what makes forces independent of the thread count. It is
made by :func:`transpose`, once per build, only when a gather pass asks for
it: the serial passes scatter the reactions and never read it, so a
one-thread run holds no transposed index (benchmarks/NOTES.md, the memory of
a 3D run).

Only rows ``i < n_rows`` are built: when particles are ordered by x and only a
prefix is being integrated (the activation front of a shock run), the rest of
the list is never needed.

The list is valid while ``2 * max|x - x_ref| + |Ly - Ly_ref| (+ |Lz - Lz_ref|) < skin`` (a pair
missing from the list was farther apart than R_i + R_j + skin at the build);
:func:`needs_rebuild` is the check, the integrators evaluate it inline.
Building counts first and fills second, so capacity is allocated exactly (with
spare room for later builds) and a list is never truncated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from granshock_cli.md.contact import pair_prefactor
from granshock_cli.md.geometry import depth, norm2, period, row, separation
from granshock_cli.md.jit import CHUNK, kernel, loop_body, serial

SPARE = 1.25  # capacity headroom so that most rebuilds reuse the arrays
# The list's integers (row offsets, neighbour indices, the transposed index): int32
# halves them (4 + 4 x capacity bytes a grain, 34 B in a 3D run: benchmarks/NOTES.md), and
# 2^31 - 1 slots is more than any box the config admits (2e7 grains) lists.
INDEX = np.int32
MAX_SLOTS = int(np.iinfo(INDEX).max)


class CellGrid(NamedTuple):
    """Uniform grid of cells of side >= the largest cutoff (a kernel bundle).

    x0 [d]: the grid's left edge; inv_wx, inv_wy, inv_wz [1 / d]: cells per unit
    length in x, y and z; ncx, ncy, ncz: cells in x, y and z (ncz = 1 in 2D; cell
    c = (cx * ncy + cy) * ncz + cz);
    start ((ncx*ncy + 1,) int64): offsets of each cell's members;
    members ((N,) int64): particle indices sorted by cell, stable;
    cell_of ((N,) int64): the cell of each particle.
    """

    x0: float
    inv_wx: float
    inv_wy: float
    inv_wz: float
    ncx: int
    ncy: int
    ncz: int
    start: np.ndarray
    members: np.ndarray
    cell_of: np.ndarray


class Scan(NamedTuple):
    """What one pass of :func:`_scan_rows` is asked to do.

    n_rows: rows [0, n_rows) are scanned; skin [d]; ly: the period in y [d];
    lz: the period in z [d] (None in 2D, see :mod:`granshock_cli.md.geometry`);
    count_only: count each row's pairs into ``start[i + 1]`` (True) or fill
    the slots from ``start[i]`` (False); pref_code, eps_const: the prefactor
    rule, see :func:`granshock_cli.md.contact.pair_prefactor`.
    """

    n_rows: int
    skin: float
    ly: float
    lz: float | None
    count_only: bool
    pref_code: int
    eps_const: float


class Rows(NamedTuple):
    """The list a scan writes: start ((N + 1,) int32) row offsets, index
    ((capacity,) int32) the neighbour j of each slot, eps ((capacity,) float64)
    its pair prefactor (see :class:`NeighborList`)."""

    start: np.ndarray
    index: np.ndarray
    eps: np.ndarray


@dataclass
class NeighborList:
    """Half Verlet list; arrays are reused across rebuilds.

    start ((n_rows+1,) int32): row offsets; ``index[start[i]:start[i+1]]`` = row i.
    index ((capacity,) int32): neighbour j > i.
    eps ((capacity,) float64): eps_ij for the slot.
    tr_start ((N+1,) int32), tr_slot ((capacity,) int32): the transposed index,
        empty until :func:`transpose` first makes it.
    ref_pos ((N, D) float64): positions at the last build [d].
    ref_ly (float): the periodic length at the last build [d].
    ref_lz (float or None): the period in z at the last build [d] (None in 2D).
    tr_build (int): the build (``n_builds``) the transposed index is of, -1: none.
    """

    skin: float
    n_rows: int
    start: np.ndarray
    index: np.ndarray
    eps: np.ndarray
    tr_start: np.ndarray
    tr_slot: np.ndarray
    ref_pos: np.ndarray
    ref_ly: float = 0.0
    n_builds: int = 0
    ref_lz: float | None = None
    tr_build: int = -1

    @property
    def n_pairs(self) -> int:
        return int(self.start[self.n_rows])


@serial
def _bin_particles(pos, n, grid, geo):
    """Fill ``grid``'s cell_of, start and members with particles [0, n) (``geo``:
    the geometry, md/geometry.py, whose type says whether pos has a z column)."""
    x0, inv_wx, inv_wy, ncx, ncy = grid.x0, grid.inv_wx, grid.inv_wy, grid.ncx, grid.ncy
    inv_wz, ncz = grid.inv_wz, grid.ncz
    cell_of, start, members = grid.cell_of, grid.start, grid.members
    ncell = ncx * ncy * ncz
    for c in range(ncell + 1):
        start[c] = 0
    for i in range(n):
        cx = int((pos[i, 0] - x0) * inv_wx)
        cx = min(max(cx, 0), ncx - 1)
        cy = int(pos[i, 1] * inv_wy)
        cy = min(max(cy, 0), ncy - 1)
        cz = int(depth(geo, pos, i) * inv_wz)
        cz = min(max(cz, 0), ncz - 1)
        c = (cx * ncy + cy) * ncz + cz
        cell_of[i] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    for i in range(n):  # increasing i: members of a cell stay in index order
        c = cell_of[i]
        members[fill[c]] = i
        fill[c] += 1


@loop_body
def _scan_chunk(lo, hi, pos, radius, grid, scan, rows):
    """Rows [lo, hi) of the half list: the j > i in the 3 x 3 (x 3 in 3D) cells
    around i's (one row of cells in a periodic direction that has fewer than 3),
    within R_i + R_j + skin.

    Called, not inlined, in the prange of :func:`_scan_rows` (it writes through
    bundle fields: see :data:`granshock_cli.md.jit.loop_body`); the bundles are
    taken apart here, before the loops.
    """
    cell_of, cstart, members = grid.cell_of, grid.start, grid.members
    ncx, ncy, ncz = grid.ncx, grid.ncy, grid.ncz
    skin, count_only = scan.skin, scan.count_only
    pref_code, eps_const = scan.pref_code, scan.eps_const
    start, index, eps = rows.start, rows.index, rows.eps
    geo = period(scan.ly, scan.lz)
    ny_scan = 3 if ncy >= 3 else 1
    nz_scan = 3 if ncz >= 3 else 1
    for i in range(lo, hi):
        p = row(geo, pos, i)
        ri = radius[i]
        c = cell_of[i]
        cxy = c // ncz
        cz = c - cxy * ncz
        cx = cxy // ncy
        cy = cxy - cx * ncy
        k = 0 if count_only else start[i]
        for dcx in range(-1, 2):
            ox = cx + dcx
            if ox < 0 or ox >= ncx:
                continue
            for dcy in range(ny_scan):
                oy = cy if ny_scan == 1 else (cy + dcy - 1) % ncy
                for dcz in range(nz_scan):
                    oz = cz if nz_scan == 1 else (cz + dcz - 1) % ncz
                    oc = (ox * ncy + oy) * ncz + oz
                    for m in range(cstart[oc], cstart[oc + 1]):
                        j = members[m]
                        if j <= i:
                            continue
                        dr = separation(geo, p, pos, j)
                        rc = ri + radius[j] + skin
                        if norm2(dr) < rc * rc:
                            if not count_only:
                                index[k] = j
                                eps[k] = pair_prefactor(ri, radius[j], pref_code, eps_const)
                            k += 1
        if count_only:
            start[i + 1] = k


def _scan_rows(pos, radius, grid, scan, rows):
    """One pass over rows [0, scan.n_rows) of the list (the count or the fill,
    see :class:`Scan`), in chunks of CHUNK rows: each row writes only its own
    slots, so the chunks run in parallel."""
    n_rows = scan.n_rows
    n_chunks = (n_rows + CHUNK - 1) // CHUNK
    for ch in numba.prange(n_chunks):
        _scan_chunk(ch * CHUNK, min(n_rows, (ch + 1) * CHUNK), pos, radius, grid, scan, rows)


_scan = kernel(_scan_rows)


@serial
def _transpose(n, n_rows, start, index, tr_start, tr_slot):
    """The transposed index of rows [0, n_rows): for each j, the slots naming it,
    in increasing slot order (the order of the force kernel's column pass)."""
    for j in range(n + 1):
        tr_start[j] = 0
    n_pairs = start[n_rows]
    for k in range(n_pairs):
        tr_start[index[k] + 1] += 1
    for j in range(n):
        tr_start[j + 1] += tr_start[j]
    fill = tr_start[:-1].copy()
    for k in range(n_pairs):  # increasing k keeps each column in slot order
        j = index[k]
        tr_slot[fill[j]] = k
        fill[j] += 1


def transpose(nl: NeighborList) -> None:
    """Make ``nl``'s transposed index of its current build, if not made yet (its
    arrays allocated on first use, grown with the list's capacity)."""
    if nl.tr_build == nl.n_builds:
        return
    n = len(nl.start) - 1
    if len(nl.tr_start) != n + 1:
        nl.tr_start = np.zeros(n + 1, dtype=INDEX)
    if len(nl.tr_slot) < len(nl.index):
        nl.tr_slot = np.empty(len(nl.index), dtype=INDEX)
    _transpose(n, nl.n_rows, nl.start, nl.index, nl.tr_start, nl.tr_slot)
    nl.tr_build = nl.n_builds


def frozen(nl: NeighborList) -> NeighborList:
    """A copy of the built list ``nl`` with only what the observables kernels read of
    it: its row offsets, and its neighbours trimmed to its pairs (no spare
    capacity, no transposed index, no reference positions, and no prefactors:
    :func:`~granshock_cli.md.forces.grain_observables` derives them from the
    radii, at records only; 48 B a sphere). For a list that is never rebuilt,
    checked or gathered: a shock run's list of the untouched packing."""
    n_pairs = nl.n_pairs
    dim = nl.ref_pos.shape[1]
    return NeighborList(
        skin=nl.skin, n_rows=nl.n_rows, start=nl.start.copy(), index=nl.index[:n_pairs].copy(),
        eps=np.empty(0), tr_start=np.empty(0, dtype=INDEX),
        tr_slot=np.empty(0, dtype=INDEX), ref_pos=np.empty((0, dim)), ref_ly=nl.ref_ly,
        n_builds=nl.n_builds, ref_lz=nl.ref_lz,
    )


def max_cutoff(radius: np.ndarray, skin: float) -> float:
    return 2.0 * float(np.max(radius)) + skin


def _cells(length: float, rc: float, name: str) -> tuple[int, float]:
    """(cells, cells per unit length) of a periodic direction of ``length`` [d]."""
    if length < 2.0 * rc:
        raise ValueError(
            f"periodic length {name} = {length:.6g} is shorter than twice the contact cutoff "
            f"{rc:.6g}: a pair would interact through two images"
        )
    nc = int(length / rc)
    if nc < 3:  # fewer than 3 cell rows would scan one cell twice
        nc = 1
    return nc, nc / length


def make_grid(pos: np.ndarray, radius: np.ndarray, skin: float, ly: float,
              lz: float | None = None) -> CellGrid:
    """Bin all particles into cells of side >= 2 R_max + skin (in x, y and, with a
    period ``lz``, z)."""
    rc = max_cutoff(radius, skin)
    ncy, inv_wy = _cells(ly, rc, "Ly")
    ncz, inv_wz = (1, 0.0) if lz is None else _cells(lz, rc, "Lz")
    n = len(radius)
    x0 = float(pos[:, 0].min())
    extent = max(float(pos[:, 0].max()) - x0, rc)
    ncx = max(1, int(extent / rc))
    grid = CellGrid(x0=x0, inv_wx=ncx / extent * (1.0 - 1e-12), inv_wy=inv_wy,
                    inv_wz=inv_wz, ncx=ncx, ncy=ncy, ncz=ncz,
                    start=np.empty(ncx * ncy * ncz + 1, dtype=np.int64),
                    members=np.empty(n, dtype=np.int64), cell_of=np.empty(n, dtype=np.int64))
    _bin_particles(pos, n, grid, period(float(ly), None if lz is None else float(lz)))
    return grid


def empty_list(n: int, skin: float, dim: int = 2) -> NeighborList:
    """An unbuilt list for ``n`` grains in ``dim`` = 2 or 3 dimensions."""
    cap = max(16, 4 * n)
    return NeighborList(
        skin=float(skin),
        n_rows=0,
        start=np.zeros(n + 1, dtype=INDEX),
        index=np.empty(cap, dtype=INDEX),
        eps=np.empty(cap, dtype=np.float64),
        tr_start=np.empty(0, dtype=INDEX),
        tr_slot=np.empty(0, dtype=INDEX),
        ref_pos=np.zeros((n, dim)),
    )


def build(
    nl: NeighborList,
    pos: np.ndarray,
    radius: np.ndarray,
    ly: float,
    law,
    n_rows: int | None = None,
    lz: float | None = None,
) -> NeighborList:
    """(Re)build ``nl`` in place for rows ``[0, n_rows)`` (default: all); ``lz``: the
    period in z of (N, 3) positions, None for (N, 2).

    ``pos`` y (and z) coordinates must lie in [0, Ly) (and [0, Lz)); callers wrap
    them first (the integrators let them drift by less than the skin between builds).
    """
    n = len(radius)
    n_rows = n if n_rows is None else int(n_rows)
    lz = None if lz is None else float(lz)
    grid = make_grid(pos, radius, nl.skin, ly, lz)
    count = Scan(n_rows=n_rows, skin=nl.skin, ly=ly, lz=lz, count_only=True,
                 pref_code=law.prefactor_code, eps_const=float(law.eps))
    start = nl.start
    start[0] = 0
    scan = _scan.for_size(n_rows)
    scan(pos, radius, grid, count, Rows(start=start, index=nl.index, eps=nl.eps))
    n_pairs = int(start[1 : n_rows + 1].sum(dtype=np.int64))
    if n_pairs > MAX_SLOTS:
        raise ValueError(f"{n_pairs} listed pairs: more than the int32 slots of a list "
                         f"({MAX_SLOTS}); use fewer grains or a smaller skin")
    np.cumsum(start[1 : n_rows + 1], dtype=INDEX, out=start[1 : n_rows + 1])
    if n_pairs > len(nl.index):
        cap = min(int(n_pairs * SPARE) + 16, MAX_SLOTS)
        nl.index = np.empty(cap, dtype=INDEX)
        nl.eps = np.empty(cap, dtype=np.float64)
    scan(pos, radius, grid, count._replace(count_only=False),
         Rows(start=start, index=nl.index, eps=nl.eps))
    start[n_rows + 1 :] = n_pairs
    nl.n_rows = n_rows
    nl.ref_pos[:] = pos
    nl.ref_ly = float(ly)
    nl.ref_lz = lz
    nl.n_builds += 1
    return nl


def needs_rebuild(nl: NeighborList, pos: np.ndarray, ly: float,
                  lz: float | None = None) -> bool:
    """True when a pair could have come within contact unseen by the list."""
    d = pos[: nl.n_rows] - nl.ref_pos[: nl.n_rows]
    dmax = math.sqrt(float(np.max(np.einsum("ij,ij->i", d, d)))) if nl.n_rows else 0.0
    strain = abs(ly - nl.ref_ly)
    if lz is not None:
        strain += abs(lz - nl.ref_lz)
    return 2.0 * dmax + strain >= nl.skin
