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
    slope_first_err: float  # their errors from the late-half noise model
    slope_second_err: float
    steady: bool  # drift within steady_tol x v_S (as steadiness() judges it)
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


def noise_model(t: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(sigma, inflation) of the trajectory's noise about a line, from its late half.

    sigma: the residual standard deviation of a line through the second half of
    the records [d]; inflation: sqrt((1 + r) / (1 - r)) for their lag-1
    correlation r (:func:`corrected_error`). The late half because the transient
    is at the start: its curvature would pass for correlated noise.
    """
    h = len(t) // 2
    _, _, _, res = linear_fit(t[h:], x[h:])
    sigma = math.sqrt(float(res @ res) / max(len(res) - 2, 1))
    infl, _ = corrected_error(1.0, res)
    return sigma, infl


def window_noise(t, x, tw, xw) -> tuple[float, float]:
    """The noise model of the fit window (t, x: every kept record; tw, xw: the window).

    The window's own late half, unless that half has fewer than 3 records: a line
    through two points leaves no residual, so its noise would be 0 and the drift
    error of the steadiness verdict round-off (a short imported run showed a drift
    "1.7e11 sigma" off). Then the late half of every kept record measures it.
    """
    if len(tw) - len(tw) // 2 >= 3:
        return noise_model(tw, xw)
    return noise_model(t, x)


def _halves(t, x, noise):
    """Slopes of the two halves of (t, x) and their errors under the ``noise`` model.

    The errors must count the correlation of the noise: with naive errors the
    transient rule takes the slow wander of a correlated trajectory for a
    transient, the window start follows the noise, and v_S_err (which does not
    count that choice) is 1.5x too small at the lag-1 correlation 0.87 of real
    runs. They must not count the transient's own curvature either (that would
    hide it), hence one noise model from the late records for every window.
    """
    sigma, infl = noise
    h = len(t) // 2
    out = []
    for tt, xx in ((t[:h], x[:h]), (t[h:], x[h:])):
        b, _, _, _ = linear_fit(tt, xx)
        dt = tt - tt.mean()
        out.append((b, sigma * infl / math.sqrt(float(dt @ dt))))
    (b1, e1), (b2, e2) = out
    return b1, b2, e1, e2


def fit_front_speed(t: np.ndarray, x: np.ndarray, x_min: float, x_max: float,
                    steady_tol: float = STEADY_TOL) -> SpeedFit | None:
    """Fit the front speed over the steady window.

    The window rule, from the data:

    1. keep records with the front in [x_min, x_max]: the caller excludes the
       piston's neighbourhood and the approach to the far wall;
    2. the transient is over at the earliest record (among the first half of
       those kept) from which the slopes of the two halves of the remaining
       window agree within three combined standard errors, the errors from the
       noise of the late half of the records (:func:`noise_model`); if no start
       qualifies, the second half of the records is used;
    3. ``steady``: the two half-window slopes differ by at most ``steady_tol``
       of v_S (the run's verdict, with M - 1's own question, is :func:`steadiness`).

    v_S_err is the slope error corrected for the lag-1 correlation of the
    window's residuals. Returns None when fewer than :data:`MIN_POINTS` records
    are usable.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    keep = (x >= x_min) & (x <= x_max)
    t, x = t[keep], x[keep]
    if len(t) < MIN_POINTS:
        return None
    noise = noise_model(t, x)
    start = len(t) // 2
    for i in range(0, len(t) // 2 + 1):
        if len(t) - i < MIN_POINTS:
            break
        b1, b2, se1, se2 = _halves(t[i:], x[i:], noise)
        if abs(b1 - b2) <= 3.0 * math.hypot(se1, se2) + 1e-12 * abs(b1 + b2):
            start = i
            break
    tw, xw = t[start:], x[start:]
    b, a, se, res = linear_fit(tw, xw)
    err, rho = corrected_error(se, res)
    b1, b2, e1, e2 = _halves(tw, xw, window_noise(t, x, tw, xw))
    steady = bool(b > 0 and abs(b1 - b2) <= steady_tol * b)
    return SpeedFit(
        v_s=b, v_s_err=err, x0=a, t_start=float(tw[0]), t_end=float(tw[-1]), n_points=len(tw),
        slope_first=b1, slope_second=b2, slope_first_err=e1, slope_second_err=e2,
        steady=steady, residual_rms=float(np.sqrt(np.mean(res**2))), autocorrelation=rho,
    )


def fit_trajectory(t: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """Slope of x(t) over the given records and its error corrected for correlated
    residuals (NaN, NaN with fewer than :data:`MIN_POINTS` finite records)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    ok = np.isfinite(t) & np.isfinite(x)
    if ok.sum() < MIN_POINTS:
        return math.nan, math.nan
    b, _, se, res = linear_fit(t[ok], x[ok])
    return b, corrected_error(se, res)[0]


def steadiness(fit: SpeedFit, c0: float | None, tol: float) -> dict:
    """Does the front move at constant speed, and is its excess over sound resolved?

    The drift is the difference of the two half-window slopes, b2 - b1, with its
    error from the late-half noise (:func:`noise_model`).

    * ``steady``: v_S > 0 and |drift| <= tol x v_S over the fit window: the front
      moves at constant speed (basis ``"v_S"``, scale v_S). ``steady_resolved``:
      2 x drift error <= tol x v_S, the data could show a steady front steady;
    * ``mach_excess_resolved``: |drift| <= tol x |v_S - c0|, the drift small
      against the excess over sound that M - 1 measures (for a weak shock at
      M = 1.01 a drift of 5 % of v_S is five times that excess: the front is
      steady, but its M - 1 is not resolved). c0 = 0 (sonic vacuum): the excess
      is v_S itself; c0 unknown (None or NaN): None. ``mach_excess_scale`` is
      |v_S - c0|.
    """
    v = fit.v_s
    drift = fit.slope_second - fit.slope_first
    drift_err = math.hypot(fit.slope_first_err, fit.slope_second_err)
    scale = abs(v)
    known = c0 is not None and math.isfinite(c0)
    excess = (abs(v - c0) if c0 > 0 else abs(v)) if known else math.nan
    return {
        "steady": bool(v > 0 and abs(drift) <= tol * scale),
        "steady_basis": "v_S", "steady_scale": scale, "steady_drift": drift,
        "steady_drift_err": drift_err, "steady_tol": tol,
        "steady_resolved": bool(2.0 * drift_err <= tol * scale),
        "mach_excess_resolved": bool(v > 0 and abs(drift) <= tol * excess) if known else None,
        "mach_excess_scale": excess,
    }
