"""The master curve M(u_P/u_P*) and the power-law exponents (Sec. III.C, Fig. 5).

Scaled by the crossover piston speed u_P* (where the strain of a linear wave equals the
precompression strain) and the sound speed c0, the shock relation of
:mod:`granshock_cli.theory.shock` collapses onto one curve per alpha, the Mach number
M = v_S/c0 against y = u_P/u_P*.  This module holds u_P*, that curve (parametric,
solved, interpolated), its weak- and strong-shock asymptotes, and the exponents of the
power laws of Fig. 5 (c0 ~ delta0^(1/4), u_P* ~ delta0^(5/4), v_S ~ u_P^(1/5) for Hertz).
"""

from __future__ import annotations

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd1, nonneg, solve_piston
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R

__all__ = [
    "crossover_exponent",
    "crossover_speed",
    "master_curve",
    "master_curve_interpolator",
    "master_curve_parametric",
    "master_curve_strong_limit",
    "master_curve_weak_limit",
    "sound_speed_exponent",
    "strong_shock_exponent",
]


def crossover_speed(delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS):
    """Crossover piston speed u_P* between weak and strong shocks (Sec. III.C, Fig. 5b).

    u_P* = c0 delta0 / 2R  (paper c0)  = sqrt((alpha-1) eps/m) delta0^(alpha/2)
         = c0 delta0 / (2R - delta0)  (exact-density c0),

    the piston speed at which the strain u_P/c0 of a linear wave equals the
    precompression strain.  It scales as delta0^(alpha/2) (5/4 for Hertz) and is the
    same in both conventions (so ``R`` does not enter it).

    delta0 [d] -> u_P* [d/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    return np.sqrt((a - 1.0) * eps / m) * d0 ** (a / 2.0)


def _master_factor(delta0, R, exact_density):
    """u_P/u_P* = M (x - 1) * factor; the paper's mixed convention adds 2R/(2R - delta0)."""
    return 1.0 if exact_density else 2.0 * R / (2.0 * R - np.asarray(delta0, float))


def master_curve_parametric(x, *, alpha=2.5, delta0=0.0, R=DEFAULT_R, exact_density=False):
    """The theory's master curve as a parametric pair (u_P/u_P*, M), parameter x.

    x = delta_S/delta0 >= 1.  M = v_S/c0 = sqrt((x^(alpha-1) - 1)/((alpha-1)(x - 1)))
    (Eq. shockspeedtheory) and u_P/u_P* = M (x - 1) (Eq. tt with u_P* of
    :func:`crossover_speed`).  This is exact and universal for ``exact_density=True``;
    with the paper's convention u_P/u_P* carries the extra factor 2R/(2R - delta0),
    applied when ``delta0`` is given (default 0: the universal curve).

    x [-] -> (y = u_P/u_P* [-], M [-]); broadcasts.
    """
    a = check_alpha(alpha)
    x = np.asarray(x, float)
    if np.any(x < 1):
        raise ValueError("x = delta_S/delta0 must be >= 1")
    mach = np.sqrt(dd1(x - 1.0, 1.0, a - 1.0) / (a - 1.0))
    return mach * (x - 1.0) * _master_factor(delta0, R, exact_density), mach


def master_curve(y, *, alpha=2.5, delta0=0.0, R=DEFAULT_R, exact_density=False):
    """Mach number M = v_S/c0 of the theory as a function of y = u_P/u_P* (Fig. 5b).

    Solves the parametric pair of :func:`master_curve_parametric` for x (bracketed
    bisection, to ~1e-15), so M is exact rather than interpolated.  M -> 1 + (alpha-2)/4 y
    for y -> 0 and M -> (alpha-1)^(-1/alpha) y^((alpha-2)/alpha) for y -> inf.

    y [-] >= 0 -> M [-]; broadcasts.
    """
    a = check_alpha(alpha)
    y = np.asarray(y, float)
    q = y / _master_factor(delta0, R, exact_density) * np.sqrt(a - 1.0)
    xi = solve_piston(q, np.ones_like(q), a)
    return np.sqrt(dd1(xi, 1.0, a - 1.0) / (a - 1.0))


def master_curve_interpolator(
    *, alpha=2.5, y_min=1e-6, y_max=1e8, n=400, delta0=0.0, R=DEFAULT_R, exact_density=False
):
    """An interpolating function y = u_P/u_P* -> M for fast repeated evaluation.

    Monotone cubic (PCHIP) interpolation of log M against log y on ``n`` points
    log-spaced in [y_min, y_max], from :func:`master_curve`; nan outside the range.
    With the defaults the relative error is below 1e-6 (checked in the unit tests).

    Returns a callable y [-] -> M [-] (broadcasts).
    """
    # imported here: scipy.interpolate costs ~0.3-0.7 s, which every command
    # would pay at start-up for a function only the analysis calls
    from scipy.interpolate import PchipInterpolator

    ys = np.geomspace(y_min, y_max, n)
    pchip = PchipInterpolator(
        np.log(ys),
        np.log(master_curve(ys, alpha=alpha, delta0=delta0, R=R, exact_density=exact_density)),
        extrapolate=False,
    )

    def curve(y):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.exp(pchip(np.log(np.asarray(y, float))))

    return curve


def master_curve_weak_limit(y, *, alpha=2.5):
    """Weak-shock asymptote M = 1 + (alpha-2)/4 y of the master curve (y = u_P/u_P* -> 0).

    From M^2 = 1 + (alpha-2)/2 (x - 1) + O((x-1)^2) and y = x - 1 + O((x-1)^2).
    y [-] -> M [-]; broadcasts.
    """
    a = check_alpha(alpha)
    return 1.0 + (a - 2.0) / 4.0 * np.asarray(y, float)


def master_curve_strong_limit(y, *, alpha=2.5):
    """Strong-shock asymptote M = (alpha-1)^(-1/alpha) y^((alpha-2)/alpha) (y -> inf).

    From M ~ x^((alpha-2)/2)/sqrt(alpha-1) and y ~ M x for x = delta_S/delta0 >> 1; the
    power law v_S ~ u_P^(1/5) of the sonic vacuum for Hertz (Sec. III.C).
    y [-] -> M [-]; broadcasts.
    """
    a = check_alpha(alpha)
    return (a - 1.0) ** (-1.0 / a) * np.asarray(y, float) ** ((a - 2.0) / a)


def strong_shock_exponent(alpha=2.5):
    """Exponent of v_S ~ u_P^((alpha-2)/alpha) for u_P >> u_P* (1/5 for Hertz)."""
    a = check_alpha(alpha)
    return (a - 2.0) / a


def sound_speed_exponent(alpha=2.5, variable="delta0"):
    """Exponent of the power law of c0 (Sec. III.C, Fig. 5a inset).

    ``variable="delta0"``: c0 ~ delta0^((alpha-2)/2) (1/4 for Hertz, as in the paper);
    ``variable="pressure"``: c0 ~ P0^((alpha-2)/(2(alpha-1))) (1/6 for Hertz), since
    P0 ~ delta0^(alpha-1).
    """
    a = check_alpha(alpha)
    if variable == "delta0":
        return (a - 2.0) / 2.0
    if variable == "pressure":
        return (a - 2.0) / (2.0 * (a - 1.0))
    raise ValueError(f"variable must be 'delta0' or 'pressure', got {variable!r}")


def crossover_exponent(alpha=2.5):
    """Exponent of u_P* ~ delta0^(alpha/2) (5/4 for Hertz, Fig. 5b inset)."""
    return check_alpha(alpha) / 2.0
