"""The contact law: U = eps_ij / alpha * delta^alpha for overlap delta > 0.

Force magnitude ``eps_ij * delta^(alpha - 1)`` along the line of centres.
Prefactors (E* = 1, lengths in mean diameters):

* ``hertz``    eps_ij = 4/3 sqrt(R_ij),  R_ij = R_i R_j / (R_i + R_j)
* ``paper``    eps_ij = 4/3 R_ij          (as printed in Gomez et al. 2012)
* ``constant`` eps_ij = eps

A flat wall is a grain of infinite radius and mass, so R_ij -> R_i for a wall.

The kernels take the law as two numbers: an integer ``law`` that selects a fast
path for the common exponents (a ``pow`` call costs several times a ``sqrt``)
and ``am1 = alpha - 1`` for the general case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli.md.jit import inline

PREFACTORS = ("hertz", "paper", "constant")
PREFACTOR_CODE = {"hertz": 0, "paper": 1, "constant": 2}

LAW_GENERAL, LAW_HERTZ, LAW_HARMONIC, LAW_CUBIC = 0, 1, 2, 3


@dataclass(frozen=True)
class ContactLaw:
    """Contact law parameters.

    alpha (float): exponent of the potential, >= 2 (5/2 is Hertz, 2 harmonic).
    prefactor (str): one of :data:`PREFACTORS`.
    eps (float): the prefactor for ``constant`` [E* d^(2 - alpha)].
    """

    alpha: float = 2.5
    prefactor: str = "hertz"
    eps: float = 1.0

    def __post_init__(self):
        if self.prefactor not in PREFACTORS:
            raise ValueError(f"unknown prefactor {self.prefactor!r}")
        if not self.alpha >= 2.0:
            raise ValueError("alpha must be >= 2")

    @property
    def law(self) -> int:
        """Fast-path code for the exponent, see :func:`force_magnitude`."""
        return {2.5: LAW_HERTZ, 2.0: LAW_HARMONIC, 3.0: LAW_CUBIC}.get(
            float(self.alpha), LAW_GENERAL
        )

    @property
    def prefactor_code(self) -> int:
        return PREFACTOR_CODE[self.prefactor]

    def pair_eps(self, r_i, r_j):
        """eps_ij for radii arrays (broadcast) [E* d^(2 - alpha)]."""
        r_i = np.asarray(r_i, dtype=np.float64)
        r_j = np.asarray(r_j, dtype=np.float64)
        reff = r_i * r_j / (r_i + r_j)
        if self.prefactor == "hertz":
            return 4.0 / 3.0 * np.sqrt(reff)
        if self.prefactor == "paper":
            return 4.0 / 3.0 * reff
        return np.full(np.broadcast(r_i, r_j).shape, float(self.eps))

    def wall_eps(self, radius):
        """eps for a disk against a flat wall (infinite radius), per disk."""
        radius = np.asarray(radius, dtype=np.float64)
        if self.prefactor == "hertz":
            return 4.0 / 3.0 * np.sqrt(radius)
        if self.prefactor == "paper":
            return 4.0 / 3.0 * radius
        return np.full(radius.shape, float(self.eps))

    def force(self, eps, delta):
        """Force magnitude eps * delta^(alpha-1) for delta > 0, else 0."""
        delta = np.asarray(delta, dtype=np.float64)
        return np.where(delta > 0, eps * np.maximum(delta, 0.0) ** (self.alpha - 1.0), 0.0)

    def energy(self, eps, delta):
        """Pair energy eps / alpha * delta^alpha for delta > 0, else 0."""
        delta = np.asarray(delta, dtype=np.float64)
        return np.where(delta > 0, eps / self.alpha * np.maximum(delta, 0.0) ** self.alpha, 0.0)

    def describe(self) -> str:
        """One line for output files: the law in words."""
        pref = {
            "hertz": "eps_ij = 4/3 E* sqrt(R_i R_j/(R_i+R_j))",
            "paper": "eps_ij = 4/3 E* R_i R_j/(R_i+R_j)",
            "constant": f"eps_ij = {self.eps!r}",
        }[self.prefactor]
        return (
            f"U = eps_ij/alpha delta^alpha, alpha = {self.alpha!r}, {pref}; "
            "walls: grain of infinite radius (R_ij -> R_i)"
        )


@inline
def force_magnitude(delta, am1, law):
    """delta^(alpha-1) for delta > 0 (the caller multiplies by eps)."""
    if law == LAW_HERTZ:
        return delta * math.sqrt(delta)
    if law == LAW_HARMONIC:
        return delta
    if law == LAW_CUBIC:
        return delta * delta
    return delta**am1


@inline
def pair_prefactor(r_i, r_j, code, eps):
    """eps_ij inside kernels; ``code`` from :data:`PREFACTOR_CODE`."""
    if code == 0:
        return 4.0 / 3.0 * math.sqrt(r_i * r_j / (r_i + r_j))
    if code == 1:
        return 4.0 / 3.0 * (r_i * r_j / (r_i + r_j))
    return eps
