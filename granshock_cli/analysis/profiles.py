"""Transverse-averaged profiles on x bins (DESIGN.md section 4).

Grains are assigned to the bin of their centre. Per bin: packing fraction,
mass density, mass-weighted mean velocity, granular temperature (kinetic
energy of the velocity fluctuations per grain and per degree of freedom),
contact stress from the per-grain virial, kinetic stress of the fluctuations,
mean overlap over the grains' contacts, elastic energy density.
"""

from __future__ import annotations

import numpy as np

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


def profiles(pos, vel, radius, mass, grain, edges, ly) -> dict[str, np.ndarray]:
    """All :data:`FIELDS` on the bins ``edges``.

    pos, vel ((N, 2)); radius, mass ((N,)); grain ((N, 7)): the per-grain table of
    :func:`granshock_cli.md.forces.grain_observables` (energy, W_xx, W_yy, W_xy,
    contacts, wall contacts, overlap sum); ly: the period in y [d].
    """
    idx = bin_index(pos[:, 0], edges)
    n = len(edges) - 1

    def total(w):
        return np.bincount(idx, weights=w, minlength=n)

    area = np.diff(edges) * ly
    count = np.bincount(idx, minlength=n).astype(float)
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
    contacts = total(grain[:, 4])
    overlap = np.where(contacts > 0, total(grain[:, 6]) / np.maximum(contacts, 1), 0.0)
    sxx = total(grain[:, 1]) / area
    syy = total(grain[:, 2]) / area
    return {
        "count": count,
        "packing_fraction": total(np.pi * radius**2) / area,
        "density": m / area,
        "u_x": ux,
        "u_y": uy,
        "temperature": temperature,
        "sigma_xx": sxx,
        "sigma_yy": syy,
        "sigma_xy": total(grain[:, 3]) / area,
        "pressure": 0.5 * (sxx + syy),
        "kinetic_xx": kxx / area,
        "kinetic_yy": kyy / area,
        "overlap": overlap,
        "elastic_energy": total(grain[:, 0]) / area,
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
