"""Hugoniot, Rayleigh line and Dyakov stability of a sampled shock relation (Sec. III.D-E).

From a sampled v_S(u_P) (measured or from :mod:`granshock_cli.theory.shock`) the mass and
momentum jump conditions give the Hugoniot points (V, P) and the squared mass flux j^2
(minus the slope of the Rayleigh line).  Dyakov's parameter L = j^2 dV/dP along the
Hugoniot and the downstream Mach number M_S decide stability against splitting
(L > -1) and corrugation (L < 1 + 2 M_S) (Fig. 10).  The 1D theory's own Hugoniot has a
closed-form L (:func:`dyakov_parameter_theory`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd1, nonneg
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R
from granshock_cli.theory.shock import sound_speed

__all__ = [
    "DyakovResult",
    "HugoniotState",
    "downstream_mach",
    "dyakov_parameter",
    "dyakov_parameter_theory",
    "dyakov_stability",
    "hugoniot",
    "rayleigh_slope",
]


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
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    return -dd1(ds - d0, d0, a - 1.0) / ((a - 1.0) * ds ** (a - 2.0))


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
    overlap, :func:`~granshock_cli.theory.shock.sound_speed` (delta_S,
    exact_density=True) with delta_S = delta0 + u_P (2R - delta0)/v_S from the mass
    balance (Eq. tt), which then needs ``delta0``.  (A speed relative to the material
    must be Eulerian, hence the (2R - delta_S) prefactor rather than the paper's 2R.)
    The lower bound fails for the splitting instability, the upper one for corrugation.

    u_p, v_s : 1D arrays along the Hugoniot (see :func:`dyakov_parameter`).
    Returns :class:`DyakovResult`.
    """
    u_p = np.asarray(u_p, float)
    v_s = np.asarray(v_s, float)
    lpar = dyakov_parameter(u_p, v_s, rho0, p0, method=method)
    if c_behind is None:
        if delta0 is None:
            raise ValueError("give c_behind or delta0")
        d0 = nonneg(delta0, "delta0")
        ds = d0 + u_p * (2.0 * R - d0) / v_s
        c_behind = sound_speed(ds, alpha=alpha, R=R, m=m, eps=eps, exact_density=True)
    mach = downstream_mach(u_p, v_s, c_behind) + np.zeros_like(lpar)
    lower = np.full_like(lpar, -1.0)
    upper = 1.0 + 2.0 * mach
    return DyakovResult(lpar, mach, lower, upper, (lpar > lower) & (lpar < upper))
