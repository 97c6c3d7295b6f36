"""Preconditioned L-BFGS on the enthalpy of a sphere packing (scene.dimension 3):
the gradient against finite differences of the enthalpy, the kernel's forces and
virial against the force kernel, and the minimum against Newton's on the same state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.md import enthalpy
from granshock_cli.md.bundles import law_terms
from granshock_cli.md.grain_table import G_ENERGY
from granshock_cli.scenes import disordered as dis
from granshock_cli.scenes import lbfgs, newton
from granshock_cli.scenes.law import pressure_guess
from granshock_cli.scenes.packing import diagnose
from tests.conftest import pack_config
from tests.unit.scenes.test_lbfgs import copy_of


@pytest.fixture(scope="module")
def spheres():
    """N = 200 spheres at delta0 = 1e-3, FIRE to ROUND_TOL (where Newton would take over)."""
    cfg = pack_config(scene__dimension=3, scene__n_particles=200, target__delta0=1e-3,
                      scene__seed=3)
    system = dis.initial_state(cfg)
    relax = dis.Relaxer(system, cfg)
    p = pressure_guess(system.law, 1e-3, 3)
    for ps in dis.stage_pressures(p):
        relax(ps, dis.STAGE_TOL, "stage", stress_tol=dis.STAGE_TOL)
    relax(p, dis.ROUND_TOL, "round")
    return system, p, cfg


def test_the_3d_gradient_is_the_derivative_of_the_enthalpy(spheres):
    system, p, _ = spheres
    system = copy_of(system)
    rng = np.random.default_rng(5)
    system.pos += rng.normal(scale=2e-4, size=system.pos.shape)  # off balance
    fn = lbfgs.Enthalpy(system, p, "independent")
    z = fn.pack()
    assert z.shape == (3 * system.n + 3,)
    z[-3:] *= 1.0 - np.array([1e-4, 2e-4, 3e-4])  # a squeezed box, unequally
    g = np.empty_like(z)
    fn(z, g)
    tmp = np.empty_like(z)
    for block in (slice(0, -3), slice(-3, None), slice(-1, None), slice(None)):
        v = np.zeros_like(z)
        v[block] = rng.normal(size=v[block].size)
        h = 1e-7
        fd = (fn(z + h * v, tmp)[0] - fn(z - h * v, tmp)[0]) / (2.0 * h)
        assert fd == pytest.approx(g @ v, rel=1e-5)
    # the Lz row is not the enthalpy's P_t Lx Ly alone: a kernel that dropped the z
    # images' dU/dLz would fail the check above
    v = np.zeros_like(z)
    v[-1] = 1.0
    fd = (fn(z + 1e-7 * v, tmp)[0] - fn(z - 1e-7 * v, tmp)[0]) / 2e-7
    assert abs(p * z[-3] * z[-2] - fd) > 0.1 * abs(p * z[-3] * z[-2])
    # the grains' rows and the box's against newton's generalized forces (g = -dH/dq),
    # two independent codes of the same derivative
    fn.unpack(z)
    g_newton = newton.generalized_forces(system, p, newton._pairs(system))
    assert np.allclose(-g_newton[:-3], g[:-3], atol=1e-12 * np.abs(g).max())
    assert -g_newton[-3:] == pytest.approx(g[-3:], rel=1e-9)


def test_the_3d_kernel_matches_the_force_kernel(spheres):
    system, _, _ = spheres
    system = copy_of(system)
    summ = system.compute_forces()
    grad = np.empty_like(system.pos)
    nl = system.nl
    u, w, _, ncont, fsum, fmax2 = enthalpy.evaluate(
        system.pos, system.radius, system.wall_eps, (nl.start, nl.index, nl.eps),
        system.box.lengths, law_terms(system.law).normal, grad)
    # the net forces are ~1e-5 of a contact force here: the round-off is the contacts'
    assert np.allclose(-grad, system.force, rtol=0, atol=1e-13 * fsum / ncont)
    table, _ = system.grain_observables()
    assert u == pytest.approx(table[:, G_ENERGY].sum(), rel=1e-12)
    assert w == pytest.approx((summ.virial_xx, summ.virial_yy, summ.virial_zz), rel=1e-12)
    assert (ncont, fsum) == pytest.approx((summ.n_contacts, summ.force_sum), rel=1e-12)
    assert math.sqrt(fmax2) == pytest.approx(
        np.sqrt((system.force**2).sum(axis=1)).max(), rel=1e-12)


@pytest.mark.parametrize("mode", ["independent", "isotropic"])
def test_reaches_the_minimum_newton_reaches_in_3d(spheres, mode):
    system, p, cfg = spheres
    tol, stol = 1e-9, cfg.minimize.stress_tol
    ours = copy_of(system)
    ratios = (ours.box.lx / ours.box.ly, ours.box.lz / ours.box.ly)
    res = lbfgs.minimize(ours, p, mode, tol, stol)
    assert res.converged and res.path == "plbfgs"
    d = diagnose(ours)
    assert d["force_residual"] <= tol
    sig = [d["sigma_xx"], d["sigma_yy"], d["sigma_zz"]]
    if mode == "independent":
        assert max(abs(s / p - 1.0) for s in sig) <= stol
    else:
        assert abs(sum(sig) / 3 / p - 1.0) <= stol
        assert (ours.box.lx / ours.box.ly, ours.box.lz / ours.box.ly) == pytest.approx(
            ratios, rel=1e-12)  # one scale factor
    ref = copy_of(system)
    assert newton.relax(ref, p, mode, tol, stol).converged
    assert abs(d["delta0"] / diagnose(ref)["delta0"] - 1.0) < 1e-4
    assert ours.box.lengths == pytest.approx(ref.box.lengths, rel=1e-6)
