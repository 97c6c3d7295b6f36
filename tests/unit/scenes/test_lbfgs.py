"""L-BFGS and PR+ CG on the enthalpy (scenes.lbfgs, md.enthalpy, md.linesearch).

References, each independent of the code under test:
* central finite differences of the enthalpy for its gradient;
* Newton's method (scenes.newton, itself checked against FIRE) from the same
  state for the minimum;
* a quadratic with a known minimum for the iteration itself.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

from granshock_cli.md import enthalpy
from granshock_cli.md.bundles import law_terms
from granshock_cli.md.grain_table import G_ENERGY
from granshock_cli.scenes import lbfgs, newton, precon
from granshock_cli.scenes.packing import diagnose
from tests.unit.scenes.test_newton import loose_state, network_rattlers


@pytest.fixture(scope="module")
def handover():
    """N = 300 at delta0 = 1e-3, FIRE to ROUND_TOL (where Newton takes over)."""
    return loose_state()


def copy_of(system):
    s = system.copy()
    s.box = system.box
    return s


def test_the_gradient_is_the_derivative_of_the_enthalpy(handover):
    system, p, _ = handover
    system = copy_of(system)
    rng = np.random.default_rng(5)
    system.pos += rng.normal(scale=2e-4, size=system.pos.shape)  # off balance: large forces
    fn = lbfgs.Enthalpy(system, p, "independent")
    z = fn.pack()
    z[-2:] *= 1.0 - 1e-4  # a squeezed box: the box gradient is not ~0 either
    g = np.empty_like(z)
    fn(z, g)
    tmp = np.empty_like(z)
    for block in (slice(0, -2), slice(-2, None), slice(None)):
        v = np.zeros_like(z)
        v[block] = rng.normal(size=v[block].size)
        h = 1e-7  # 1e-4 of the overlaps: contacts neither open nor close
        fd = (fn(z + h * v, tmp)[0] - fn(z - h * v, tmp)[0]) / (2.0 * h)
        assert fd == pytest.approx(g @ v, rel=1e-5)
    # the box rows against the generalized forces of newton (g = -dH/dq)
    fn.unpack(z)
    pairs = newton._pairs(system)
    g_newton = newton.generalized_forces(system, p, pairs)
    assert np.allclose(-g_newton[:-2], g[:-2], atol=1e-12 * np.abs(g).max())
    assert -g_newton[-2] == pytest.approx(g[-2], rel=1e-9)


def test_evaluate_matches_the_force_kernel(handover):
    system, _, _ = handover
    system = copy_of(system)
    summ = system.compute_forces()
    grad = np.empty_like(system.pos)
    nl = system.nl
    u, (wxx, wyy, wzz), (_, _, dlz), ncont, fsum, fmax2 = enthalpy.evaluate(
        system.pos, system.radius, system.wall_eps, (nl.start, nl.index, nl.eps),
        (system.box.lx, system.box.ly, 1.0), law_terms(system.law).normal, grad)
    assert wzz == 0.0 and dlz == 0.0  # disks: no z terms
    assert np.allclose(-grad, system.force, rtol=0, atol=1e-13 * np.abs(system.force).max()
                       + 1e-18)
    table, _ = system.grain_observables()
    assert u == pytest.approx(table[:, G_ENERGY].sum(), rel=1e-12)
    assert (wxx, wyy) == pytest.approx((summ.virial_xx, summ.virial_yy), rel=1e-12)
    assert (ncont, fsum) == pytest.approx((summ.n_contacts, summ.force_sum), rel=1e-12)
    assert math.sqrt(fmax2) == pytest.approx(np.hypot(*system.force.T).max(), rel=1e-12)


NEEDS_PYAMG = pytest.mark.skipif(importlib.util.find_spec("pyamg") is None,
                                 reason="pyamg is not installed (not a granshock dependency)")


@pytest.mark.parametrize("method, pc", [("lbfgs", "splu-mmd"), ("cg", "splu-mmd"),
                                        pytest.param("lbfgs", "amg-sa", marks=NEEDS_PYAMG)])
def test_reaches_the_minimum_newton_reaches(handover, method, pc):
    system, p, cfg = handover
    tol, stol = 1e-9, cfg.minimize.stress_tol
    ours = copy_of(system)
    res = lbfgs.minimize(ours, p, "independent", tol, stol,
                         lbfgs.Params(method=method, precon=pc))
    assert res.converged and res.status == "converged" and res.path == "p" + method
    d = diagnose(ours)
    assert d["force_residual"] <= tol
    assert abs(d["sigma_xx"] / p - 1.0) <= stol and abs(d["sigma_yy"] / p - 1.0) <= stol
    ref = copy_of(system)
    assert newton.relax(ref, p, "independent", tol, stol).converged
    net = ~network_rattlers(ref)
    shift = ours.pos[net] - ref.pos[net]
    shift[:, 1] -= ours.box.ly * np.round(shift[:, 1] / ours.box.ly)
    shift -= np.median(shift, axis=0)  # the free uniform y translation
    assert np.abs(shift).max() < 1e-6
    assert abs(ours.box.lx / ref.box.lx - 1.0) < 1e-6
    assert abs(d["delta0"] / diagnose(ref)["delta0"] - 1.0) < 1e-4


def test_isotropic_box_and_newton_handover(handover):
    system, p, cfg = handover
    ours = copy_of(system)
    ratio = ours.box.lx / ours.box.ly
    res = lbfgs.minimize(ours, p, "isotropic", 1e-9, cfg.minimize.stress_tol,
                         lbfgs.Params(newton_at=1e-5))
    assert res.converged and res.path == "plbfgs+newton" and res.newton_steps > 0
    assert ours.box.lx / ours.box.ly == pytest.approx(ratio, rel=1e-12)  # one scale
    d = diagnose(ours)
    assert abs(0.5 * (d["sigma_xx"] + d["sigma_yy"]) / p - 1.0) <= cfg.minimize.stress_tol


def test_says_no_when_it_runs_out_of_iterations(handover):
    system, p, _cfg = handover
    ours = copy_of(system)
    res = lbfgs.minimize(ours, p, "independent", 1e-12, 1e-12, lbfgs.Params(max_iter=3))
    assert not res.converged and res.status == "max_iter" and res.iterations == 3
    assert res.force_residual > 1e-12


class Quadratic:
    """phi = z A z / 2 - b z, A SPD with condition number 100; conv: max |g|."""

    def __init__(self, n, exact_precon=False):
        rng = np.random.default_rng(2)
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        self.a = q @ np.diag(np.geomspace(1.0, 100.0, n)) @ q.T
        self.b = rng.normal(size=n)
        self.n = n // 2
        self.dim = 2
        self.clock = lbfgs._Clock()
        self.exact = exact_precon

    def evaluate(self, z, g):
        g[:] = self.a @ z - self.b
        return 0.5 * z @ self.a @ z - self.b @ z, 1.0, (np.abs(g).max(), 0.0)

    def converged(self, conv):
        return conv[0] <= 1e-10

    def refresh(self, z):
        import scipy.sparse as sp
        m = self.a if self.exact else np.eye(len(z))
        return precon.factorise(sp.csc_matrix(m), "splu-mmd-scipy")

    def handover(self, z):
        raise AssertionError("not asked for")


@pytest.mark.parametrize("method", ["lbfgs", "cg"])
def test_a_quadratic_in_about_n_iterations(method):
    n = 12
    quad = Quadratic(n)
    # t_grow None: the unit step first (t_grow is for packings that rearrange)
    z, res = lbfgs.descend(quad, np.zeros(n), lbfgs.Params(
        method=method, memory=n, max_step=math.inf, t_grow=None))
    assert res.converged
    # n with exact line searches (measured: 13 L-BFGS, 26 CG iterations to max|g| 1e-10)
    assert res.iterations <= (n + 1 if method == "lbfgs" else 3 * n)
    assert np.allclose(z, np.linalg.solve(quad.a, quad.b), atol=1e-9)


def test_with_the_exact_hessian_as_preconditioner_one_step():
    n = 12
    quad = Quadratic(n, exact_precon=True)
    _z, res = lbfgs.descend(quad, np.zeros(n), lbfgs.Params(max_step=math.inf, t_grow=None))
    assert res.converged and res.iterations == 1 and res.trials == {1: 1}  # the unit step
