"""A static packing and its diagnostics (what ``granshock pack`` reports)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.grain_table import G_VIRIAL, G_WALL_CONTACTS, G_WXZ, G_WYZ, G_WZZ
from granshock_cli.md.material import grain_mass
from granshock_cli.md.system import Box, System

# Frictionless disks need d + 1 = 3 contacts to be stable in 2D (spheres 4 in 3D:
# min_contacts(3)).
MIN_CONTACTS = 3


def min_contacts(dim: int) -> int:
    """D + 1: the contacts a frictionless grain needs to be stable in D dimensions."""
    return dim + 1


@dataclass
class Packing:
    """A force-balanced packing of N disks (or spheres, box.lz set), ordered by x
    (grain 0 nearest the piston).

    pos ((N, D) float64): positions [d]; radius, mass ((N,) float64) [d], [rho d^3].
    box: walls at x_lo (= 0) and x_hi, period ly in y (and lz in z) [d].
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
    """Grain-grain contacts from the neighbour list: (i, j, overlap, |f|); minimum
    images in y (and z for spheres)."""
    system.ensure_list()
    nl = system.nl
    n_pairs = nl.n_pairs
    i = np.repeat(np.arange(nl.n_rows), np.diff(nl.start[: nl.n_rows + 1]))
    j = nl.index[:n_pairs].astype(np.int64)  # the list's int32, as i (and as before)
    d = system.pos[i] - system.pos[j]
    ly = system.box.ly
    d[:, 1] -= ly * np.round(d[:, 1] / ly)
    r = np.hypot(d[:, 0], d[:, 1])
    lz = system.box.lz
    if lz is not None:
        d[:, 2] -= lz * np.round(d[:, 2] / lz)
        r = np.hypot(r, d[:, 2])
    delta = system.radius[i] + system.radius[j] - r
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


def stresses(table: np.ndarray, box: Box) -> dict:
    """The contact virial over the box's area (volume in 3D): sigma_xx, sigma_yy,
    sigma_xy, and in 3D sigma_zz, sigma_xz, sigma_yz [E*] (a force per length in
    2D, per area in 3D)."""
    measure = box.volume
    w = table[:, G_VIRIAL].sum(axis=0)
    out = {"sigma_xx": w[0] / measure, "sigma_yy": w[1] / measure, "sigma_xy": w[2] / measure}
    if box.lz is not None:
        for key, col in (("sigma_zz", G_WZZ), ("sigma_xz", G_WXZ), ("sigma_yz", G_WYZ)):
            out[key] = table[:, col].sum() / measure
    return out


def _bulk(system: System, sig: dict, one_dimensional: bool, fmag: np.ndarray) -> tuple:
    """(pressure [E*], packing fraction, stress anisotropy or None) of a static state:
    trace / D of the stress and the grains' area (sphere volume) fraction; on a line
    the mean contact force and the line fraction. The anisotropy is the largest
    difference of two normal stresses over P (|sigma_xx - sigma_yy| / P in 2D)."""
    box = system.box
    if one_dimensional:
        pressure = float(fmag.mean()) if len(fmag) else 0.0
        return pressure, float(2.0 * system.radius.sum() / box.lx), None
    if box.lz is None:
        pressure = 0.5 * (sig["sigma_xx"] + sig["sigma_yy"])
        phi = float(np.pi * np.sum(system.radius**2) / box.area)
        spread = abs(sig["sigma_xx"] - sig["sigma_yy"])
    else:
        normal = (sig["sigma_xx"], sig["sigma_yy"], sig["sigma_zz"])
        pressure = sum(normal) / 3.0
        phi = float(4.0 / 3.0 * np.pi * np.sum(system.radius**3) / box.volume)
        spread = max(normal) - min(normal)
    # undefined for an unstressed (delta0 = 0) lattice
    anisotropy = float(spread / pressure) if pressure > 0 else None
    return float(pressure), phi, anisotropy


def net_force_norms(force: np.ndarray) -> np.ndarray:
    """|F_i| of each grain's (N, D) net force."""
    out = np.hypot(force[:, 0], force[:, 1])
    return np.hypot(out, force[:, 2]) if force.shape[1] == 3 else out


def diagnose(system: System, one_dimensional: bool = False) -> dict:
    """Force balance, stress, contacts and overlaps of a static state.

    ``delta0`` is the mean overlap over grain-grain contacts of the force
    network (rattlers excluded: fewer than D + 1 contacts); stresses are contact
    virials / box area (volume for spheres, with sigma_zz, sigma_xz, sigma_yz and
    lz added). For a chain (``one_dimensional``) the pressure is the mean contact
    force, as in the 1D theory of the paper (Sec. IV), and the packing fraction
    is a line fraction.
    """
    summ = system.compute_forces(stats=True)
    table, totals = system.grain_observables()
    f_left, f_right = totals[0], totals[1]
    n = system.n
    box = system.box
    i, j, delta, fmag = contact_pairs(system)
    wall_contacts = table[:, G_WALL_CONTACTS].astype(np.int64)
    rattler = find_rattlers(n, i, j, wall_contacts,
                            2 if one_dimensional else min_contacts(box.dim))
    net = rattler[i] | rattler[j]
    network = ~net
    sig = stresses(table, box)
    n_wall = int(wall_contacts.sum())
    wall_f = abs(f_left) + abs(f_right)
    n_all = len(delta) + n_wall
    mean_f = (fmag.sum() + wall_f) / n_all if n_all else 0.0
    fnet = net_force_norms(system.force)
    residual = float(fnet.max() / mean_f) if mean_f > 0 else 0.0
    d_net = delta[network]
    pressure, phi, anisotropy = _bulk(system, sig, one_dimensional, fmag)
    n_nr = int((~rattler).sum())
    z_nr = (2.0 * network.sum() + wall_contacts[~rattler].sum()) / n_nr if n_nr else 0.0
    out = {
        "n_particles": n,
        "delta0": float(d_net.mean()) if len(d_net) else 0.0,
        "pressure": pressure,
        "packing_fraction": phi,
        "contact_number": float((2.0 * len(delta) + n_wall) / n),
        "contact_number_no_rattlers": float(z_nr),
        "rattler_fraction": float(rattler.mean()),
        "force_residual": residual,
        "stress_anisotropy": anisotropy,
        "sigma_xx": float(sig["sigma_xx"]),
        "sigma_yy": float(sig["sigma_yy"]),
        "sigma_xy": float(sig["sigma_xy"]),
        "wall_pressure_left": float(f_left / box.section),
        "wall_pressure_right": float(-f_right / box.section),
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
    if box.lz is not None:
        out.update({key: float(sig[key]) for key in ("sigma_zz", "sigma_xz", "sigma_yz")},
                   lz=float(box.lz))
    return out


def float64_residual_floor(system: System, delta0: float) -> float:
    """Smallest force residual float64 positions can resolve at mean overlap delta0.

    A coordinate |x| ~ L is known to 2^-52 L, so a contact force
    eps delta^(alpha - 1) is known to (alpha - 1) 2^-52 L / delta relative,
    and a net force is a sum of a few of those.
    """
    box = system.box
    return residual_floor(system.law.alpha, max(box.x_hi, box.ly, box.lz or 0.0), delta0)


def residual_floor(alpha: float, extent: float, delta0: float) -> float:
    """:func:`float64_residual_floor` for a box whose largest coordinate is ``extent`` [d]."""
    return (alpha - 1.0) * 2.0**-52 * extent / max(delta0, 1e-300) * math.sqrt(2.0)
