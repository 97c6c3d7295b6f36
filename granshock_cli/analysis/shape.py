"""The steady profile in the co-moving frame and its shape (Sec. III.D, Fig. 6-7).

Fit: u(X) = u_P / (1 + sum_i exp(p_i (X - X0))) with one and with three terms,
p_i > 0 (the front moves towards +x). Width Delta = u_P / max(du/dX) and
asymmetry Q = int_{x*}^inf u dX / int_{-inf}^{x*} (u_P - u) dX, u(x*) = u_P / 2,
both evaluated on the fits (the averaged data are noisy; the raw values from
the data are reported beside them).

A fit says when it fails (:attr:`ProfileFit.status`): ``converged`` (the only
status whose width and asymmetry are results), ``at_bound`` (a parameter at
its bound: the optimum is outside the model's range, so the value is the
bound's, not the data's), ``at_start`` (the optimiser did not move from its
starting guess), ``failed`` (the optimiser raised) and ``rejected`` (the
profile has no front, or the fit does not describe it). Width and asymmetry
are NaN unless the fit converged.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np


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


P_BOUNDS = (1e-4, 1e3)  # [1/d]: the rates p_i are searched in this range
# At a bound: a rate within 0.1 % of its bound (the optimiser stops short of a bound
# where the cost has flattened: measured 0.002 % short for a front too sharp for the
# grid), or the midpoint x0 within 1e-6 of the data's range from either end of it.
BOUND_TOL = 1e-3
START_TOL = 1e-9  # parameters this close (relative) to the starting guess have not moved
FRONT_LEVELS = (0.75, 0.25)  # a front: the behind end above 0.75 u_P, the ahead end below 0.25
RESIDUAL_MAX = 0.1  # a fit whose rms residual exceeds this x u_P does not describe the profile


@dataclass(frozen=True)
class ProfileFit:
    terms: int
    x0: float  # NaN when the optimiser failed
    p: tuple
    residual_rms: float  # [same unit as u]
    width: float  # Delta [d]; NaN unless converged
    asymmetry: float  # Q; NaN unless converged
    status: str  # converged | at_bound | at_start | failed | rejected
    reason: str = ""  # why, when not converged

    @property
    def converged(self) -> bool:
        """The fit's width and asymmetry are results (status ``converged``)."""
        return self.status == "converged"


def front_problem(x: np.ndarray, u: np.ndarray, u_p: float) -> str:
    """Why the sampled profile has no front to fit ("" if it has one).

    A front falls from u_P behind to 0 ahead: the mean of the first (behind)
    and of the last (ahead) tenth of the points, at least 3 each, must be
    above 0.75 u_P and below 0.25 u_P (:data:`FRONT_LEVELS`).
    """
    m = max(3, len(x) // 10)
    behind, ahead = float(np.mean(u[:m])), float(np.mean(u[-m:]))
    hi, lo = FRONT_LEVELS
    if behind < hi * u_p or ahead > lo * u_p:
        return (f"no front: u is {behind / u_p:.2f} u_P behind and {ahead / u_p:.2f} u_P "
                f"ahead (a front needs > {hi} and < {lo})")
    return ""


def _bound_problem(popt, lo, hi, names) -> str:
    span = hi[0] - lo[0]
    for i, (v, a, b, name) in enumerate(zip(popt, lo, hi, names, strict=True)):
        if i == 0:
            near_lo, near_hi = v - a <= 1e-6 * span, b - v <= 1e-6 * span
        else:
            near_lo, near_hi = v <= a * (1 + BOUND_TOL), v >= b * (1 - BOUND_TOL)
        if near_lo or near_hi:
            side, bound = ("lower", a) if near_lo else ("upper", b)
            return f"{name} = {v:.6g} at its {side} bound {bound:.6g}"
    return ""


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


def _judge(x, u, u_p, popt, p_start, lo, hi, model) -> tuple[str, str]:
    """Status and reason of a fit the optimiser returned (see the module docstring);
    the profile has a front (checked before the fit)."""
    names = ["x0", *(f"p{i + 1}" for i in range(len(popt) - 1))]
    if np.allclose(popt, p_start, rtol=START_TOL, atol=0.0):
        return "at_start", "the optimiser did not move from its starting guess"
    bound = _bound_problem(popt, lo, hi, names)
    if bound:
        return "at_bound", bound
    rms = float(np.sqrt(np.mean((u - model(x, *popt)) ** 2)))
    if rms > RESIDUAL_MAX * u_p:
        return "rejected", f"rms residual {rms / u_p:.3f} u_P > {RESIDUAL_MAX} u_P"
    return "converged", ""


def curve_fit(*args, **kwargs):
    """scipy.optimize.curve_fit, imported on first use: scipy.optimize costs
    ~0.3 s that a command which fits nothing need not pay at start-up."""
    from scipy.optimize import curve_fit as fit

    return fit(*args, **kwargs)


def fit_profile(x: np.ndarray, u: np.ndarray, u_p: float, terms: int) -> ProfileFit | None:
    """Least-squares fit of the front model with ``terms`` exponentials, with its status.

    None with fewer than 2 terms + 4 finite points. A profile without a front
    (:func:`front_problem`) is rejected before any fit. The width and asymmetry
    are those of the fitted curve (on a fine grid) when the status is
    ``converged``, else NaN; a failed optimisation or a rejected profile reports
    NaN parameters, not a guess.
    """
    ok = np.isfinite(u)
    x, u = x[ok], u[ok]
    if len(x) < 2 * terms + 4:
        return None
    nan = math.nan
    no_front = front_problem(x, u, u_p)
    if no_front:
        return ProfileFit(terms, nan, (nan,) * terms, nan, nan, nan, "rejected", no_front)
    w0, _ = width_and_asymmetry(x, np.clip(u, 0, None), u_p)
    w0 = w0 if math.isfinite(w0) and w0 > 0 else 5.0
    half = np.nonzero(u >= 0.5 * u_p)[0]
    x0 = float(x[half[-1]]) if len(half) else 0.0
    p0 = [4.0 / w0 * f for f in ((1.0,) if terms == 1 else (0.3, 1.0, 3.0))[:terms]]

    def model(xx, x0_, *p):
        return front_model(xx, 1.0, x0_, *p)

    # fit u / u_P: the optimiser's tolerances (gtol in particular) are absolute, so
    # on a profile of u_P ~ 1e-6 the gradient at the starting guess is already
    # below them and the fit "converges" without moving (weak shocks at small
    # delta0 all quoted the guess's Q = 0.337)
    v = u / u_p
    lo = [x.min()] + [P_BOUNDS[0]] * terms
    hi = [x.max()] + [P_BOUNDS[1]] * terms
    from scipy.optimize import OptimizeWarning  # lazily, see curve_fit

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, _ = curve_fit(model, x, v, p0=[x0, *p0], bounds=(lo, hi), maxfev=20000)
    except (RuntimeError, ValueError) as exc:
        return ProfileFit(terms, nan, (nan,) * terms, nan, nan, nan, "failed",
                          f"optimiser: {str(exc).splitlines()[0][:120]}")
    status, reason = _judge(x, v, 1.0, popt, [x0, *p0], lo, hi, model)
    res = u - u_p * model(x, *popt)
    width, q = nan, nan
    if status == "converged":
        fine = np.linspace(x.min(), x.max(), 20001)
        width, q = width_and_asymmetry(fine, model(fine, *popt), 1.0)
    return ProfileFit(terms, float(popt[0]), tuple(float(v) for v in popt[1:]),
                      float(np.sqrt(np.mean(res**2))), width, q, status, reason)
