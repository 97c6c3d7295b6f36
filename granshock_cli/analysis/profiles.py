"""Transverse-averaged profiles on x bins (docs/analysis.md).

Packing fraction and mass density split each disk's area exactly between the
bins it overlaps (:func:`disk_area_below`, the circular-segment integral), so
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
    G_WYY,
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
def _split_totals(x, radius, mass, lo, hi, inner, area, mass_out):
    for i in range(len(x)):
        r = radius[i]
        per_area = mass[i] / (math.pi * r * r)
        below = disk_area_below(inner[lo[i]] - x[i], r)
        for b in range(lo[i], hi[i] + 1):
            above = disk_area_below(inner[b + 1] - x[i], r)  # right edge = next's left
            a = above - below
            below = above
            area[b] += a
            mass_out[b] += a * per_area


def split_totals(x, radius, mass, edges) -> tuple[np.ndarray, np.ndarray]:
    """Disk area and mass per bin, each disk split exactly between the bins it
    overlaps (the parts beyond the first or last edge count in the end bin, as
    :func:`bin_index` clips centres, so the totals are the disks' whatever the
    edges), in one compiled pass over the disks and their bins (a numpy split's
    (N, m) arrays were a noticeable share of a weak shock run: benchmarks/NOTES.md)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    r = np.ascontiguousarray(radius, dtype=np.float64)
    n = len(edges) - 1
    inner = np.concatenate([[-np.inf], np.asarray(edges[1:-1], float), [np.inf]])
    area = np.zeros(n)
    mass_out = np.zeros(n)
    _split_totals(x, r, np.ascontiguousarray(mass, dtype=np.float64), bin_index(x - r, edges),
                  bin_index(x + r, edges), inner, area, mass_out)
    return area, mass_out


def profiles(pos, vel, radius, mass, grain, edges, ly) -> dict[str, np.ndarray]:
    """All :data:`FIELDS` on the bins ``edges``.

    pos, vel ((N, 2)); radius, mass ((N,)); grain ((N, WIDTH)): the per-grain table of
    :func:`granshock_cli.md.forces.grain_observables` (columns named in
    :mod:`granshock_cli.md.grain_table`); ly: the period in y [d].
    ``packing_fraction`` and ``density`` split each disk between the bins it
    overlaps (:func:`split_totals`; mass in a bin = grain mass x area fraction);
    the other fields bin grains by centre.
    """
    idx = bin_index(pos[:, 0], edges)
    n = len(edges) - 1

    def total(w):
        return np.bincount(idx, weights=w, minlength=n)

    area = np.diff(edges) * ly
    count = np.bincount(idx, minlength=n).astype(float)
    split_area, split_mass = split_totals(pos[:, 0], radius, mass, edges)
    m = total(mass)
    has = m > 0
    safe_m = np.where(has, m, 1.0)
    ux = np.where(has, total(mass * vel[:, 0]) / safe_m, 0.0)
    uy = np.where(has, total(mass * vel[:, 1]) / safe_m, 0.0)
    dvx = vel[:, 0] - ux[idx]
    dvy = vel[:, 1] - uy[idx]
    kxx = total(mass * dvx * dvx)
    kyy = total(mass * dvy * dvy)
    temperature = np.where(count > 0, 0.5 * (kxx + kyy) / (2.0 * np.maximum(count, 1)), 0.0)
    contacts = total(grain[:, G_CONTACTS])
    overlap = np.where(contacts > 0, total(grain[:, G_OVERLAP]) / np.maximum(contacts, 1), 0.0)
    sxx = total(grain[:, G_WXX]) / area
    syy = total(grain[:, G_WYY]) / area
    return {
        "count": count,
        "packing_fraction": split_area / area,
        "density": split_mass / area,
        "u_x": ux,
        "u_y": uy,
        "temperature": temperature,
        "sigma_xx": sxx,
        "sigma_yy": syy,
        "sigma_xy": total(grain[:, G_WXY]) / area,
        "pressure": 0.5 * (sxx + syy),
        "kinetic_xx": kxx / area,
        "kinetic_yy": kyy / area,
        "overlap": overlap,
        "elastic_energy": total(grain[:, G_ENERGY]) / area,
    }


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
