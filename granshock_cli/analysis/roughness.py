"""Front roughness: Delta_x(t) = std over y strips of the strip fronts x0(y, t)."""

from __future__ import annotations

import numpy as np


def roughness_series(strips: np.ndarray) -> np.ndarray:
    """Delta_x per record from ``strips`` ((n_records, n_strips)); 0 with one strip."""
    strips = np.asarray(strips, float)
    if strips.ndim != 2 or strips.shape[1] < 2:
        return np.zeros(len(strips))
    return strips.std(axis=1)


def plateau(series: np.ndarray, window: list[int]) -> float:
    """Mean of the second half of the steady window (the roughness has saturated)."""
    late = window[len(window) // 2 :]
    return float(np.mean(np.asarray(series)[late])) if late else float("nan")
