"""Front position: where u_x first falls below u_P / 2 from the undisturbed side."""

from __future__ import annotations

import numpy as np


def front_position(centres: np.ndarray, u: np.ndarray, u_p: float) -> float:
    """Front on a binned profile ``u`` (bin ``centres``), interpolated linearly.

    Scans from the right (undisturbed) end for the first bin with u >= u_P / 2 and
    interpolates between it and its right neighbour. Returns the left edge of the
    profile if no bin is disturbed yet and the right end if every bin is.
    """
    half = 0.5 * u_p
    above = np.nonzero(u >= half)[0]
    if len(above) == 0:
        return float(centres[0])
    b = above[-1]
    if b == len(u) - 1:
        return float(centres[-1])
    u0, u1 = u[b], u[b + 1]
    frac = (u0 - half) / (u0 - u1) if u0 != u1 else 0.0
    return float(centres[b] + frac * (centres[b + 1] - centres[b]))


def strip_fronts(centres: np.ndarray, u_strips: np.ndarray, u_p: float) -> np.ndarray:
    """:func:`front_position` of each row of ``u_strips``: (n_strips, n_bins), y strips
    of disks, gives (n_strips,); (n_y, n_z, n_bins), y-z cells of spheres, (n_y, n_z)."""
    u_strips = np.asarray(u_strips)
    if u_strips.ndim == 2:
        return np.array([front_position(centres, row, u_p) for row in u_strips])
    rows = u_strips.reshape(-1, u_strips.shape[-1])
    fronts = np.array([front_position(centres, row, u_p) for row in rows])
    return fronts.reshape(u_strips.shape[:-1])


def momentum_fronts(edges: np.ndarray, u_x: np.ndarray, piston: np.ndarray,
                    u_p: float) -> np.ndarray:
    """The equivalent-step front X = x_piston + int_{x_piston} u dx / u_P of each record.

    edges ((n_bins + 1,)) [d]; u_x ((n_records, n_bins)) [d/t]: the binned
    profiles, constant on each bin; piston ((n_records,)) [d]. The step of height
    u_P from the piston to X carries the profile's integral of u, so X moves at
    v_S whatever the front's shape once that shape is steady, and it does not
    depend on where the profile crosses u_P / 2 (the half-height front does,
    when a spreading front changes its shape). The bin holding the piston
    counts from the piston on; bins behind it count nothing.
    """
    edges = np.asarray(edges, float)
    u_x = np.atleast_2d(np.asarray(u_x, float))
    piston = np.asarray(piston, float).reshape(-1)
    lo = np.maximum(edges[None, :-1], piston[:, None])
    length = np.clip(edges[None, 1:] - lo, 0.0, None)  # (n_records, n_bins)
    return piston + (u_x * length).sum(axis=1) / u_p
