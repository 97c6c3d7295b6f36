"""Solitary waves of the undamped chain (App. B, Solitary waves).

Without dissipation the only steady travelling waves are solitary: the effective
particle of App. B leaves the maximum W(delta0) = 0 of the potential
(:func:`~granshock_cli.theory.potential.effective_potential`), turns at the peak
overlap delta_sol where W(delta_sol, v_S) = 0 again, and returns.  This module holds
that turning-point relation in both directions, speed from peak overlap and peak
overlap from speed, in the form that is finite in the sonic vacuum (delta0 = 0).
"""

from __future__ import annotations

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd2, lagrangian_v2, log_bisect, nonneg
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R

__all__ = ["solitary_overlap", "solitary_wave_speed"]


def solitary_wave_speed(
    delta_sol,
    delta0,
    *,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """Speed of the solitary wave of peak overlap delta_sol (App. B, Solitary waves).

    The turning point W(delta_sol, v_S) = 0 of Eq. (field) gives the paper's
    v_S/c0 = sqrt(2/(alpha(alpha-1)) [(x^alpha - 1)/(x - 1)^2 - alpha/(x - 1)]),
    x = delta_sol/delta0, written in the form finite at delta0 = 0:

        v_S^2 = (8 R^2 eps/(alpha m)) (delta_sol^alpha - delta0^alpha
                 - alpha delta0^(alpha-1)(delta_sol - delta0)) / (delta_sol - delta0)^2,

    which tends to c0 for delta_sol -> delta0 and to (8 R^2 eps/(alpha m))
    delta_sol^(alpha-2) at delta0 = 0.  ``exact_density=True`` returns the lab speed
    (the model speed times (2R - delta0)/2R).

    delta_sol, delta0 [d], delta_sol >= delta0 -> v_S [d/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = np.asarray(delta_sol, float)
    if np.any(ds < d0):
        raise ValueError("delta_sol must be >= delta0")
    v = np.sqrt(8.0 * R**2 * eps / (a * m) * dd2(ds - d0, d0, a))
    return v * (2.0 * R - d0) / (2.0 * R) if exact_density else v


def solitary_overlap(
    v_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Peak overlap delta_sol of the solitary wave of speed v_S (inverse of the above).

    The root delta_sol > delta0 of W(delta, v_S) = 0 (App. B); nan for v_S <= c0 and for
    alpha = 2.  v_s [d/time], delta0 [d] -> delta_sol [d]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    v2, d0 = np.broadcast_arrays(lagrangian_v2(v_s, d0, R, exact_density), d0)
    target = a * m * v2 / (8.0 * R**2 * eps)
    if a == 2.0:
        return np.full(target.shape, np.nan)
    pos = target > a * (a - 1.0) / 2.0 * d0 ** (a - 2.0)
    # The quotient dd2 is >= h^(alpha-2) (integral form of the Taylor remainder).
    with np.errstate(divide="ignore"):
        log_hi = np.clip(np.log(np.where(pos, target, 1.0)) / (a - 2.0), -700.0, 700.0)
    hi = np.exp(log_hi) * 1.01
    h = log_bisect(lambda x: dd2(x, d0, a), np.where(pos, target, 1.0), hi * 0.5, hi)
    return np.where(pos, d0 + h, np.nan)
