"""Closed-form and ODE results of the 1D theory of Gomez, Turner & Vitelli (PRE 86, 041302, 2012).

The theory describes a chain of equal grains (radius ``R``, mass ``m``) on a line, with
the contact law of the simulations,

    overlap delta,   force  eps * delta**(alpha - 1),   energy  eps / alpha * delta**alpha,

precompressed to a uniform overlap ``delta0 >= 0`` (``delta0 = 0`` is the sonic vacuum)
and driven by a piston at speed ``u_p``.  It gives the sound speed, the shock relation
v_S(u_P) of Sec. IV, its thermal-energy estimate, and the steady profiles of Appendix B.

Conventions
-----------
* Units are the project's: lengths in mean grain diameters (so the chain spacing at zero
  overlap is ``2R = 1`` and ``R = 1/2`` by default), grain density 1, E* = 1, time in
  d * sqrt(rho / E*).  ``eps`` carries units E* d**(2 - alpha) (force / length**(alpha-1)).
  In 1D the "pressure" P is the contact force itself, P = eps * delta**(alpha - 1), and
  energies "per unit length" are per unit chain length (divide by the grain spacing
  ``2R - delta`` to go from per grain to per length).
* The defaults ``m`` and ``eps`` are those of :func:`chain_parameters` for mean-size disks
  with the Hertz prefactor: m = pi R**2 = pi/4, eps = 4/3 sqrt(R/2) = 2/3.
* ``alpha`` is a scalar >= 2 everywhere.  All other inputs of the closed-form functions
  broadcast with numpy rules; the ODE functions take scalars.
* The model parameters ``alpha``, ``R``, ``m``, ``eps`` (and ``exact_density``) are
  keyword arguments of every function they enter.

The two shock-speed conventions (``exact_density``)
-------------------------------------------------
The mass and momentum jump conditions for the chain, with density rho = m / (2R - delta)
and P = eps delta**(alpha-1), give for the lab-frame front speed

    v_S**2 = (2R - delta0)**2 * (eps / m) * (delta_S**(alpha-1) - delta0**(alpha-1))
                                           / (delta_S - delta0)                 (exact)

while the paper's Eq. (shockspeedtheory, Sec. IV) together with its c0 (App. B) reads

    v_S**2 = (2R)**2 * (eps / m) * (delta_S**(alpha-1) - delta0**(alpha-1))
                                  / (delta_S - delta0)                          (paper).

The paper's form is the exact *Lagrangian* front speed: the number of grains swept per
unit time times the undeformed spacing 2R (the continuum model of App. A labels grains
by x = 2Rn).  The lab speed is smaller by the factor (2R - delta0) / 2R.  The paper then
combines its v_S with the Eulerian mass balance u_P = v_S (delta_S - delta0)/(2R - delta0)
(Eq. tt), which makes u_P too large by 2R / (2R - delta0) -- a relative error
O(delta0 / 2R), below 1% for the paper's packings.  ``exact_density=False`` (default)
reproduces the paper's formulas; ``exact_density=True`` uses the exact lab-frame
relations, for which mass, momentum *and* the energy budget per grain close exactly.  The
same keyword selects the matching sound speed (2R or 2R - delta0 prefactor) and, in the
Appendix-B functions, converts a lab speed to the model's Lagrangian speed.

Paper typos found while deriving these results (the code implements the corrected forms)
-------------------------------------------------------------------------------------
* App. B, travelling-wave ODE before integration: printed
  ``R^2/(3 v^2) d4delta - v^2 d delta/dt + eps/(m v^2) d2[delta^(alpha-1)] = 0``; from the
  continuum equation it is
  ``R^2/(3 v^2) d4delta - d2delta + 4 R^2 eps/(m v^2) d2[delta^(alpha-1)] = 0``.  The
  integrated form and W (Eq. field) are correct.
* App. B, damped equation of motion: the nonlinear term is printed with 4R^2 instead of
  (2R)^alpha (App. A's Eq. motionphi); it does not affect W.
* Sec. IV: the Hertzian energy per unit length is printed as eps delta^alpha rho/M and
  rho_S delta_S^alpha/(M alpha); it is eps delta^alpha rho / (M alpha).
* Sec. IV: "U_thermal is (alpha-2)/4 of the potential energy" at delta0 = 0; the formula
  as printed gives (alpha-2)/2 of the Hertzian energy of one contact (one contact per
  grain in a chain).  See :func:`thermal_energy_ratio`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

__all__ = [
    "DEFAULT_EPS",
    "DEFAULT_MASS",
    "DEFAULT_R",
    "DyakovResult",
    "EnergyBudget",
    "HugoniotState",
    "ProfileClassification",
    "SteadyProfile",
    "chain_parameters",
    "classify_profile",
    "contact_force",
    "count_overshoots",
    "critical_viscosity",
    "crossover_exponent",
    "crossover_speed",
    "damping_from_dashpot",
    "downstream_mach",
    "dyakov_parameter",
    "dyakov_parameter_theory",
    "dyakov_stability",
    "effective_potential",
    "effective_potential_curvature",
    "effective_potential_derivative",
    "energy_budget_per_grain",
    "hugoniot",
    "master_curve",
    "master_curve_interpolator",
    "master_curve_parametric",
    "master_curve_strong_limit",
    "master_curve_weak_limit",
    "overlap_from_shock_speed",
    "overlap_jump",
    "piston_speed_from_overlap",
    "rayleigh_slope",
    "shock_curvature",
    "shock_speed",
    "shock_speed_from_overlap",
    "shocked_overlap",
    "solitary_overlap",
    "solitary_wave_speed",
    "sound_speed",
    "sound_speed_exponent",
    "steady_profile",
    "strong_shock_exponent",
    "thermal_energy",
    "thermal_energy_ratio",
]

DEFAULT_R = 0.5
"""Mean grain radius [d]: lengths are in mean diameters."""
DEFAULT_MASS = math.pi * DEFAULT_R**2
"""Mass of a mean disk of density 1 [rho d^2 per unit thickness]."""
DEFAULT_EPS = 4.0 / 3.0 * math.sqrt(DEFAULT_R / 2.0)
"""Hertz prefactor 4/3 E* sqrt(R_ij) for two mean grains, R_ij = R/2 [E* d^(2-alpha)]."""

# Series are used for |delta - delta0| < _SERIES_CUT * delta0, where the closed forms
# lose digits to cancellation; 80 terms put the truncation below 0.5**80 ~ 1e-24.
_SERIES_CUT = 0.5
_SERIES_TERMS = 80


# ---------------------------------------------------------------------------------------
# parameters and small helpers
# ---------------------------------------------------------------------------------------


def _check_alpha(alpha) -> float:
    a = float(alpha)
    if not a >= 2.0:
        raise ValueError(f"alpha must be >= 2, got {alpha!r}")
    return a


def _nonneg(x, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if np.any(x < 0):
        raise ValueError(f"{name} must be >= 0")
    return x


def chain_parameters(
    alpha=2.5, prefactor="hertz", eps=1.0, mass="disk", *, R=DEFAULT_R, e_star=1.0, density=1.0
):
    """(R, m, eps) of a chain of mean-size grains under a DESIGN.md sec. 1 contact law.

    Parameters
    ----------
    alpha : float
        Contact exponent (>= 2); only validated: no prefactor depends on it.
    prefactor : {"hertz", "paper", "constant"}
        ``hertz``: eps = 4/3 E* sqrt(R_ij); ``paper``: eps = 4/3 E* R_ij (as printed in
        the paper, Sec. II); ``constant``: eps as given.  R_ij = R_i R_j / (R_i + R_j)
        = R/2 for two equal grains.
    eps : float
        The prefactor for ``constant`` [E* d^(2-alpha)]; ignored otherwise.
    mass : {"disk", "sphere"} or float
        ``disk``: m = density pi R^2; ``sphere``: m = density 4/3 pi R^3; a number is
        used as the mass itself.
    R : float
        Grain radius [d]; 0.5 for mean grains.
    e_star, density : float
        Effective Young's modulus and grain density (1 in project units).

    Returns
    -------
    (R, m, eps) : tuple of float
    """
    _check_alpha(alpha)
    r_ij = R / 2.0
    if prefactor == "hertz":
        eps_out = 4.0 / 3.0 * e_star * math.sqrt(r_ij)
    elif prefactor == "paper":
        eps_out = 4.0 / 3.0 * e_star * r_ij
    elif prefactor == "constant":
        eps_out = float(eps)
    else:
        raise ValueError(f"unknown prefactor {prefactor!r} (hertz, paper, constant)")
    if isinstance(mass, str):
        if mass == "disk":
            m = density * math.pi * R**2
        elif mass == "sphere":
            m = density * 4.0 / 3.0 * math.pi * R**3
        else:
            raise ValueError(f"unknown mass {mass!r} (disk, sphere or a number)")
    else:
        m = float(mass)
    if not (R > 0 and m > 0 and eps_out > 0):
        raise ValueError("R, m and eps must be positive")
    return float(R), float(m), float(eps_out)


def damping_from_dashpot(eta_dashpot, m=DEFAULT_MASS):
    """The paper's damping coefficient eta of App. B from the simulation's dashpot.

    The simulation's dashpot acts on overlapping pairs with force on i
    ``-eta_dashpot ((v_i - v_j) . n) n``.  On a chain grain n feels
    ``eta_dashpot (v_{n+1} - 2 v_n + v_{n-1})``, whose continuum limit with x = 2Rn and
    v_n = phi_t(x) is ``eta_dashpot (2R)^2 phi_txx``.  Dividing Newton's law by m gives
    ``phi_tt - ... - 4 R^2 (eta_dashpot/m) phi_txx = 0``, the paper's damped equation
    (App. B, Shock waves) with eta = eta_dashpot / m.

    eta_dashpot [mass/time] -> eta [1/time]; broadcasts.
    """
    return np.asarray(eta_dashpot, dtype=float) / m


def contact_force(delta, *, alpha=2.5, eps=DEFAULT_EPS):
    """Contact force (the 1D pressure) P = eps max(delta, 0)^(alpha-1) (Sec. II, IV).

    delta [d] -> P [E* d^2]; broadcasts.
    """
    a = _check_alpha(alpha)
    return eps * np.maximum(np.asarray(delta, dtype=float), 0.0) ** (a - 1.0)


def _binomials(p: float, n: int) -> np.ndarray:
    """C(p, k) for k = 0 .. n-1 (generalised binomial coefficients)."""
    c = np.empty(n)
    c[0] = 1.0
    for k in range(1, n):
        c[k] = c[k - 1] * (p - k + 1) / k
    return c


def _poly(y, coeffs):
    """sum_k coeffs[k] y^k by Horner's rule (broadcasts over y)."""
    out = np.zeros_like(y)
    for c in coeffs[::-1]:
        out = out * y + c
    return out


def _dd1(xi, d0, p):
    """First divided difference ((d0+xi)^p - d0^p)/xi, stable for any xi in [-d0, inf).

    With r = min/max of (d0, d0+xi) and L = log r <= 0 taken from log1p(xi/d0), the
    quotient is max^(p-1) expm1(pL)/expm1(L): no cancellation for small xi, exact
    limit p d0^(p-1) at xi = 0, and max^(p-1) at d0 = 0.  Requires p >= 1.
    """
    xi, d0 = np.broadcast_arrays(np.asarray(xi, float), np.asarray(d0, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        pos = d0 > 0
        ratio_arg = np.where(pos, xi / np.where(pos, d0, 1.0), 0.0)
        lg = np.where(pos, -np.abs(np.log1p(np.maximum(ratio_arg, -1.0))), -np.inf)
        lg_safe = np.where(lg == 0, -1.0, lg)
        ratio = np.where(lg == 0, p, np.expm1(p * lg_safe) / np.expm1(lg_safe))
        top = d0 + np.maximum(xi, 0.0)
        return top ** (p - 1.0) * ratio


def _dd2(xi, d0, p):
    """Second-order quotient ((d0+xi)^p - d0^p - p d0^(p-1) xi)/xi^2, p >= 1, xi >= -d0.

    Limit p(p-1)/2 d0^(p-2) at xi = 0; equals xi^(p-2) at d0 = 0.  A binomial series is
    used for |xi| < d0/2, where the closed form cancels.
    """
    xi, d0 = np.broadcast_arrays(np.asarray(xi, float), np.asarray(d0, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos = d0 > 0
        y = np.where(pos, xi / np.where(pos, d0, 1.0), np.inf)
        near = np.abs(y) < _SERIES_CUT
        ys = np.where(near, y, 0.0)
        series = np.where(pos, d0, 1.0) ** (p - 2.0) * _poly(ys, _binomials(p, _SERIES_TERMS)[2:])
        x = d0 + xi
        xis = np.where(near | (xi == 0), 1.0, xi)
        direct = (x**p - d0**p - p * d0 ** (p - 1.0) * xi) / xis**2
        at_zero = np.maximum(xi, 0.0) ** (p - 2.0)
        return np.where(near, series, np.where(pos, direct, at_zero))


def _trapezoid_excess(xi, d0, p):
    """(d0^p + (d0+xi)^p) xi/2 - ((d0+xi)^(p+1) - d0^(p+1))/(p+1), xi >= 0.

    The error of the trapezoid rule for int delta^p, i.e. the paper's thermal energy per
    grain divided by eps (p = alpha - 1).  It is O(xi^3); a series is used near xi = 0:
    sum_{j>=3} C(p, j-1) (j-2)/(2j) y^j d0^(p+1), y = xi/d0.
    """
    xi, d0 = np.broadcast_arrays(np.asarray(xi, float), np.asarray(d0, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos = d0 > 0
        y = np.where(pos, xi / np.where(pos, d0, 1.0), np.inf)
        near = np.abs(y) < _SERIES_CUT
        ys = np.where(near, y, 0.0)
        j = np.arange(_SERIES_TERMS)
        coeffs = np.zeros(_SERIES_TERMS)
        cp = _binomials(p, _SERIES_TERMS)
        coeffs[3:] = cp[2:-1] * (j[3:] - 2.0) / (2.0 * j[3:])
        series = np.where(pos, d0, 1.0) ** (p + 1.0) * _poly(ys, coeffs)
        x = d0 + xi
        direct = 0.5 * (d0**p + x**p) * xi - (x ** (p + 1.0) - d0 ** (p + 1.0)) / (p + 1.0)
        return np.where(near, series, direct)


def _log_bisect(func, target, lo, hi, *, expand_iter=2200, iters=200):
    """Vectorised root of an increasing positive function: func(x) = target, x > 0.

    ``lo`` and ``hi`` are first widened geometrically until they bracket the root, then
    bisected in log x down to adjacent floating-point numbers.  Entries that do not
    bracket after ``expand_iter`` doublings are returned as nan.
    """
    target = np.asarray(target, float)
    lo = np.broadcast_to(np.asarray(lo, float), target.shape).copy()
    hi = np.broadcast_to(np.asarray(hi, float), target.shape).copy()
    for _ in range(expand_iter):
        bad_lo = func(lo) > target
        if not bad_lo.any():
            break
        lo = np.where(bad_lo, lo * 0.5, lo)
    for _ in range(expand_iter):
        bad_hi = func(hi) < target
        if not bad_hi.any():
            break
        hi = np.where(bad_hi, hi * 2.0, hi)
    ok = (func(lo) <= target) & (func(hi) >= target) & (lo > 0) & np.isfinite(hi)
    for _ in range(iters):
        mid = np.sqrt(lo) * np.sqrt(hi)
        go_up = func(mid) < target
        lo = np.where(go_up, mid, lo)
        hi = np.where(go_up, hi, mid)
        if np.all(hi[ok] <= lo[ok] * (1.0 + 4.0 * np.finfo(float).eps)):
            break
    return np.where(ok, np.sqrt(lo) * np.sqrt(hi), np.nan)


def _k_shock(d0, R, m, eps, exact_density):
    """The prefactor L^2 eps/m of the shock relation, L = 2R (paper) or 2R - delta0."""
    length = (2.0 * R - d0) if exact_density else 2.0 * R
    return length**2 * eps / m


# ---------------------------------------------------------------------------------------
# sound speed and the shock relation (App. B condition, Sec. III.B-C, Sec. IV)
# ---------------------------------------------------------------------------------------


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
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    return np.sqrt(_k_shock(d0, R, m, eps, exact_density) * (a - 1.0)) * d0 ** ((a - 2.0) / 2)


def _shock_speed_h(h, d0, a, R, m, eps, exact_density):
    return np.sqrt(_k_shock(d0, R, m, eps, exact_density) * _dd1(h, d0, a - 1.0))


def shock_speed_from_overlap(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Front speed v_S of a shock taking the chain from delta0 to delta_S (Sec. IV).

    Mass + momentum jump conditions with P = eps delta^(alpha-1) (Eq. shockspeedtheory,
    v_S/c0 = sqrt((x^(alpha-1) - 1)/((alpha-1)(x - 1))), x = delta_S/delta0), written in
    the form that is finite at delta0 = 0:

        v_S^2 = L^2 (eps/m) (delta_S^(alpha-1) - delta0^(alpha-1)) / (delta_S - delta0),

    L = 2R (paper, default) or 2R - delta0 (``exact_density=True``, the lab speed from
    rho = m/(2R - delta); see the module docstring).  The limit delta_S -> delta0 is
    c0 (:func:`sound_speed`) and is evaluated without cancellation.  At delta0 = 0,
    v_S = L sqrt(eps/m) delta_S^((alpha-2)/2).  The same expression is the minimum
    condition dW/ddelta = 0 of App. B (Shock waves).

    delta_s, delta0 [d], delta_s >= delta0 >= 0 (a compression shock) -> v_S [d/time];
    broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    if np.any(ds < d0):
        raise ValueError("delta_s must be >= delta0 (compression shock)")
    return _shock_speed_h(ds - d0, d0, a, R, m, eps, exact_density)


def piston_speed_from_overlap(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Piston (particle) speed behind a shock to overlap delta_S (mass balance, Eq. tt).

    u_P = v_S (delta_S - delta0) / (2R - delta0), with v_S from
    :func:`shock_speed_from_overlap` in the chosen convention.  With
    ``exact_density=True`` this is exact for the chain; with the paper's v_S it is too
    large by 2R/(2R - delta0) (module docstring).

    delta_s, delta0 [d] -> u_P [d/time]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    if np.any(ds < d0):
        raise ValueError("delta_s must be >= delta0 (compression shock)")
    h = ds - d0
    return _shock_speed_h(h, d0, a, R, m, eps, exact_density) * h / (2.0 * R - d0)


def _solve_piston(q, d0, a):
    """h >= 0 with sqrt(D(h, d0)) h = q, D the divided difference of delta^(alpha-1).

    Bracket from D >= (alpha-1) d0^(alpha-2) (so h <= q / c-term), D >= h^(alpha-2)
    (superadditivity of delta^(alpha-1)) and D <= (alpha-1)(d0+h)^(alpha-2)
    (mean value theorem): the root lies in [lo, hi] below, a factor sqrt(alpha-1) wide.
    """
    q, d0 = np.broadcast_arrays(np.asarray(q, float), np.asarray(d0, float))
    p = a - 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        hi_weak = np.where(d0 > 0, q / np.sqrt(p * d0 ** (a - 2.0)), np.inf)
        hi = np.minimum(hi_weak, q ** (2.0 / a))
        lo = q / np.sqrt(p * (d0 + hi) ** (a - 2.0))
    pos = (q > 0) & np.isfinite(q)
    lo = np.where(pos, lo * 0.99, 1.0)
    hi = np.where(pos, hi * 1.01, 1.0)

    def g(h):
        return np.sqrt(_dd1(h, d0, p)) * h

    h = _log_bisect(g, np.where(pos, q, 1.0), lo, hi)
    h = np.where(q == 0, 0.0, h)
    h = np.where(np.isposinf(q), np.inf, h)
    return np.where((q < 0) | np.isnan(q), np.nan, h)


def _shocked_h(u_p, d0, a, R, m, eps, exact_density):
    u_p, d0 = np.broadcast_arrays(np.asarray(u_p, float), np.asarray(d0, float))
    q = u_p * (2.0 * R - d0) / np.sqrt(_k_shock(d0, R, m, eps, exact_density))
    return _solve_piston(q, d0, a)


def shocked_overlap(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Overlap delta_S behind a shock driven at piston speed u_P (inverse of Eq. tt + IV).

    Solves piston_speed_from_overlap(delta_S, delta0) = u_P for delta_S >= delta0 by
    bracketed bisection in log(delta_S - delta0) (the bracket follows from convexity of
    the force law, see ``_solve_piston``), vectorised over arrays.  Works at delta0 = 0
    and for arbitrarily small u_P (relative precision ~1e-15 on delta_S - delta0).
    u_P = 0 gives delta0; u_P < 0 (no compression shock) gives nan.

    u_p, delta0 [d/time], [d] -> delta_S [d]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    return d0 + _shocked_h(u_p, d0, a, R, m, eps, exact_density)


def overlap_jump(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """delta_S - delta0 for piston speed u_P, to full relative precision (see below).

    Same root as :func:`shocked_overlap`, returned as the jump itself: for very weak
    shocks delta0 + jump rounds to the precision of delta0, which the jump does not.
    u_p [d/time], delta0 [d] -> delta_S - delta0 [d]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    return _shocked_h(u_p, d0, a, R, m, eps, exact_density)


def shock_speed(
    u_p, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Front speed v_S(u_P) of the 1D theory (Sec. IV, Eqs. tt + shockspeedtheory).

    v_S = shock_speed_from_overlap(shocked_overlap(u_P)).  Limits: v_S -> c0 as u_P -> 0,
    v_S/c0 ~ (alpha-1)^(-1/alpha) (u_P/u_P*)^((alpha-2)/alpha) for u_P >> u_P*
    (:func:`crossover_speed`), and v_S = c0 for every u_P when alpha = 2.

    u_p, delta0 [d/time], [d] -> v_S [d/time]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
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
    h = _log_bisect(lambda x: _dd1(x, d0, p), np.where(pos, w, 1.0), hi * 0.5, hi)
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
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    return d0 + _speed_h(v_s, d0, a, R, m, eps, exact_density)


# ---------------------------------------------------------------------------------------
# master curve and exponents (Sec. III.C, Fig. 5)
# ---------------------------------------------------------------------------------------


def crossover_speed(delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS):
    """Crossover piston speed u_P* between weak and strong shocks (Sec. III.C, Fig. 5b).

    u_P* = c0 delta0 / 2R  (paper c0)  = sqrt((alpha-1) eps/m) delta0^(alpha/2)
         = c0 delta0 / (2R - delta0)  (exact-density c0),

    the piston speed at which the strain u_P/c0 of a linear wave equals the
    precompression strain.  It scales as delta0^(alpha/2) (5/4 for Hertz) and is the
    same in both conventions.

    delta0 [d] -> u_P* [d/time]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    return np.sqrt((a - 1.0) * eps / m) * d0 ** (a / 2.0)


def _master_factor(delta0, R, exact_density):
    # u_P/u_P* = M (x - 1) * factor; the paper's mixed convention adds 2R/(2R - delta0).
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
    a = _check_alpha(alpha)
    x = np.asarray(x, float)
    if np.any(x < 1):
        raise ValueError("x = delta_S/delta0 must be >= 1")
    mach = np.sqrt(_dd1(x - 1.0, 1.0, a - 1.0) / (a - 1.0))
    return mach * (x - 1.0) * _master_factor(delta0, R, exact_density), mach


def master_curve(y, *, alpha=2.5, delta0=0.0, R=DEFAULT_R, exact_density=False):
    """Mach number M = v_S/c0 of the theory as a function of y = u_P/u_P* (Fig. 5b).

    Solves the parametric pair of :func:`master_curve_parametric` for x (bracketed
    bisection, to ~1e-15), so M is exact rather than interpolated.  M -> 1 + (alpha-2)/4 y
    for y -> 0 and M -> (alpha-1)^(-1/alpha) y^((alpha-2)/alpha) for y -> inf.

    y [-] >= 0 -> M [-]; broadcasts.
    """
    a = _check_alpha(alpha)
    y = np.asarray(y, float)
    q = y / _master_factor(delta0, R, exact_density) * np.sqrt(a - 1.0)
    xi = _solve_piston(q, np.ones_like(q), a)
    return np.sqrt(_dd1(xi, 1.0, a - 1.0) / (a - 1.0))


def master_curve_interpolator(
    *, alpha=2.5, y_min=1e-6, y_max=1e8, n=400, delta0=0.0, R=DEFAULT_R, exact_density=False
):
    """An interpolating function y = u_P/u_P* -> M for fast repeated evaluation.

    Monotone cubic (PCHIP) interpolation of log M against log y on ``n`` points
    log-spaced in [y_min, y_max], from :func:`master_curve`; nan outside the range.
    With the defaults the relative error is below 1e-6 (checked in the unit tests).

    Returns a callable y [-] -> M [-] (broadcasts).
    """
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
    a = _check_alpha(alpha)
    return 1.0 + (a - 2.0) / 4.0 * np.asarray(y, float)


def master_curve_strong_limit(y, *, alpha=2.5):
    """Strong-shock asymptote M = (alpha-1)^(-1/alpha) y^((alpha-2)/alpha) (y -> inf).

    From M ~ x^((alpha-2)/2)/sqrt(alpha-1) and y ~ M x for x = delta_S/delta0 >> 1; the
    power law v_S ~ u_P^(1/5) of the sonic vacuum for Hertz (Sec. III.C).
    y [-] -> M [-]; broadcasts.
    """
    a = _check_alpha(alpha)
    return (a - 1.0) ** (-1.0 / a) * np.asarray(y, float) ** ((a - 2.0) / a)


def strong_shock_exponent(alpha=2.5):
    """Exponent of v_S ~ u_P^((alpha-2)/alpha) for u_P >> u_P* (1/5 for Hertz)."""
    a = _check_alpha(alpha)
    return (a - 2.0) / a


def sound_speed_exponent(alpha=2.5, variable="delta0"):
    """Exponent of the power law of c0 (Sec. III.C, Fig. 5a inset).

    ``variable="delta0"``: c0 ~ delta0^((alpha-2)/2) (1/4 for Hertz, as in the paper);
    ``variable="pressure"``: c0 ~ P0^((alpha-2)/(2(alpha-1))) (1/6 for Hertz), since
    P0 ~ delta0^(alpha-1).
    """
    a = _check_alpha(alpha)
    if variable == "delta0":
        return (a - 2.0) / 2.0
    if variable == "pressure":
        return (a - 2.0) / (2.0 * (a - 1.0))
    raise ValueError(f"variable must be 'delta0' or 'pressure', got {variable!r}")


def crossover_exponent(alpha=2.5):
    """Exponent of u_P* ~ delta0^(alpha/2) (5/4 for Hertz, Fig. 5b inset)."""
    return _check_alpha(alpha) / 2.0


# ---------------------------------------------------------------------------------------
# solitary waves (App. B)
# ---------------------------------------------------------------------------------------


def _lagrangian_v2(v_s, d0, R, exact_density):
    """Square of the App. B model speed: the lab speed times 2R/(2R - delta0) if exact."""
    v_s = np.asarray(v_s, float)
    if exact_density:
        return (v_s * 2.0 * R / (2.0 * R - d0)) ** 2
    return v_s**2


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
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_sol, float)
    if np.any(ds < d0):
        raise ValueError("delta_sol must be >= delta0")
    v = np.sqrt(8.0 * R**2 * eps / (a * m) * _dd2(ds - d0, d0, a))
    return v * (2.0 * R - d0) / (2.0 * R) if exact_density else v


def solitary_overlap(
    v_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Peak overlap delta_sol of the solitary wave of speed v_S (inverse of the above).

    The root delta_sol > delta0 of W(delta, v_S) = 0 (App. B); nan for v_S <= c0 and for
    alpha = 2.  v_s [d/time], delta0 [d] -> delta_sol [d]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    v2, d0 = np.broadcast_arrays(_lagrangian_v2(v_s, d0, R, exact_density), d0)
    target = a * m * v2 / (8.0 * R**2 * eps)
    if a == 2.0:
        return np.full(target.shape, np.nan)
    pos = target > a * (a - 1.0) / 2.0 * d0 ** (a - 2.0)
    # The quotient _dd2 is >= h^(alpha-2) (integral form of the Taylor remainder).
    with np.errstate(divide="ignore"):
        log_hi = np.clip(np.log(np.where(pos, target, 1.0)) / (a - 2.0), -700.0, 700.0)
    hi = np.exp(log_hi) * 1.01
    h = _log_bisect(lambda x: _dd2(x, d0, a), np.where(pos, target, 1.0), hi * 0.5, hi)
    return np.where(pos, d0 + h, np.nan)


# ---------------------------------------------------------------------------------------
# thermal energy and energy budget (Sec. IV)
# ---------------------------------------------------------------------------------------


def thermal_energy(delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, eps=DEFAULT_EPS, per="length"):
    """The paper's thermal energy U_thermal behind the shock (Sec. IV), as printed.

    U_thermal = [eps/2 (delta0^(alpha-1) + delta_S^(alpha-1))(delta_S - delta0)
                 - eps/alpha (delta_S^alpha - delta0^alpha)] / (2R - delta_S),

    the energy the third jump condition requires beyond the Hertzian one, when pressure
    and density are Hertzian (from (rho0 U_S - rho_S U0)/(rho_S - rho0) = (P0 + P_S)/2 with
    rho = m/(2R - delta): per grain u_S - u_0 = (P0 + P_S)/2 (delta_S - delta0)).  The
    numerator is eps times the trapezoid-rule error of int delta^(alpha-1) ddelta: >= 0,
    O((delta_S - delta0)^3), evaluated without cancellation.  It vanishes for alpha = 2.

    per : "length" (default, the paper's U_thermal, energy per unit chain length in the
        shocked state) or "grain" (the numerator: energy per grain).
    delta_s, delta0 [d] -> [E* d^2 / d] per length or [E* d^3 / d] per grain; broadcasts.
    See :func:`thermal_energy_ratio` for its size relative to the elastic energy.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    if np.any(ds < d0):
        raise ValueError("delta_s must be >= delta0")
    per_grain = eps * _trapezoid_excess(ds - d0, d0, a - 1.0)
    if per == "grain":
        return per_grain
    if per == "length":
        return per_grain / (2.0 * R - ds)
    raise ValueError(f"per must be 'length' or 'grain', got {per!r}")


def thermal_energy_ratio(delta_s, delta0, *, alpha=2.5, normalisation="contact"):
    """U_thermal relative to the Hertzian elastic energy in the shocked state (Sec. IV).

    ``normalisation="contact"``: divided by the Hertzian energy per unit length
    eps delta_S^alpha / (alpha (2R - delta_S)), i.e. one contact per grain, as in the
    chain.  At delta0 = 0 this is exactly (alpha-2)/2 (1/4 for Hertz):
    U_thermal (2R - delta_S) = eps delta_S^alpha (1/2 - 1/alpha).

    ``normalisation="grain"``: divided by twice that, i.e. a grain's potential energy
    counted as the sum over both its contacts, 2 eps delta_S^alpha/alpha per grain (each
    contact counted once for each of its grains).  At delta0 = 0 this is (alpha-2)/4
    (1/8 for Hertz), the number stated in the paper; the paper's statement matches the
    formula only in this normalisation (or, equivalently, if only half the thermal
    energy -- its kinetic share under equipartition -- is compared with one contact).

    delta_s, delta0 [d] -> ratio [-] (independent of R and eps); broadcasts.
    """
    a = _check_alpha(alpha)
    ds = np.asarray(delta_s, float)
    per_grain = thermal_energy(ds, delta0, alpha=a, eps=1.0, per="grain")
    contact = ds**a / a
    if normalisation == "contact":
        return per_grain / contact
    if normalisation == "grain":
        return per_grain / (2.0 * contact)
    raise ValueError(f"normalisation must be 'contact' or 'grain', got {normalisation!r}")


@dataclass(frozen=True)
class EnergyBudget:
    """Energy per grain swept by the shock [E* d^3] (see :func:`energy_budget_per_grain`).

    work: piston work P_S (delta_S - delta0); kinetic: m u_P^2 / 2; elastic: increase of
    the Hertzian energy eps/alpha (delta_S^alpha - delta0^alpha); thermal: the paper's
    U_thermal per grain.  ``residual`` = work - (kinetic + elastic + thermal).
    """

    work: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    thermal: np.ndarray

    @property
    def residual(self) -> np.ndarray:
        return self.work - (self.kinetic + self.elastic + self.thermal)


def energy_budget_per_grain(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Energy balance per grain engulfed by the shock front (Sec. IV).

    While the front sweeps one grain the piston advances delta_S - delta0 against the
    force P_S, doing work P_S (delta_S - delta0); this goes into kinetic energy
    m u_P^2/2, Hertzian energy eps/alpha (delta_S^alpha - delta0^alpha) and the paper's
    thermal energy.  With ``exact_density=True`` the balance closes exactly for any
    delta0 (mass + momentum give m u_P^2 = (P_S - P0)(delta_S - delta0)); with the paper's
    convention it closes exactly at delta0 = 0 (where both coincide) and to
    O(delta0/2R) otherwise.

    delta_s, delta0 [d] -> :class:`EnergyBudget` of arrays [E* d^3]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    u_p = piston_speed_from_overlap(ds, d0, alpha=a, R=R, m=m, eps=eps, exact_density=exact_density)
    work = eps * ds ** (a - 1.0) * (ds - d0)
    elastic = eps / a * (ds**a - d0**a)
    thermal = thermal_energy(ds, d0, alpha=a, R=R, eps=eps, per="grain")
    work, kinetic, elastic, thermal = np.broadcast_arrays(work, 0.5 * m * u_p**2, elastic, thermal)
    return EnergyBudget(work, kinetic, elastic, thermal)


# ---------------------------------------------------------------------------------------
# Appendix B: effective potential, steady profiles, critical viscosity
# ---------------------------------------------------------------------------------------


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
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    delta = np.asarray(delta, float)
    v2 = _lagrangian_v2(v_s, d0, R, exact_density)
    xi = delta - d0
    xi_c = np.maximum(xi, -d0)  # the force law is clipped at delta = 0
    elastic = 12.0 * eps / (m * a) * (xi_c**2 * _dd2(xi_c, d0, a) + a * d0 ** (a - 1) * (xi_c - xi))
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
    reproduces the shock relation of Sec. IV (:func:`shock_speed_from_overlap`).
    Units [d/time^2]; conventions as in :func:`effective_potential`; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    xi = np.asarray(delta, float) - d0
    v2 = _lagrangian_v2(v_s, d0, R, exact_density)
    xi_c = np.maximum(xi, -d0)
    return 12.0 * eps / m * xi_c * _dd1(xi_c, d0, a - 1.0) - 3.0 * v2 / R**2 * xi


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
    travelling waves possible) iff v_S > c0.  Units [1/time^2]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    delta = np.maximum(np.asarray(delta, float), 0.0)
    v2 = _lagrangian_v2(v_s, d0, R, exact_density)
    return 12.0 * eps * (a - 1.0) / m * delta ** (a - 2.0) - 3.0 * v2 / R**2


def shock_curvature(delta_s, delta0, *, alpha=2.5, m=DEFAULT_MASS, eps=DEFAULT_EPS):
    """W''(delta_S) at the minimum, for v_S on the shock relation (App. B) [1/time^2].

    With 4R^2 eps/m times the secant slope of delta^(alpha-1) for v_S^2 (the model's
    speed, either convention), W''(delta_S) = 12 eps/m [(alpha-1) delta_S^(alpha-2)
    - (delta_S^(alpha-1) - delta0^(alpha-1))/(delta_S - delta0)], tangent minus secant
    slope of the force law: > 0 for alpha > 2, O(delta_S - delta0) for weak shocks.  It is
    evaluated without cancellation and does not depend on R.  Broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    h = ds - d0
    # tangent - secant = h * ((ds - h)^p - ds^p + p ds^(p-1) h) / h^2, a _dd2 about ds
    return 12.0 * eps / m * h * _dd2(-h, ds, a - 1.0)


def critical_viscosity(
    v_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Critical damping eta_c = sqrt(W''(delta_S))/6 of the shock profile (App. B).

    Linearising d^2 delta/dt~^2 = -dW/ddelta - 12 eta d delta/dt~ about the minimum delta_S
    of W gives a damped oscillator of stiffness W''(delta_S) and friction 12 eta: the
    profile oscillates behind the front iff (12 eta)^2 < 4 W''(delta_S), i.e. eta < eta_c.
    eta is the paper's coefficient, eta = eta_dashpot/m (:func:`damping_from_dashpot`).
    nan for v_S <= c0 and for alpha = 2.

    v_s [d/time], delta0 [d] -> eta_c [1/time]; broadcasts.
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = overlap_from_shock_speed(v_s, d0, alpha=a, R=R, m=m, eps=eps, exact_density=exact_density)
    with np.errstate(invalid="ignore"):
        return np.sqrt(shock_curvature(ds, d0, alpha=a, m=m, eps=eps)) / 6.0


@dataclass(frozen=True)
class SteadyProfile:
    """A steady travelling wave of App. B (see :func:`steady_profile`).

    t : t~ = t - x/v_S [time], uniform grid; t~ = 0 is where the integration starts, in
        the undisturbed region.  At a fixed time, x = -v_S t~ + const: large t~ is behind
        the front (towards the piston).
    delta : overlap delta(t~) [d].
    ddelta : d delta/dt~ [d/time].
    u : particle velocity v_S (delta - delta0)/(2R - delta0) [d/time] (local mass
        balance, same convention as :func:`piston_speed_from_overlap`), -> u_P behind a
        shock.
    energy : 1/2 ddelta^2 + W(delta) [d^2/time^2], conserved for eta = 0 and
        decreasing as -12 eta ddelta^2 otherwise.
    v_s, delta0, eta : the inputs; delta_s : the minimum of W (the shocked state);
    delta_sol : the solitary-wave peak (W = 0) for this v_S;
    t_peak, delta_peak : the first maximum of delta(t~), located by a solve_ivp event
        (the solitary-wave peak for eta = 0, the first overshoot for an oscillatory
        shock); nan if delta rises monotonically;
    success, message : from scipy.integrate.solve_ivp.
    """

    t: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray
    u: np.ndarray
    energy: np.ndarray
    v_s: float
    delta0: float
    eta: float
    delta_s: float
    delta_sol: float
    t_peak: float
    delta_peak: float
    success: bool
    message: str


def _dd1_scalar(xi, d0, p):
    """Scalar version of _dd1 for the ODE right-hand side (math instead of numpy)."""
    if d0 > 0.0:
        if xi <= -d0:
            return d0 ** (p - 1.0)
        lg = -abs(math.log1p(xi / d0))
        ratio = p if lg == 0.0 else math.expm1(p * lg) / math.expm1(lg)
        return (d0 + max(xi, 0.0)) ** (p - 1.0) * ratio
    return max(xi, 0.0) ** (p - 1.0)


def steady_profile(
    v_s=None,
    delta0=0.0,
    eta=0.0,
    *,
    u_p=None,
    t_span=None,
    n_points=4001,
    perturbation=1e-8,
    rtol=1e-10,
    atol=None,
    method="DOP853",
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """Integrate the steady-wave ODE of App. B from the undisturbed state.

    d^2 delta/dt~^2 = -dW/ddelta(delta, v_S) - 12 eta d delta/dt~    (App. B, Eq. field),

    with scipy.integrate.solve_ivp.  For v_S > c0, delta0 is an unstable maximum of W;
    the integration starts on its unstable manifold, delta = delta0 + e,
    d delta/dt~ = lam e, with e = perturbation (delta_S - delta0) and lam the growth
    rate -6 eta + sqrt(36 eta^2 - W''(delta0)) (at delta0 = 0 this is the leading-order
    growth delta ~ e exp(sqrt(3) v_S t~/R) for alpha > 2).  The state is integrated as
    (delta - delta0)/(delta_S - delta0) so that atol is meaningful at any scale.

    With eta = 0 the solution is the solitary wave: it peaks at delta_sol, W(delta_sol)=0,
    and returns to delta0 (a homoclinic orbit: the closest approach to delta0 after the
    peak is ~ sqrt(rtol) (delta_S - delta0), after which integration errors, amplified by
    the saddle, carry it away again; the default span stops at twice the peak time).
    With eta > 0 it decays to the minimum delta_S of W, the shocked state of Sec. IV; it
    oscillates about delta_S iff eta < eta_c
    (:func:`critical_viscosity`).  eta is the paper's coefficient: eta = eta_dashpot/m for
    the simulation's dashpot force -eta_dashpot ((v_i - v_j).n) n (the discrete chain's
    dashpot sum eta_dashpot (v_{n+1} - 2v_n + v_{n-1}) -> eta_dashpot (2R)^2 phi_txx, see
    :func:`damping_from_dashpot`).

    Parameters
    ----------
    v_s : float, optional
        Front speed [d/time] (> c0).  Give exactly one of ``v_s`` and ``u_p``.
    delta0 : float
        Precompression overlap [d], >= 0.
    eta : float
        Paper's damping coefficient [1/time], >= 0.
    u_p : float, optional
        Piston speed [d/time]; v_S = :func:`shock_speed` (u_p, delta0) is used.
    t_span : (float, float), optional
        Range of t~ [time].  Default: from 0 to t_grow + 2 T_S + 25 / kappa for eta > 0
        (kappa the slowest decay rate at delta_S, T_S = 2 pi/sqrt(W''(delta_S)),
        t_grow = ln(1/perturbation)/lam), so the tail has relaxed by ~e^-25; for eta = 0,
        to twice the time of the peak (one whole solitary wave, which is symmetric about
        its peak), found by a preliminary integration.
    n_points : int
        Number of points of the returned uniform grid (dense output).
    perturbation : float
        Initial offset from delta0 relative to delta_S - delta0.
    rtol, atol : float
        solve_ivp tolerances on the scaled state (delta - delta0)/(delta_S - delta0) and
        its derivative; atol defaults to 1e-3 rtol times (1, the profile's fastest rate).
    method : str
        solve_ivp method.
    alpha, R, m, eps, exact_density :
        Model parameters (module docstring); with ``exact_density`` v_s is a lab speed.

    Returns
    -------
    SteadyProfile
    """
    a = _check_alpha(alpha)
    if a == 2.0:
        raise ValueError("alpha = 2: W is quadratic, no solitary wave or shocked state")
    if (v_s is None) == (u_p is None):
        raise ValueError("give exactly one of v_s and u_p")
    d0 = float(delta0)
    eta = float(eta)
    if d0 < 0 or eta < 0:
        raise ValueError("delta0 and eta must be >= 0")
    kw = {"alpha": a, "R": R, "m": m, "eps": eps, "exact_density": exact_density}
    if v_s is None:
        v_s = float(shock_speed(u_p, d0, **kw))
    v_s = float(v_s)
    ds = float(overlap_from_shock_speed(v_s, d0, **kw))
    if not np.isfinite(ds) or ds <= d0:
        raise ValueError("v_s must exceed the sound speed c0 for a travelling wave")
    h = ds - d0
    v2 = float(_lagrangian_v2(v_s, d0, R, exact_density))
    w2_0 = float(effective_potential_curvature(d0, v_s, d0, **kw))
    lam = -6.0 * eta + math.sqrt(36.0 * eta**2 - w2_0)
    w2_s = float(shock_curvature(ds, d0, alpha=a, m=m, eps=eps))
    period = 2.0 * math.pi / math.sqrt(w2_s)
    t_grow = math.log(1.0 / perturbation) / lam
    p = a - 1.0
    c_force = 12.0 * eps / m / h
    c_lin = 3.0 * v2 / R**2

    def rhs(_t, y):
        xi = h * y[0]
        xi_c = max(xi, -d0)
        return [y[1], -c_force * xi_c * _dd1_scalar(xi_c, d0, p) + c_lin * y[0] - 12.0 * eta * y[1]]

    def peak(_t, y):
        return y[1]

    peak.direction = -1.0
    y0 = [perturbation, lam * perturbation]
    if atol is None:
        # Absolute tolerances far below the round-off of the right-hand side (which
        # cancels to O(1e-16) near delta_S) make the step size collapse; errors in the
        # tiny initial state only shift the profile in t~ or decay.
        rate = max(lam, math.sqrt(w2_s))
        atol = [1e-3 * rtol, 1e-3 * rtol * rate]
    opts = {"method": method, "rtol": rtol, "atol": atol}
    if t_span is None:
        if eta == 0.0:
            peak.terminal = True
            pre = solve_ivp(rhs, (0.0, 10.0 * (t_grow + 10.0 * period)), y0, events=peak, **opts)
            peak.terminal = False
            if pre.t_events[0].size == 0:
                raise RuntimeError(f"no solitary-wave peak found: {pre.message}")
            t_span = (0.0, 2.0 * float(pre.t_events[0][0]))
        else:
            disc = 36.0 * eta**2 - w2_s
            kappa = 6.0 * eta - (math.sqrt(disc) if disc > 0 else 0.0)
            t_span = (0.0, t_grow + 2.0 * period + 25.0 / kappa)
    sol = solve_ivp(rhs, t_span, y0, events=peak, dense_output=True, **opts)
    if sol.t_events[0].size:
        t_peak = float(sol.t_events[0][0])
        delta_peak = d0 + h * float(sol.y_events[0][0][0])
    else:
        t_peak = delta_peak = math.nan
    t = np.linspace(t_span[0], t_span[1], n_points)
    z, zp = sol.sol(t) if sol.success else (np.full_like(t, np.nan), np.full_like(t, np.nan))
    delta = d0 + h * z
    ddelta = h * zp
    energy = 0.5 * ddelta**2 + effective_potential(delta, v_s, d0, **kw)
    u = v_s * (delta - d0) / (2.0 * R - d0)
    dsol = float(solitary_overlap(v_s, d0, **kw))
    return SteadyProfile(
        t,
        delta,
        ddelta,
        u,
        energy,
        v_s,
        d0,
        eta,
        ds,
        dsol,
        t_peak,
        delta_peak,
        bool(sol.success),
        str(sol.message),
    )


def count_overshoots(delta, delta_s, delta0, *, tol=1e-7):
    """Number of crossings of delta_S by a profile delta(t~) (App. B shock profiles).

    Samples within tol (delta_S - delta0) of delta_S are ignored, so numerical noise in
    the tail is not counted (the default suits the default rtol = 1e-10 of
    :func:`steady_profile`; successive overshoots shrink by exp(-pi z/sqrt(1 - z^2)),
    z = eta/eta_c, so close to eta_c only a small tol sees two of them).  A monotonic
    (overdamped) profile gives 0 (an overdamped linear oscillator crosses at most once);
    an oscillatory one gives >= 2.

    delta : 1D array [d]; delta_s, delta0 : float [d] -> int.
    """
    d = np.asarray(delta, float) - delta_s
    big = np.abs(d) > tol * (delta_s - delta0)
    signs = np.sign(d[big])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


@dataclass(frozen=True)
class ProfileClassification:
    """Result of :func:`classify_profile`.

    linear : "oscillatory" or "monotonic" from the linearised criterion eta vs eta_c.
    numerical : the same from the ODE solution (>= 2 crossings of delta_S is
        oscillatory), or None if not computed.
    eta_c : critical viscosity [1/time]; n_crossings : crossings found (or None).
    """

    linear: str
    numerical: str | None
    eta_c: float
    n_crossings: int | None

    @property
    def agree(self) -> bool:
        return self.numerical is None or self.numerical == self.linear


def classify_profile(
    v_s,
    delta0,
    eta,
    *,
    numerical=True,
    tol=1e-7,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
    **ode_kwargs,
):
    """Oscillatory or monotonic shock profile at damping eta (App. B, Shock waves).

    Linearised criterion: "oscillatory" iff eta < eta_c = sqrt(W''(delta_S))/6.  With
    ``numerical=True`` the ODE is integrated by :func:`steady_profile` (extra keyword
    arguments are passed on) and the crossings of delta_S are counted by
    :func:`count_overshoots` with tolerance ``tol``.  Scalars only.

    v_s [d/time], delta0 [d], eta [1/time] -> :class:`ProfileClassification`.
    """
    kw = {"alpha": alpha, "R": R, "m": m, "eps": eps, "exact_density": exact_density}
    eta_c = float(critical_viscosity(v_s, delta0, **kw))
    linear = "oscillatory" if eta < eta_c else "monotonic"
    if not numerical:
        return ProfileClassification(linear, None, eta_c, None)
    prof = steady_profile(v_s, delta0, eta, **kw, **ode_kwargs)
    n = count_overshoots(prof.delta, prof.delta_s, prof.delta0, tol=tol)
    return ProfileClassification(linear, "oscillatory" if n >= 2 else "monotonic", eta_c, n)


# ---------------------------------------------------------------------------------------
# Hugoniot and Dyakov stability (Sec. III.D-E)
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HugoniotState:
    """Shocked state from the jump conditions: V/V0 [-], V = 1/rho [1/density], P."""

    volume_ratio: np.ndarray
    volume: np.ndarray
    pressure: np.ndarray


def hugoniot(u_p, v_s, rho0=1.0, p0=0.0):
    """Hugoniot point from the mass and momentum jump conditions (Sec. III.D).

    V/V0 = 1 - u_P/v_S and P - P0 = rho0 u_P v_S, with V0 = 1/rho0 (specific volume).

    u_p, v_s [d/time]; rho0 [density]; p0 [pressure] -> :class:`HugoniotState`
    (arrays of the broadcast shape).
    """
    u_p, v_s, rho0, p0 = np.broadcast_arrays(*(np.asarray(x, float) for x in (u_p, v_s, rho0, p0)))
    ratio = 1.0 - u_p / v_s
    return HugoniotState(ratio, ratio / rho0, p0 + rho0 * u_p * v_s)


def rayleigh_slope(u_p, v_s, rho0=1.0):
    """j^2 = (P - P0)/(V0 - V) = (rho0 v_S)^2, the squared mass flux (Rayleigh line).

    The slope of the Rayleigh line is -j^2 in the (V, P) plane; the closed form avoids
    0/0 at u_P -> 0.  Broadcasts; [density^2 d^2/time^2].
    """
    u_p, v_s, rho0 = np.broadcast_arrays(*(np.asarray(x, float) for x in (u_p, v_s, rho0)))
    return np.where(np.isnan(u_p), np.nan, (rho0 * v_s) ** 2)


def dyakov_parameter(u_p, v_s, rho0=1.0, p0=0.0, *, method="chain"):
    """Dyakov's parameter L = j^2 dV/dP along a sampled Hugoniot v_S(u_P) (Sec. III.E).

    V and P along the Hugoniot are those of :func:`hugoniot`; j^2 from
    :func:`rayleigh_slope`.  Sign convention: the derivative is taken along the Hugoniot
    with V decreasing as P increases, so dV/dP < 0 and L < 0 for a normal Hugoniot
    (L = -1 when the Hugoniot is tangent to the Rayleigh line, as for u_P -> 0).
    The shock is stable against corrugation and splitting iff -1 < L < 1 + 2 M_S
    (:func:`dyakov_stability`).

    method : "chain" (default): L = -(v_S - u_P s)/(v_S + u_P s), s = dv_S/du_P by
        np.gradient (second order, exact for a linear v_S(u_P)); follows from
        dV/dP = (dV/du_P)/(dP/du_P) and rho0 V0 = 1.  "direct": dV/dP = np.gradient(V, P)
        on the sampled Hugoniot (second-order accurate, needs P strictly monotone).
    u_p, v_s : 1D arrays sampled along the curve, u_p strictly increasing (>= 3 points).
    rho0, p0 : scalars (p0 only shifts P and does not enter L).

    Returns L [-], same shape as u_p.
    """
    u_p = np.asarray(u_p, float)
    v_s = np.asarray(v_s, float)
    if u_p.ndim != 1 or u_p.shape != v_s.shape or u_p.size < 3:
        raise ValueError("u_p and v_s must be 1D arrays of equal length >= 3")
    if np.any(np.diff(u_p) <= 0):
        raise ValueError("u_p must be strictly increasing")
    if method == "chain":
        s = np.gradient(v_s, u_p, edge_order=2)
        return -(v_s - u_p * s) / (v_s + u_p * s)
    if method == "direct":
        state = hugoniot(u_p, v_s, rho0, p0)
        if np.any(np.diff(state.pressure) <= 0):
            raise ValueError("P must increase along the sampled Hugoniot")
        dv_dp = np.gradient(state.volume, state.pressure, edge_order=2)
        return rayleigh_slope(u_p, v_s, rho0) * dv_dp
    raise ValueError(f"method must be 'chain' or 'direct', got {method!r}")


def dyakov_parameter_theory(delta_s, delta0, *, alpha=2.5):
    """L = j^2 dV/dP of the 1D theory's own Hugoniot (exact density), closed form.

    With V = (2R - delta)/m and P = eps delta^(alpha-1), L = -(secant slope)/(tangent
    slope at delta_S) of the force law = -[(delta_S^(alpha-1) - delta0^(alpha-1))/
    (delta_S - delta0)] / [(alpha-1) delta_S^(alpha-2)], in (-1, 0] for alpha >= 2
    (-1/(alpha-1) at delta0 = 0, -> -1 for weak shocks).  Since there is no thermal
    pressure, the Hugoniot is the isentrope and L = -M_S^2 (:func:`downstream_mach`):
    the theory's shocks are always Dyakov-stable.  Broadcasts; [-].
    """
    a = _check_alpha(alpha)
    d0 = _nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    return -_dd1(ds - d0, d0, a - 1.0) / ((a - 1.0) * ds ** (a - 2.0))


def downstream_mach(u_p, v_s, c_behind):
    """Mach number of the shock relative to the material behind it, M_S = (v_S - u_P)/c_S.

    c_behind is the sound speed of the shocked material relative to the material (an
    Eulerian speed).  Broadcasts; [-].
    """
    return (np.asarray(v_s, float) - np.asarray(u_p, float)) / np.asarray(c_behind, float)


@dataclass(frozen=True)
class DyakovResult:
    """Dyakov stability test (:func:`dyakov_stability`); arrays of the input shape.

    parameter : L = j^2 dV/dP; mach_behind : M_S; lower : -1; upper : 1 + 2 M_S;
    stable : lower < L < upper.
    """

    parameter: np.ndarray
    mach_behind: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    stable: np.ndarray


def dyakov_stability(
    u_p,
    v_s,
    rho0=1.0,
    p0=0.0,
    *,
    c_behind=None,
    delta0=None,
    method="chain",
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
):
    """Dyakov's stability conditions -1 < j^2 dV/dP < 1 + 2 M_S (Sec. III.E, Fig. 10).

    L from :func:`dyakov_parameter` (``method`` as there).  M_S = (v_S - u_P)/c_S; if
    ``c_behind`` is not given it is the 1D theory's lab-frame sound speed at the shocked
    overlap, :func:`sound_speed` (delta_S, exact_density=True) with
    delta_S = delta0 + u_P (2R - delta0)/v_S from the mass balance (Eq. tt), which then
    needs ``delta0``.  (A speed relative to the material must be Eulerian, hence the
    (2R - delta_S) prefactor rather than the paper's 2R.)  The lower bound fails for the
    splitting instability, the upper one for corrugation.

    u_p, v_s : 1D arrays along the Hugoniot (see :func:`dyakov_parameter`).
    Returns :class:`DyakovResult`.
    """
    u_p = np.asarray(u_p, float)
    v_s = np.asarray(v_s, float)
    lpar = dyakov_parameter(u_p, v_s, rho0, p0, method=method)
    if c_behind is None:
        if delta0 is None:
            raise ValueError("give c_behind or delta0")
        d0 = _nonneg(delta0, "delta0")
        ds = d0 + u_p * (2.0 * R - d0) / v_s
        c_behind = sound_speed(ds, alpha=alpha, R=R, m=m, eps=eps, exact_density=True)
    mach = downstream_mach(u_p, v_s, c_behind) + np.zeros_like(lpar)
    lower = np.full_like(lpar, -1.0)
    upper = 1.0 + 2.0 * mach
    return DyakovResult(lpar, mach, lower, upper, (lpar > lower) & (lpar < upper))
