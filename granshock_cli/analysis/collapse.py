"""Across runs: power laws, the master-curve collapse, Hugoniot and Dyakov (Fig. 5, 8, 9).

* c0(delta0) ~ delta0^a (the paper: a = 1/4 for Hertz, (alpha - 2)/2 in general);
* u_P*(delta0): for each delta0, the scale that puts M = v_S / c0 against
  u_P / u_P* on the theory's master curve (least squares in log M over one
  parameter, log u_P*); then u_P* ~ delta0^b (5/4, alpha/2);
* the strong branch v_S ~ u_P^s (1/5, (alpha-2)/alpha) from the points with
  u_P / u_P* >= ``strong_min``, one common slope with an intercept per delta0;
* the collapse residual: rms of log(M / M_theory(u_P / u_P*)).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from granshock_cli import theory

STRONG_MIN = 10.0  # u_P / u_P* above which a shock counts as strong


def power_law(x, y, yerr=None) -> dict:
    """Fit y = A x^b in log-log; returns exponent b, its standard error, A."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    x, y = np.log(x[ok]), np.log(y[ok])
    if len(x) < 2:
        return {"exponent": math.nan, "exponent_err": math.nan, "prefactor": math.nan, "n": len(x)}
    w = np.ones_like(x)
    if yerr is not None:
        rel = np.asarray(yerr, float)[ok] / np.exp(y)
        w = np.where(np.isfinite(rel) & (rel > 0), 1.0 / np.maximum(rel, 1e-12) ** 2, 1.0)
    a_mat = np.column_stack([np.ones_like(x), x]) * np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(a_mat, y * np.sqrt(w), rcond=None)
    res = y - (coef[0] + coef[1] * x)
    dof = max(len(x) - 2, 1)
    cov = np.linalg.pinv(a_mat.T @ a_mat) * (float(w @ res**2) / dof)
    err = math.sqrt(cov[1, 1]) if len(x) > 2 else math.nan
    return {"exponent": float(coef[1]), "exponent_err": err,
            "prefactor": float(np.exp(coef[0])), "n": len(x)}


def fit_ustar(u_p, mach, alpha: float, delta0: float, r: float = 0.5) -> dict:
    """u_P* putting (u_P / u_P*, M) on the theory's master curve (1-parameter fit)."""
    u_p = np.asarray(u_p, float)
    mach = np.asarray(mach, float)
    ok = (u_p > 0) & (mach > 0) & np.isfinite(mach)
    u_p, mach = u_p[ok], mach[ok]
    if len(u_p) < 2:
        return {"u_star": math.nan, "u_star_err": math.nan, "residual": math.nan, "n": len(u_p)}

    def cost(log_us):
        m_th = theory.master_curve(u_p / math.exp(log_us), alpha=alpha, delta0=delta0, R=r)
        return float(np.sum(np.log(mach / m_th) ** 2))

    centre = math.log(float(np.median(u_p)))
    best = minimize_scalar(cost, bounds=(centre - 25.0, centre + 25.0), method="bounded",
                           options={"xatol": 1e-10})
    ls = float(best.x)
    h = 1e-3
    curv = (cost(ls + h) - 2 * cost(ls) + cost(ls - h)) / h**2
    dof = max(len(u_p) - 1, 1)
    var = (best.fun / dof) * 2.0 / curv if curv > 0 else math.nan
    return {"u_star": math.exp(ls), "u_star_err": math.exp(ls) * math.sqrt(var)
            if var == var else math.nan, "residual": math.sqrt(best.fun / len(u_p)),
            "n": len(u_p)}


def strong_exponent(groups: list[tuple[np.ndarray, np.ndarray, float]]) -> dict:
    """Common slope of log v_S vs log u_P over the strong points of every group.

    groups: (u_P, v_S, u_P*) per delta0. Each group gets its own intercept.
    """
    xs, ys, gid = [], [], []
    for g, (u_p, v_s, u_star) in enumerate(groups):
        u_p = np.asarray(u_p, float)
        v_s = np.asarray(v_s, float)
        ok = (u_p / u_star >= STRONG_MIN) & (v_s > 0) & np.isfinite(v_s)
        xs.append(np.log(u_p[ok]))
        ys.append(np.log(v_s[ok]))
        gid.append(np.full(ok.sum(), g))
    x = np.concatenate(xs) if xs else np.array([])
    y = np.concatenate(ys) if ys else np.array([])
    gi = np.concatenate(gid) if gid else np.array([], int)
    groups_used = np.unique(gi)
    if len(x) < len(groups_used) + 2:
        return {"exponent": math.nan, "exponent_err": math.nan, "n": len(x)}
    cols = [x] + [(gi == g).astype(float) for g in groups_used]
    a_mat = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(a_mat, y, rcond=None)
    res = y - a_mat @ coef
    dof = max(len(x) - a_mat.shape[1], 1)
    cov = np.linalg.pinv(a_mat.T @ a_mat) * float(res @ res) / dof
    return {"exponent": float(coef[0]), "exponent_err": float(math.sqrt(cov[0, 0])),
            "n": len(x), "min_ratio": STRONG_MIN}


def dyakov_from_fit(u_p: np.ndarray, u_star: float, alpha: float, delta0: float,
                    r: float = 0.5) -> np.ndarray:
    """L = j^2 dV/dP = -(1 - k)/(1 + k), k = dlog v_S / dlog u_P, on the fitted master curve.

    The identity is that of :func:`granshock_cli.theory.dyakov_parameter`
    (L = -(v - u s)/(v + u s), s = dv/du). Finite differences of the data (a few
    per cent scatter) swing past the bounds at the ends of a curve; the slope of
    the theory curve with the fitted u_P* is smooth and tends to the linear
    limit L = -1 for weak shocks.
    """
    y = np.asarray(u_p, float) / u_star
    h = 1e-4
    m_hi = theory.master_curve(y * math.exp(h), alpha=alpha, delta0=delta0, R=r)
    m_lo = theory.master_curve(y * math.exp(-h), alpha=alpha, delta0=delta0, R=r)
    k = (np.log(m_hi) - np.log(m_lo)) / (2 * h)
    return -(1.0 - k) / (1.0 + k)


def collapse(table, alpha: float, r: float = 0.5) -> dict:
    """The ``collapse.json`` content from the per-(delta0, u_P) table.

    table columns: delta0, piston_speed, v_S, v_S_err, c0, c0_err (one row per
    delta0 and u_P, seeds already averaged), rho0, P0, rho_S, P_S.
    """
    by_d = {}
    for d0, grp in table.groupby("delta0_group"):
        grp = grp.sort_values("piston_speed")
        c0 = float(np.nanmean(grp["c0"]))
        # the error of c0: the spread over seeds when there are several (it holds the
        # packing-to-packing scatter), else the error of the weak-piston fit
        c0_err = math.nan
        for err_col in ("c0_sem", "c0_err"):
            errs = grp[err_col].to_numpy(dtype=float) if err_col in grp else np.array([])
            if np.isfinite(errs).any():
                c0_err = float(np.mean(errs[np.isfinite(errs)]))
                break
        d0_meas = float(np.nanmean(grp["delta0"]))
        mach = grp["v_S"].to_numpy() / c0
        fit = fit_ustar(grp["piston_speed"].to_numpy(), mach, alpha, d0_meas, r)
        u_p = grp["piston_speed"].to_numpy()
        v_s = grp["v_S"].to_numpy()
        rho0 = float(np.nanmean(grp["rho0"]))
        p0 = float(np.nanmean(grp["P0"]))
        hug = theory.hugoniot(u_p, v_s, rho0, p0)
        entry = {
            "delta0": d0_meas, "delta0_target": float(d0), "c0": c0, "c0_err": c0_err,
            "u_star": fit["u_star"], "u_star_err": fit["u_star_err"],
            "u_star_theory": float(theory.crossover_speed(d0_meas, alpha=alpha, R=r)),
            "collapse_residual": fit["residual"],
            "u_p": u_p.tolist(), "v_s": v_s.tolist(), "mach": mach.tolist(),
            "hugoniot": {"V_over_V0": hug.volume_ratio.tolist(), "P": hug.pressure.tolist(),
                         "V_over_V0_measured": (rho0 / grp["rho_S"].to_numpy()).tolist(),
                         "P_measured": grp["P_S"].to_numpy().tolist()},
        }
        finite = np.isfinite(v_s) & (u_p > 0)
        if finite.sum() >= 3 and np.all(np.diff(u_p[finite]) > 0) and math.isfinite(fit["u_star"]):
            dy = dyakov_from_fit(u_p[finite], fit["u_star"], alpha, d0_meas, r)
            dy_data = theory.dyakov_parameter(u_p[finite], v_s[finite], rho0, p0)
            # the sound speed behind the front: the measured c0 scaled by the theory's
            # delta dependence (the 2D packing is softer than the chain by ~c0/c0_1D)
            d_s = d0_meas + u_p[finite] * (1.0 - d0_meas) / v_s[finite]
            scale = c0 / float(theory.sound_speed(d0_meas, alpha=alpha, R=r, exact_density=True))
            c_s = scale * theory.sound_speed(d_s, alpha=alpha, R=r, exact_density=True)
            m_s = theory.downstream_mach(u_p[finite], v_s[finite], c_s)
            entry["dyakov"] = {
                "L": dy.tolist(), "L_data": dy_data.tolist(), "upper": (1.0 + 2.0 * m_s).tolist(),
                "mach_behind": m_s.tolist(),
                # L = -1 is the linear limit itself: marginal, counted as stable
                "stable": bool(np.all((dy >= -1.0 - 1e-9) & (dy < 1.0 + 2.0 * m_s))),
            }
        by_d[f"{d0:.6g}"] = entry
    by_d = dict(sorted(by_d.items(), key=lambda kv: kv[1]["delta0"]))
    groups = list(by_d.values())
    d0s = np.array([g["delta0"] for g in groups])
    c0_fit = power_law(d0s, [g["c0"] for g in groups], [g["c0_err"] for g in groups])
    us_fit = power_law(d0s, [g["u_star"] for g in groups], [g["u_star_err"] for g in groups])
    strong = strong_exponent([(np.array(g["u_p"]), np.array(g["v_s"]), g["u_star"])
                              for g in groups if math.isfinite(g["u_star"])])
    resid = [g["collapse_residual"] for g in groups if math.isfinite(g["collapse_residual"])]
    return {
        "alpha": alpha,
        "c0_exponent": c0_fit["exponent"], "c0_exponent_err": c0_fit["exponent_err"],
        "c0_exponent_theory": float(theory.sound_speed_exponent(alpha)),
        "ustar_exponent": us_fit["exponent"], "ustar_exponent_err": us_fit["exponent_err"],
        "ustar_exponent_theory": float(theory.crossover_exponent(alpha)),
        "strong_exponent": strong["exponent"], "strong_exponent_err": strong["exponent_err"],
        "strong_exponent_theory": float(theory.strong_shock_exponent(alpha)),
        "strong_points": strong["n"],
        "collapse_residual": float(np.sqrt(np.mean(np.square(resid)))) if resid else math.nan,
        "dyakov_stable": all(g.get("dyakov", {}).get("stable", True) for g in groups),
        "per_delta0": by_d,
    }
