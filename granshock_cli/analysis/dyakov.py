"""Dyakov's stability test judged on the measured Hugoniot, with its uncertainty (Fig. 9).

L = j^2 dV/dP = -(1 - k)/(1 + k), k = dlog v_S/dlog u_P by finite differences
of the measured v_S(u_P) (the identity of :func:`granshock_cli.theory.dyakov_parameter`),
must lie in -1 < L < 1 + 2 M_S. The error of L is propagated linearly from the
errors of v_S through the finite-difference weights; the bounds are judged in
units of that error.

How many sigma make a violation: weak shocks sit at the linear limit L = -1
by construction (the Hugoniot is tangent to the Rayleigh line as u_P -> 0), so
noise alone puts half of them below -1. A point violates a bound when it lies
beyond it by more than :data:`DYAKOV_SIGMA` = 3 errors: a weak shock exactly at
the limit is then called unstable with probability 0.13 % (one-sided normal),
about 1 % over the handful of weakest points of a fig5 sweep, while a real
violation (v_S falling with u_P gives L < -1 by tens of errors) still says no.
``margin`` is the smallest distance to a bound in errors (negative = beyond it).

L is unchanged when every v_S is scaled by one factor (it depends on
dlog v_S / dlog u_P only), so a packing-to-packing spread of c0 common to all
u_P does not enter it; the relative errors passed in should be those of M.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory

DYAKOV_SIGMA = 3.0


def dyakov_from_fit(u_p: np.ndarray, u_star: float, alpha: float, delta0: float,
                    r: float = 0.5) -> np.ndarray:
    """L = -(1 - k)/(1 + k), k = dlog M / dlog u_P, on the master curve with the fitted u_P*.

    The curve the figure draws beside the data: smooth, tending to the linear
    limit L = -1 for weak shocks and to -2/3 (Hertz) for strong ones.
    """
    y = np.asarray(u_p, float) / u_star
    h = 1e-4
    m_hi = theory.master_curve(y * math.exp(h), alpha=alpha, delta0=delta0, R=r)
    m_lo = theory.master_curve(y * math.exp(-h), alpha=alpha, delta0=delta0, R=r)
    k = (np.log(m_hi) - np.log(m_lo)) / (2 * h)
    return -(1.0 - k) / (1.0 + k)


def dyakov_data(u_p, v_s, v_err) -> tuple[np.ndarray, np.ndarray]:
    """L of the data and its standard error, from v_S(u_P) and the errors of v_S.

    L = -(1 - k)/(1 + k) with k = dlog v_S / dlog u_P, the identity of
    :func:`granshock_cli.theory.dyakov_parameter` (k = u_P s / v_S), with k
    from second-order finite differences in log-log: sweeps are log-spaced
    (a factor ~2 between piston speeds), where differences in u_P itself are
    tens of per cent off on a power-law branch and these are exact.
    k = G log v, so dL_i/dlog v_j = 2 G_ij / (1 + k_i)^2 and
    cov(L) = J diag((v_err / v)^2) J^T.

    u_p (n,) strictly increasing, n >= 3; v_s, v_err (n,) [d/time].
    """
    lu = np.log(np.asarray(u_p, float))
    v = np.asarray(v_s, float)
    g = np.gradient(np.eye(len(lu)), lu, axis=0, edge_order=2)
    k = g @ np.log(v)
    lpar = -(1.0 - k) / (1.0 + k)
    jac = (2.0 / (1.0 + k) ** 2)[:, None] * g
    rel = np.asarray(v_err, float) / v
    cov = jac @ np.diag(rel**2) @ jac.T
    return lpar, np.sqrt(np.clip(np.diag(cov), 0.0, None))


def judge(lpar, l_err, upper, upper_err, n_sigma: float = DYAKOV_SIGMA) -> dict:
    """Per point: margin to the nearer bound in errors, the verdict and what fails.

    Without a usable error (nan or 0) the point is judged on the bounds alone,
    L = -1 counting as stable (the linear limit is marginal), and its margin is nan.
    """
    lpar, l_err = np.asarray(lpar, float), np.asarray(l_err, float)
    upper, upper_err = np.asarray(upper, float), np.asarray(upper_err, float)
    has_err = np.isfinite(l_err) & (l_err > 0)
    up_err = np.hypot(l_err, np.where(np.isfinite(upper_err), upper_err, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        m_lo = np.where(has_err, (lpar + 1.0) / l_err, np.nan)
        m_hi = np.where(has_err, (upper - lpar) / up_err, np.nan)
    margin = np.fmin(m_lo, m_hi)
    raw_lo = lpar >= -1.0 - 1e-9
    raw_hi = lpar < upper
    ok_lo = np.where(has_err, m_lo > -n_sigma, raw_lo)
    ok_hi = np.where(has_err, m_hi > -n_sigma, raw_hi)
    violation = np.where(~ok_lo, "splitting", np.where(~ok_hi, "corrugation", ""))
    return {"margin": margin, "stable_points": ok_lo & ok_hi, "violation": violation}


def behind_mach(u_p, v_s, v_err, c0: float, c0_rel_err: float, alpha: float,
                delta0: float, r: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """M_S = (v_S - u_P)/c_S and its error.

    c_S is the measured c0 scaled by the 1D theory's overlap dependence from
    delta0 to delta_S = delta0 + u_P (2R - delta0)/v_S (the 2D packing is
    softer than the chain by about c0/c0_1D); that model is not part of the
    error, which holds v_S's and c0's.
    """
    u, v = np.asarray(u_p, float), np.asarray(v_s, float)
    d_s = delta0 + u * (2.0 * r - delta0) / v
    scale = c0 / float(theory.sound_speed(delta0, alpha=alpha, R=r, exact_density=True))
    c_s = scale * theory.sound_speed(d_s, alpha=alpha, R=r, exact_density=True)
    m_s = theory.downstream_mach(u, v, c_s)
    rel = c0_rel_err if math.isfinite(c0_rel_err) else 0.0
    return m_s, np.hypot(np.asarray(v_err, float) / c_s, m_s * rel)


def dyakov_curve(u_p, v_s, v_err, *, c0: float, c0_rel_err: float, alpha: float,
                 delta0: float, u_star: float, r: float = 0.5,
                 n_sigma: float = DYAKOV_SIGMA) -> dict:
    """The ``dyakov`` entry of one delta0: data's L with errors and verdicts, theory's L.

    ``stable``: every point of the data within its bounds by the n_sigma rule;
    ``stable_theory``: the same bounds on the template's L (stable by
    construction, kept for comparison with the first build).
    """
    l_data, l_err = dyakov_data(u_p, v_s, v_err)
    m_s, m_s_err = behind_mach(u_p, v_s, v_err, c0, c0_rel_err, alpha, delta0, r)
    upper, upper_err = 1.0 + 2.0 * m_s, 2.0 * m_s_err
    verdict = judge(l_data, l_err, upper, upper_err, n_sigma)
    out = {"L_data": l_data.tolist(), "L_data_err": l_err.tolist(),
           "mach_behind": m_s.tolist(), "mach_behind_err": m_s_err.tolist(),
           "upper": upper.tolist(), "upper_err": upper_err.tolist(),
           "margin": verdict["margin"].tolist(),
           "stable_points": verdict["stable_points"].tolist(),
           "violation": verdict["violation"].tolist(),
           "stable": bool(np.all(verdict["stable_points"])), "n_sigma": n_sigma}
    finite = verdict["margin"][np.isfinite(verdict["margin"])]
    out["margin_min"] = float(finite.min()) if len(finite) else math.nan
    if math.isfinite(u_star):
        l_fit = dyakov_from_fit(u_p, u_star, alpha, delta0, r)
        out["L"] = l_fit.tolist()
        out["stable_theory"] = bool(np.all((l_fit >= -1.0 - 1e-9) & (l_fit < upper)))
    else:
        out["L"] = [math.nan] * len(l_data)
        out["stable_theory"] = None
    return out
