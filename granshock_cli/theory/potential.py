"""The effective potential W(delta, v_S) of steady travelling waves (App. B, Eq. field).

A wave delta(t~), t~ = t - x/v_S, of the continuum chain moves like a particle in the
potential W: d^2 delta/dt~^2 = -dW/ddelta (- 12 eta d delta/dt~ with the damping of
App. B, Shock waves).  This module holds W, its first and second derivatives, the
curvature at its minimum delta_S (the shocked state) and the critical damping eta_c
that curvature implies, which separates oscillatory from monotonic shock profiles.
The profiles themselves are in :mod:`granshock_cli.theory.steady`.

Speeds: W is written in the model's (Lagrangian) speed; with ``exact_density=True``
v_s is a lab speed and is converted (docs/model.md).
"""

from __future__ import annotations

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd1, dd2, lagrangian_v2, nonneg
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R
from granshock_cli.theory.shock import overlap_from_shock_speed

__all__ = [
    "critical_viscosity",
    "effective_potential",
    "effective_potential_curvature",
    "effective_potential_derivative",
    "shock_curvature",
]


def effective_potential(
    delta,
    v_s,
    delta0,
    *,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """Effective potential W(delta, v_S) of the steady travelling waves (App. B, Eq. field).

    W = 12 eps/(m alpha) (delta^alpha - delta0^alpha) - 3 v_S^2/(2R^2) (delta - delta0)^2
        - 12 eps/m delta0^(alpha-1) (delta - delta0),

    so that d^2 delta/dt~^2 = -dW/ddelta (- 12 eta d delta/dt~ with damping), t~ = t - x/v_S.
    W(delta0) = 0 and dW/ddelta(delta0) = 0.  Evaluated as (delta - delta0)^2 times a
    quotient, without cancellation near delta0.  For delta < 0 the contact force is zero
    (no tension), which the expression respects.  ``exact_density=True`` treats v_s as the
    lab speed and converts it to the model's Lagrangian speed v_s 2R/(2R - delta0).

    delta [d], v_s [d/time], delta0 [d] -> W [d^2/time^2]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    delta = np.asarray(delta, float)
    v2 = lagrangian_v2(v_s, d0, R, exact_density)
    xi = delta - d0
    xi_c = np.maximum(xi, -d0)  # the force law is clipped at delta = 0
    elastic = 12.0 * eps / (m * a) * (xi_c**2 * dd2(xi_c, d0, a) + a * d0 ** (a - 1) * (xi_c - xi))
    return elastic - 1.5 * v2 / R**2 * xi**2


def effective_potential_derivative(
    delta,
    v_s,
    delta0,
    *,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """dW/ddelta = 12 eps/m (delta^(alpha-1) - delta0^(alpha-1)) - 3 v_S^2/R^2 (delta - delta0).

    App. B, Eq. (field) differentiated; its zero delta_S > delta0 is the shocked state and
    reproduces the shock relation of Sec. IV
    (:func:`~granshock_cli.theory.shock.shock_speed_from_overlap`).
    Units [d/time^2]; conventions as in :func:`effective_potential`; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    xi = np.asarray(delta, float) - d0
    v2 = lagrangian_v2(v_s, d0, R, exact_density)
    xi_c = np.maximum(xi, -d0)
    return 12.0 * eps / m * xi_c * dd1(xi_c, d0, a - 1.0) - 3.0 * v2 / R**2 * xi


def effective_potential_curvature(
    delta,
    v_s,
    delta0,
    *,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """d^2W/ddelta^2 = 12 eps (alpha-1)/m delta^(alpha-2) - 3 v_S^2/R^2 (App. B).

    At delta0 it equals 3 (c0^2 - v_S^2)/R^2 (paper c0): negative (an unstable maximum,
    travelling waves possible) iff v_S > c0.  For delta < 0 the contacts are open and
    only the -3 v_S^2/R^2 term is left.  At delta = 0 with alpha = 2 (harmonic, where
    W'' jumps there) the compression side is returned, the one whose sound speed
    2R sqrt(eps/m) :func:`~granshock_cli.theory.shock.sound_speed` gives at delta0 = 0.
    Units [1/time^2]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    delta = np.asarray(delta, float)
    v2 = lagrangian_v2(v_s, d0, R, exact_density)
    # delta^(alpha-2) of the open contacts must be 0, not 0.0**0.0 = 1 at alpha = 2
    stiff = np.where(delta > 0.0, np.maximum(delta, 0.0) ** (a - 2.0), 0.0)
    if a == 2.0:
        stiff = np.where(delta == 0.0, 1.0, stiff)
    return 12.0 * eps * (a - 1.0) / m * stiff - 3.0 * v2 / R**2


def shock_curvature(delta_s, delta0, *, alpha=2.5, m=DEFAULT_MASS, eps=DEFAULT_EPS):
    """W''(delta_S) at the minimum, for v_S on the shock relation (App. B) [1/time^2].

    With 4R^2 eps/m times the secant slope of delta^(alpha-1) for v_S^2 (the model's
    speed, either convention), W''(delta_S) = 12 eps/m [(alpha-1) delta_S^(alpha-2)
    - (delta_S^(alpha-1) - delta0^(alpha-1))/(delta_S - delta0)], tangent minus secant
    slope of the force law: > 0 for alpha > 2, O(delta_S - delta0) for weak shocks.  It is
    evaluated without cancellation and does not depend on R.  Broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    h = ds - d0
    # tangent - secant = h * ((ds - h)^p - ds^p + p ds^(p-1) h) / h^2, a dd2 about ds
    return 12.0 * eps / m * h * dd2(-h, ds, a - 1.0)


def critical_viscosity(
    v_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Critical damping eta_c = sqrt(W''(delta_S))/6 of the shock profile (App. B).

    Linearising d^2 delta/dt~^2 = -dW/ddelta - 12 eta d delta/dt~ about the minimum delta_S
    of W gives a damped oscillator of stiffness W''(delta_S) and friction 12 eta: the
    profile oscillates behind the front iff (12 eta)^2 < 4 W''(delta_S), i.e. eta < eta_c.
    eta is the paper's coefficient, eta = eta_dashpot/m
    (:func:`~granshock_cli.theory.chain.damping_from_dashpot`).
    nan for v_S <= c0 and for alpha = 2.

    v_s [d/time], delta0 [d] -> eta_c [1/time]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = overlap_from_shock_speed(v_s, d0, alpha=a, R=R, m=m, eps=eps, exact_density=exact_density)
    with np.errstate(invalid="ignore"):
        return np.sqrt(shock_curvature(ds, d0, alpha=a, m=m, eps=eps)) / 6.0
