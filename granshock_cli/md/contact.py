"""The contact law: U = eps_ij / alpha * delta^alpha for overlap delta > 0.

Force magnitude ``eps_ij * delta^(alpha - 1)`` along the line of centres. The
prefactor rule eps_ij lives in :mod:`granshock_cli.md.material` (plain Python);
this module compiles it for the kernels and applies it to arrays.

The kernels take the exponent as two numbers: an integer ``law`` that selects a
fast path for the common exponents (a ``pow`` call costs several times a
``sqrt``) and ``am1 = alpha - 1`` for the general case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli.md import material
from granshock_cli.md.jit import inline, serial
from granshock_cli.md.material import PREFACTOR_CODE, PREFACTORS

__all__ = ["PREFACTORS", "PREFACTOR_CODE", "ContactLaw", "force_magnitude", "pair_prefactor"]

LAW_GENERAL, LAW_HERTZ, LAW_HARMONIC, LAW_CUBIC = 0, 1, 2, 3

_prefactor = inline(material.prefactor)
_reduced_radius = inline(material.reduced_radius)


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
    """eps_ij of two grains inside kernels; ``code`` from :data:`PREFACTOR_CODE`."""
    return _prefactor(code, _reduced_radius(r_i, r_j), eps)


@serial
def _pair_eps(r_i, r_j, code, eps, out):
    for k in range(out.shape[0]):
        out[k] = pair_prefactor(r_i[k], r_j[k], code, eps)


@serial
def _wall_eps(radius, code, eps, out):
    for k in range(out.shape[0]):
        out[k] = _prefactor(code, radius[k], eps)  # a wall is a grain of infinite radius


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
        material.prefactor_code(self.prefactor)  # ValueError if unknown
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
        """The integer the kernels take for :attr:`prefactor`."""
        return material.prefactor_code(self.prefactor)

    def pair_eps(self, r_i, r_j) -> np.ndarray:
        """eps_ij for radii (arrays or numbers, broadcast) [E* d^(2 - alpha)]."""
        r_i, r_j = np.broadcast_arrays(np.asarray(r_i, dtype=np.float64),
                                       np.asarray(r_j, dtype=np.float64))
        out = np.empty(r_i.shape)
        _pair_eps(np.ravel(r_i), np.ravel(r_j), self.prefactor_code, float(self.eps),
                  out.reshape(-1))
        return out

    def wall_eps(self, radius) -> np.ndarray:
        """eps for disks of ``radius`` against a flat wall [E* d^(2 - alpha)]."""
        radius = np.asarray(radius, dtype=np.float64)
        out = np.empty(radius.shape)
        _wall_eps(np.ravel(radius), self.prefactor_code, float(self.eps), out.reshape(-1))
        return out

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
