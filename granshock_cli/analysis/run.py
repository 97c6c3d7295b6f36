"""Analysis of one run: the numbers the paper reports, with uncertainties.

Windows (all from the data):

* the far-wall approach starts at the first record where the wall force has
  risen by ``wall_fraction`` of the piston force's rise; later records are
  dropped;
* the steady window of the front speed fit (:mod:`granshock_cli.analysis.speed`);
* the shocked state is averaged over records of the steady window, on bins
  from ``piston_exclusion`` behind the piston to two shock widths behind the
  front (falling back to one width when the shocked region is short).
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.roughness import plateau, roughness_series
from granshock_cli.analysis.shape import comoving_profile, fit_profile, width_and_asymmetry
from granshock_cli.analysis.speed import fit_front_speed

NAN = float("nan")


def _nan_to_none(d):
    if isinstance(d, dict):
        return {k: _nan_to_none(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_nan_to_none(v) for v in d]
    if isinstance(d, (float, np.floating)):
        return float(d) if math.isfinite(d) else None
    if isinstance(d, np.integer):
        return int(d)
    if isinstance(d, np.bool_):
        return bool(d)
    return d


def wall_approach_index(series: dict, fraction: float) -> int:
    """First record index of the far-wall approach (len if it never starts)."""
    fw = np.asarray(series["wall_force"], float)
    fp = np.asarray(series["piston_force"], float)
    rise_p = fp - fp[0]
    rise_w = fw - fw[0]
    ref = np.maximum.accumulate(np.abs(rise_p))
    hit = np.nonzero(np.abs(rise_w) > fraction * np.maximum(ref, 1e-300))[0]
    hit = hit[hit > 0]
    return int(hit[0]) if len(hit) else len(fw)


def analyze(run, c0: float | None, options, c0_source: str = "",
            c0_err: float | None = None) -> dict:
    """All shock summary keys (DESIGN.md section 3) and the details behind them.

    run: :class:`granshock_cli.storage.RunData`; c0: the packing's sound speed
    (None if unknown; 0 for a sonic vacuum) and c0_err its standard error (None if
    it has none, e.g. taken from the theory); options: the config's analysis section.
    """
    ser = run.series
    t = np.asarray(ser["time"], float)
    front = np.asarray(ser["front"], float)
    piston = np.asarray(ser["piston_position"], float)
    u_p = float(run.summary["piston_speed"])
    box = run.box
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    pk = run.packing_diagnostics
    end = wall_approach_index(ser, options.wall_fraction)
    fit = fit_front_speed(t[:end], front[:end], x_min=box.x_lo + 2.0 * options.piston_exclusion,
                          x_max=box.x_hi - options.piston_exclusion,
                          steady_tol=options.steady_tol)
    out: dict = {"piston_speed": u_p, "delta0": float(pk.get("delta0", NAN)),
                 "n_records_used": 0, "window_end_record": end, "c0_source": c0_source}
    if fit is None:
        out.update({"v_S": NAN, "v_S_err": NAN, "steady": False,
                    "warning": "too few records with the front away from piston and wall"})
        return _nan_to_none(out)
    v_s = fit.v_s
    window = [k for k in range(end) if fit.t_start <= t[k] <= fit.t_end]
    out.update(v_S=v_s, v_S_err=fit.v_s_err, steady=fit.steady, speed_fit=fit.as_dict(),
               n_records_used=len(window))

    # steady profile in the co-moving frame and its shape
    step = 0.5 * float(np.diff(run.edges).mean())
    grid, mean_u, _ = comoving_profile(centres, run.profiles["u_x"], front, window,
                                       lambda k: piston[k], box.x_hi, step)
    fit1 = fit_profile(grid, mean_u, u_p, 1)
    fit3 = fit_profile(grid, mean_u, u_p, 3)
    good = np.isfinite(mean_u)
    w_data, q_data = width_and_asymmetry(grid[good], mean_u[good], u_p) if good.sum() > 3 else (
        NAN, NAN)
    width = fit3.width if fit3 is not None and fit3.converged else w_data
    out.update(
        width=width, asymmetry=fit3.asymmetry if fit3 is not None else NAN,
        width_data=w_data, asymmetry_data=q_data,
        fit1={"x0": fit1.x0, "p": list(fit1.p), "residual_rms": fit1.residual_rms,
              "width": fit1.width} if fit1 else None,
        fit3={"x0": fit3.x0, "p": list(fit3.p), "residual_rms": fit3.residual_rms,
              "width": fit3.width, "asymmetry": fit3.asymmetry,
              "converged": fit3.converged} if fit3 else None,
        profile={"X": grid.tolist(), "u": mean_u.tolist()},
    )

    # shocked state behind the front
    back = 2.0 * width if math.isfinite(width) else 10.0
    rows = []
    for k in window:
        lo = piston[k] + options.piston_exclusion
        hi = front[k] - back
        if hi - lo < 3.0:
            hi = front[k] - 0.5 * back
        sel = (centres > lo) & (centres < hi)
        if sel.sum() < 2:
            continue
        pr = {name: run.profiles[name][k][sel] for name in run.profiles}
        mass = pr["density"]
        cnt = pr["count"]
        rows.append({
            "u": (mass * pr["u_x"]).sum() / mass.sum(),
            "rho": mass.mean(),
            "phi": pr["packing_fraction"].mean(),
            "sigma_xx": pr["sigma_xx"].mean(),
            "sigma_yy": pr["sigma_yy"].mean(),
            "pressure": pr["pressure"].mean(),
            "kinetic_xx": pr["kinetic_xx"].mean(),
            "overlap": (pr["overlap"] * cnt).sum() / max(cnt.sum(), 1),
            "temperature": (pr["temperature"] * cnt).sum() / max(cnt.sum(), 1),
        })
    if rows:
        keys = rows[0].keys()
        mean = {k: float(np.mean([r[k] for r in rows])) for k in keys}
        err = {k: float(np.std([r[k] for r in rows]) / math.sqrt(len(rows))) for k in keys}
    else:
        names = ("u", "rho", "phi", "sigma_xx", "sigma_yy", "pressure", "kinetic_xx", "overlap",
                 "temperature")
        mean = dict.fromkeys(names, NAN)
        err = dict.fromkeys(mean, NAN)
    # the undisturbed state from the first record's bulk bins: the box average would
    # include the sparse layers at the walls
    bulk = (centres > box.x_lo + options.piston_exclusion) & (
        centres < box.x_hi - options.piston_exclusion)
    rho0 = float(run.profiles["density"][0][bulk].mean())
    p0 = float(pk.get("pressure", NAN))
    sxx0 = float(pk.get("sigma_xx", p0))
    s_tot = mean["sigma_xx"] + mean["kinetic_xx"]
    mass_res = mean["rho"] * (v_s - mean["u"]) / (rho0 * v_s) - 1.0
    mom_res = (s_tot - sxx0) / (rho0 * v_s * mean["u"]) - 1.0 if mean["u"] else NAN
    out.update(
        u_behind=mean["u"], u_behind_err=err["u"], rho_S=mean["rho"], rho_S_err=err["rho"],
        phi_S=mean["phi"], P_S=mean["pressure"], P_S_err=err["pressure"],
        sigma_xx_S=mean["sigma_xx"], sigma_yy_S=mean["sigma_yy"],
        kinetic_xx_S=mean["kinetic_xx"], sigma_xx_total_S=s_tot, delta_S=mean["overlap"],
        delta_S_err=err["overlap"],
        temperature_S=mean["temperature"], rho0=rho0, P0=p0, sigma_xx0=sxx0,
        mass_residual=mass_res, momentum_residual=mom_res,
    )

    # thermal energy vs the paper's estimate (1D chain of mean grains)
    r, _, eps = (float(v) for v in run.plan["chain"])
    alpha = run.alpha
    ds, d0 = mean["overlap"], out["delta0"]
    if math.isfinite(ds) and ds > d0 >= 0:
        u_th = float(theory.thermal_energy(ds, d0, alpha=alpha, R=r, eps=eps, per="grain"))
    else:
        u_th = NAN
    out.update(thermal_kinetic_per_grain=2.0 * mean["temperature"],
               thermal_theory_per_grain=u_th,
               thermal_ratio=2.0 * mean["temperature"] / u_th if u_th and u_th > 0 else NAN)

    rough_t = roughness_series(run.strips)
    out.update(roughness=plateau(rough_t, window), roughness_series=rough_t.tolist())

    # speed of sound and Mach number
    out["c0"] = c0 if c0 is not None else NAN
    out["c0_err"] = c0_err if c0_err is not None else NAN
    out["mach"] = v_s / c0 if c0 else NAN
    out["c0_theory"] = float(run.summary.get("c0_theory", NAN))
    out["v_s_theory"] = float(run.summary.get("v_s_theory", NAN))
    out["energy_balance_error"] = run.summary.get("energy_balance_error")
    out["dt"] = run.summary.get("dt")
    out["n_steps"] = run.summary.get("n_steps")
    out["wall_seconds"] = run.summary.get("wall_seconds")
    return _nan_to_none(out)
