"""Dyakov's stability test judged on the measured Hugoniot, with bootstrap errors (Fig. 9).

L = j^2 (dV/dP)_H must lie in -1 < L < 1 + 2 M_S (splitting below, corrugation
above; M_S the Mach number behind the front). It is evaluated on the Hugoniot the
runs measure (per delta0 and u_P, seeds averaged: V/V0 from the shocked density,
P - P0 the normal-stress jump, j = rho0 v_S), as L = rho0 v_S^2 d(V/V0)/dP taken
parametrically in log u_P by second-order differences (:func:`hugoniot_L`), not on
v_S(u_P) alone: there L = -(1 - k)/(1 + k), k = dlog v_S/dlog u_P, is below 1 for
every k > -1, so only dv_S/du_P > 0 would be tested (kept as ``L_vs``,
:func:`dyakov_from_v`). Errors come from a bootstrap of :data:`N_BOOT` replicates
(V/V0, P, v_S and c0 redrawn), the spread s the half-width of the central 68 %:
robust where the denominator dP crosses 0 and linear errors diverge.

Verdict per point from margin, the distance in s of the replicates' median L to the
nearer bound: ``stable`` above :data:`DYAKOV_SIGMA`, ``unstable`` below
-DYAKOV_SIGMA (``violation`` says which bound), ``unresolved`` in between (the weak
pistons first, as L -> -1 in the linear limit). A point without errors is judged on
the bounds alone, with a NaN margin. The method in full: docs/analysis.md.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory

DYAKOV_SIGMA = 3.0
N_BOOT = 4000  # replicates: the 16-84 % quantiles to ~1.5 % of the spread
BOOT_SEED = 20121016  # fixed: collapse.json is reproducible
_Q = (15.865525393145708, 84.13447460685429)  # the normal's +-1 sigma quantiles [%]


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


def _dlog(lu: np.ndarray, y: np.ndarray) -> np.ndarray:
    """dy/dlog u_P along the last axis, second order (one-sided at the ends)."""
    return np.gradient(y, lu, axis=-1, edge_order=2)


def dyakov_from_v(u_p, v_s) -> np.ndarray:
    """L = -(1 - k)/(1 + k), k = dlog v_S/dlog u_P by differences in log-log (no errors):
    the identity of :func:`granshock_cli.theory.dyakov_parameter`, for comparison."""
    lu = np.log(np.asarray(u_p, float))
    k = _dlog(lu, np.log(np.asarray(v_s, float)))
    with np.errstate(divide="ignore"):
        return -(1.0 - k) / (1.0 + k)


def hugoniot_L(u_p, v_over_v0, p_jump, v_s, rho0) -> np.ndarray:
    """L = rho0 v_S^2 d(V/V0)/dP on a measured Hugoniot, parametric in log u_P.

    With e = 1 - V/V0 > 0 and P = P_S - P0 > 0, d(V/V0)/dP = -(e/P) dlog e/dlog P,
    so L = -[rho0 v_S^2 e / P] (dlog e/dlog u_P) / (dlog P/dlog u_P): the bracket is
    j^2 over the Rayleigh line's slope (1 when the mass and momentum jump
    conditions hold) and the differences in log-log are exact on power laws
    (on the jump conditions L is then -(1 - k)/(1 + k) with the same differences
    of log v_S as :func:`dyakov_from_v`). NaN where e <= 0 or P <= 0 (no
    compression or no stress jump resolved).

    u_p (n,) increasing; v_over_v0, p_jump, v_s: (..., n) (a leading axis of
    bootstrap replicates is allowed); rho0 scalar.
    """
    lu = np.log(np.asarray(u_p, float))
    e = 1.0 - np.asarray(v_over_v0, float)
    p = np.asarray(p_jump, float)
    ok = (e > 0) & (p > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        le = np.log(np.where(ok, e, np.nan))
        lp = np.log(np.where(ok, p, np.nan))
        ratio = rho0 * np.asarray(v_s, float) ** 2 * e / p
        return -ratio * _dlog(lu, le) / _dlog(lu, lp)


def behind_mach(u_p, v_s, c0, alpha: float, delta0: float, r: float = 0.5) -> np.ndarray:
    """M_S = (v_S - u_P)/c_S (any shape broadcasting with u_p; c0 scalar or (..., 1)).

    c_S is the measured c0 scaled by the 1D theory's overlap dependence from
    delta0 to delta_S = delta0 + u_P (2R - delta0)/v_S (the 2D packing is
    softer than the chain by about c0/c0_1D); that model is not part of the error.
    """
    u, v = np.asarray(u_p, float), np.asarray(v_s, float)
    d_s = delta0 + u * (2.0 * r - delta0) / v
    scale = np.asarray(c0, float) / float(theory.sound_speed(delta0, alpha=alpha, R=r,
                                                             exact_density=True))
    c_s = scale * theory.sound_speed(d_s, alpha=alpha, R=r, exact_density=True)
    return theory.downstream_mach(u, v, c_s)


def quantiles(samples: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The lo and hi percentiles of the replicates (axis 0), a NaN replicate (L
    undefined) counting against the point: below every value for the lower
    quantile, above every value for the upper (so a point with more than 16 %
    undefined replicates has an infinite spread)."""
    q_lo = np.percentile(np.where(np.isnan(samples), -np.inf, samples), lo, axis=0,
                         method="lower")
    q_hi = np.percentile(np.where(np.isnan(samples), np.inf, samples), hi, axis=0,
                         method="higher")
    return q_lo, q_hi


def _spread(samples: np.ndarray) -> np.ndarray:
    """Half the central 68 % range of the replicates (axis 0), see :func:`quantiles`."""
    q_lo, q_hi = quantiles(samples, *_Q)
    with np.errstate(invalid="ignore"):
        return 0.5 * (q_hi - q_lo)


def _centre(samples: np.ndarray) -> np.ndarray:
    """The replicates' median (axis 0): finite where the point's own L is not (dP = 0)."""
    finite = np.where(np.isfinite(samples), samples, np.nan)
    out = np.full(samples.shape[1:], np.nan)
    some = np.isfinite(finite).any(axis=0)
    out[some] = np.nanmedian(finite[:, some], axis=0)
    return out


def judge(lpar, l_err, upper, d_err, n_sigma: float = DYAKOV_SIGMA) -> dict:
    """Per point: margins to both bounds and the nearer one in sigma, verdict, what fails.

    l_err: spread of L; d_err: spread of (1 + 2 M_S - L). Without a usable error
    (NaN or 0) a point is judged on the bounds alone (L = -1 counting as stable,
    the linear limit is marginal) and its margins are NaN; a point without L
    (NaN) is unresolved.
    """
    lpar, l_err = np.asarray(lpar, float), np.asarray(l_err, float)
    upper, d_err = np.asarray(upper, float), np.asarray(d_err, float)
    has_err = np.isfinite(l_err) & (l_err > 0) & np.isfinite(d_err) & (d_err > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        m_lo = np.where(has_err, (lpar + 1.0) / l_err, np.nan)
        m_hi = np.where(has_err, (upper - lpar) / d_err, np.nan)
    margin = np.fmin(m_lo, m_hi)
    known = np.isfinite(lpar) & np.isfinite(upper)  # no L (no replicate had one): unresolved
    raw_lo = lpar >= -1.0 - 1e-9
    raw_hi = lpar < upper
    bad_lo = np.where(has_err, m_lo < -n_sigma, known & ~raw_lo)
    bad_hi = np.where(has_err, m_hi < -n_sigma, known & ~raw_hi)
    good = np.where(has_err, margin > n_sigma, known & raw_lo & raw_hi)
    verdict = np.where(bad_lo | bad_hi, "unstable", np.where(good, "stable", "unresolved"))
    violation = np.where(bad_lo, "splitting", np.where(bad_hi, "corrugation", ""))
    return {"margin": margin, "margin_lower": m_lo, "margin_upper": m_hi,
            "stable_points": good & ~bad_lo & ~bad_hi, "verdict": verdict,
            "violation": violation}


def bootstrap(u_p, hug: dict, *, c0: float, c0_rel_err: float, alpha: float, delta0: float,
              r: float = 0.5, n_boot: int = N_BOOT, seed: int = BOOT_SEED) -> dict:
    """Replicates of L and of 1 + 2 M_S - L over the points' errors (see the docstring).

    hug: ``V_over_V0``, ``P`` (P - P0), ``v_s`` (n,) and their errors ``*_err``
    (the larger of seed spread and run errors over sqrt(n_seeds); NaN counts as 0),
    ``rho0`` (scalar). Returns the replicates ``L`` and ``D`` ((n_boot, n)).
    """
    rng = np.random.default_rng(seed)
    n = len(u_p)

    def draw(name):
        err = np.nan_to_num(np.asarray(hug[f"{name}_err"], float), nan=0.0)
        return np.asarray(hug[name], float) + err * rng.normal(size=(n_boot, n))

    vv0, p, v = draw("V_over_V0"), draw("P"), draw("v_s")
    rel = c0_rel_err if math.isfinite(c0_rel_err) else 0.0
    c0_b = c0 * (1.0 + rel * rng.normal(size=(n_boot, 1)))
    lpar = hugoniot_L(u_p, vv0, p, v, hug["rho0"])
    upper = 1.0 + 2.0 * behind_mach(u_p, v, c0_b, alpha, delta0, r)
    return {"L": lpar, "D": upper - lpar}


def dyakov_curve(u_p, hug: dict, *, c0: float, c0_rel_err: float, alpha: float,
                 delta0: float, u_star: float, r: float = 0.5,
                 n_sigma: float = DYAKOV_SIGMA, n_boot: int = N_BOOT) -> dict:
    """The ``dyakov`` entry of one delta0: the measured Hugoniot's L, bootstrap spreads,
    margins and verdicts; the v_S-identity's L and the template's beside it.

    u_p (n,) strictly increasing, n >= 3; hug as in :func:`bootstrap`.
    ``stable``: every point stable; ``verdict``: ``stable``, ``unstable`` (some
    point beyond a bound by more than n_sigma) or ``unresolved``.
    """
    u_p = np.asarray(u_p, float)
    v = np.asarray(hug["v_s"], float)
    lpar = hugoniot_L(u_p, hug["V_over_V0"], hug["P"], v, hug["rho0"])
    m_s = behind_mach(u_p, v, c0, alpha, delta0, r)
    upper = 1.0 + 2.0 * m_s
    boot = bootstrap(u_p, hug, c0=c0, c0_rel_err=c0_rel_err, alpha=alpha, delta0=delta0, r=r,
                     n_boot=n_boot)
    l_err, d_err = _spread(boot["L"]), _spread(boot["D"])
    tail = 50.0 * math.erfc(n_sigma / math.sqrt(2.0))
    q_lo, q_hi = quantiles(boot["L"], tail, 100.0 - tail)
    l_mid = _centre(boot["L"])
    v_j = judge(l_mid, l_err, _centre(boot["D"]) + l_mid, d_err, n_sigma)
    verdicts = set(v_j["verdict"].tolist())
    overall = ("unstable" if "unstable" in verdicts
               else "unresolved" if "unresolved" in verdicts else "stable")
    out = {"L_data": lpar.tolist(), "L_data_err": l_err.tolist(),
           "L_median": l_mid.tolist(), "L_band": [q_lo.tolist(), q_hi.tolist()],
           "L_vs": dyakov_from_v(u_p, v).tolist(),
           "mach_behind": m_s.tolist(), "upper": upper.tolist(),
           "upper_minus_L_err": d_err.tolist(),
           "margin": v_j["margin"].tolist(), "margin_lower": v_j["margin_lower"].tolist(),
           "margin_upper": v_j["margin_upper"].tolist(),
           "stable_points": v_j["stable_points"].tolist(),
           "point_verdict": v_j["verdict"].tolist(), "violation": v_j["violation"].tolist(),
           "stable": overall == "stable", "verdict": overall, "n_sigma": n_sigma,
           "n_boot": n_boot, "method": "measured Hugoniot, bootstrap"}
    finite = v_j["margin"][np.isfinite(v_j["margin"])]
    out["margin_min"] = float(finite.min()) if len(finite) else math.nan
    if math.isfinite(u_star):
        l_fit = dyakov_from_fit(u_p, u_star, alpha, delta0, r)
        out["L"] = l_fit.tolist()
        out["stable_theory"] = bool(np.all((l_fit >= -1.0 - 1e-9) & (l_fit < upper)))
    else:
        out["L"] = [math.nan] * len(u_p)
        out["stable_theory"] = None
    return out
