"""Tests of granshock_cli.theory.chain: chain parameters, contact force, dashpot damping.

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, M, R


def test_mean_hertz_disk_chain_by_hand():
    # R = 1/2, R_ij = 1/4 (hand.py): Hertz eps = 2/3, disk m = pi/4; paper eps =
    # 4/3 * 1/4 = 1/3, sphere m = 4/3 pi (1/2)^3 = pi/6.  One or two roundings: 1e-15.
    assert th.chain_parameters() == pytest.approx((R, M, EPS), rel=1e-15)
    _, m_s, eps_p = th.chain_parameters(prefactor="paper", mass="sphere")
    assert m_s == pytest.approx(math.pi / 6, rel=1e-15)
    assert eps_p == pytest.approx(1.0 / 3.0, rel=1e-15)
    # the default model of every theory function is this chain
    defaults = (th.DEFAULT_R, th.DEFAULT_MASS, th.DEFAULT_EPS)
    assert defaults == pytest.approx((R, M, EPS), rel=1e-15)


@pytest.mark.parametrize("r", [0.1, 0.37, 2.0])
def test_chain_parameters_scale_with_radius_modulus_and_density(r):
    # Hertz eps ~ E* sqrt(R), paper eps ~ E* R, disk mass ~ rho R^2, sphere mass ~ rho R^3;
    # a constant eps and a given mass ignore R, E* and rho.  Ratios to the R = 1/2,
    # E* = rho = 1 chain, a few roundings each: 1e-14.
    e_star, rho = 2.7, 3.1
    for pref, power in (("hertz", 0.5), ("paper", 1.0)):
        eps_r = th.chain_parameters(prefactor=pref, R=r, e_star=e_star)[2]
        eps_mean = th.chain_parameters(prefactor=pref)[2]
        assert eps_r / eps_mean == pytest.approx(e_star * (r / R) ** power, rel=1e-14)
    for mass, power in (("disk", 2), ("sphere", 3)):
        m_r = th.chain_parameters(mass=mass, R=r, density=rho)[1]
        m_mean = th.chain_parameters(mass=mass)[1]
        assert m_r / m_mean == pytest.approx(rho * (r / R) ** power, rel=1e-14)
    fixed = th.chain_parameters(
        prefactor="constant", eps=2.5, mass=3.0, R=r, e_star=e_star, density=rho
    )
    assert fixed == (r, 3.0, 2.5)


def test_chain_parameters_refuse_unknown_and_unphysical_input():
    for kwargs in (
        {"prefactor": "nope"},
        {"mass": "brick"},
        {"alpha": 1.5},
        {"R": -0.5},
        {"mass": 0.0},
        {"prefactor": "constant", "eps": -1.0},
    ):
        with pytest.raises(ValueError):
            th.chain_parameters(**kwargs)


@pytest.mark.parametrize("alpha", [2.0, 2.5, 3.0, 4.2])
def test_contact_force_is_minus_the_gradient_of_the_pair_energy(alpha):
    # P = dU/ddelta with U = eps/alpha delta^alpha written out here; central difference
    # with step 1e-6 delta: truncation ~1e-12 relative, round-off ~1e-16/1e-6 = 1e-10,
    # hence 1e-8.
    delta = np.array([1e-4, 3e-3, 0.05])
    step = 1e-6 * delta

    def energy(d):
        return EPS / alpha * d**alpha

    fd = (energy(delta + step) - energy(delta - step)) / (2 * step)
    np.testing.assert_allclose(th.contact_force(delta, alpha=alpha), fd, rtol=1e-8)
    # no tension: grains out of contact feel no force
    assert np.all(th.contact_force([-1e-3, 0.0], alpha=alpha) == 0.0)
    with pytest.raises(ValueError):
        th.contact_force(delta, alpha=1.9)


def test_dashpot_damping_matches_discrete_chain():
    # A periodic harmonic chain with the simulation's dashpot c: the long-wavelength
    # decay rate must equal the continuum one 2 R^2 eta q^2 of the paper's damped
    # equation (App. B) with eta = damping_from_dashpot(c, m) = c/m.  The discrete rate is
    # 2 (c/m) sin^2(qR), so the relative difference is sin^2(qR)/(qR)^2 - 1 ~ (qR)^2/3:
    # the tolerance is 1.1 times that.
    n, k, m, c = 32, 1.0, 0.7, 0.05
    lap = -2.0 * np.eye(n) + np.roll(np.eye(n), 1, axis=1) + np.roll(np.eye(n), -1, axis=1)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [k / m * lap, c / m * lap]])
    lam = np.linalg.eigvals(a)
    q = 2.0 * math.pi / (n * 2.0 * R)
    omega = 2.0 * R * q * math.sqrt(k / m)
    lowest = lam[np.argmin(np.abs(np.abs(lam.imag) - omega) + 1e9 * (np.abs(lam.imag) < 1e-9))]
    eta = th.damping_from_dashpot(c, m)
    expected = -2.0 * R**2 * eta * q**2
    assert abs(lowest.real / expected - 1.0) < 1.1 * (q * R) ** 2 / 3.0
