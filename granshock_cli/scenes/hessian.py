"""The exact sparse Hessian of the contact energy: one core for Newton and the moduli.

Grains in D = 2 or 3 dimensions between walls at x = x_lo and x_hi, periodic in
the D - 1 other directions. For U = eps / alpha delta^alpha per contact, with
branch d = pos_i - pos_j (minimum image in each periodic direction a:
d_a = a_i - a_j - s_a L_a, s_a the pair's image shift), r = |d|, n = d / r and
force f, the pair's D x D block is K = k n n^T - t (1 - n n^T):
k = dF/ddelta = (alpha - 1) f / delta along the normal, t = f / r the tension
term across it. It enters H as c_a K_ab c_b^T with the coefficient vectors of
d on the degrees of freedom, c_x = e_xi - e_xj and c_a = e_ai - e_aj
(- s_a e_La when the box is one). A wall is a grain of infinite radius: it adds
k_w on (x_i, x_i), and the right wall, at x = Lx, couples x_i to Lx. The
enthalpy U + P V (V = Lx Ly, or Lx Ly Lz) adds d^2 (P V) / dL_a dL_b.

:func:`contacts` and :func:`assemble` take a ``System`` (disks or spheres: its neighbour list's
pairs, so Newton's and the moduli's bits are those they were fixed with);
:func:`contacts_of` and :func:`assemble_terms` take plain arrays in any D, the
touching pairs found by :func:`touching_pairs`. :mod:`~granshock_cli.scenes.moduli`
takes the exact blocks on the grains, :mod:`~granshock_cli.scenes.newton` modifies
k and t of its loose contacts and adds the box. The order of the entries is part
of the result (see :func:`pair_entries`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

# scipy.sparse is imported in the function that uses it: a shock from a stored
# packing never does, and it is 0.3 s of every command's start-up.
if TYPE_CHECKING:
    import scipy.sparse as sp

    from granshock_cli.md.contact import ContactLaw

from granshock_cli.md.system import System
from granshock_cli.scenes.packing import contact_pairs


@dataclass(frozen=True)
class Contacts:
    """The touching pairs (one row each): grains i, j; overlap delta [d]; force
    magnitude f; unit normal nvec (m, D) along d = pos_i - pos_j; centre
    distance r [d]; image shifts s (m, D - 1) of d in each periodic direction
    (in its period); normal stiffness k = dF/ddelta = (alpha - 1) f / delta."""

    i: np.ndarray
    j: np.ndarray
    delta: np.ndarray
    f: np.ndarray
    nvec: np.ndarray
    r: np.ndarray
    s: np.ndarray
    k: np.ndarray


def branches(pos: np.ndarray, i: np.ndarray, j: np.ndarray, periods) -> tuple:
    """(d, s, r): the minimum-image branches d = pos_i - pos_j (m, D), their image
    shifts s (m, D - 1) and lengths r [d]; ``periods``: (Ly,) or (Ly, Lz)."""
    d = pos[i] - pos[j]
    s = np.empty((len(d), len(periods)))
    for a, length in enumerate(periods, start=1):
        s[:, a - 1] = np.round(d[:, a] / length)
        d[:, a] -= length * s[:, a - 1]
    r = np.hypot(d[:, 0], d[:, 1])
    for a in range(2, d.shape[1]):
        r = np.hypot(r, d[:, a])
    return d, s, r


def geometry(pos, i, j, delta, f, alpha: float, periods) -> Contacts:
    """The Contacts of the touching pairs (i, j) with overlaps ``delta`` and forces ``f``."""
    d, s, r = branches(pos, i, j, periods)
    k = (alpha - 1.0) * f / delta
    nvec = d / r[:, None]
    return Contacts(i, j, delta, f, nvec, r, s, k)


def contacts(system: System) -> Contacts:
    """The geometry and normal stiffness of every touching pair of ``system`` (its
    neighbour list's pairs, in their order; periodic in y, and z for spheres)."""
    i, j, delta, f = contact_pairs(system)
    return geometry(system.pos, i, j, delta, f, system.law.alpha, system.box.periods)


def touching_pairs(pos: np.ndarray, radius: np.ndarray, periods) -> tuple:
    """(i, j, delta) of every overlapping pair, i < j, sorted, for grains walled in x
    and periodic in the other directions (periods (Ly,) or (Ly, Lz)).

    scipy's cKDTree with the periodic directions as its torus (box size 0 in x:
    not periodic) finds the candidates within the largest contact distance,
    2 max(R), in O(N log N): the neighbour list is md's and 2D only, and a brute
    force pass is O(N^2) memory. Needs every period > 4 max(R) (a pair sees one
    image of the other).
    """
    from scipy.spatial import cKDTree
    pos = np.asarray(pos, dtype=np.float64)
    reach = 2.0 * float(radius.max())
    if min(periods) <= 2.0 * reach:
        raise ValueError(f"periods {tuple(periods)} must exceed twice the contact reach {reach}")
    wrapped = pos.copy()
    for a, length in enumerate(periods, start=1):
        wrapped[:, a] = np.mod(wrapped[:, a], length)
        wrapped[wrapped[:, a] >= length, a] = 0.0  # mod of a tiny negative can round to L
    tree = cKDTree(wrapped, boxsize=[0.0, *periods])
    cand = tree.query_pairs(reach, output_type="ndarray")
    cand = cand[np.lexsort((cand[:, 1], cand[:, 0]))]
    i, j = cand[:, 0].astype(np.int64), cand[:, 1].astype(np.int64)
    _, _, r = branches(pos, i, j, periods)
    delta = radius[i] + radius[j] - r
    touch = delta > 0.0
    return i[touch], j[touch], delta[touch]


def contacts_of(pos, radius, law: ContactLaw, periods) -> Contacts:
    """The Contacts of grains (pos (N, D), radius (N,)) under ``law``, from arrays."""
    i, j, delta = touching_pairs(pos, radius, periods)
    f = law.force(law.pair_eps(radius[i], radius[j]), delta)
    return geometry(pos, i, j, delta, f, law.alpha, periods)


def pair_block(k: np.ndarray, t: np.ndarray, nvec: np.ndarray, a: int, b: int) -> np.ndarray:
    """Entry (a, b) of each contact's D x D block K = k n n^T - t (1 - n n^T):
    normal stiffness k = dF/ddelta, tension term t = f / r [E* d]."""
    return (k + t) * nvec[:, a] * nvec[:, b] - t * (a == b)


def wall_terms(x, radius, wall_eps, walls, alpha: float) -> tuple:
    """(grain, k_w) of every wall contact, the left wall's first:
    k_w = (alpha - 1) eps_w delta^(alpha - 2); walls (x_lo, x_hi) [d]."""
    am2 = alpha - 2.0
    grains, ks = [], []
    for d in (radius - (x - walls[0]), radius - (walls[1] - x)):
        touch = np.flatnonzero(d > 0.0)
        grains.append(touch)
        ks.append((alpha - 1.0) * wall_eps[touch] * d[touch] ** am2)
    return np.concatenate(grains), np.concatenate(ks)


def wall_stiffness(system: System) -> tuple[np.ndarray, np.ndarray]:
    """(grain, k_w) of every wall contact of ``system``, see :func:`wall_terms`."""
    box = system.box
    return wall_terms(system.pos[:, 0], system.radius, system.wall_eps, (box.x_lo, box.x_hi),
                      system.law.alpha)


def pair_entries(i, j, k, t, nvec, s=None, period_dofs=(), diagonal_first: bool = False):
    """The contacts' (rows, cols, vals) lists: c_a K_ab c_b^T for a, b in x, y (, z),
    DOF D i + a; with ``s`` (m, D - 1), c_a has the box column ``period_dofs[a - 1]``
    with weight -s_a.

    The terms of a block go in product order, (i, i), (i, j), (j, i), (j, j);
    ``diagonal_first`` (grains only, no ``s``) puts them as (i, i), (j, j),
    (i, j), (j, i). The values are the same, but the order decides the last
    bits of H: scipy sums a row's duplicate entries in the order its unstable
    sort of the row leaves them. Newton keeps product order and the moduli
    diagonal-first, the orders their results were fixed with.
    """
    if diagonal_first and s is not None:
        raise ValueError("diagonal_first orders the grain terms only (no box column)")
    dim = nvec.shape[1]
    ones = np.ones_like(k)
    coef = [[(dim * i + a, ones), (dim * j + a, -ones)] for a in range(dim)]
    if s is not None:
        for a in range(1, dim):
            coef[a].append((np.full_like(i, period_dofs[a - 1]), -s[:, a - 1]))
    rows, cols, vals = [], [], []
    for a, ca in enumerate(coef):
        for b, cb in enumerate(coef):
            kab = pair_block(k, t, nvec, a, b)
            terms = [(p, wp, q, wq) for p, wp in ca for q, wq in cb]
            if diagonal_first:
                terms = [terms[m] for m in (0, 3, 1, 2)]
            for p, wp, q, wq in terms:
                rows.append(p)
                cols.append(q)
                vals.append(kab * wp * wq)
    return rows, cols, vals


def wall_entries(walls, dim: int, lx_dof: int | None = None):
    """The wall contacts' (rows, cols, vals) lists: k_w on (x_i, x_i); with
    ``lx_dof``, the right wall's couplings of x_i and Lx. ``walls``: (grain, k_w,
    right) with right the contacts on the wall at x_hi."""
    wg, wk, right = walls
    rows, cols, vals = [dim * wg], [dim * wg], [wk]
    if lx_dof is not None:
        m = right.sum()
        rows += [dim * wg[right], np.full(m, lx_dof), np.full(m, lx_dof)]
        cols += [np.full(m, lx_dof), dim * wg[right], np.full(m, lx_dof)]
        vals += [-wk[right], -wk[right], wk[right]]
    return rows, cols, vals


def enthalpy_entries(pressure: float, lengths, first_dof: int):
    """d^2 (P V) / dL_a dL_b (a != b) of V = prod L: P times the other lengths
    (P itself in 2D), the box DOFs from ``first_dof`` in the order of ``lengths``."""
    rows, cols, vals = [], [], []
    dim = len(lengths)
    for a in range(dim):
        for b in range(a + 1, dim):
            other = math.prod(lengths[c] for c in range(dim) if c not in (a, b))
            rows.append(np.array([first_dof + a, first_dof + b]))
            cols.append(np.array([first_dof + b, first_dof + a]))
            vals.append(np.array([pressure * other, pressure * other]))
    return rows, cols, vals


def assemble_terms(n: int, pairs, walls, box=None, diagonal_first: bool = False
                   ) -> sp.csr_matrix:
    """H of the contact energy of n grains in D dimensions, from arrays.

    pairs: (i, j, k, t, nvec) of the contacts' blocks; walls: (grain, k_w, right)
    (see :func:`wall_entries`). box None: (D N, D N) on the grains (DOF D i + a).
    box (s, P, lengths): (D N + D, D N + D) of the enthalpy U + P V, the box
    lengths (Lx, Ly[, Lz]) last, s (m, D - 1) the pairs' image shifts.
    diagonal_first: the term order, see :func:`pair_entries`. Units [E* d].
    """
    import scipy.sparse as sp
    i, j, k, t, nvec = pairs
    dim = nvec.shape[1]
    box_dofs = list(range(dim * n, dim * n + dim))
    shift = None if box is None else box[0]
    rows, cols, vals = pair_entries(i, j, k, t, nvec, shift, box_dofs[1:], diagonal_first)
    wall = wall_entries(walls, dim, None if box is None else box_dofs[0])
    for acc, part in zip((rows, cols, vals), wall, strict=True):
        acc += part
    m = dim * n
    if box is not None:
        for acc, part in zip((rows, cols, vals), enthalpy_entries(box[1], box[2], m),
                             strict=True):
            acc += part
        m += dim
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m, m)
    ).tocsr()


def assemble(system: System, i, j, k, t, nvec, box=None,
             diagonal_first: bool = False) -> sp.csr_matrix:
    """H of a ``system``'s contact energy from the pairs' blocks (k, t, nvec) and
    the walls, see :func:`assemble_terms`.

    box None: (D N, D N) on the grains. box (s, P): (D N + D, D N + D) of the
    enthalpy U + P V, the box lengths Lx, Ly (, Lz) last, s ((m,) or (m, D - 1))
    the pairs' image shifts in y (and z).
    """
    b = system.box
    wg, wk = wall_stiffness(system)
    right = system.radius[wg] > b.x_hi - system.pos[wg, 0]
    terms = None if box is None else (np.reshape(box[0], (len(i), b.dim - 1)), box[1],
                                      b.lengths)
    return assemble_terms(system.n, (i, j, k, t, nvec), (wg, wk, right), terms, diagonal_first)
