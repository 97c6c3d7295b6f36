"""Analysis of one run: the numbers the paper reports, with uncertainties.

Windows (all from the data):

* the far-wall approach starts at the first record where the wall force has
  risen by ``wall_fraction`` of the piston force's rise; later records are
  dropped (:func:`wall_approach_index`);
* the steady window of the front speed fit (:mod:`granshock_cli.analysis.speed`,
  :func:`front_speed`, :func:`steady_window`);
* the shocked state is averaged over records of the steady window, on bins
  from ``piston_exclusion`` behind the piston to two shock widths behind the
  front (falling back to one width when the shocked region is short;
  :func:`behind_front`).

:func:`analyze` composes one pure function per section: front speed, steady
profile and its shape, shocked state and jump conditions, thermal energy,
roughness, c0 and Mach number. Each returns the summary keys of its section.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.roughness import plateau, roughness_series
from granshock_cli.analysis.shape import comoving_profile, fit_profile, width_and_asymmetry
from granshock_cli.analysis.speed import SpeedFit, fit_front_speed

NAN = float("nan")

# The shocked-state averages, in summary order (see :func:`bins_state`).
STATE_NAMES = ("u", "rho", "phi", "sigma_xx", "sigma_yy", "pressure", "kinetic_xx", "overlap",
               "temperature")

# Bookkeeping of the run copied into the analysis unchanged.
RUN_KEYS = ("energy_balance_error", "dt", "n_steps", "wall_seconds")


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


def front_speed(t: np.ndarray, front: np.ndarray, end: int, x_lo: float, x_hi: float,
                exclusion: float, steady_tol: float) -> SpeedFit | None:
    """Fit of the front trajectory over records [0, end), the steady window from the data.

    t, front ((n_records,)): record times [t] and front positions [d]; x_lo, x_hi:
    the box [d]. Records with the front within 2 ``exclusion`` of the piston's start
    (the piston moves into that region) or within ``exclusion`` of the far wall are
    left out. None when too few records remain.
    """
    return fit_front_speed(t[:end], front[:end], x_min=x_lo + 2.0 * exclusion,
                           x_max=x_hi - exclusion, steady_tol=steady_tol)


def steady_window(t: np.ndarray, end: int, fit: SpeedFit) -> list[int]:
    """Indices of the records before ``end`` inside the fit's time window."""
    return [k for k in range(end) if fit.t_start <= t[k] <= fit.t_end]


def speed_summary(fit: SpeedFit, window: list[int]) -> dict:
    """The front speed keys: v_S [d/t], its error, the steadiness verdict, the fit."""
    return {"v_S": fit.v_s, "v_S_err": fit.v_s_err, "steady": fit.steady,
            "speed_fit": fit.as_dict(), "n_records_used": len(window)}


def steady_profile(edges: np.ndarray, u_x: np.ndarray, front: np.ndarray, piston: np.ndarray,
                   window: list[int], x_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """u_x averaged over ``window`` in the co-moving frame X = x - x_front.

    edges ((n_bins + 1,)) [d]; u_x ((n_records, n_bins)) [d/t]; front, piston
    ((n_records,)) [d]. The grid step is half a bin. Returns (X [d], mean u [d/t]),
    NaN where no record covers X.
    """
    centres = 0.5 * (edges[1:] + edges[:-1])
    step = 0.5 * float(np.diff(edges).mean())
    grid, mean_u, _ = comoving_profile(centres, u_x, front, window, lambda k: piston[k], x_hi,
                                       step)
    return grid, mean_u


def profile_shape(grid: np.ndarray, mean_u: np.ndarray, u_p: float) -> dict:
    """Width and asymmetry of the steady profile: the 1- and 3-term fits and the raw data.

    The width is the three-term fit's when that fit converged, else the data's;
    the asymmetry is the three-term fit's (NaN without a fit).
    """
    fit1 = fit_profile(grid, mean_u, u_p, 1)
    fit3 = fit_profile(grid, mean_u, u_p, 3)
    good = np.isfinite(mean_u)
    w_data, q_data = width_and_asymmetry(grid[good], mean_u[good], u_p) if good.sum() > 3 else (
        NAN, NAN)
    width = fit3.width if fit3 is not None and fit3.converged else w_data
    return {
        "width": width, "asymmetry": fit3.asymmetry if fit3 is not None else NAN,
        "width_data": w_data, "asymmetry_data": q_data,
        "fit1": {"x0": fit1.x0, "p": list(fit1.p), "residual_rms": fit1.residual_rms,
                 "width": fit1.width} if fit1 is not None else None,
        "fit3": {"x0": fit3.x0, "p": list(fit3.p), "residual_rms": fit3.residual_rms,
                 "width": fit3.width, "asymmetry": fit3.asymmetry,
                 "converged": fit3.converged} if fit3 is not None else None,
        "profile": {"X": grid.tolist(), "u": mean_u.tolist()},
    }


def behind_front(centres: np.ndarray, piston_x: float, front_x: float, exclusion: float,
                 back: float) -> np.ndarray:
    """Bins of the shocked region of one record (bool mask on ``centres``).

    From ``exclusion`` ahead of the piston to ``back`` behind the front; when that
    leaves less than 3 d, to ``back / 2`` behind the front.
    """
    lo = piston_x + exclusion
    hi = front_x - back
    if hi - lo < 3.0:
        hi = front_x - 0.5 * back
    return (centres > lo) & (centres < hi)


def bins_state(pr: dict) -> dict:
    """The :data:`STATE_NAMES` averages over some bins of one record.

    pr: the profile fields on those bins. u is mass weighted; overlap and
    temperature are weighted by the grain count (they are per-grain means);
    the densities and stresses are plain bin means.
    """
    mass = pr["density"]
    cnt = pr["count"]
    return {
        "u": (mass * pr["u_x"]).sum() / mass.sum(),
        "rho": mass.mean(),
        "phi": pr["packing_fraction"].mean(),
        "sigma_xx": pr["sigma_xx"].mean(),
        "sigma_yy": pr["sigma_yy"].mean(),
        "pressure": pr["pressure"].mean(),
        "kinetic_xx": pr["kinetic_xx"].mean(),
        "overlap": (pr["overlap"] * cnt).sum() / max(cnt.sum(), 1),
        "temperature": (pr["temperature"] * cnt).sum() / max(cnt.sum(), 1),
    }


def shocked_state(centres: np.ndarray, profiles: dict, piston: np.ndarray, front: np.ndarray,
                  window: list[int], exclusion: float, width: float) -> tuple[dict, dict]:
    """Mean and standard error over ``window`` of :func:`bins_state` behind the front.

    profiles: field -> (n_records, n_bins); piston, front ((n_records,)) [d];
    width: the shock width [d] (10 d of margin when it is not finite). Records
    with fewer than two shocked bins are skipped; all NaN when none is left.
    The error is std / sqrt(records) over the records used.
    """
    back = 2.0 * width if math.isfinite(width) else 10.0
    rows = []
    for k in window:
        sel = behind_front(centres, piston[k], front[k], exclusion, back)
        if sel.sum() < 2:
            continue
        rows.append(bins_state({name: profiles[name][k][sel] for name in profiles}))
    if not rows:
        mean = dict.fromkeys(STATE_NAMES, NAN)
        return mean, dict.fromkeys(mean, NAN)
    mean = {k: float(np.mean([r[k] for r in rows])) for k in STATE_NAMES}
    err = {k: float(np.std([r[k] for r in rows]) / math.sqrt(len(rows))) for k in STATE_NAMES}
    return mean, err


def undisturbed_state(centres: np.ndarray, density0: np.ndarray, x_lo: float, x_hi: float,
                      exclusion: float, diagnostics: dict) -> dict:
    """rho0, P0 and sigma_xx0 of the packing ahead of the shock.

    rho0 from the first record's bins ``exclusion`` away from both walls (the box
    average would include the sparse layers at the walls); P0 and sigma_xx0 from
    the packing diagnostics (sigma_xx0 = P0 when only P0 is known).
    """
    bulk = (centres > x_lo + exclusion) & (centres < x_hi - exclusion)
    rho0 = float(density0[bulk].mean())
    p0 = float(diagnostics.get("pressure", NAN))
    return {"rho0": rho0, "P0": p0, "sigma_xx0": float(diagnostics.get("sigma_xx", p0))}


def jump_residuals(mean: dict, v_s: float, rho0: float, sigma_xx0: float) -> dict:
    """Relative residuals of the mass and momentum jump conditions across the front.

    mass: rho_S (v_S - u) = rho0 v_S; momentum: sigma_S - sigma_0 = rho0 v_S u with
    sigma_S the contact plus kinetic stress behind the front (mean: the
    :func:`shocked_state` means).
    """
    s_tot = mean["sigma_xx"] + mean["kinetic_xx"]
    mass_res = mean["rho"] * (v_s - mean["u"]) / (rho0 * v_s) - 1.0
    mom_res = (s_tot - sigma_xx0) / (rho0 * v_s * mean["u"]) - 1.0 if mean["u"] else NAN
    return {"sigma_xx_total_S": s_tot, "mass_residual": mass_res, "momentum_residual": mom_res}


def shocked_summary(mean: dict, err: dict, undisturbed: dict, v_s: float) -> dict:
    """The shocked-state keys: the state behind the front, ahead of it, and the residuals."""
    jump = jump_residuals(mean, v_s, undisturbed["rho0"], undisturbed["sigma_xx0"])
    return {
        "u_behind": mean["u"], "u_behind_err": err["u"], "rho_S": mean["rho"],
        "rho_S_err": err["rho"], "phi_S": mean["phi"], "P_S": mean["pressure"],
        "P_S_err": err["pressure"], "sigma_xx_S": mean["sigma_xx"],
        "sigma_yy_S": mean["sigma_yy"], "kinetic_xx_S": mean["kinetic_xx"],
        "sigma_xx_total_S": jump["sigma_xx_total_S"], "delta_S": mean["overlap"],
        "delta_S_err": err["overlap"], "temperature_S": mean["temperature"],
        "rho0": undisturbed["rho0"], "P0": undisturbed["P0"],
        "sigma_xx0": undisturbed["sigma_xx0"],
        "mass_residual": jump["mass_residual"], "momentum_residual": jump["momentum_residual"],
    }


def thermal_comparison(temperature: float, delta_s: float, delta0: float, chain,
                       alpha: float) -> dict:
    """Fluctuation kinetic energy per grain behind the front vs the paper's U_thermal.

    temperature: per grain and degree of freedom [E* d^3], so 2 T per grain in 2D;
    chain: (R, mass, eps) of the 1D chain of mean grains the theory uses. The
    theory needs delta_S > delta0 >= 0; NaN otherwise.
    """
    r, _, eps = (float(v) for v in chain)
    if math.isfinite(delta_s) and delta_s > delta0 >= 0:
        u_th = float(theory.thermal_energy(delta_s, delta0, alpha=alpha, R=r, eps=eps,
                                           per="grain"))
    else:
        u_th = NAN
    return {"thermal_kinetic_per_grain": 2.0 * temperature, "thermal_theory_per_grain": u_th,
            "thermal_ratio": 2.0 * temperature / u_th if u_th and u_th > 0 else NAN}


def front_roughness(strips: np.ndarray, window: list[int]) -> dict:
    """Delta_x(t) from the strip fronts ((n_records, n_strips)) and its late-window plateau."""
    rough_t = roughness_series(strips)
    return {"roughness": plateau(rough_t, window), "roughness_series": rough_t.tolist()}


def mach_number(v_s: float, c0: float | None, c0_err: float | None, summary: dict) -> dict:
    """c0 and M = v_S / c0 (NaN when c0 is unknown or 0), the theory's values beside them."""
    return {
        "c0": c0 if c0 is not None else NAN,
        "c0_err": c0_err if c0_err is not None else NAN,
        "mach": v_s / c0 if c0 else NAN,
        "c0_theory": float(summary.get("c0_theory", NAN)),
        "v_s_theory": float(summary.get("v_s_theory", NAN)),
    }


def analyze(run, c0: float | None, options, c0_source: str = "",
            c0_err: float | None = None) -> dict:
    """All shock summary keys (DESIGN.md section 3) and the details behind them.

    run: :class:`granshock_cli.storage.RunData`; c0: the packing's sound speed
    (None if unknown; 0 for a sonic vacuum) and c0_err its standard error (None if
    it has none, e.g. taken from the theory); options: the config's analysis section.
    """
    t = np.asarray(run.series["time"], float)
    front = np.asarray(run.series["front"], float)
    piston = np.asarray(run.series["piston_position"], float)
    box, excl = run.box, options.piston_exclusion
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    end = wall_approach_index(run.series, options.wall_fraction)
    fit = front_speed(t, front, end, box.x_lo, box.x_hi, excl, options.steady_tol)
    out: dict = {"piston_speed": float(run.summary["piston_speed"]),
                 "delta0": float(run.packing_diagnostics.get("delta0", NAN)),
                 "n_records_used": 0, "window_end_record": end, "c0_source": c0_source}
    if fit is None:
        out.update({"v_S": NAN, "v_S_err": NAN, "steady": False,
                    "warning": "too few records with the front away from piston and wall"})
        return _nan_to_none(out)
    window = steady_window(t, end, fit)
    out.update(speed_summary(fit, window))
    grid, mean_u = steady_profile(run.edges, run.profiles["u_x"], front, piston, window,
                                  box.x_hi)
    out.update(profile_shape(grid, mean_u, out["piston_speed"]))
    mean, err = shocked_state(centres, run.profiles, piston, front, window, excl, out["width"])
    ahead = undisturbed_state(centres, run.profiles["density"][0], box.x_lo, box.x_hi, excl,
                              run.packing_diagnostics)
    out.update(shocked_summary(mean, err, ahead, fit.v_s))
    out.update(thermal_comparison(mean["temperature"], mean["overlap"], out["delta0"],
                                  run.plan["chain"], run.alpha))
    out.update(front_roughness(run.strips, window))
    out.update(mach_number(fit.v_s, c0, c0_err, run.summary))
    out.update({key: run.summary.get(key) for key in RUN_KEYS})
    return _nan_to_none(out)
