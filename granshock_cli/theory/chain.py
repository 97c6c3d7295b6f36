"""The 1D chain the theory describes: its parameters, contact force and damping.

A chain of equal grains (radius ``R`` [d], mass ``m``) with the simulations' contact
law, force eps delta^(alpha-1) (Sec. II; in 1D the pressure of Sec. IV), whose
prefactor eps and mass follow from the grain material exactly as in the simulation
(:mod:`granshock_cli.md.material`, the one place that rule is written).  Also the
paper's damping coefficient eta of App. B from the simulation's dashpot.

The ``DEFAULT_*`` constants are the mean-size Hertz disks of the project's units and are
the default model parameters of every theory function.
"""

from __future__ import annotations

import numpy as np

from granshock_cli.md import material
from granshock_cli.theory._numerics import check_alpha

__all__ = [
    "DEFAULT_EPS",
    "DEFAULT_MASS",
    "DEFAULT_R",
    "chain_parameters",
    "contact_force",
    "damping_from_dashpot",
]

DEFAULT_R = 0.5
"""Mean grain radius [d]: lengths are in mean diameters."""
DEFAULT_MASS = material.grain_mass(DEFAULT_R, "disk")
"""Mass of a mean disk of density 1, pi R^2 [rho d^2 per unit thickness]."""
DEFAULT_EPS = material.prefactor(material.HERTZ, material.reduced_radius(DEFAULT_R, DEFAULT_R), 1.0)
"""Hertz prefactor 4/3 E* sqrt(R_ij) for two mean grains, R_ij = R/2 [E* d^(2-alpha)]."""


def chain_parameters(
    alpha=2.5, prefactor="hertz", eps=1.0, mass="disk", *, R=DEFAULT_R, e_star=1.0, density=1.0
):
    """(R, m, eps) of a chain of mean-size grains under a contact law of docs/model.md.

    Parameters
    ----------
    alpha : float
        Contact exponent (>= 2); only validated: no prefactor depends on it.
    prefactor : {"hertz", "paper", "constant"}
        ``hertz``: eps = 4/3 E* sqrt(R_ij); ``paper``: eps = 4/3 E* R_ij (as printed in
        the paper, Sec. II); ``constant``: eps as given.  R_ij = R_i R_j / (R_i + R_j)
        = R/2 for two equal grains.
    eps : float
        The prefactor for ``constant`` [E* d^(2-alpha)]; ignored otherwise.
    mass : {"disk", "sphere"} or float
        ``disk``: m = density pi R^2; ``sphere``: m = density 4/3 pi R^3; a number is
        used as the mass itself.
    R : float
        Grain radius [d]; 0.5 for mean grains.
    e_star, density : float
        Effective Young's modulus and grain density (1 in project units).  e_star
        multiplies the ``hertz`` and ``paper`` prefactors, not ``constant``.

    Returns
    -------
    (R, m, eps) : tuple of float
    """
    check_alpha(alpha)
    # The names are checked here so the messages keep listing what this function takes
    # (a mass may also be a number); the rule itself is material's.
    if prefactor not in material.PREFACTORS:
        raise ValueError(f"unknown prefactor {prefactor!r} ({', '.join(material.PREFACTORS)})")
    code = material.prefactor_code(prefactor)
    # The same R_ij and eps_ij the force kernels compute for two grains of radius R.
    r_ij = material.reduced_radius(R, R)
    if code == material.CONSTANT:
        eps_out = float(eps)
    else:
        eps_out = e_star * material.prefactor(code, r_ij, eps)
    if isinstance(mass, str):
        if mass not in material.MASS_MODELS:
            models = ", ".join(material.MASS_MODELS)
            raise ValueError(f"unknown mass {mass!r} ({models} or a number)")
        m = material.grain_mass(R, mass, density)
    else:
        m = float(mass)
    if not (R > 0 and m > 0 and eps_out > 0):
        raise ValueError("R, m and eps must be positive")
    return float(R), float(m), float(eps_out)


def damping_from_dashpot(eta_dashpot, m=DEFAULT_MASS):
    """The paper's damping coefficient eta of App. B from the simulation's dashpot.

    The simulation's dashpot acts on overlapping pairs with force on i
    ``-eta_dashpot ((v_i - v_j) . n) n``.  On a chain grain n feels
    ``eta_dashpot (v_{n+1} - 2 v_n + v_{n-1})``, whose continuum limit with x = 2Rn and
    v_n = phi_t(x) is ``eta_dashpot (2R)^2 phi_txx``.  Dividing Newton's law by m gives
    ``phi_tt - ... - 4 R^2 (eta_dashpot/m) phi_txx = 0``, the paper's damped equation
    (App. B, Shock waves) with eta = eta_dashpot / m.

    eta_dashpot [mass/time] -> eta [1/time]; broadcasts.
    """
    return np.asarray(eta_dashpot, dtype=float) / m


def contact_force(delta, *, alpha=2.5, eps=DEFAULT_EPS):
    """Contact force (the 1D pressure) P = eps max(delta, 0)^(alpha-1) (Sec. II, IV).

    delta [d] -> P [E* d^2]; broadcasts.
    """
    a = check_alpha(alpha)
    return eps * np.maximum(np.asarray(delta, dtype=float), 0.0) ** (a - 1.0)
