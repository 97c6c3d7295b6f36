"""Isotropic linear elasticity in D = 1, 2 or 3 dimensions: the moduli of a stiffness
block and the longitudinal sound speed they give.

A packing's weak-piston sound speed is checked against the longitudinal speed c_L
of the packing as an elastic continuum (docs/packing.md). For an isotropic medium
with Lame constants lambda, mu in D dimensions the bulk modulus is B = lambda +
2 mu / D, the shear modulus G = mu, and a plane wave along any direction is
longitudinal at rho c_L^2 = lambda + 2 mu = B + 2 (D - 1) / D G: B + G for disks,
B + 4/3 G for spheres, B itself on a line (no shear). rho is the mass per volume
(per area in 2D, per length in 1D), the moduli the stress per strain in the same
dimension's units.
"""

from __future__ import annotations

import numpy as np

__all__ = ["isotropic_moduli", "longitudinal_modulus", "longitudinal_sound_speed"]


def _check_dimension(dimension: int) -> int:
    if dimension not in (1, 2, 3):
        raise ValueError(f"dimension {dimension}: a line (1), disks (2) or spheres (3)")
    return dimension


def longitudinal_modulus(bulk, shear, dimension: int):
    """M = B + 2 (D - 1) / D G = lambda + 2 mu (broadcasts; ``shear`` is ignored on a
    line, which has none)."""
    d = _check_dimension(dimension)
    if d == 1:
        return np.asarray(bulk, float) + 0.0
    return np.asarray(bulk, float) + (2.0 * (d - 1) / d) * np.asarray(shear, float)


def longitudinal_sound_speed(bulk, shear, density, dimension: int):
    """c_L = sqrt(M / rho) [d/t] from B, G [E*] and the mass per volume rho (broadcasts)."""
    return np.sqrt(longitudinal_modulus(bulk, shear, dimension) / np.asarray(density, float))


def isotropic_moduli(c) -> tuple[float | None, float | None, float]:
    """(B, G, C11) of a D x D block of uniaxial stiffnesses C_ij = d sigma_ii / d e_jj
    (tension positive): the isotropic medium's nearest B and G, from C_ii = lambda +
    2 mu and C_ij = lambda (i != j): B = sum C_ij / D^2, G = (sum C_ii - sum_(i != j)
    C_ij / (D - 1)) / 2D; on a line (None, None, C11), C11 being its only modulus. In
    2D the operations are those of the packing's moduli (scenes.moduli.isotropic), so
    its bits are kept."""
    c = np.asarray(c, float)
    d = _check_dimension(c.shape[0])
    if c.shape != (d, d):
        raise ValueError(f"a stiffness block of shape {c.shape}: square, D x D")
    if d == 1:
        return None, None, float(c[0, 0])
    if d == 2:
        b = 0.25 * (c[0, 0] + c[1, 1] + c[0, 1] + c[1, 0])
        g = 0.25 * (c[0, 0] + c[1, 1] - c[0, 1] - c[1, 0])
        return float(b), float(g), float(c[0, 0])
    diag = float(np.trace(c))
    off = float(c.sum()) - diag
    return (diag + off) / 9.0, (diag - 0.5 * off) / 6.0, float(c[0, 0])
