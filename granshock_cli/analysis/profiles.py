"""Transverse-averaged profiles on x bins (docs/analysis.md).

Packing fraction and mass density split each disk's area exactly between the
bins it overlaps (:func:`disk_area_below`, the circular-segment integral), or
each sphere's volume (:func:`sphere_volume_below`, the spherical cap), so
they are continuous in the grains' positions and resolve density changes far
below one grain per bin. The other fields assign a grain to the bin of its
centre. Per bin: packing fraction, mass density, mass-weighted mean velocity,
granular temperature (kinetic energy of the velocity fluctuations per grain
and per degree of freedom), contact stress from the per-grain virial, kinetic
stress of the fluctuations, mean overlap over the grains' contacts, elastic
energy density.

Run files written before the area split hold centre-binned packing fraction
and density under the same names (resolution ~ one grain per bin, ~1 %).
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.md.grain_table import (
    G_CONTACTS,
    G_ENERGY,
    G_OVERLAP,
    G_WXX,
    G_WXY,
    G_WXZ,
    G_WYY,
    G_WYZ,
    G_WZZ,
    WIDTH_3D,
)
from granshock_cli.md.jit import serial

# Profile fields, in storage order, with units.
FIELDS = {
    "count": "1",
    "packing_fraction": "1",
    "density": "rho",
    "u_x": "d/t",
    "u_y": "d/t",
    "temperature": "E* d^3",
    "sigma_xx": "E*",
    "sigma_yy": "E*",
    "sigma_xy": "E*",
    "pressure": "E*",
    "kinetic_xx": "E*",
    "kinetic_yy": "E*",
    "overlap": "d",
    "elastic_energy": "E*",
}

# The spheres' fields: the velocity, the kinetic stress and the contact stress gain
# their z components (the 3D table's W_zz, W_xz, W_yz), the pressure is the trace / 3;
# the disks' fields keep their names and order (a 2D run file is unchanged).
FIELDS_3D = {
    "count": "1",
    "packing_fraction": "1",
    "density": "rho",
    "u_x": "d/t",
    "u_y": "d/t",
    "u_z": "d/t",
    "temperature": "E* d^3",
    "sigma_xx": "E*",
    "sigma_yy": "E*",
    "sigma_xy": "E*",
    "sigma_zz": "E*",
    "sigma_xz": "E*",
    "sigma_yz": "E*",
    "pressure": "E*",
    "kinetic_xx": "E*",
    "kinetic_yy": "E*",
    "kinetic_zz": "E*",
    "overlap": "d",
    "elastic_energy": "E*",
}


def bin_edges(x_lo: float, x_hi: float, width: float) -> np.ndarray:
    """Edges of bins of about ``width`` covering [x_lo, x_hi] exactly."""
    n = max(1, round((x_hi - x_lo) / width))
    return np.linspace(x_lo, x_hi, n + 1)


def bin_index(x, edges) -> np.ndarray:
    """Bin of each x (grains outside the edges are clipped into the end bins)."""
    n = len(edges) - 1
    return np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n - 1)


def binned(x, weights, edges, idx=None) -> np.ndarray:
    """Sum of ``weights`` per bin of ``edges``; ``idx`` from :func:`bin_index` if known."""
    idx = bin_index(x, edges) if idx is None else idx
    return np.bincount(idx, weights=weights, minlength=len(edges) - 1)


@serial
def disk_area_below(s, r):
    """Area of the part of a disk of radius ``r`` left of a line ``s`` from its centre
    (scalars; compiled, called by the split's kernel).

    The circular-segment integral: R^2 (pi/2 + asin(s/R)) + s sqrt(R^2 - s^2) for
    |s| <= R, 0 below -R and pi R^2 above R (s may be +-inf).
    """
    c = min(max(s, -r), r)
    return r * r * (0.5 * math.pi + math.asin(c / r)) + c * math.sqrt(max(r * r - c * c, 0.0))


@serial
def sphere_volume_below(s, r):
    """Volume of the part of a sphere of radius ``r`` left of a plane ``s`` from its
    centre (scalars; compiled, called by the split's kernel).

    The spherical cap of height h = R + s: pi h^2 (3R - h) / 3 = pi (R + s)^2 (2R - s) / 3
    for |s| <= R, 0 below -R and 4/3 pi R^3 above R (s may be +-inf).
    """
    c = min(max(s, -r), r)
    h = r + c
    return math.pi * h * h * (2.0 * r - c) / 3.0


@serial
def grain_measure_below(s, r, dimension):
    """The disk's area (``dimension`` 2) or the sphere's volume (3) left of a plane
    ``s`` from its centre."""
    if dimension == 2:
        return disk_area_below(s, r)
    return sphere_volume_below(s, r)


@serial
def grain_measure(r, dimension):
    """The disk's area pi R^2 (``dimension`` 2) or the sphere's volume 4/3 pi R^3 (3)."""
    if dimension == 2:
        return math.pi * r * r
    return 4.0 / 3.0 * math.pi * r * r * r


@serial
def _split_totals(x, radius, mass, lo, hi, inner, area, mass_out, dimension):
    for i in range(len(x)):
        r = radius[i]
        per_area = mass[i] / grain_measure(r, dimension)
        below = grain_measure_below(inner[lo[i]] - x[i], r, dimension)
        for b in range(lo[i], hi[i] + 1):
            above = grain_measure_below(inner[b + 1] - x[i], r, dimension)  # = next's left
            a = above - below
            below = above
            area[b] += a
            mass_out[b] += a * per_area


def split_totals(x, radius, mass, edges, dimension: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Grain area (disks, ``dimension`` 2) or volume (spheres, 3) and mass per bin, each
    grain split exactly between the bins it overlaps (the parts beyond the first or
    last edge count in the end bin, as :func:`bin_index` clips centres, so the totals
    are the grains' whatever the edges), in one compiled pass over the grains and
    their bins (a numpy split's (N, m) arrays were a noticeable share of a weak shock
    run: benchmarks/NOTES.md)."""
    if dimension not in (2, 3):
        raise ValueError(f"dimension {dimension}: grains are disks (2) or spheres (3)")
    x = np.ascontiguousarray(x, dtype=np.float64)
    r = np.ascontiguousarray(radius, dtype=np.float64)
    n = len(edges) - 1
    inner = np.concatenate([[-np.inf], np.asarray(edges[1:-1], float), [np.inf]])
    area = np.zeros(n)
    mass_out = np.zeros(n)
    _split_totals(x, r, np.ascontiguousarray(mass, dtype=np.float64), bin_index(x - r, edges),
                  bin_index(x + r, edges), inner, area, mass_out, dimension)
    return area, mass_out


def _dimension(pos, lz) -> int:
    """2 for disks ((N, 2) positions, no ``lz``), 3 for spheres ((N, 3), ``lz`` given)."""
    dim = np.shape(pos)[1]
    if dim not in (2, 3):
        raise ValueError(f"positions of shape {np.shape(pos)}: disks (N, 2) or spheres (N, 3)")
    if (dim == 3) != (lz is not None):
        raise ValueError("the z period lz is given for spheres ((N, 3) positions) and only them")
    return dim


def profiles(pos, vel, radius, mass, grain, edges, ly, lz=None) -> dict[str, np.ndarray]:
    """All :data:`FIELDS` (disks) or :data:`FIELDS_3D` (spheres) on the bins ``edges``.

    pos, vel ((N, D)): disks for D = 2, spheres for D = 3; radius, mass ((N,)); grain
    ((N, WIDTH)): the per-grain table of :func:`granshock_cli.md.forces.grain_observables`
    (columns named in :mod:`granshock_cli.md.grain_table`); ly: the period in y [d]; lz:
    the period in z [d], given for spheres only. A bin is the slab of its width x ly
    (x lz). ``packing_fraction`` and ``density`` split each grain between the bins it
    overlaps (:func:`split_totals`; mass in a bin = grain mass x area or volume
    fraction); the other fields bin grains by centre. The temperature is per degree
    of freedom (D per grain). Stresses are the virials per slab area or volume; the
    pressure is the trace over D. Spheres need the 3D table's W_zz, W_xz, W_yz
    columns.
    """
    dim = _dimension(pos, lz)
    if dim == 3 and np.shape(grain)[1] < WIDTH_3D:
        raise ValueError(f"spheres need the 3D per-grain table ({WIDTH_3D} columns), "
                         f"not {np.shape(grain)[1]}")
    idx = bin_index(pos[:, 0], edges)
    n = len(edges) - 1

    def total(w):
        return np.bincount(idx, weights=w, minlength=n)

    area = np.diff(edges) * ly if dim == 2 else np.diff(edges) * ly * lz
    count = np.bincount(idx, minlength=n).astype(float)
    split_area, split_mass = split_totals(pos[:, 0], radius, mass, edges, dim)
    m = total(mass)
    has = m > 0
    safe_m = np.where(has, m, 1.0)
    u = [np.where(has, total(mass * vel[:, k]) / safe_m, 0.0) for k in range(dim)]
    kin = [total(mass * dv * dv) for dv in (vel[:, k] - u[k][idx] for k in range(dim))]
    temperature = np.where(count > 0, 0.5 * sum(kin[1:], kin[0]) / (dim * np.maximum(count, 1)),
                           0.0)
    contacts = total(grain[:, G_CONTACTS])
    overlap = np.where(contacts > 0, total(grain[:, G_OVERLAP]) / np.maximum(contacts, 1), 0.0)
    sxx = total(grain[:, G_WXX]) / area
    syy = total(grain[:, G_WYY]) / area
    out = {
        "count": count,
        "packing_fraction": split_area / area,
        "density": split_mass / area,
        "temperature": temperature,
        "sigma_xx": sxx,
        "sigma_yy": syy,
        "sigma_xy": total(grain[:, G_WXY]) / area,
        "overlap": overlap,
        "elastic_energy": total(grain[:, G_ENERGY]) / area,
    }
    for axis, ua, ka in zip("xyz", u, kin, strict=False):
        out[f"u_{axis}"] = ua
        out[f"kinetic_{axis}{axis}"] = ka / area
    if dim == 2:
        out["pressure"] = 0.5 * (sxx + syy)
    else:
        szz = total(grain[:, G_WZZ]) / area
        out["sigma_zz"] = szz
        out["sigma_xz"] = total(grain[:, G_WXZ]) / area
        out["sigma_yz"] = total(grain[:, G_WYZ]) / area
        out["pressure"] = (sxx + syy + szz) / 3.0
    return {k: out[k] for k in (FIELDS if dim == 2 else FIELDS_3D)}


def strip_velocity(pos, vel, mass, edges, ly, n_strips) -> np.ndarray:
    """Mass-weighted u_x on (n_strips, n_bins) cells: y strips of height ly / n_strips."""
    n = len(edges) - 1
    ix = np.clip(np.searchsorted(edges, pos[:, 0], side="right") - 1, 0, n - 1)
    iy = np.clip((np.mod(pos[:, 1], ly) / ly * n_strips).astype(np.int64), 0, n_strips - 1)
    cell = iy * n + ix
    m = np.bincount(cell, weights=mass, minlength=n * n_strips)
    p = np.bincount(cell, weights=mass * vel[:, 0], minlength=n * n_strips)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(m > 0, p / m, 0.0)
    return u.reshape(n_strips, n)


def cell_velocity(pos, vel, mass, edges, ly, lz, n_cells) -> np.ndarray:
    """Mass-weighted u_x of spheres ((N, 3) positions) on (n_y, n_z, n_bins) cells: the
    y-z plane cut into ``n_cells`` = (n_y, n_z) columns of ly / n_y x lz / n_z, so
    that each column has a front (the 3D form of :func:`strip_velocity`)."""
    n = len(edges) - 1
    n_y, n_z = n_cells
    ix = np.clip(np.searchsorted(edges, pos[:, 0], side="right") - 1, 0, n - 1)
    iy = np.clip((np.mod(pos[:, 1], ly) / ly * n_y).astype(np.int64), 0, n_y - 1)
    iz = np.clip((np.mod(pos[:, 2], lz) / lz * n_z).astype(np.int64), 0, n_z - 1)
    cell = (iy * n_z + iz) * n + ix
    size = n * n_y * n_z
    m = np.bincount(cell, weights=mass, minlength=size)
    p = np.bincount(cell, weights=mass * vel[:, 0], minlength=size)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(m > 0, p / m, 0.0)
    return u.reshape(n_y, n_z, n)


STRIP_SIZE = 5.0  # [d] the side of a roughness cell for record.strips: auto


def auto_strips(ly: float, lz: float | None = None) -> int:
    """record.strips: auto: y strips about 5 d high (disks), or the side k of a k x k
    grid of y-z columns about 5 d a side (spheres, k from sqrt(ly lz)); at least 1."""
    side = ly if lz is None else math.sqrt(ly * lz)
    return max(1, round(side / STRIP_SIZE))


def front_cells(pos, vel, mass, edges, ly, lz, n_strips) -> np.ndarray:
    """u_x on the roughness cells: (n_strips, n_bins) y strips of disks (lz None), or
    (k, k, n_bins) y-z columns of spheres (k = n_strips)."""
    if lz is None:
        return strip_velocity(pos, vel, mass, edges, ly, n_strips)
    return cell_velocity(pos, vel, mass, edges, ly, lz, (n_strips, n_strips))
