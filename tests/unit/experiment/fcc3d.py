"""A sphere packing for the 3D run tests: the force-balanced fcc crystal of
:func:`granshock_cli.scenes.crystal.fcc_lattice` (compressed along x, cube axes x, y,
z) as a :class:`~granshock_cli.scenes.packing.Packing` in a 3D box with sphere
masses, stamped and written as ``granshock pack`` would write it, and the
crystal's elastic constants in closed form (the references the runs are judged by).

The crystal is built by hand (no pack config of spheres exists for a shock
config's sections); its diagnostics are the lattice's delta0 and overlap, and
the moduli of :func:`granshock_cli.scenes.moduli.measure` on its arrays.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.material import grain_mass
from granshock_cli.md.system import Box
from granshock_cli.scenes import moduli
from granshock_cli.scenes.crystal import fcc_lattice
from granshock_cli.scenes.packing import Packing
from granshock_cli.scenes.statics import ArrayGrains

SKIN = 0.1


def fcc_packing(nx: int = 60, n: int = 2, delta0: float = 1e-3, mass_model: str = "sphere",
                law: ContactLaw | None = None, with_moduli: bool = True,
                shift: float = 0.0) -> Packing:
    """``nx`` (100) layers along x of 2 n^2 spheres each (N = 2 nx n^2), period n a in
    y and z; ``mass_model`` "disk" gives the wrong masses a check must catch; ``shift``
    [d] translates the crystal in y and z (the lattice puts spheres on y = 0, z = 0)."""
    law = law or ContactLaw()
    pos, radius, x_hi, period = fcc_lattice(law, nx, n, delta0)
    pos[:, 1:] = np.mod(pos[:, 1:] + shift, period)
    box = Box(0.0, x_hi, period, period)
    mass = grain_mass(radius, mass_model)
    diag = {"delta0": delta0, "overlap_max": delta0}
    if with_moduli:
        grains = ArrayGrains(pos, radius, mass, (0.0, x_hi), (period, period), law)
        diag.update(moduli.measure(grains, delta0, box_dof=2))
    config = {"contact": {"alpha": law.alpha, "prefactor": law.prefactor, "eps": law.eps,
                          "mass": mass_model}, "neighbors": {"skin": SKIN}}
    return Packing("fcc", pos, radius, mass, box, law, SKIN, diag, config,
                   cfgmod.config_hash(config), mass_model)


def write_fcc(path: Path, **kw) -> tuple[Packing, Path]:
    """:func:`fcc_packing` written to ``path`` by the packing writer."""
    packing = fcc_packing(**kw)
    storage.write_packing(path, packing, provenance.record(None))
    return packing, Path(path)


def fcc_constants(law: ContactLaw, delta0: float, mass: float,
                  radius: float = 0.5) -> tuple[float, float, float]:
    """(C11, C12, rho) of the uniformly compressed fcc crystal, cube axes x, y, z.

    Bonds r = 2R - delta0 along (+-1, +-1, 0) / sqrt(2) and permutations, cube side
    a = r sqrt(2), volume per sphere v = a^3 / 4; a bond's force F = eps delta0^(alpha - 1)
    and stiffness k = (alpha - 1) eps delta0^(alpha - 2) (its energy eps delta^alpha /
    alpha). The lattice sums (with the pre-stress of the bonds' rotation and of the
    volume change; tests/unit/scenes/test_moduli3d.py derives them):
    C11 = (k r^2 - F r) / v, C12 = (k r^2 / 2 + 5 F r / 2) / v, rho = m / v.
    C11 is the [100] wave modulus: c = sqrt(C11 / rho).
    """
    eps = float(law.pair_eps(radius, radius))
    k = (law.alpha - 1.0) * eps * delta0 ** (law.alpha - 2.0)
    f = eps * delta0 ** (law.alpha - 1.0)
    r = 2.0 * radius - delta0
    v = (r * math.sqrt(2.0)) ** 3 / 4.0
    return (k * r * r - f * r) / v, (0.5 * k * r * r + 2.5 * f * r) / v, mass / v


def fcc_speed(law: ContactLaw, delta0: float, mass: float) -> float:
    """The [100] long-wave sound speed sqrt(C11 / rho) [d/t]."""
    c11, _, rho = fcc_constants(law, delta0, mass)
    return math.sqrt(c11 / rho)


def total_mass(profiles_density: np.ndarray, edges: np.ndarray, box: Box) -> np.ndarray:
    """Per record, the mass the density profiles hold: sum of rho x bin x ly x lz."""
    return profiles_density @ (np.diff(edges) * box.ly * box.lz)
