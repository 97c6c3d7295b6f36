"""The shock relation of the chain: sound speed and v_S(u_P) (Sec. IV, App. B condition).

The mass and momentum jump conditions with P = eps delta^(alpha-1) relate the overlap
delta_S behind a shock to its front speed v_S (Eq. shockspeedtheory) and, through the
mass balance (Eq. tt), to the piston speed u_P.  This module holds that relation in
every direction (overlap -> v_S, u_P; u_P -> overlap, v_S; v_S -> overlap) and its
long-wavelength limit, the sound speed c0.  The minimum condition dW/ddelta = 0 of
App. B gives the same relation.  Both shock-speed conventions (``exact_density``,
docs/model.md) are available everywhere.
"""

from __future__ import annotations

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd1, log_bisect, nonneg, solve_piston
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R

__all__ = [
    "overlap_from_shock_speed",
    "overlap_jump",
    "piston_speed_from_overlap",
    "shock_speed",
    "shock_speed_from_overlap",
    "shocked_overlap",
    "sound_speed",
]


def _k_shock(d0, R, m, eps, exact_density):
    """The prefactor L^2 eps/m of the shock relation, L = 2R (paper) or 2R - delta0."""
    length = (2.0 * R - d0) if exact_density else 2.0 * R
    return length**2 * eps / m


def sound_speed(
    delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Long-wavelength sound speed of the chain at overlap delta0 (App. B, v_S >= c0).

    c0 = 2R sqrt((alpha-1) eps/m) delta0^((alpha-2)/2)            (paper, default)
    c0 = (2R - delta0) sqrt((alpha-1) eps/m) delta0^((alpha-2)/2)  (exact_density=True)

    The first is the Lagrangian speed (grain labels 2R apart), the second the lab-frame
    speed relative to the grains (dP/drho with rho = m/(2R - delta)).  c0 = 0 at
    delta0 = 0 for alpha > 2 (sonic vacuum); alpha = 2 gives 2R sqrt(eps/m) for any
    delta0.  Any state may be passed (e.g. delta_S for the sound speed behind a shock).

    delta0 [d] -> c0 [d/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    return np.sqrt(_k_shock(d0, R, m, eps, exact_density) * (a - 1.0)) * d0 ** ((a - 2.0) / 2)


def _shock_speed_h(h, d0, a, R, m, eps, exact_density):
    """v_S for the overlap jump h = delta_S - delta0 [d] (no argument checks)."""
    return np.sqrt(_k_shock(d0, R, m, eps, exact_density) * dd1(h, d0, a - 1.0))


def _compression(delta_s, d0):
    """delta_s as a float array; ValueError unless delta_s >= delta0 everywhere."""
    ds = np.asarray(delta_s, float)
    if np.any(ds < d0):
        raise ValueError("delta_s must be >= delta0 (compression shock)")
    return ds


def shock_speed_from_overlap(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Front speed v_S of a shock taking the chain from delta0 to delta_S (Sec. IV).

    Mass + momentum jump conditions with P = eps delta^(alpha-1) (Eq. shockspeedtheory,
    v_S/c0 = sqrt((x^(alpha-1) - 1)/((alpha-1)(x - 1))), x = delta_S/delta0), written in
    the form that is finite at delta0 = 0:

        v_S^2 = L^2 (eps/m) (delta_S^(alpha-1) - delta0^(alpha-1)) / (delta_S - delta0),

    L = 2R (paper, default) or 2R - delta0 (``exact_density=True``, the lab speed from
    rho = m/(2R - delta); see docs/model.md).  The limit delta_S -> delta0 is
    c0 (:func:`sound_speed`) and is evaluated without cancellation.  At delta0 = 0,
    v_S = L sqrt(eps/m) delta_S^((alpha-2)/2).  The same expression is the minimum
    condition dW/ddelta = 0 of App. B (Shock waves).

    delta_s, delta0 [d], delta_s >= delta0 >= 0 (a compression shock) -> v_S [d/time];
    broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = _compression(delta_s, d0)
    return _shock_speed_h(ds - d0, d0, a, R, m, eps, exact_density)


def piston_speed_from_overlap(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Piston (particle) speed behind a shock to overlap delta_S (mass balance, Eq. tt).

    u_P = v_S (delta_S - delta0) / (2R - delta0), with v_S from
    :func:`shock_speed_from_overlap` in the chosen convention.  With
    ``exact_density=True`` this is exact for the chain; with the paper's v_S it is too
    large by 2R/(2R - delta0) (docs/model.md).

    delta_s, delta0 [d] -> u_P [d/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = _compression(delta_s, d0)
    h = ds - d0
    return _shock_speed_h(h, d0, a, R, m, eps, exact_density) * h / (2.0 * R - d0)


def _shocked_h(u_p, d0, a, R, m, eps, exact_density):
    """Overlap jump h = delta_S - delta0 [d] for piston speed u_p (no argument checks)."""
    u_p, d0 = np.broadcast_arrays(np.asarray(u_p, float), np.asarray(d0, float))
    q = u_p * (2.0 * R - d0) / np.sqrt(_k_shock(d0, R, m, eps, exact_density))
    return solve_piston(q, d0, a)


def shocked_overlap(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Overlap delta_S behind a shock driven at piston speed u_P (inverse of Eq. tt + IV).

    Solves piston_speed_from_overlap(delta_S, delta0) = u_P for delta_S >= delta0 by
    bracketed bisection in log(delta_S - delta0) (the bracket follows from convexity of
    the force law, see ``_numerics.solve_piston``), vectorised over arrays.  Works at
    delta0 = 0 and for arbitrarily small u_P (relative precision ~1e-15 on
    delta_S - delta0).  u_P = 0 gives delta0; u_P < 0 (no compression shock) gives nan.

    u_p, delta0 [d/time], [d] -> delta_S [d]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    return d0 + _shocked_h(u_p, d0, a, R, m, eps, exact_density)


def overlap_jump(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """delta_S - delta0 for piston speed u_P, to full relative precision (see below).

    Same root as :func:`shocked_overlap`, returned as the jump itself: for very weak
    shocks delta0 + jump rounds to the precision of delta0, which the jump does not.
    u_p [d/time], delta0 [d] -> delta_S - delta0 [d]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    return _shocked_h(u_p, d0, a, R, m, eps, exact_density)


def shock_speed(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Front speed v_S(u_P) of the 1D theory (Sec. IV, Eqs. tt + shockspeedtheory).

    v_S = shock_speed_from_overlap(shocked_overlap(u_P)).  Limits: v_S -> c0 as u_P -> 0,
    v_S/c0 ~ (alpha-1)^(-1/alpha) (u_P/u_P*)^((alpha-2)/alpha) for u_P >> u_P*
    (:func:`~granshock_cli.theory.master.crossover_speed`), and v_S = c0 for every u_P
    when alpha = 2.

    u_p, delta0 [d/time], [d] -> v_S [d/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    h = _shocked_h(u_p, d0, a, R, m, eps, exact_density)
    return _shock_speed_h(h, d0, a, R, m, eps, exact_density)


def _speed_h(v_s, d0, a, R, m, eps, exact_density):
    """h >= 0 with v_S(d0 + h) = v_s; nan for v_s < c0 and for alpha = 2."""
    v_s, d0 = np.broadcast_arrays(np.asarray(v_s, float), np.asarray(d0, float))
    p = a - 1.0
    w = v_s**2 / _k_shock(d0, R, m, eps, exact_density)
    if a == 2.0:
        return np.full(w.shape, np.nan)
    w_min = p * d0 ** (a - 2.0)
    pos = w > w_min
    # D >= h^(alpha-2) bounds h from above; the log keeps alpha -> 2 from overflowing.
    with np.errstate(divide="ignore"):
        log_hi = np.clip(np.log(np.where(pos, w, 1.0)) / (a - 2.0), -700.0, 700.0)
    hi = np.exp(log_hi) * 1.01
    h = log_bisect(lambda x: dd1(x, d0, p), np.where(pos, w, 1.0), hi * 0.5, hi)
    h = np.where(w == w_min, 0.0, h)
    return np.where(pos | (w == w_min), h, np.nan)


def overlap_from_shock_speed(
    v_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """delta_S with shock_speed_from_overlap(delta_S, delta0) = v_S (inverse of Sec. IV).

    Also the minimum of the App. B potential W(delta, v_S).  Returns nan for v_S < c0
    (no compression shock) and for alpha = 2 (v_S = c0 for every delta_S).

    v_s [d/time], delta0 [d] -> delta_S [d]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    return d0 + _speed_h(v_s, d0, a, R, m, eps, exact_density)
