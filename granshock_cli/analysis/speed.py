"""Shock speed from the front trajectory, with a data-driven steady window."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

MIN_POINTS = 8  # records needed for a fit
STEADY_TOL = 0.05  # two halves of the window may differ in slope by this fraction


@dataclass(frozen=True)
class SpeedFit:
    """Linear fit x_front = x0 + v_S t over the steady window [t_start, t_end]."""

    v_s: float  # [d/t]
    v_s_err: float  # standard error, corrected for autocorrelated residuals
    x0: float
    t_start: float
    t_end: float
    n_points: int
    slope_first: float  # slopes of the two halves of the window
    slope_second: float
    steady: bool
    residual_rms: float  # [d]
    autocorrelation: float  # lag-1 autocorrelation of the residuals

    def as_dict(self) -> dict:
        return asdict(self)


def linear_fit(t: np.ndarray, x: np.ndarray) -> tuple[float, float, float, np.ndarray]:
    """Least squares x = a + b t: (b, a, naive standard error of b, residuals)."""
    n = len(t)
    tm = t.mean()
    dt = t - tm
    sxx = float(dt @ dt)
    b = float(dt @ (x - x.mean())) / sxx
    a = float(x.mean() - b * tm)
    res = x - (a + b * t)
    se = math.sqrt(float(res @ res) / max(n - 2, 1) / sxx) if n > 2 else math.inf
    return b, a, se, res


def corrected_error(se: float, res: np.ndarray) -> tuple[float, float]:
    """Inflate a slope error for lag-1 correlated residuals: var x (1 + r)/(1 - r)."""
    if len(res) < 4 or not np.any(res):
        return se, 0.0
    r = float(np.corrcoef(res[:-1], res[1:])[0, 1])
    if not math.isfinite(r):
        return se, 0.0
    r = min(max(r, 0.0), 0.95)
    return se * math.sqrt((1.0 + r) / (1.0 - r)), r


def _halves(t, x):
    h = len(t) // 2
    b1, _, se1, _ = linear_fit(t[:h], x[:h])
    b2, _, se2, _ = linear_fit(t[h:], x[h:])
    return b1, b2, se1, se2


def fit_front_speed(t: np.ndarray, x: np.ndarray, x_min: float, x_max: float,
                    steady_tol: float = STEADY_TOL) -> SpeedFit | None:
    """Fit the front speed over the steady window.

    The window rule, from the data:

    1. keep records with the front in [x_min, x_max]: the caller excludes the
       piston's neighbourhood and the approach to the far wall;
    2. the transient is over at the earliest record (among the first half of
       those kept) from which the slopes of the two halves of the remaining
       window agree within three combined standard errors; if no start
       qualifies, the second half of the records is used;
    3. ``steady``: the two half-window slopes differ by at most ``steady_tol``
       of v_S.

    Returns None when fewer than :data:`MIN_POINTS` records are usable.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    keep = (x >= x_min) & (x <= x_max)
    t, x = t[keep], x[keep]
    if len(t) < MIN_POINTS:
        return None
    start = len(t) // 2
    for i in range(0, len(t) // 2 + 1):
        if len(t) - i < MIN_POINTS:
            break
        b1, b2, se1, se2 = _halves(t[i:], x[i:])
        if abs(b1 - b2) <= 3.0 * math.hypot(se1, se2) + 1e-12 * abs(b1 + b2):
            start = i
            break
    tw, xw = t[start:], x[start:]
    b, a, se, res = linear_fit(tw, xw)
    err, rho = corrected_error(se, res)
    b1, b2, _, _ = _halves(tw, xw)
    steady = bool(b > 0 and abs(b1 - b2) <= steady_tol * b)
    return SpeedFit(
        v_s=b, v_s_err=err, x0=a, t_start=float(tw[0]), t_end=float(tw[-1]), n_points=len(tw),
        slope_first=b1, slope_second=b2, steady=steady,
        residual_rms=float(np.sqrt(np.mean(res**2))), autocorrelation=rho,
    )
