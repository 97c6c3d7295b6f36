"""The steady profile in the co-moving frame and its shape (Sec. III.D, Fig. 6-7).

Fit: u(X) = u_P / (1 + sum_i exp(p_i (X - X0))) with one and with three terms,
p_i > 0 (the front moves towards +x). Width Delta = u_P / max(du/dX) and
asymmetry Q = int_{x*}^inf u dX / int_{-inf}^{x*} (u_P - u) dX, u(x*) = u_P / 2,
both evaluated on the three-term fit (the averaged data are noisy; the raw
values from the data are reported beside them).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit


def comoving_profile(centres, profiles, fronts, window, x_lo_of, x_hi, grid_step,
                     behind=None, ahead=None):
    """Average of the profiles over records ``window`` as a function of X = x - x_front.

    x_lo_of(k): the piston position at record k (bins closer than 2 d are dropped).
    Returns (X grid, mean u, number of records contributing per point).
    """
    behind = behind if behind is not None else max(fronts[k] - x_lo_of(k) for k in window)
    ahead = ahead if ahead is not None else max(x_hi - fronts[k] for k in window)
    grid = np.arange(-behind, ahead + grid_step / 2, grid_step)
    acc = np.zeros_like(grid)
    cnt = np.zeros_like(grid)
    for k in window:
        ok = (centres > x_lo_of(k) + 2.0) & (centres < x_hi - 1.0)
        xk = centres[ok] - fronts[k]
        if len(xk) < 2:
            continue
        vals = np.interp(grid, xk, profiles[k][ok], left=np.nan, right=np.nan)
        good = np.isfinite(vals)
        acc[good] += vals[good]
        cnt[good] += 1
    with np.errstate(invalid="ignore"):
        mean = np.where(cnt > 0, acc / np.maximum(cnt, 1), np.nan)
    return grid, mean, cnt


def front_model(x, u_p, x0, *p):
    z = np.zeros_like(x, dtype=float)
    for pi in p:
        z = z + np.exp(np.clip(pi * (x - x0), -700.0, 700.0))
    return u_p / (1.0 + z)


@dataclass(frozen=True)
class ProfileFit:
    terms: int
    x0: float
    p: tuple
    residual_rms: float  # [same unit as u]
    width: float  # Delta [d]
    asymmetry: float  # Q
    converged: bool


def width_and_asymmetry(x: np.ndarray, u: np.ndarray, u_p: float) -> tuple[float, float]:
    """Delta = u_P / max(-du/dX) and Q on a sampled profile (u_P behind, 0 ahead)."""
    du = -np.gradient(u, x)
    dmax = float(np.nanmax(du))
    width = u_p / dmax if dmax > 0 else math.nan
    half = 0.5 * u_p
    above = np.nonzero(u >= half)[0]
    if len(above) == 0 or above[-1] == len(u) - 1:
        return width, math.nan
    b = above[-1]
    xs = x[b] + (u[b] - half) / (u[b] - u[b + 1]) * (x[b + 1] - x[b])
    ahead = x > xs
    q2 = np.trapezoid(np.r_[half, u[ahead]], np.r_[xs, x[ahead]])
    q1 = np.trapezoid(np.r_[u_p - u[~ahead], half], np.r_[x[~ahead], xs])
    return width, float(q2 / q1) if q1 > 0 else math.nan


def fit_profile(x: np.ndarray, u: np.ndarray, u_p: float, terms: int) -> ProfileFit | None:
    """Least-squares fit of the front model with ``terms`` exponentials."""
    ok = np.isfinite(u)
    x, u = x[ok], u[ok]
    if len(x) < 2 * terms + 4:
        return None
    w0, _ = width_and_asymmetry(x, np.clip(u, 0, None), u_p)
    w0 = w0 if math.isfinite(w0) and w0 > 0 else 5.0
    half = np.nonzero(u >= 0.5 * u_p)[0]
    x0 = float(x[half[-1]]) if len(half) else 0.0
    p0 = [4.0 / w0 * f for f in ((1.0,) if terms == 1 else (0.3, 1.0, 3.0))[:terms]]

    def model(xx, x0_, *p):
        return front_model(xx, u_p, x0_, *p)

    lo = [x.min()] + [1e-4] * terms
    hi = [x.max()] + [1e3] * terms
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, _ = curve_fit(model, x, u, p0=[x0, *p0], bounds=(lo, hi), maxfev=20000)
        converged = True
    except (RuntimeError, ValueError):
        popt = np.array([x0, *p0])
        converged = False
    res = u - model(x, *popt)
    fine = np.linspace(x.min(), x.max(), 20001)
    width, q = width_and_asymmetry(fine, model(fine, *popt), u_p)
    return ProfileFit(terms, float(popt[0]), tuple(float(v) for v in popt[1:]),
                      float(np.sqrt(np.mean(res**2))), width, q, converged)
