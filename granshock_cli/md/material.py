"""The grain material: the contact prefactor rule and the mass model, written once.

Plain Python on scalars (``math`` only), so the same functions serve the
Numba kernels (compiled inline, see :mod:`granshock_cli.md.contact`), the
array helpers of :class:`~granshock_cli.md.contact.ContactLaw`, the scene
builders and :mod:`granshock_cli.theory`. This module imports nothing that
compiles: the theory can use it without loading Numba.

Prefactors of U = eps_ij / alpha * delta^alpha (E* = 1, lengths in mean diameters):

* ``hertz``    eps_ij = 4/3 sqrt(R_ij)
* ``paper``    eps_ij = 4/3 R_ij          (as printed in Gomez et al. 2012)
* ``constant`` eps_ij = eps

with R_ij = R_i R_j / (R_i + R_j); a flat wall is a grain of infinite radius,
so R_ij -> R_i against a wall.
"""

from __future__ import annotations

import math
from typing import NamedTuple

PREFACTORS = ("hertz", "paper", "constant")
HERTZ, PAPER, CONSTANT = 0, 1, 2
PREFACTOR_CODE = {"hertz": HERTZ, "paper": PAPER, "constant": CONSTANT}



def prefactor_code(name: str) -> int:
    """The integer the kernels take for a prefactor name (ValueError if unknown)."""
    try:
        return PREFACTOR_CODE[name]
    except KeyError:
        raise ValueError(f"unknown prefactor {name!r} (one of {', '.join(PREFACTORS)})") from None


def reduced_radius(r_i, r_j):
    """R_ij = R_i R_j / (R_i + R_j) of two grains [d] (use ``r_i`` itself for a wall)."""
    return r_i * r_j / (r_i + r_j)


def prefactor(code, r_eff, eps):
    """eps_ij for a contact of reduced radius ``r_eff`` [E* d^(2 - alpha)].

    code: from :data:`PREFACTOR_CODE`; eps: the value used by ``constant``.
    """
    if code == HERTZ:
        return 4.0 / 3.0 * math.sqrt(r_eff)
    if code == PAPER:
        return 4.0 / 3.0 * r_eff
    return eps


class MassModel(NamedTuple):
    """How a grain's mass follows from its radius: density x factor x R^power.

    The mass model is a part of its own, as the contact parts of md/parts.py
    are: a new one (another shape, another dimension) is one entry of
    :data:`MASS_MODELS`, and every mass (scenes, limits, cost, theory) is
    made by :func:`grain_mass`.
    """

    factor: float
    power: float

    def mass(self, radius, density: float = 1.0):
        """Mass of grains of ``radius`` (a number or a numpy array) [rho d^3]."""
        return density * self.factor * radius**self.power


MASS_MODELS = {
    "disk": MassModel(factor=math.pi, power=2.0),  # pi R^2, a 2D grain
    "sphere": MassModel(factor=4.0 / 3.0 * math.pi, power=3.0),  # 4/3 pi R^3
}
"""The mass models by config name (``contact.mass``)."""


def mass_model(name: str) -> MassModel:
    """The mass model of a config name (ValueError if unknown)."""
    try:
        return MASS_MODELS[name]
    except KeyError:
        raise ValueError(f"unknown mass model {name!r} (one of {', '.join(MASS_MODELS)})") from None


def grain_mass(radius, model: str, density: float = 1.0):
    """Mass of grains of ``radius`` (a number or a numpy array) [rho d^3]."""
    return mass_model(model).mass(radius, density)
