"""The crossover piston speed u_P* of one delta0, by several estimators, with honest errors.

u_P* marks the crossover from acoustic to shock-like fronts (Sec. III.C). In 2D the
measured M(u_P) does not have the 1D chain's shape exactly (the shear modulus and
the excess contacts add a delta0^(1/2) correction), so how u_P* is read off matters,
and the exponent of u_P* ~ delta0^b is given by each estimator side by side:

* ``definition``: c0 delta0 / (2R) with the measured c0
  (:func:`granshock_cli.theory.crossover_speed`); its exponent is 1 + c0's, so it
  tests c0, not the crossover;
* ``template_all``: the chain's master curve fitted to every point (one parameter);
* ``template_window``: the same fit on one u_P/u_P* window common to every delta0
  (iterated), so a mismatch of shape biases every delta0 alike;
* ``template_shape``: u_P* and the template's alpha (alpha_eff) fitted together
  per delta0 on the common window: free of the chain's shape within the family;
* ``crossing``: the u_P at which M first reaches :data:`CROSSING_MACH` (log
  interpolation), over the template's own crossing y_c, on the others' scale.

Errors hold the fit's (from the scatter), c0's as the normalisation of M (by
refitting with c0 shifted: u_P* is 5-15 times as sensitive, in log, as c0) and,
with seeds, c0's spread over the packings.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq, minimize_scalar

from granshock_cli import theory
from granshock_cli.analysis.fitting import nonlinear_fit

# M = 1.2 is where the weak regime ends (y ~ 2.7 on the Hertz template): high
# enough that M - 1 stands well above the 1-3 % error of v_S (at 1.1 the c0
# sensitivity dlog u / dlog c0 = 1 / (dlog M / dlog y) is 13.5, at 1.2 it is
# 9.6), low enough that every delta0 of the fig5 grid reaches it before its
# refusals (M <= 1.38 at delta0 = 1e-2).
CROSSING_MACH = 1.2
C0_STEP = 0.01  # relative shift of c0 for the sensitivity refits
ALPHA_EFF_BOUNDS = (2.0 + 1e-6, 8.0)
Y_RANGE = 1e6  # fits keep u_P/u_P* within [1/Y_RANGE, Y_RANGE]


@lru_cache(maxsize=256)
def _template_log(alpha: float, delta0: float, r: float) -> PchipInterpolator:
    """log M against log y of the master curve, from its closed parametric form."""
    x = 1.0 + np.geomspace(1e-7, 1e7, 600)
    y, m = theory.master_curve_parametric(x, alpha=alpha, delta0=delta0, R=r)
    return PchipInterpolator(np.log(y), np.log(m), extrapolate=False)


def template(y, alpha: float, delta0: float, r: float = 0.5) -> np.ndarray:
    """theory.master_curve(y, alpha, delta0, R) to a relative 1e-6, ~100x faster.

    The fits evaluate the curve thousands of times (the exact one solves for
    delta_S by bisection, 2.5 ms a call); monotone cubic interpolation of the
    parametric form on 600 points is within 1e-6 for alpha <= 6 and
    u_P/u_P* in [1e-6, 1e6] (checked in the tests), nan outside.
    """
    f = _template_log(float(alpha), float(delta0), float(r))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.exp(f(np.log(np.asarray(y, float))))


# eq=False: curves are compared by identity (their arrays have no truth value)
@dataclass(frozen=True, eq=False)
class Curve:
    """One delta0's measured Mach curve M(u_P), points sorted by u_P.

    mach_err: relative error of each M (independent between points);
    c0_err_norm: relative error of c0 as the normalisation of M (common to all
    points); c0_err_ensemble: relative spread of c0 over packings (0 for one
    packing); c0_err_law: relative error of c0 as used in the c0(delta0) law.
    """

    key: str
    delta0: float
    u_p: np.ndarray
    mach: np.ndarray
    mach_err: np.ndarray
    c0: float
    c0_err_norm: float
    c0_err_ensemble: float
    c0_err_law: float


def _log_ustar_bounds(u_p: np.ndarray) -> tuple[float, float]:
    """log u_P* keeping every u_P/u_P* in [1e-6, 1e6], inside the template's range."""
    return (math.log(float(u_p.max())) - math.log(Y_RANGE),
            math.log(float(u_p.min())) + math.log(Y_RANGE))


def fit_ustar(u_p, mach, alpha: float, delta0: float, r: float = 0.5) -> dict:
    """u_P* putting (u_P / u_P*, M) on the theory's master curve (1-parameter fit).

    Least squares in log M; the error is the Gauss-Newton one scaled by the
    residual variance (the scatter, including any mismatch of shape).
    """
    u_p = np.asarray(u_p, float)
    mach = np.asarray(mach, float)
    ok = (u_p > 0) & (mach > 0) & np.isfinite(mach)
    u_p, mach = u_p[ok], mach[ok]
    if len(u_p) < 2:
        return {"u_star": math.nan, "u_star_err": math.nan, "residual": math.nan, "n": len(u_p)}

    def cost(log_us):
        m_th = template(u_p / math.exp(log_us), alpha, delta0, r)
        return float(np.sum(np.log(mach / m_th) ** 2))

    best = minimize_scalar(cost, bounds=_log_ustar_bounds(u_p), method="bounded",
                           options={"xatol": 1e-10})
    ls = float(best.x)
    h = 1e-3
    curv = (cost(ls + h) - 2 * cost(ls) + cost(ls - h)) / h**2
    dof = max(len(u_p) - 1, 1)
    var = (best.fun / dof) * 2.0 / curv if curv > 0 else math.nan
    return {"u_star": math.exp(ls), "u_star_err": math.exp(ls) * math.sqrt(var)
            if var == var else math.nan, "residual": math.sqrt(best.fun / len(u_p)),
            "n": len(u_p)}


def fit_ustar_shape(u_p, mach, alpha: float, delta0: float, r: float = 0.5,
                    u_start: float | None = None) -> dict:
    """u_P* and alpha_eff of the master curve M(u_P/u_P*; alpha_eff), fitted together.

    Least squares in log M over both (no weights; errors from the scatter).
    ``alpha`` is the starting value; ``at_bound`` says alpha_eff hit its bounds
    (then its error means little).
    """
    u_p = np.asarray(u_p, float)
    mach = np.asarray(mach, float)
    ok = (u_p > 0) & (mach > 0) & np.isfinite(mach)
    u_p, lm = u_p[ok], np.log(mach[ok])
    nan = {"u_star": math.nan, "u_star_err": math.nan, "alpha_eff": math.nan,
           "alpha_eff_err": math.nan, "residual": math.nan, "n": len(u_p), "at_bound": False}
    if len(u_p) < 3:
        return nan
    if u_start is None or not math.isfinite(u_start):
        u_start = fit_ustar(u_p, np.exp(lm), alpha, delta0, r)["u_star"]

    def resid(p):
        return lm - np.log(template(u_p / math.exp(p[0]), p[1], delta0, r))

    a0 = min(max(alpha, ALPHA_EFF_BOUNDS[0] + 0.01), ALPHA_EFF_BOUNDS[1] - 0.01)
    ls_lo, ls_hi = _log_ustar_bounds(u_p)
    ls0 = min(max(math.log(u_start), ls_lo + 1e-6), ls_hi - 1e-6)
    fit = nonlinear_fit(resid, [ls0, a0], weighted=False,
                        bounds=([ls_lo, ALPHA_EFF_BOUNDS[0]], [ls_hi, ALPHA_EFF_BOUNDS[1]]))
    us = math.exp(fit.params[0])
    a_eff = float(fit.params[1])
    at_bound = bool(min(a_eff - ALPHA_EFF_BOUNDS[0], ALPHA_EFF_BOUNDS[1] - a_eff) < 1e-3)
    return {"u_star": us, "u_star_err": us * fit.err(0), "alpha_eff": a_eff,
            "alpha_eff_err": fit.err(1), "residual": math.sqrt(fit.chi2 / len(u_p)),
            "n": len(u_p), "at_bound": at_bound}


def crossing_speed(u_p, mach, mach_err, m_c: float = CROSSING_MACH) -> dict:
    """The u_P at which M first reaches m_c coming from the weak side, log-interpolated.

    ln u_c = ln u_i + t (ln u_{i+1} - ln u_i), t = (ln m_c - ln M_i)/(ln M_{i+1} - ln M_i)
    for the first i with M_i < m_c <= M_{i+1}. err_rel: from the two points'
    relative errors; sens_c0 = dlog u_c / dlog c0 (M scales as 1/c0). When the
    data do not bracket m_c, u_cross is nan and ``reason`` says why.
    """
    u = np.asarray(u_p, float)
    m = np.asarray(mach, float)
    e = np.asarray(mach_err, float)
    nan = {"u_cross": math.nan, "err_rel": math.nan, "sens_c0": math.nan}
    if len(m) < 2:
        return {**nan, "reason": f"{len(m)} points"}
    if m[0] >= m_c:
        return {**nan, "reason": f"M = {m[0]:.3g} >= {m_c} already at the weakest piston"}
    up = np.nonzero((m[:-1] < m_c) & (m[1:] >= m_c))[0]
    if len(up) == 0:
        return {**nan, "reason": f"M never reaches {m_c} (largest M = {np.nanmax(m):.3g})"}
    i = int(up[0])
    dlu = math.log(u[i + 1] / u[i])
    dlm = math.log(m[i + 1] / m[i])
    t = math.log(m_c / m[i]) / dlm
    ln_u = math.log(u[i]) + t * dlu
    err = abs(dlu / dlm) * math.hypot((1.0 - t) * e[i], t * e[i + 1])
    return {"u_cross": math.exp(ln_u), "err_rel": err, "sens_c0": dlu / dlm, "reason": None}


def template_crossing(m_c: float, alpha: float, delta0: float, r: float = 0.5) -> float:
    """y_c with master_curve(y_c) = m_c: the template's own crossing of m_c."""
    def f(ly):
        return float(template(math.exp(ly), alpha, delta0, r)) - m_c

    return math.exp(brentq(f, -math.log(Y_RANGE), math.log(Y_RANGE), xtol=1e-12))


def c0_refits(fit: Callable[[np.ndarray, np.ndarray], dict], u_p, mach) -> tuple[dict, dict]:
    """The fit with c0 shifted up and down by exp(C0_STEP) (M scaled by exp(-+C0_STEP))."""
    return fit(u_p, mach * math.exp(-C0_STEP)), fit(u_p, mach * math.exp(C0_STEP))


def c0_sensitivity(fit: Callable[[np.ndarray, np.ndarray], dict], u_p, mach) -> float:
    """dlog u_P* / dlog c0 of a fit, by central differences over c0_refits."""
    up, down = c0_refits(fit, u_p, mach)
    return math.log(up["u_star"] / down["u_star"]) / (2.0 * C0_STEP)


def total_error(u_star: float, fit_rel: float, sens: float, curve: Curve) -> float:
    """Absolute error of u_P*: the fit's, c0's as a normalisation, c0's over packings.

    An unknown c0 error (nan: c0 from the theory, or no seeds for the spread)
    adds nothing; an unknown fit error or sensitivity leaves the total unknown.
    """
    if not (math.isfinite(u_star) and math.isfinite(fit_rel) and math.isfinite(sens)):
        return math.nan
    norm = curve.c0_err_norm if math.isfinite(curve.c0_err_norm) else 0.0
    ens = curve.c0_err_ensemble if math.isfinite(curve.c0_err_ensemble) else 0.0
    return u_star * math.sqrt(fit_rel**2 + (sens * norm) ** 2 + ens**2)
