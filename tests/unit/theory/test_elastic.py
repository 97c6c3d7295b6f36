"""Isotropic elasticity in any dimension against the continuum's own closed form: the
Christoffel matrix of the isotropic stiffness tensor C_ijkl = lambda d_ij d_kl +
mu (d_ik d_jl + d_il d_jk), whose eigenvalues along any direction are rho c^2 =
lambda + 2 mu (longitudinal, once) and mu (transverse, D - 1 times)."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from granshock_cli.scenes.moduli import isotropic as packing_isotropic


def stiffness_tensor(lam: float, mu: float, d: int) -> np.ndarray:
    k = np.eye(d)
    return (lam * np.einsum("ij,kl->ijkl", k, k)
            + mu * (np.einsum("ik,jl->ijkl", k, k) + np.einsum("il,jk->ijkl", k, k)))


def wave_moduli(c: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Eigenvalues rho c^2 of the Christoffel matrix Gamma_ik = C_ijkl n_j n_l, ascending."""
    return np.linalg.eigvalsh(np.einsum("ijkl,j,l->ik", c, n, n))


@pytest.mark.parametrize("d", [2, 3])
def test_the_longitudinal_speed_is_the_christoffel_eigenvalue(d):
    """Random Lame constants (lambda may be negative down to -2 mu / D, B > 0) and
    directions: c_L from B = lambda + 2 mu / D and G = mu is the largest plane-wave
    speed, and the D - 1 others are the shear waves' sqrt(mu / rho)."""
    rng = np.random.default_rng(d)
    for _ in range(20):
        mu = rng.uniform(0.01, 2.0)
        lam = rng.uniform(-2 * mu / d + 1e-3, 5.0)
        rho = rng.uniform(0.5, 2.0)
        n = rng.normal(size=d)
        n /= np.linalg.norm(n)
        waves = wave_moduli(stiffness_tensor(lam, mu, d), n)
        c_l = th.longitudinal_sound_speed(lam + 2 * mu / d, mu, rho, d)
        assert c_l**2 * rho == pytest.approx(waves[-1], rel=1e-12)
        assert c_l**2 * rho == pytest.approx(lam + 2 * mu, rel=1e-12)
        np.testing.assert_allclose(waves[:-1], mu, rtol=1e-12)


def test_b_plus_g_is_the_disks_form_only():
    """In 3D the disks' B + G misses G / 3 of rho c_L^2 (lambda = 1, mu = 0.6: B = 1.4,
    rho c_L^2 = 2.2 and B + G = 2.0); in 2D B + G is exact, on a line B alone."""
    lam, mu = 1.0, 0.6
    b3 = lam + 2 * mu / 3
    assert th.longitudinal_modulus(b3, mu, 3) == pytest.approx(2.2, rel=1e-15)
    assert th.longitudinal_modulus(b3, mu, 3) - (b3 + mu) == pytest.approx(mu / 3, rel=1e-12)
    assert th.longitudinal_modulus(lam + mu, mu, 2) == lam + mu + mu
    assert th.longitudinal_modulus(3.5, 123.0, 1) == 3.5
    with pytest.raises(ValueError, match="dimension 4"):
        th.longitudinal_modulus(1.0, 1.0, 4)


@pytest.mark.parametrize("d", [2, 3])
def test_isotropic_moduli_of_the_uniaxial_block(d):
    """The block C_ij = C_iijj of an isotropic medium gives back B = lambda + 2 mu / D,
    G = mu and C11 = lambda + 2 mu = the longitudinal modulus of B and G."""
    lam, mu = 0.7, 0.45
    block = np.einsum("iijj->ij", stiffness_tensor(lam, mu, d))
    b, g, c11 = th.isotropic_moduli(block)
    assert b == pytest.approx(lam + 2 * mu / d, rel=1e-14)
    assert g == pytest.approx(mu, rel=1e-14)
    assert c11 == pytest.approx(lam + 2 * mu, rel=1e-14)
    assert th.longitudinal_modulus(b, g, d) == pytest.approx(c11, rel=1e-14)


def test_isotropic_moduli_keep_the_packings_bits_in_2d():
    """On measured-like (not symmetric, not isotropic) 2 x 2 blocks, the same doubles as
    the packing's moduli (scenes.moduli.isotropic), so that code can call this one;
    and on a line only C11."""
    rng = np.random.default_rng(12)
    for _ in range(200):
        block = rng.normal(size=(2, 2)) * 10.0 ** rng.uniform(-4, 1)
        assert th.isotropic_moduli(block) == packing_isotropic(block)
    assert th.isotropic_moduli(np.array([[2.5]])) == packing_isotropic(np.array([[2.5]]))
    with pytest.raises(ValueError, match="square"):
        th.isotropic_moduli(np.zeros((3, 2)))
