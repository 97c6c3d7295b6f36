"""Newton's method on the enthalpy of a packing: the end of the minimisation.

Near jamming FIRE, a first-order method, crawls: the softest modes soften as
delta0 drops and its iterations grow roughly as delta0^(-1/2) (docs/validation.md:
several 10^5 at delta0 = 1e-5, N = 10^4). The Hessian of this contact law is
exact and sparse (:mod:`granshock_cli.scenes.hessian`), so once FIRE
has found the basin, Newton's method converges quadratically whatever the
conditioning.

Variables q = (x_0, y_0, ..., x_N-1, y_N-1, Lx, Ly) in absolute coordinates
(the left wall fixed at x = 0; spheres add z_i and Lz): the box lengths enter
through the right wall (overlap r_i - (Lx - x_i)) and the periodic images
(d_y = y_i - y_j - s Ly, s the image shift of the pair; likewise z), so a pair
block K = k n n^T - (f / r)(1 - n n^T) enters H as c_a K_ab c_b^T with
c_x = e_xi - e_xj, c_y = e_yi - e_yj - s e_Ly. The enthalpy U + P V adds
d^2 (P V) / dL_a dL_b (P on (Lx, Ly) in 2D). ``box: isotropic`` keeps one
scale factor dL = L dmu; ``fixed`` drops the box.

Rattlers (fewer than D + 1 contacts, :func:`~granshock_cli.scenes.packing.
find_rattlers`) and grains whose own D x D block is not positive definite are
unstable across their contacts while their force is not yet zero: their pair
blocks keep only the normal term, with the secant stiffness f / delta, which
closes a lone contact's overlap in one step (see :func:`hessian`).

Each step solves (H + mu D) dq = g (g = -dH/dq, the generalized forces; D the
diagonal of H, mu = MU_SHIFT) with a sparse LU; mu removes the uniform y
translation (the one exact zero mode) and the empty rows of grains with no
contact, at a relative cost of mu in the step. The step is accepted on the
residual |g|^2, which the Newton direction decreases whatever the curvature
(d|g|^2/dt = -2 |g|^2 at t = 0), halved until it does. A converged state must
be a minimum: the LU's pivots count H's negative eigenvalues (Sylvester), and
a saddle is refused. Anything else (no descent, the step cap) returns
unconverged, and the caller goes on with FIRE from the state reached, which is
never worse than where Newton started (steps are only taken when they lower
the residual).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

# scipy.sparse is imported in the functions that use it: a shock from a stored
# packing never does, and it is 0.3 s of every command's start-up.
if TYPE_CHECKING:
    import scipy.sparse as sp

from granshock_cli.md.system import Box, System
from granshock_cli.scenes.hessian import assemble, contacts, pair_block
from granshock_cli.scenes.packing import find_rattlers, min_contacts, net_force_norms

MU_SHIFT = 1e-12  # relative diagonal shift of the Newton matrix (see the module doc)
MAX_STEPS = 30  # Newton steps before giving up (measured: 3-8 from FIRE's 1e-5 state)
MAX_HALVINGS = 12  # step halvings in the line search
SADDLE_PIVOT = 1e-9  # a pivot below -this x the largest one is a negative mode


@dataclass
class NewtonResult:
    """What :func:`relax` reached: converged (both tolerances met at a minimum),
    steps, force residual (max |F_i| / mean contact force), stress error (the
    largest |sigma_aa - P| / P the box mode judges), negative modes of H at the
    end (-1: not known), why (a reason when not converged)."""

    converged: bool
    steps: int
    force_residual: float
    stress_error: float
    negative_modes: int
    why: str = ""


def _pairs(system: System):
    """Contacts (i, j, f, k, n, r, s, loose): s the y image shift of d = pos_i -
    pos_j ((m,); spheres (m, 2), y and z); loose: the pair touches a rattler (see
    :func:`hessian`)."""
    c = contacts(system)
    box = system.box
    x = system.pos[:, 0]
    walls = ((system.radius > x - box.x_lo).astype(np.int64)
             + (system.radius > box.x_hi - x).astype(np.int64))
    rattler = find_rattlers(system.n, c.i, c.j, walls, min_contacts(box.dim))
    loose = rattler | unstable_grains(system.n, c.i, c.j, c.k, c.f / c.r, c.nvec, walls)
    shift = c.s[:, 0] if box.lz is None else c.s
    return c.i, c.j, c.f, c.k, c.nvec, c.r, shift, loose[c.i] | loose[c.j]


def unstable_grains(n, i, j, k, t, nvec, walls) -> np.ndarray:
    """Grains whose own D x D block of H (the others held fixed) is not positive
    definite: a grain about to lose a contact, whose Newton step would climb."""
    if nvec.shape[1] == 3:
        return _unstable_spheres(n, i, j, k, t, nvec, walls)
    blk = np.zeros((n, 3))  # xx, yy, xy
    for a, (u, v) in enumerate(((0, 0), (1, 1), (0, 1))):
        kab = pair_block(k, t, nvec, u, v)
        blk[:, a] = np.bincount(i, kab, n) + np.bincount(j, kab, n)
    trace = blk[:, 0] + blk[:, 1]
    det = blk[:, 0] * blk[:, 1] - blk[:, 2] ** 2
    # a wall only adds to xx: a grain on a wall is as stable as its block says
    return (walls == 0) & ((det <= 0.0) | (trace <= 0.0)) | (walls > 0) & (blk[:, 1] <= 0.0)


def _unstable_spheres(n, i, j, k, t, nvec, walls) -> np.ndarray:
    """:func:`unstable_grains` for spheres: the 3x3 block's eigenvalues, those of its
    y-z block for a grain on a wall (a wall adds to xx only)."""
    blk = np.zeros((n, 3, 3))
    for u in range(3):
        for v in range(u, 3):
            kab = pair_block(k, t, nvec, u, v)
            blk[:, u, v] = blk[:, v, u] = np.bincount(i, kab, n) + np.bincount(j, kab, n)
    free = np.linalg.eigvalsh(blk)[:, 0] <= 0.0
    walled = np.linalg.eigvalsh(blk[:, 1:, 1:])[:, 0] <= 0.0
    return (walls == 0) & free | (walls > 0) & walled


def generalized_forces(system: System, pressure: float, pairs) -> np.ndarray:
    """g = -dH/dq, (D N + D,): the grains' net forces, then the box's (Lx, Ly[, Lz])."""
    n = system.n
    _, _, f, _, nvec, _, s, _ = pairs
    box = system.box
    dim = box.dim
    lengths = box.lengths
    shifts = s[:, None] if s.ndim == 1 else s  # the image shifts along y (and z)
    g = np.empty(dim * n + dim)
    g[: dim * n] = system.force.ravel()
    over = system.radius - (box.x_hi - system.pos[:, 0])
    touch = over > 0.0
    f_right = system.law.force(system.wall_eps[touch], over[touch]).sum()
    # d(P V)/dL_a = P V / L_a, the product of the other lengths in their order
    g[dim * n] = f_right - pressure * math.prod(lengths[1:])
    for a in range(1, dim):
        # dU/dL_a = sum f s_a n_a (the image's overlap grows by s_a n_a per unit of L_a)
        others = math.prod(lengths[b] for b in range(dim) if b != a)
        g[dim * n + a] = -np.sum(f * shifts[:, a - 1] * nvec[:, a]) - pressure * others
    return g


def hessian(system: System, pressure: float, pairs) -> sp.csr_matrix:
    """d^2 H / dq^2 (D N + D, D N + D), see the module doc."""
    i, j, f, k, nvec, r, s, loose = pairs
    # A rattler's contacts are unstable across their normal (the tension term
    # -f/r) while its force is not yet zero: Newton would climb to the saddle.
    # Their blocks keep the normal stiffness alone, which moves a rattler along
    # its contacts until they open (the overlap falls 3x per step at alpha =
    # 2.5); the network keeps the exact blocks, and so its quadratic convergence.
    t = np.where(loose, 0.0, f / r)
    # ... and their secant stiffness f / delta, not the tangent (alpha - 1) f /
    # delta: the step that closes a lone contact's overlap exactly, where the
    # tangent one takes a third of it per step (f ~ delta^1.5 has a root of
    # order 1.5, on which Newton's method is only linear).
    k = np.where(loose, k / (system.law.alpha - 1.0), k)
    return assemble(system, i, j, k, t, nvec, (s, pressure))


def box_map(system: System, box_mode: str) -> sp.csr_matrix:
    """T: reduced DOFs -> q (grains, then none, mu, or the D box lengths)."""
    import scipy.sparse as sp
    box = system.box
    dim = box.dim
    n2 = dim * system.n
    eye = sp.identity(n2, format="csr")
    if box_mode == "independent":
        return sp.identity(n2 + dim, format="csr")
    if box_mode == "fixed":
        return sp.vstack([eye, sp.csr_matrix((dim, n2))]).tocsr()
    col = sp.csr_matrix(np.array(box.lengths)[:, None])
    return sp.bmat([[eye, None], [None, col]]).tocsr()


def measure(system: System, pressure: float, box_mode: str):
    """(pairs, g, force residual, stress error) at the current state."""
    summ = system.compute_forces(stats=True)
    pairs = _pairs(system)
    g = generalized_forces(system, pressure, pairs)
    fmean = summ.force_sum / summ.n_contacts if summ.n_contacts else 0.0
    fmax = float(net_force_norms(system.force).max())
    residual = fmax / fmean if fmean > 0.0 else math.inf
    box = system.box
    vol = box.volume
    normal = [summ.virial_xx / vol, summ.virial_yy / vol]
    if box.lz is not None:
        normal.append(summ.virial_zz / vol)
    return pairs, g, residual, stress_error(normal, pressure, box_mode)


def stress_error(normal, pressure: float, box_mode: str) -> float:
    """The stress error a box mode judges: the largest |sigma_aa - P| / P of the D
    normal stresses ``normal`` (independent), that of their mean (isotropic), or 0
    (fixed: the box holds no pressure)."""
    if box_mode == "independent":
        return max(abs(s - pressure) for s in normal) / pressure
    if box_mode == "isotropic":
        return abs(sum(normal) / len(normal) - pressure) / pressure
    return 0.0


def apply(system: System, dq: np.ndarray) -> None:
    """q += dq: grains move, the box takes its new lengths (left wall at 0)."""
    n = system.n
    box = system.box
    dim = box.dim
    system.pos += dq[: dim * n].reshape(n, dim)
    lz = None if box.lz is None else box.lz + dq[dim * n + 2]
    system.box = Box(0.0, box.x_hi + dq[dim * n], box.ly + dq[dim * n + 1], lz)
    system.wrap()


def factor(tmap, hess):
    """Sparse LU of T^T H T + mu D (None if exactly singular)."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu
    h = (tmap.T @ hess @ tmap).tocsc()
    diag = np.abs(h.diagonal())
    scale = diag.max() if diag.size else 1.0
    h = h + sp.diags(MU_SHIFT * np.maximum(diag, 1e-3 * scale)).tocsc()
    try:
        return splu(h, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True})
    except RuntimeError:
        return None


def negative_modes(lu) -> int:
    """H's negative eigenvalues from the pivots of an unpivoted LU (-1: pivoted)."""
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return -1
    piv = lu.U.diagonal()
    return int(np.count_nonzero(piv < -SADDLE_PIVOT * np.abs(piv).max()))


def relax(system: System, pressure: float, box_mode: str, force_tol: float,
          stress_tol: float, max_steps: int = MAX_STEPS) -> NewtonResult:
    """Newton's method from ``system``'s state to force_tol and stress_tol.

    The state is changed in place only by steps that lower the residual |g|.
    """
    mode = box_mode if box_mode in ("independent", "isotropic") else "fixed"
    pairs, g, residual, err = measure(system, pressure, mode)
    n_neg = -1
    for step in range(max_steps + 1):
        if residual <= force_tol and err <= stress_tol:
            if n_neg > 0:
                return NewtonResult(False, step, residual, err, n_neg,
                                    f"a saddle: {n_neg} negative modes")
            return NewtonResult(True, step, residual, err, n_neg)
        if step == max_steps:
            break
        tmap = box_map(system, mode)
        g_red = tmap.T @ g
        lu = factor(tmap, hessian(system, pressure, pairs))
        if lu is None:
            return NewtonResult(False, step, residual, err, -1, "singular Hessian")
        n_neg = negative_modes(lu)
        dq = tmap @ lu.solve(g_red)
        phi0 = float(g_red @ g_red)
        saved = (system.pos.copy(), system.box)
        t = 1.0
        for _ in range(MAX_HALVINGS):
            apply(system, t * dq)
            new = measure(system, pressure, mode)
            g_new = box_map(system, mode).T @ new[1]  # isotropic: the scaled box
            if float(g_new @ g_new) < (1.0 - 1e-4 * t) * phi0:
                pairs, g, residual, err = new
                break
            system.pos[:] = saved[0]
            system.box = saved[1]
            t *= 0.5
        else:
            system.compute_forces(stats=False)
            return NewtonResult(False, step, residual, err, n_neg,
                                "no step along the Newton direction lowers the residual")
    return NewtonResult(False, max_steps, residual, err, n_neg,
                        f"not converged in {max_steps} Newton steps")
