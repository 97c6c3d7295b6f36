"""A static packing and its diagnostics (what ``granshock pack`` reports)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.grain_table import G_VIRIAL, G_WALL_CONTACTS
from granshock_cli.md.material import grain_mass
from granshock_cli.md.system import Box, System

# Frictionless disks need d + 1 = 3 contacts to be stable in 2D.
MIN_CONTACTS = 3


@dataclass
class Packing:
    """A force-balanced packing of N disks, ordered by x (grain 0 nearest the piston).

    pos ((N, 2) float64): positions [d]; radius, mass ((N,) float64) [d], [rho d^3].
    box: walls at x_lo (= 0) and x_hi, period ly in y [d].
    diagnostics: the pack summary (docs/reference/summary.md) and more.
    config, config_hash: the resolved pack config and its hash (set by
    :func:`granshock_cli.scenes.build`, read back from the file).
    mass_model: "disk" or "sphere", how the masses were made from the radii.
    """

    kind: str
    pos: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    box: Box
    law: ContactLaw
    skin: float
    diagnostics: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)
    config_hash: str = ""
    mass_model: str = "disk"

    @property
    def n(self) -> int:
        return len(self.radius)

    def system(self, skin: float | None = None) -> System:
        """A System at rest in this packing (neighbour skin: ``skin`` or the packing's)."""
        return System(
            self.pos.copy(), np.zeros_like(self.pos), self.radius, self.mass, self.box, self.law,
            skin=self.skin if skin is None else skin,
        )


def masses(radius: np.ndarray, model: str) -> np.ndarray:
    """Mass at density 1: 'disk' pi R^2 or 'sphere' 4/3 pi R^3 (see md.material)."""
    return grain_mass(np.asarray(radius, dtype=np.float64), model)


def contact_pairs(system: System):
    """Grain-grain contacts from the neighbour list: (i, j, overlap, |f|)."""
    system.ensure_list()
    nl = system.nl
    n_pairs = nl.n_pairs
    i = np.repeat(np.arange(nl.n_rows), np.diff(nl.start[: nl.n_rows + 1]))
    j = nl.index[:n_pairs]
    d = system.pos[i] - system.pos[j]
    ly = system.box.ly
    d[:, 1] -= ly * np.round(d[:, 1] / ly)
    delta = system.radius[i] + system.radius[j] - np.hypot(d[:, 0], d[:, 1])
    touch = delta > 0
    f = system.law.force(nl.eps[:n_pairs][touch], delta[touch])
    return i[touch], j[touch], delta[touch], f


def find_rattlers(n: int, i: np.ndarray, j: np.ndarray, wall_contacts: np.ndarray,
                  min_contacts: int = MIN_CONTACTS) -> np.ndarray:
    """Grains with fewer than ``min_contacts`` contacts among non-rattlers, removed
    iteratively (3 for disks in 2D; 2 on a line)."""
    rattler = np.zeros(n, dtype=bool)
    while True:
        keep = ~rattler[i] & ~rattler[j]
        z = np.bincount(i[keep], minlength=n) + np.bincount(j[keep], minlength=n)
        z = z + wall_contacts
        new = (z < min_contacts) & ~rattler
        if not new.any():
            return rattler
        rattler |= new


def diagnose(system: System, one_dimensional: bool = False) -> dict:
    """Force balance, stress, contacts and overlaps of a static state.

    ``delta0`` is the mean overlap over grain-grain contacts of the force
    network (rattlers excluded); stresses are contact virials / box area. For a
    chain (``one_dimensional``) the pressure is the mean contact force, as in
    the 1D theory of the paper (Sec. IV), and the packing fraction is a line
    fraction.
    """
    summ = system.compute_forces(stats=True)
    table, totals = system.grain_observables()
    f_left, f_right = totals[0], totals[1]
    n = system.n
    box = system.box
    area = box.area
    i, j, delta, fmag = contact_pairs(system)
    wall_contacts = table[:, G_WALL_CONTACTS].astype(np.int64)
    rattler = find_rattlers(n, i, j, wall_contacts, 2 if one_dimensional else MIN_CONTACTS)
    net = rattler[i] | rattler[j]
    network = ~net
    w = table[:, G_VIRIAL].sum(axis=0)
    sxx, syy, sxy = w[0] / area, w[1] / area, w[2] / area
    n_wall = int(wall_contacts.sum())
    wall_f = abs(f_left) + abs(f_right)
    n_all = len(delta) + n_wall
    mean_f = (fmag.sum() + wall_f) / n_all if n_all else 0.0
    fnet = np.hypot(system.force[:, 0], system.force[:, 1])
    residual = float(fnet.max() / mean_f) if mean_f > 0 else 0.0
    d_net = delta[network]
    if one_dimensional:
        pressure = float(fmag.mean()) if len(fmag) else 0.0
        phi = float(2.0 * system.radius.sum() / box.lx)
    else:
        pressure = 0.5 * (sxx + syy)
        phi = float(np.pi * np.sum(system.radius**2) / area)
    n_nr = int((~rattler).sum())
    z_nr = (2.0 * network.sum() + wall_contacts[~rattler].sum()) / n_nr if n_nr else 0.0
    return {
        "n_particles": n,
        "delta0": float(d_net.mean()) if len(d_net) else 0.0,
        "pressure": float(pressure),
        "packing_fraction": phi,
        "contact_number": float((2.0 * len(delta) + n_wall) / n),
        "contact_number_no_rattlers": float(z_nr),
        "rattler_fraction": float(rattler.mean()),
        "force_residual": residual,
        # undefined on a line, and for an unstressed (delta0 = 0) lattice
        "stress_anisotropy": (
            float(abs(sxx - syy) / pressure) if pressure > 0 and not one_dimensional else None
        ),
        "sigma_xx": float(sxx),
        "sigma_yy": float(syy),
        "sigma_xy": float(sxy),
        "wall_pressure_left": float(f_left / box.ly),
        "wall_pressure_right": float(-f_right / box.ly),
        "overlap_std": float(d_net.std()) if len(d_net) else 0.0,
        "overlap_min": float(d_net.min()) if len(d_net) else 0.0,
        "overlap_max": float(d_net.max()) if len(d_net) else 0.0,
        "n_contacts": len(delta),
        "n_wall_contacts": n_wall,
        "n_rattlers": int(rattler.sum()),
        "mean_contact_force": float(mean_f),
        "max_net_force": float(fnet.max()),
        "lx": float(box.lx),
        "ly": float(box.ly),
        "max_overlap_any": float(summ.max_overlap),
    }


def float64_residual_floor(system: System, delta0: float) -> float:
    """Smallest force residual float64 positions can resolve at mean overlap delta0.

    A coordinate |x| ~ L is known to 2^-52 L, so a contact force
    eps delta^(alpha - 1) is known to (alpha - 1) 2^-52 L / delta relative,
    and a net force is a sum of a few of those.
    """
    return residual_floor(system.law.alpha, max(system.box.x_hi, system.box.ly), delta0)


def residual_floor(alpha: float, extent: float, delta0: float) -> float:
    """:func:`float64_residual_floor` for a box whose largest coordinate is ``extent`` [d]."""
    return (alpha - 1.0) * 2.0**-52 * extent / max(delta0, 1e-300) * math.sqrt(2.0)
