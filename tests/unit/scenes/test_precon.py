"""The contact-stiffness preconditioner (scenes.precon).

Reference, independent of the code under test: K assembled entry by entry in
a Python loop over the contacts (k n n^T on the coefficient vectors of the
pair's separation, the right wall on Lx, the periodic image on Ly).
"""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest

from granshock_cli.scenes import disordered as dis
from granshock_cli.scenes import newton, precon
from granshock_cli.scenes.law import pressure_guess
from tests.conftest import pack_config


@pytest.fixture(scope="module")
def packing():
    """N = 150 grains relaxed by FIRE to 1 % at the pressure of delta0 = 1e-3."""
    cfg = pack_config(scene__n_particles=150, target__delta0=1e-3)
    system = dis.initial_state(cfg)
    relax = dis.Relaxer(system, cfg)
    p = pressure_guess(system.law, 1e-3)
    for ps in dis.stage_pressures(p):
        relax(ps, dis.STAGE_TOL, "stage", stress_tol=dis.STAGE_TOL)
    system.compute_forces()
    return system


def naive_k(system):
    """K (2N + 2 square, independent box) by a loop over contacts."""
    n = system.n
    m = 2 * n + 2
    k_mat = np.zeros((m, m))
    law = system.law
    ly, lx = system.box.ly, system.box.lx
    pos, rad = system.pos, system.radius
    for a in range(n):
        for b in range(a + 1, n):
            d = pos[a] - pos[b]
            s = np.round(d[1] / ly)
            d[1] -= s * ly
            r = np.hypot(*d)
            delta = rad[a] + rad[b] - r
            if delta <= 0.0:
                continue
            eps = law.pair_eps(rad[a], rad[b])
            k = (law.alpha - 1.0) * eps * delta ** (law.alpha - 2.0)
            c = np.zeros(m)  # n . (the derivative of d with respect to q)
            c[2 * a], c[2 * b] = d[0] / r, -d[0] / r
            c[2 * a + 1], c[2 * b + 1], c[2 * n + 1] = d[1] / r, -d[1] / r, -s * d[1] / r
            k_mat += k * np.outer(c, c)
    for a in range(n):
        eps_w = law.wall_eps(rad[a])
        for over, lx_coef in ((rad[a] - pos[a, 0], 0.0), (rad[a] - (lx - pos[a, 0]), -1.0)):
            if over > 0.0:
                c = np.zeros(m)
                c[2 * a] = 1.0
                c[2 * n] = lx_coef
                k_mat += (law.alpha - 1.0) * eps_w * over ** (law.alpha - 2.0) * np.outer(c, c)
    return k_mat


def test_p_is_the_normal_stiffness_plus_the_shift(packing):
    p, mu, _ = precon.assemble(packing, "independent")
    k_ref = naive_k(packing)
    dense = p.toarray()
    assert np.allclose(dense - mu * np.eye(len(dense)), k_ref, rtol=0, atol=1e-12 * np.abs(
        k_ref).max())
    # the box rows are there: the right wall on Lx, the periodic image on Ly
    assert k_ref[-2, -2] > 0.0 and k_ref[-1, -1] > 0.0
    # mu: 1e-2 of the median contact stiffness
    k = newton._pairs(packing)[3]
    assert mu == pytest.approx(precon.MU_REL * np.median(k))


def test_p_is_symmetric_positive_definite(packing):
    for mode in ("independent", "isotropic", "fixed"):
        p, mu, _ = precon.assemble(packing, mode)
        dense = p.toarray()
        # symmetric up to the order in which duplicate entries were summed
        assert np.abs(dense - dense.T).max() <= 1e-14 * np.abs(dense).max()
        # P - mu I = T^T K T is positive semi-definite: P - 0.999 mu I has a Cholesky factor
        np.linalg.cholesky(dense - 0.999 * mu * np.eye(len(dense)))


def test_p_is_the_hessian_without_its_force_terms(packing):
    # the normal part of newton's exact Hessian: H at zero force and pressure
    p, mu, _ = precon.assemble(packing, "independent")
    i, j, f, k, nvec, r, s, _ = newton._pairs(packing)
    h0 = newton.hessian(packing, 0.0, (i, j, 0 * f, k, nvec, r, s, np.zeros(len(i), bool)))
    assert abs(p - mu * np.eye(p.shape[0]) - h0).max() <= 1e-12 * abs(h0).max()


EXACT = [m for m in precon.METHODS if m not in (*precon.AMG_METHODS, "identity")]
NEEDS_PYAMG = pytest.mark.skipif(importlib.util.find_spec("pyamg") is None,
                                 reason="pyamg is not installed (not a granshock dependency)")


@pytest.mark.parametrize("method", EXACT)
def test_every_factorisation_solves_p(packing, method):
    p, _, _ = precon.assemble(packing, "isotropic")
    f = precon.factorise(p, method)
    b = np.random.default_rng(1).normal(size=p.shape[0])
    x = f.solve(b)
    # ilu is incomplete (a preconditioner only); splu-mmd keeps float32 factors
    tol = {"ilu": 0.5, "splu-mmd": 1e-5}.get(method, 1e-10)
    assert np.linalg.norm(p @ x - b) <= tol * np.linalg.norm(b)


@NEEDS_PYAMG
@pytest.mark.parametrize("method", precon.AMG_METHODS)
def test_an_amg_cycle_is_a_convergent_spd_preconditioner(packing, method):
    p, _, _ = precon.assemble(packing, "independent")
    f = precon.factorise(p, method, 2 * packing.n)
    m = np.column_stack([f.solve(e) for e in np.eye(p.shape[0])])
    # L-BFGS's H0 must be symmetric positive definite; the symmetric Gauss-Seidel
    # smoothing makes the cycle symmetric up to round-off
    assert np.abs(m - m.T).max() <= 1e-10 * np.abs(m).max()
    # one cycle's error propagation I - M P has its spectrum in [0, 1): the
    # eigenvalues of M P (similar to P^1/2 M P^1/2) lie in (0, 1]
    lam = np.linalg.eigvals(m @ p.toarray()).real
    assert lam.min() > 0.0 and lam.max() <= 1.0 + 1e-8


@NEEDS_PYAMG
def test_the_rs_cycle_is_pyamgs_own(packing):
    import pyamg
    p, _, _ = precon.assemble(packing, "isotropic")
    b = np.random.default_rng(2).normal(size=p.shape[0])
    ref = pyamg.ruge_stuben_solver(p.tocsr()).aspreconditioner().matvec(b)
    x = precon.factorise(p, "amg-rs").solve(b)
    assert np.abs(x - ref).max() <= 1e-12 * np.abs(ref).max()


def test_amg_without_pyamg_says_what_is_missing(packing, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyamg", None)  # import pyamg raises ImportError
    p, _, _ = precon.assemble(packing, "isotropic")
    with pytest.raises(ImportError, match="pyamg"):
        precon.factorise(p, "amg-sa")
