"""Across runs: the ``collapse.json`` content (Fig. 5, 8, 9) from the per-(delta0, u_P) table.

* c0(delta0): pure power law, the delta0^(1/2)-corrected law, local slopes, and
  each packing's weak-piston c0 against the sweep's slowest runs
  (:mod:`~granshock_cli.analysis.c0`);
* u_P*(delta0) by several estimators, ``ustar_exponent`` from the primary one
  (template_shape, chosen by validation), the systematic error and the
  clusters of the others; per-delta0 ``u_star`` on the chain template's scale
  (:mod:`~granshock_cli.analysis.ustar`, :mod:`~granshock_cli.analysis.ustar_estimators`);
* the strong branch against the template's own slope on the same points, and
  how it depends on delta0 at a fixed u_P (:mod:`~granshock_cli.analysis.strong`);
* the collapse residual: rms of log(M / M_theory(u_P / u_P*)) over all points;
* the Hugoniot, and Dyakov's test judged on the data with its errors
  (:mod:`~granshock_cli.analysis.dyakov`).

What the errors of one delta0 are made of (the table averages seeds):
the relative error of each M is the larger of v_S_err / v_S / sqrt(n_seeds)
(the front fits) and the seed spread mach_sem / mach (v_S_sem / v_S if there
is no mach column); c0 as the normalisation of M has c0_err / sqrt(n_seeds)
(the weak-piston fits of the packings averaged; the packing-to-packing spread
of c0 cancels in M, which divides each packing's v_S by its own c0); c0 in the
c0 law has c0_sem over seeds (the spread between packings), else c0_err.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis import ustar_estimators
from granshock_cli.analysis.c0 import c0_fits, weak_limit
from granshock_cli.analysis.dyakov import DYAKOV_SIGMA, dyakov_curve
from granshock_cli.analysis.strong import (
    strong_delta0_exponent,
    strong_delta0_template,
    strong_exponent,
    strong_exponent_template,
    template_groups,
)
from granshock_cli.analysis.ustar import Curve


@dataclass(frozen=True, eq=False)
class Group:
    """One delta0 of the table: points sorted by u_P, with the errors described above."""

    key: str
    delta0: float
    delta0_target: float
    n_seeds: int
    u_p: np.ndarray
    v_s: np.ndarray
    v_rel_err: np.ndarray
    c0: float
    c0_err: float  # absolute, for the c0 law
    c0_norm_rel: float  # relative, as the normalisation of M
    c0_ens_rel: float  # relative spread over packings (nan for one packing)
    rho0: float
    p0: float
    rho_s: np.ndarray
    p_s: np.ndarray
    hug: dict  # the measured Hugoniot with its errors (:func:`measured_hugoniot`)

    @property
    def mach(self) -> np.ndarray:
        return self.v_s / self.c0

    def curve(self) -> Curve:
        return Curve(self.key, self.delta0, self.u_p, self.mach, self.v_rel_err, self.c0,
                     self.c0_norm_rel, self.c0_ens_rel, self.c0_err / self.c0)


def _col(grp, name: str) -> np.ndarray:
    return grp[name].to_numpy(dtype=float) if name in grp else np.full(len(grp), np.nan)


def _mean(values) -> float:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if len(v) else math.nan


def _point_err(grp, name: str, n: np.ndarray) -> np.ndarray:
    """The larger of a column's seed spread (``_sem``) and its runs' errors over sqrt(n)."""
    return np.fmax(_col(grp, f"{name}_err") / np.sqrt(n), _col(grp, f"{name}_sem"))


def measured_hugoniot(grp, n: np.ndarray, v: np.ndarray, v_err: np.ndarray) -> dict:
    """The Hugoniot the runs measured, for Dyakov's test (:mod:`~granshock_cli.analysis.dyakov`).

    V/V0: the paired ``V_over_V0`` (rho0/rho_S for tables without it, no error);
    P: the normal-stress jump ``sigma_jump`` (sigma_xx_total_S - sigma_xx0, else
    P_S - P0, for tables without it); errors from :func:`_point_err`.
    """
    if np.isfinite(_col(grp, "V_over_V0")).any():
        vv0, vv0_err = _col(grp, "V_over_V0"), _point_err(grp, "V_over_V0", n)
    else:
        vv0, vv0_err = _col(grp, "rho0") / _col(grp, "rho_S"), np.full(len(grp), np.nan)
    if np.isfinite(_col(grp, "sigma_jump")).any():
        p, p_err = _col(grp, "sigma_jump"), _point_err(grp, "sigma_jump", n)
    elif np.isfinite(_col(grp, "sigma_xx_total_S")).any():
        p, p_err = _col(grp, "sigma_xx_total_S") - _col(grp, "sigma_xx0"), _point_err(
            grp, "sigma_xx_S", n)
    else:
        p, p_err = _col(grp, "P_S") - _col(grp, "P0"), _point_err(grp, "P_S", n)
    return {"V_over_V0": vv0, "V_over_V0_err": vv0_err, "P": p, "P_err": p_err, "v_s": v,
            "v_s_err": v_err, "rho0": _mean(_col(grp, "rho0"))}


def read_group(d0, grp) -> Group:
    """A :class:`Group` from the table rows of one delta0 (finite positive v_S only)."""
    grp = grp[np.isfinite(_col(grp, "v_S")) & (_col(grp, "v_S") > 0)]
    grp = grp.sort_values("piston_speed")
    v = _col(grp, "v_S")
    n = np.where(np.isfinite(_col(grp, "n_seeds")), _col(grp, "n_seeds"), 1.0)
    c0 = _mean(grp["c0"])
    fit_rel = _col(grp, "v_S_err") / v / np.sqrt(n)
    mach_sem = _col(grp, "mach_sem") / _col(grp, "mach")
    seed_rel = np.where(np.isfinite(mach_sem), mach_sem, _col(grp, "v_S_sem") / v)
    c0_sem, c0_fit = _mean(_col(grp, "c0_sem")), _mean(_col(grp, "c0_err"))
    n_seeds = round(_mean(n))
    return Group(
        key=f"{d0:.6g}", delta0=_mean(grp["delta0"]), delta0_target=float(d0),
        n_seeds=n_seeds, u_p=grp["piston_speed"].to_numpy(dtype=float), v_s=v,
        v_rel_err=np.fmax(fit_rel, seed_rel), c0=c0,
        c0_err=c0_sem if math.isfinite(c0_sem) else c0_fit,
        c0_norm_rel=c0_fit / c0 / math.sqrt(n_seeds),
        c0_ens_rel=c0_sem / c0 if n_seeds > 1 else math.nan,
        rho0=_mean(_col(grp, "rho0")), p0=_mean(_col(grp, "P0")),
        rho_s=_col(grp, "rho_S"), p_s=_col(grp, "P_S"),
        hug=measured_hugoniot(grp, n, v, np.fmax(fit_rel, seed_rel) * v))


def _primary_u_star(est: dict, key: str) -> tuple[str, float, float]:
    """(estimator, u_P*, error) for one delta0: the chain template's scale on the common
    window (SCALE_ESTIMATOR), else the all-points fit."""
    for name in (ustar_estimators.SCALE_ESTIMATOR, "template_all"):
        us = est[name]["u_star"].get(key, math.nan)
        if math.isfinite(us):
            return name, us, est[name]["u_star_err"][key]
    return "", math.nan, math.nan


def _ratio_to_definition(g: Group, est: dict, name: str, us: float, r: float):
    """u_P* over c0 delta0 / (2R) (1 for the chain), error without c0's common part."""
    if not name:
        return math.nan, math.nan
    ratio = us * 2.0 * r / (g.c0 * g.delta0)
    fit_rel = est[name]["fit_err_rel"][g.key]
    sens = est[name]["sens_c0"][g.key]
    norm = g.c0_norm_rel if math.isfinite(g.c0_norm_rel) else 0.0
    return ratio, ratio * math.hypot(fit_rel, (sens - 1.0) * norm)


def group_entry(g: Group, est: dict, alpha: float, r: float) -> dict:
    """The per_delta0 entry of one delta0."""
    name, us, us_err = _primary_u_star(est, g.key)
    ratio, ratio_err = _ratio_to_definition(g, est, name, us, r)
    shape = est["template_shape"]
    mach = g.mach
    resid = math.nan
    if math.isfinite(us):
        m_th = theory.master_curve(g.u_p / us, alpha=alpha, delta0=g.delta0, R=r)
        resid = float(np.sqrt(np.mean(np.log(mach / m_th) ** 2)))
    hug = theory.hugoniot(g.u_p, g.v_s, g.rho0, g.p0)
    entry = {
        "delta0": g.delta0, "delta0_target": g.delta0_target, "n_seeds": g.n_seeds,
        "c0": g.c0, "c0_err": g.c0_err, "c0_norm_err": g.c0 * g.c0_norm_rel,
        "u_star": us, "u_star_err": us_err, "u_star_estimator": name,
        "u_star_theory": float(theory.crossover_speed(g.delta0, alpha=alpha, R=r)),
        "ustar_over_c0_delta0": ratio, "ustar_over_c0_delta0_err": ratio_err,
        "alpha_eff": shape["alpha_eff"].get(g.key, math.nan),
        "alpha_eff_err": shape["alpha_eff_err"].get(g.key, math.nan),
        "collapse_residual": resid,
        "u_p": g.u_p.tolist(), "v_s": g.v_s.tolist(), "v_s_err": (g.v_rel_err * g.v_s).tolist(),
        "mach": mach.tolist(),
        "hugoniot": {"V_over_V0": hug.volume_ratio.tolist(), "P": hug.pressure.tolist(),
                     "V_over_V0_measured": (g.rho0 / g.rho_s).tolist(),
                     "P_measured": g.p_s.tolist()},
        "c0_weak_limit": weak_limit(g.u_p, g.v_s, g.v_rel_err * g.v_s, c0=g.c0,
                                    c0_rel_err=g.c0_norm_rel, u_star=us, alpha=alpha,
                                    delta0=g.delta0, r=r),
    }
    measured = np.isfinite(g.hug["V_over_V0"]).all() and np.isfinite(g.hug["P"]).all()
    if len(g.u_p) >= 3 and np.all(np.diff(g.u_p) > 0) and measured:
        entry["dyakov"] = dyakov_curve(g.u_p, g.hug, c0=g.c0, c0_rel_err=g.c0_norm_rel,
                                       alpha=alpha, delta0=g.delta0, u_star=us, r=r)
    return entry


def _weighted_mean(values, errors) -> tuple[float, float]:
    v, e = np.asarray(values, float), np.asarray(errors, float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    if not ok.any():
        return math.nan, math.nan
    w = 1.0 / e[ok] ** 2
    return float(np.sum(w * v[ok]) / w.sum()), float(1.0 / math.sqrt(w.sum()))


def c0_keys(groups: list[Group], per: dict, alpha: float) -> dict:
    """The c0 keys of collapse.json."""
    fits = c0_fits([g.delta0 for g in groups], [g.c0 for g in groups],
                   [g.c0_err for g in groups], alpha)
    weak = [per[g.key]["c0_weak_limit"] for g in groups]
    # the straight line's own bias on the template divided out
    ratio, ratio_err = _weighted_mean([w["ratio"] / w["ratio_template"] for w in weak],
                                      [w["ratio_err"] / w["ratio_template"] for w in weak])
    pure = fits["power_law"]
    return {
        "c0_exponent": pure["exponent"], "c0_exponent_err": pure["exponent_err"],
        "c0_exponent_theory": float(theory.sound_speed_exponent(alpha)),
        "c0_prefactor": pure["prefactor"], "c0_prefactor_err": pure["prefactor_err"],
        "c0_corrected": fits["corrected"], "c0_corrected_free": fits["corrected_free"],
        "c0_local_slopes": fits["local_slopes"],
        "c0_weak_ratio": ratio, "c0_weak_ratio_err": ratio_err,
    }


def ustar_keys(est: dict) -> dict:
    """The u_P* keys of collapse.json."""
    prim = est["estimators"][ustar_estimators.PRIMARY]
    syst = est["systematic"]
    return {
        "ustar_exponent": prim["exponent"], "ustar_exponent_err": prim["exponent_err"],
        "ustar_exponent_syst": syst["syst"], "ustar_syst_farthest": syst["farthest"],
        "ustar_syst_rule": ustar_estimators.SYST_RULE,
        "ustar_syst_deviations": syst["deviations"],
        "ustar_syst_clusters": syst["clusters"], "ustar_syst_split": syst["split"],
        "ustar_syst_validation": syst["validation"],
        "ustar_method": ustar_estimators.PRIMARY,
        "ustar_method_reason": ustar_estimators.PRIMARY_REASON,
        "ustar_scale_method": ustar_estimators.SCALE_ESTIMATOR,
        "ustar_window": est["estimators"]["template_window"].get("window"),
        "ustar_estimators": est["estimators"],
    }


def strong_keys(groups: list[Group], per: dict, alpha: float, r: float) -> dict:
    """The strong-branch keys: measured slope, the template's on the same points, 1/5."""
    used = [(g, per[g.key]["u_star"]) for g in groups if math.isfinite(per[g.key]["u_star"])]
    meas = strong_exponent([(g.u_p, g.v_s, us) for g, us in used])
    dep = strong_delta0_exponent([(g.u_p, g.v_s, us, g.delta0) for g, us in used])
    curve = template_groups([(g.u_p, us, g.delta0) for g, us in used], alpha, r)
    tmpl, dep_tmpl = strong_exponent_template(curve), strong_delta0_template(curve, alpha)
    return {"strong_exponent": meas["exponent"], "strong_exponent_err": meas["exponent_err"],
            "strong_exponent_template": tmpl["exponent"],
            "strong_exponent_theory": float(theory.strong_shock_exponent(alpha)),
            "strong_points": meas["n"], "strong_window": [meas["y_min"], meas["y_max"]],
            "strong_delta0_exponent": dep["exponent"],
            "strong_delta0_exponent_err": dep["exponent_err"],
            "strong_delta0_template": dep_tmpl["exponent"], "strong_delta0_groups": dep["n_delta0"]}


def dyakov_keys(per: dict) -> dict:
    """The overall Dyakov verdict on the measured Hugoniot from every delta0's points.

    ``dyakov_stable``: every point of every delta0 stable (True), some point not
    shown stable (False: unstable or unresolved, ``dyakov_verdict`` says which),
    None if nothing was judged; ``dyakov_margin``: the smallest distance to a
    bound in bootstrap sigma (:mod:`granshock_cli.analysis.dyakov`).
    """
    dys = {k: g["dyakov"] for k, g in per.items() if "dyakov" in g}
    margins = [d["margin_min"] for d in dys.values() if math.isfinite(d["margin_min"])]
    bad, unresolved = [], []
    for k, d in dys.items():
        for i, what in enumerate(d["point_verdict"]):
            point = {"delta0": k, "u_p": per[k]["u_p"][i], "L": float(d["L_data"][i]),
                     "L_err": float(d["L_data_err"][i]), "margin": float(d["margin"][i]),
                     "violation": d["violation"][i]}
            if what == "unstable":
                bad.append(point)
            elif what == "unresolved":
                unresolved.append(point)
    verdict = None
    if dys:
        verdict = "unstable" if bad else "unresolved" if unresolved else "stable"
    theory_ok = [d["stable_theory"] for d in dys.values() if d["stable_theory"] is not None]
    # with no delta0 of 3 points or more nothing was judged: say so (null), not "stable"
    return {"dyakov_stable": all(d["stable"] for d in dys.values()) if dys else None,
            "dyakov_margin": min(margins) if margins else math.nan,
            "dyakov_sigma": DYAKOV_SIGMA, "dyakov_unstable_points": bad,
            "dyakov_verdict": verdict, "dyakov_unresolved_points": unresolved,
            "dyakov_method": "measured Hugoniot, bootstrap",
            "dyakov_stable_theory": all(theory_ok) if theory_ok else None}


def collapse(table, alpha: float, r: float = 0.5) -> dict:
    """The ``collapse.json`` content from the per-(delta0, u_P) table.

    table columns: delta0_group, delta0, piston_speed, v_S, v_S_err, c0, c0_err,
    rho0, P0, rho_S, P_S (one row per delta0 and u_P, seeds averaged); used
    when present: n_seeds, v_S_sem, mach, mach_sem, c0_sem, and for Dyakov's test
    the measured Hugoniot V_over_V0, sigma_jump with their _err and _sem
    (:func:`measured_hugoniot`).
    """
    groups = [read_group(d0, grp) for d0, grp in table.groupby("delta0_group")]
    groups = sorted((g for g in groups if len(g.u_p) and g.c0 > 0), key=lambda g: g.delta0)
    est = ustar_estimators.estimate([g.curve() for g in groups], alpha, r)
    per = {g.key: group_entry(g, est["estimators"], alpha, r) for g in groups}
    resid = [e["collapse_residual"] for e in per.values() if math.isfinite(e["collapse_residual"])]
    return {
        "alpha": alpha,
        **c0_keys(groups, per, alpha),
        **ustar_keys(est),
        "ustar_exponent_theory": float(theory.crossover_exponent(alpha)),
        **strong_keys(groups, per, alpha, r),
        "collapse_residual": float(np.sqrt(np.mean(np.square(resid)))) if resid else math.nan,
        **dyakov_keys(per),
        "per_delta0": per,
    }
