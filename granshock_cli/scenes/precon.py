"""The contact-stiffness preconditioner of a packing: P = T^T K T + mu I.

K is the normal-stiffness part of the enthalpy's Hessian in the absolute
coordinates q = (x_i, y_i, Lx, Ly) of :mod:`granshock_cli.scenes.newton` (spheres:
(x_i, y_i, z_i, Lx, Ly, Lz)): per
contact k n n^T (k = dF/ddelta, n the unit normal) on the pair's grains and,
through the coefficient vectors there, on the box lengths (the right wall on
Lx, the periodic image on Ly); a wall contact adds k_w on its grain's x. It is
positive semi-definite (a sum of k c c^T), so P is positive definite. Left out
of H: the tension terms -(f / r)(1 - n n^T), which make H indefinite at a
contact about to open, and the enthalpy's P_t on (Lx, Ly), whose eigenvalues
are +-P_t; both are of relative order delta0 against k. The box rows then have
the stiffness of the contacts that hold the box (sum k_w over the right wall
for Lx, sum k s^2 n_y^2 over the image pairs for Ly), which is the scale the
box moves on.

T is :func:`~granshock_cli.scenes.newton.box_map` (independent: Lx, Ly;
isotropic: one log-scale u with (dLx, dLy) = (Lx, Ly) du; fixed: none). mu =
``MU_REL`` x the median contact stiffness removes K's zero modes (the y
translation, grains with no contact) at the price of a floor under the
softest modes (a larger floor costs iterations, a smaller one line-search
work; benchmarks/NOTES.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from granshock_cli.md.jit import serial
from granshock_cli.md.system import System
from granshock_cli.scenes import newton

MU_REL = 1e-2
AMG_METHODS = ("amg-sa", "amg-rs")  # need pyamg, which the project does not depend on
METHODS = ("splu-mmd", "splu-mmd-scipy", "splu-colamd", "splu-rcm", "ilu", *AMG_METHODS,
           "identity")


def normal_pairs(system: System):
    """newton's pair geometry with the force terms off: the same (i, j, f, k,
    n, r, s, loose) with f = 0 (no tension term) and no grain loose (the normal
    stiffness k everywhere), so that :func:`newton.hessian` at zero pressure
    assembles K alone."""
    i, j, f, k, nvec, r, s, _ = newton._pairs(system)
    return i, j, np.zeros_like(f), k, nvec, r, s, np.zeros(len(i), dtype=bool)


def assemble(system: System, box_mode: str, mu_rel: float = MU_REL):
    """(P as CSC, mu, T): P = T^T K T + mu I at ``system``'s state (the module doc)."""
    import scipy.sparse as sp
    pairs = normal_pairs(system)
    k = pairs[3]
    mu = mu_rel * float(np.median(k)) if len(k) else mu_rel
    tmap = newton.box_map(system, box_mode)
    kmat = tmap.T @ newton.hessian(system, 0.0, pairs) @ tmap
    p = (kmat + mu * sp.identity(kmat.shape[0], format="csr")).tocsc()
    p.eliminate_zeros()
    return p, mu, tmap


@dataclass
class Factor:
    """A factorised P: ``solve(r)`` returns P^-1 r; nnz of the factors, build seconds."""

    solve: object
    nnz: int
    seconds: float
    method: str


def factorise(p, method: str = "splu-mmd", grain_dofs: int | None = None,
              dim: int = 2) -> Factor:
    """Factorise the SPD matrix ``p`` by ``method`` (one of :data:`METHODS`);
    ``grain_dofs``: the rows of grain coordinates (x, y[, z] interleaved, ``dim`` a
    grain, the box after them; default all), which amg-sa's near-null space needs.

    splu-*: SuperLU's complete LU without pivoting (P is SPD: the diagonal
    pivots are safe) in the given column order (MMD on A + A^T, COLAMD, or
    reverse Cuthill-McKee applied beforehand); splu-mmd applies the factors
    with the triangular solves of :func:`_lu_solve`, faster than SuperLU's own
    (splu-mmd-scipy: its supernodal blocks are small here, and the call copies;
    benchmarks/NOTES.md);
    ilu: SuperLU's incomplete LU
    (drop tolerance 1e-4, fill up to 10x); identity: P replaced by its mean
    diagonal, the unpreconditioned method at the preconditioner's scale;
    amg-*: one V-cycle of pyamg's algebraic multigrid (:func:`_amg`), an
    approximate P^-1 (measured in benchmarks/results/minimisers/lbfgs.md).
    """
    import scipy.sparse.linalg as sla
    t0 = time.process_time()
    opts = {"SymmetricMode": True}
    if method == "identity":
        scale = float(p.diagonal().mean())
        return Factor(lambda r: r / scale, 0, time.process_time() - t0, method)
    if method in AMG_METHODS:
        solve, nnz = _amg(p, method, p.shape[0] if grain_dofs is None else grain_dofs, dim)
        return Factor(solve, nnz, time.process_time() - t0, method)
    if method == "splu-rcm":
        from scipy.sparse.csgraph import reverse_cuthill_mckee
        perm = reverse_cuthill_mckee(p.tocsr(), symmetric_mode=True)
        inv = np.empty_like(perm)
        inv[perm] = np.arange(len(perm))
        lu = sla.splu(p[perm][:, perm].tocsc(), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                      options=opts)

        def solve(r):
            return lu.solve(r[perm])[inv]

        nnz = lu.L.nnz + lu.U.nnz
    elif method == "ilu":
        lu = sla.spilu(p, drop_tol=1e-4, fill_factor=10, permc_spec="MMD_AT_PLUS_A",
                       diag_pivot_thresh=0.0, options=opts)
        solve, nnz = lu.solve, lu.L.nnz + lu.U.nnz
    else:
        spec = {"splu-mmd": "MMD_AT_PLUS_A", "splu-mmd-scipy": "MMD_AT_PLUS_A",
                "splu-colamd": "COLAMD"}[method]
        lu = sla.splu(p, permc_spec=spec, diag_pivot_thresh=0.0, options=opts)
        solve, nnz = lu.solve, lu.L.nnz + lu.U.nnz
        if method == "splu-mmd":
            solve = _triangular_solver(lu)
    return Factor(solve, int(nnz), time.process_time() - t0, method)


def _triangular_solver(lu):
    """x = A^-1 b from SuperLU's Pr A Pc = L U, by :func:`_lu_solve`."""
    low, up = lu.L.tocsc(), lu.U.tocsc()
    low.sort_indices()
    up.sort_indices()
    # float32 factors: the solve is bound by reading them, and P is only a
    # preconditioner (its round-off at 1e-7 is far below mu's 1e-2 shift)
    args = (low.indptr, low.indices, low.data.astype(np.float32), up.indptr, up.indices,
            up.data.astype(np.float32),
            np.asarray(lu.perm_r, dtype=np.int64), np.asarray(lu.perm_c, dtype=np.int64))
    work = np.empty(lu.shape[0])

    def solve(b):
        x = np.empty_like(b)
        _lu_solve(*args, b, work, x)
        return x

    return solve


@serial
def _lu_solve(lp, li, lv, up, ui, uv, perm_r, perm_c, b, w, x):
    """Solve Pr^T L U Pc^T x = b (L, U in CSC with sorted rows: L's diagonal
    first in its column, U's last)."""
    n = b.shape[0]
    for i in range(n):
        w[perm_r[i]] = b[i]
    for j in range(n):  # L w = Pr b, by columns
        wj = w[j] / lv[lp[j]]
        w[j] = wj
        for k in range(lp[j] + 1, lp[j + 1]):
            w[li[k]] -= lv[k] * wj
    for j in range(n - 1, -1, -1):  # U y = w
        wj = w[j] / uv[up[j + 1] - 1]
        w[j] = wj
        for k in range(up[j], up[j + 1] - 1):
            w[ui[k]] -= uv[k] * wj
    for i in range(n):
        x[i] = w[perm_c[i]]


def _amg(p, method: str, grain_dofs: int, dim: int = 2):
    """(one V-cycle x = M^-1 b as a function, the nonzeros of all levels) for
    amg-sa (smoothed aggregation, near-null space the D translations) or
    amg-rs (classical Ruge-Stueben), built by pyamg.

    The cycle is pyamg's with symmetric Gauss-Seidel before and after each
    coarse correction, so M is symmetric positive definite, as L-BFGS's H0
    must be; it is applied here by pyamg's C++ kernels without pyamg's
    ``solve`` driver (at N = 10^4: 80 ms of CPU a cycle on 2 loaded cores, its
    residual norms in a threaded BLAS; 18 ms with one BLAS thread; this 5 ms).
    """
    try:
        import pyamg
        from pyamg.amg_core import gauss_seidel
    except ImportError as exc:
        raise ImportError(f"precon method {method!r} needs pyamg (pip install pyamg), "
                          "which granshock does not depend on") from exc
    a = p.tocsr()
    if method == "amg-sa":
        b = np.zeros((a.shape[0], dim))  # the box rows get no near-null vector
        for axis in range(dim):
            b[axis:grain_dofs:dim, axis] = 1.0
        ml = pyamg.smoothed_aggregation_solver(a, B=b)
    else:
        ml = pyamg.ruge_stuben_solver(a)
    levels = [(lv.A.tocsr(), lv.P.tocsr(), lv.R.tocsr()) for lv in ml.levels[:-1]]
    coarse = np.linalg.pinv(ml.levels[-1].A.toarray())
    nnz = sum(lv.A.nnz for lv in ml.levels)
    return (lambda r: _vcycle(levels, coarse, np.asarray(r, dtype=float), 0, gauss_seidel),
            int(nnz))


def _vcycle(levels, coarse, b, depth: int, gauss_seidel):
    """M^-1 b at level ``depth`` from a zero guess (the recursion of :func:`_amg`;
    ``gauss_seidel``: pyamg's kernel, imported once by it)."""
    if depth == len(levels):
        return coarse @ b
    a, prol, rest = levels[depth]
    n = len(b)
    x = np.zeros(n)
    gauss_seidel(a.indptr, a.indices, a.data, x, b, 0, n, 1)
    gauss_seidel(a.indptr, a.indices, a.data, x, b, n - 1, -1, -1)
    x += prol @ _vcycle(levels, coarse, rest @ (b - a @ x), depth + 1, gauss_seidel)
    gauss_seidel(a.indptr, a.indices, a.data, x, b, 0, n, 1)
    gauss_seidel(a.indptr, a.indices, a.data, x, b, n - 1, -1, -1)
    return x
