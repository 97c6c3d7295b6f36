"""Numerical helpers shared by the theory modules (private).

The shock relation, the master curve, the thermal energy, the solitary waves and the
effective potential of App. B are all built from the divided differences of
delta**p, which cancel catastrophically near delta = delta0 if written naively.  This
module holds the cancellation-free forms, the vectorised root finders that invert them,
the argument checks every public function shares, and the one speed-convention
conversion (lab -> Lagrangian speed) that the solitary-wave and steady-profile modules
both apply.  Nothing here is part of the public API.

Notation: ``xi = delta - delta0`` (the overlap jump, [d]), ``d0 = delta0`` [d],
``p`` an exponent (alpha - 1 or alpha).  Array helpers broadcast with numpy rules.
"""

from __future__ import annotations

import math

import numpy as np

# Series are used for |delta - delta0| < SERIES_CUT * delta0, where the closed forms
# lose digits to cancellation; 80 terms put the truncation below 0.5**80 ~ 1e-24.
SERIES_CUT = 0.5
SERIES_TERMS = 80


def check_alpha(alpha) -> float:
    """alpha as a float, ValueError unless alpha >= 2 (the theory's convex force laws)."""
    a = float(alpha)
    if not a >= 2.0:
        raise ValueError(f"alpha must be >= 2, got {alpha!r}")
    return a


def nonneg(x, name: str) -> np.ndarray:
    """x as a float array, ValueError if any entry is negative (``name`` in the message)."""
    x = np.asarray(x, dtype=float)
    if np.any(x < 0):
        raise ValueError(f"{name} must be >= 0")
    return x


def binomials(p: float, n: int) -> np.ndarray:
    """C(p, k) for k = 0 .. n-1 (generalised binomial coefficients), shape (n,)."""
    c = np.empty(n)
    c[0] = 1.0
    for k in range(1, n):
        c[k] = c[k - 1] * (p - k + 1) / k
    return c


def poly(y, coeffs):
    """sum_k coeffs[k] y^k by Horner's rule (broadcasts over y)."""
    out = np.zeros_like(y)
    for c in coeffs[::-1]:
        out = out * y + c
    return out


def dd1(xi, d0, p):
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


def dd1_scalar(xi, d0, p):
    """:func:`dd1` on Python floats (math instead of numpy), for the ODE right-hand side."""
    if d0 > 0.0:
        if xi <= -d0:
            return d0 ** (p - 1.0)
        lg = -abs(math.log1p(xi / d0))
        ratio = p if lg == 0.0 else math.expm1(p * lg) / math.expm1(lg)
        return (d0 + max(xi, 0.0)) ** (p - 1.0) * ratio
    return max(xi, 0.0) ** (p - 1.0)


def _series_split(xi, d0):
    """(d0 > 0, where the binomial series in y = xi/d0 is used, y there and 0 elsewhere)."""
    pos = d0 > 0
    y = np.where(pos, xi / np.where(pos, d0, 1.0), np.inf)
    near = np.abs(y) < SERIES_CUT
    return pos, near, np.where(near, y, 0.0)


def dd2(xi, d0, p):
    """Second-order quotient ((d0+xi)^p - d0^p - p d0^(p-1) xi)/xi^2, p >= 1, xi >= -d0.

    Limit p(p-1)/2 d0^(p-2) at xi = 0; equals xi^(p-2) at d0 = 0.  A binomial series is
    used for |xi| < d0/2, where the closed form cancels.
    """
    xi, d0 = np.broadcast_arrays(np.asarray(xi, float), np.asarray(d0, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos, near, ys = _series_split(xi, d0)
        series = np.where(pos, d0, 1.0) ** (p - 2.0) * poly(ys, binomials(p, SERIES_TERMS)[2:])
        x = d0 + xi
        xis = np.where(near | (xi == 0), 1.0, xi)
        direct = (x**p - d0**p - p * d0 ** (p - 1.0) * xi) / xis**2
        at_zero = np.maximum(xi, 0.0) ** (p - 2.0)
        return np.where(near, series, np.where(pos, direct, at_zero))


def trapezoid_excess(xi, d0, p):
    """(d0^p + (d0+xi)^p) xi/2 - ((d0+xi)^(p+1) - d0^(p+1))/(p+1), xi >= 0.

    The error of the trapezoid rule for int delta^p, i.e. the paper's thermal energy per
    grain divided by eps (p = alpha - 1).  It is O(xi^3); a series is used near xi = 0:
    sum_{j>=3} C(p, j-1) (j-2)/(2j) y^j d0^(p+1), y = xi/d0.
    """
    xi, d0 = np.broadcast_arrays(np.asarray(xi, float), np.asarray(d0, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos, near, ys = _series_split(xi, d0)
        j = np.arange(SERIES_TERMS)
        coeffs = np.zeros(SERIES_TERMS)
        cp = binomials(p, SERIES_TERMS)
        coeffs[3:] = cp[2:-1] * (j[3:] - 2.0) / (2.0 * j[3:])
        series = np.where(pos, d0, 1.0) ** (p + 1.0) * poly(ys, coeffs)
        x = d0 + xi
        direct = 0.5 * (d0**p + x**p) * xi - (x ** (p + 1.0) - d0 ** (p + 1.0)) / (p + 1.0)
        return np.where(near, series, direct)


def log_bisect(func, target, lo, hi, *, expand_iter=2200, iters=200):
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


def solve_piston(q, d0, a):
    """h >= 0 with sqrt(D(h, d0)) h = q, D = :func:`dd1` of delta^(alpha-1).

    The dimensionless piston-speed equation shared by the shock relation (q from u_P)
    and the master curve (d0 = 1).  Bracket from D >= (alpha-1) d0^(alpha-2) (so
    h <= q / c-term), D >= h^(alpha-2) (superadditivity of delta^(alpha-1)) and
    D <= (alpha-1)(d0+h)^(alpha-2) (mean value theorem): the root lies in [lo, hi]
    below, a factor sqrt(alpha-1) wide.  q = 0 -> 0, q = inf -> inf, q < 0 or nan -> nan.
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
        return np.sqrt(dd1(h, d0, p)) * h

    h = log_bisect(g, np.where(pos, q, 1.0), lo, hi)
    h = np.where(q == 0, 0.0, h)
    h = np.where(np.isposinf(q), np.inf, h)
    return np.where((q < 0) | np.isnan(q), np.nan, h)


def lagrangian_v2(v_s, d0, R, exact_density):
    """Square of the App. B model speed: the lab speed times 2R/(2R - delta0) if exact.

    The App. B model labels grains by x = 2Rn, so its speeds are Lagrangian; with
    ``exact_density`` the caller's v_s is a lab speed and is converted (see
    docs/model.md on the two conventions).  v_s [d/time] -> v^2 [d^2/time^2].
    """
    v_s = np.asarray(v_s, float)
    if exact_density:
        return (v_s * 2.0 * R / (2.0 * R - d0)) ** 2
    return v_s**2
