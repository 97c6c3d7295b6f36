"""The contacts of a state, one row each: what a coarse-graining pass integrates.

:func:`contact_table` lists every grain-grain contact (i, j, the branch
r_ij = x_i - x_j with the minimum image in y, the force f_ij of j on i) and
every wall contact (i, -1 for the piston or -2 for the far wall, the branch
from the wall plane to the centre, the wall's force on i), in the order of
:func:`granshock_cli.md.forces.grain_observables` (the same contact test and
force law, :func:`~granshock_cli.md.forces.pair_contact` and
:func:`~granshock_cli.md.forces.wall_contact`). Elastic forces only (the
recorded virials are elastic too). Units: lengths [d], forces [E* d^2].
"""

from __future__ import annotations

import numpy as np

from granshock_cli.md.bundles import law_terms
from granshock_cli.md.forces import LEFT, pair_contact, record_slot, wall_contact, wall_plane
from granshock_cli.md.geometry import period
from granshock_cli.md.jit import serial

# Columns of the table.
C_I, C_J, C_RX, C_RY, C_FX, C_FY = range(6)
WIDTH = 6
WALL_LO, WALL_HI = -1, -2  # the j of a wall contact


@serial
def _rows(i, pos, radius, pairs, ly, law, out, n):
    """Row i's contacts from ``pairs`` = (start, index, eps, one): a list that keeps
    no prefactors has them derived (forces.record_slot, scratch ``one``)."""
    start, index, eps, one = pairs
    gi = ((pos[i, 0], pos[i, 1]), radius[i])
    for k in range(start[i], start[i + 1]):
        j = index[k]
        arr, slot_k = record_slot(eps, k, one, law, radius, i, j)
        touch, (dx, dy), _, r, _, fm = pair_contact(gi, pos, radius, j, arr, slot_k,
                                                    period(ly), law)
        if touch:
            f = fm / r
            out[n, C_I] = i
            out[n, C_J] = j
            out[n, C_RX] = dx
            out[n, C_RY] = dy
            out[n, C_FX] = f * dx
            out[n, C_FY] = f * dy
            n += 1
    return n


@serial
def _table(g, rows, tail, split, walls, law, out):
    pos, radius, wall_eps = g.pos, g.radius, g.wall_eps
    n_grains = radius.shape[0]
    n = 0
    one = np.empty(1)
    for i in range(n_grains):
        if i < split:
            n = _rows(i, pos, radius, (rows.start, rows.index, rows.eps, one), walls.ly, law,
                      out, n)
        else:
            n = _rows(i, pos, radius, (tail.start, tail.index, tail.eps, one), walls.ly, law,
                      out, n)
        for side in range(2):
            plane, normal = wall_plane(walls, side)
            d, fm = wall_contact(pos[i, 0], radius[i], wall_eps[i], plane, normal, law)
            if d > 0.0:
                out[n, C_I] = i
                out[n, C_J] = WALL_LO if side == LEFT else WALL_HI
                out[n, C_RX] = pos[i, 0] - plane
                out[n, C_RY] = 0.0
                out[n, C_FX] = normal * fm
                out[n, C_FY] = 0.0
                n += 1
    return n


def contact_table(system, static=None) -> np.ndarray:
    """The contacts of ``system`` ((n_contacts, 6): i, j, r_x, r_y, f_x, f_y).

    static: as for :meth:`System.grain_observables`, whose list choice this
    follows (call that first: it brings the list up to date).
    """
    s = system
    if s.box.lz is not None:  # its columns are the 2D branch and force
        raise ValueError("contact_table lists the contacts of disks (a 2D box)")
    tail = static if (static is not None and s.nl.n_builds > 0 and s.nl.n_rows < s.n) else s.nl
    rows, tail_list = s.pair_list(), s.pair_list(tail)
    capacity = len(rows.index) + len(tail_list.index) + 2 * s.n  # contacts <= slots
    out = np.empty((capacity, WIDTH))
    n = _table(s.grains(), rows, tail_list, s.nl.n_rows, s.walls(), law_terms(s.law), out)
    return out[:n]
