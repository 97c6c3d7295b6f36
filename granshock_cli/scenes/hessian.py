"""The exact sparse Hessian of the contact energy: one core for Newton and the moduli.

For U = eps / alpha delta^alpha per contact, with branch d = pos_i - pos_j
(minimum image in y: d_y = y_i - y_j - s Ly, s the pair's image shift),
r = |d|, n = d / r and force f, the pair's 2x2 block is
K = k n n^T - t (1 - n n^T): k = dF/ddelta = (alpha - 1) f / delta along the
normal, t = f / r the tension term across it. It enters H as c_a K_ab c_b^T
with the coefficient vectors of d on the degrees of freedom,
c_x = e_xi - e_xj and c_y = e_yi - e_yj (- s e_Ly when the box is one).
A wall is a grain of infinite radius: it adds k_w on (x_i, x_i), and the
right wall, at x = Lx, couples x_i to Lx. The enthalpy U + P Lx Ly adds P on
(Lx, Ly).

:func:`contacts` measures the geometry, :func:`assemble` builds the matrix:
:mod:`~granshock_cli.scenes.moduli` takes the exact blocks on the grains,
:mod:`~granshock_cli.scenes.newton` modifies k and t of its loose contacts
and adds the box. The order of the entries is part of the result (see
:func:`pair_entries`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

# scipy.sparse is imported in the function that uses it: a shock from a stored
# packing never does, and it is 0.3 s of every command's start-up.
if TYPE_CHECKING:
    import scipy.sparse as sp

from granshock_cli.md.system import System
from granshock_cli.scenes.packing import contact_pairs


@dataclass(frozen=True)
class Contacts:
    """The touching pairs (one row each): grains i, j; overlap delta [d]; force
    magnitude f; unit normal nvec (m, 2) along d = pos_i - pos_j; centre
    distance r [d]; image shift s of d_y (in Ly); normal stiffness
    k = dF/ddelta = (alpha - 1) f / delta."""

    i: np.ndarray
    j: np.ndarray
    delta: np.ndarray
    f: np.ndarray
    nvec: np.ndarray
    r: np.ndarray
    s: np.ndarray
    k: np.ndarray


def contacts(system: System) -> Contacts:
    """The geometry and normal stiffness of every touching pair of ``system``."""
    i, j, delta, f = contact_pairs(system)
    d = system.pos[i] - system.pos[j]
    ly = system.box.ly
    s = np.round(d[:, 1] / ly)
    d[:, 1] -= ly * s
    r = np.hypot(d[:, 0], d[:, 1])
    k = (system.law.alpha - 1.0) * f / delta
    nvec = d / r[:, None]
    return Contacts(i, j, delta, f, nvec, r, s, k)


def pair_block(k: np.ndarray, t: np.ndarray, nvec: np.ndarray, a: int, b: int) -> np.ndarray:
    """Entry (a, b) of each contact's 2x2 block K = k n n^T - t (1 - n n^T):
    normal stiffness k = dF/ddelta, tension term t = f / r [E* d]."""
    return (k + t) * nvec[:, a] * nvec[:, b] - t * (a == b)


def wall_stiffness(system: System) -> tuple[np.ndarray, np.ndarray]:
    """(grain, k_w) of every wall contact: k_w = (alpha - 1) eps_w delta^(alpha - 2)."""
    box = system.box
    x = system.pos[:, 0]
    am2 = system.law.alpha - 2.0
    grains, ks = [], []
    for d in (system.radius - (x - box.x_lo), system.radius - (box.x_hi - x)):
        touch = np.flatnonzero(d > 0.0)
        grains.append(touch)
        ks.append((system.law.alpha - 1.0) * system.wall_eps[touch] * d[touch] ** am2)
    return np.concatenate(grains), np.concatenate(ks)


def pair_entries(i, j, k, t, nvec, s=None, ly_dof: int = -1, diagonal_first: bool = False):
    """The contacts' (rows, cols, vals) lists: c_a K_ab c_b^T for a, b in x, y;
    with ``s``, c_y has the box column ``ly_dof`` with weight -s.

    The terms of a block go in product order, (i, i), (i, j), (j, i), (j, j);
    ``diagonal_first`` (grains only, no ``s``) puts them as (i, i), (j, j),
    (i, j), (j, i). The values are the same, but the order decides the last
    bits of H: scipy sums a row's duplicate entries in the order its unstable
    sort of the row leaves them. Newton keeps product order and the moduli
    diagonal-first, the orders their results were fixed with.
    """
    if diagonal_first and s is not None:
        raise ValueError("diagonal_first orders the grain terms only (no box column)")
    ones = np.ones_like(k)
    cx = [(2 * i, ones), (2 * j, -ones)]
    cy = [(2 * i + 1, ones), (2 * j + 1, -ones)]
    if s is not None:
        cy.append((np.full_like(i, ly_dof), -s))
    rows, cols, vals = [], [], []
    for a, ca in ((0, cx), (1, cy)):
        for b, cb in ((0, cx), (1, cy)):
            kab = pair_block(k, t, nvec, a, b)
            terms = [(p, wp, q, wq) for p, wp in ca for q, wq in cb]
            if diagonal_first:
                terms = [terms[m] for m in (0, 3, 1, 2)]
            for p, wp, q, wq in terms:
                rows.append(p)
                cols.append(q)
                vals.append(kab * wp * wq)
    return rows, cols, vals


def wall_entries(system: System, lx_dof: int | None = None):
    """The wall contacts' (rows, cols, vals) lists: k_w on (x_i, x_i); with
    ``lx_dof``, the right wall's couplings of x_i and Lx."""
    wg, wk = wall_stiffness(system)
    rows, cols, vals = [2 * wg], [2 * wg], [wk]
    if lx_dof is not None:
        right = system.radius[wg] > system.box.x_hi - system.pos[wg, 0]
        m = right.sum()
        rows += [2 * wg[right], np.full(m, lx_dof), np.full(m, lx_dof)]
        cols += [np.full(m, lx_dof), 2 * wg[right], np.full(m, lx_dof)]
        vals += [-wk[right], -wk[right], wk[right]]
    return rows, cols, vals


def assemble(system: System, i, j, k, t, nvec, box=None,
             diagonal_first: bool = False) -> sp.csr_matrix:
    """H of the contact energy from the pairs' blocks (k, t, nvec) and the walls.

    box None: (2N, 2N) on the grains (DOF 2i + a). box (s, P): (2N + 2, 2N + 2)
    of the enthalpy U + P Lx Ly, the box lengths Lx, Ly last, s the pairs'
    image shifts. diagonal_first: the term order, see :func:`pair_entries`.
    Units [E* d] (force per length).
    """
    import scipy.sparse as sp
    n = system.n
    lx_dof, ly_dof = 2 * n, 2 * n + 1
    shift = None if box is None else box[0]
    rows, cols, vals = pair_entries(i, j, k, t, nvec, shift, ly_dof, diagonal_first)
    walls = wall_entries(system, None if box is None else lx_dof)
    for acc, part in zip((rows, cols, vals), walls, strict=True):
        acc += part
    m = 2 * n
    if box is not None:
        rows += [np.array([lx_dof, ly_dof])]
        cols += [np.array([ly_dof, lx_dof])]
        vals += [np.array([box[1], box[1]])]
        m += 2
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m, m)
    ).tocsr()
