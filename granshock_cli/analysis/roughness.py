"""Front roughness: Delta_x(t) = the rms spread of the fronts x0 of the strips (disks:
y strips, a line of fronts) or of the y-z columns (spheres: a front surface
x0(y, z, t), a 2D interface) about their mean."""

from __future__ import annotations

import numpy as np


def roughness_series(strips: np.ndarray) -> np.ndarray:
    """Delta_x per record from ``strips``: (n_records, n_strips) fronts of y strips, or
    (n_records, n_y, n_z) fronts of y-z columns, the population standard deviation
    over the strips or the whole grid; 0 with one strip or one column."""
    strips = np.asarray(strips, float)
    if strips.ndim == 3 and strips.shape[1] * strips.shape[2] >= 2:
        return strips.reshape(len(strips), -1).std(axis=1)
    if strips.ndim != 2 or strips.shape[1] < 2:
        return np.zeros(len(strips))
    return strips.std(axis=1)


def plateau(series: np.ndarray, window: list[int]) -> float:
    """Mean of the second half of the steady window (the roughness has saturated)."""
    late = window[len(window) // 2 :]
    return float(np.mean(np.asarray(series)[late])) if late else float("nan")
