"""Analysis of one run: the numbers the paper reports, with uncertainties.

Windows (all from the data):

* the far-wall approach starts at the first record where the wall force has
  risen by ``wall_fraction`` of the piston force's rise; later records are
  dropped (:func:`wall_approach_index`);
* the steady window of the front speed fit (:mod:`granshock_cli.analysis.speed`,
  :func:`front_speed`, :func:`steady_window`);
* the shocked state is averaged over records of the steady window, on bins
  from ``piston_exclusion`` behind the piston to two shock widths behind the
  front (falling back to one width when the shocked region is short), each
  record compared with the same bins at record 0
  (:mod:`granshock_cli.analysis.state`).

:func:`analyze_shock` composes one pure function per section: front speed and its
steadiness, the momentum front, steady profile and its shape, the width
against time, shocked state and the Hugoniot point, thermal energy,
roughness, c0 and Mach number. Each returns the summary keys of its section.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.front import momentum_fronts
from granshock_cli.analysis.roughness import plateau, roughness_series
from granshock_cli.analysis.shape import (
    comoving_profile,
    fit_profile,
    front_problem,
    width_and_asymmetry,
)
from granshock_cli.analysis.speed import SpeedFit, fit_front_speed, fit_trajectory, steadiness
from granshock_cli.analysis.state import shocked_state, shocked_summary, undisturbed_state
from granshock_cli.analysis.width import subwindow_widths, width_evolution
from granshock_cli.errors import InputError

NAN = float("nan")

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


def speed_summary(fit: SpeedFit, window: list[int], c0: float | None, steady_tol: float) -> dict:
    """The front speed keys: v_S [d/t], its error, the fit, and the steadiness verdict
    with what it was judged on (:func:`granshock_cli.analysis.speed.steadiness`)."""
    out = {"v_S": fit.v_s, "v_S_err": fit.v_s_err, "speed_fit": fit.as_dict(),
           "n_records_used": len(window), "window_start_time": fit.t_start,
           "window_end_time": fit.t_end}
    out.update(steadiness(fit, c0, steady_tol))
    return out


def momentum_front_speed(edges: np.ndarray, u_x: np.ndarray, piston: np.ndarray,
                         t: np.ndarray, front: np.ndarray, window: list[int], u_p: float,
                         v_s: float) -> dict:
    """v_S of the momentum (equivalent-step) front beside the half-height one's.

    The momentum front X = x_piston + int u dx / u_P of every record
    (:func:`granshock_cli.analysis.front.momentum_fronts`, from the stored u_x
    profiles) fitted over the same records as v_S: v_S_momentum and its error.
    v_S_difference = v_S - v_S_momentum, from a fit of the gap between the two
    fronts (their noise is shared, so this error is smaller than the two added);
    front_offset_momentum: the mean gap [d]. For a front of steady shape both
    fronts move at v_S; when the shape changes (a spreading or steepening front)
    the half-height point moves relative to the momentum front, so v_S from the
    half-height front alone mixes the speed of the shock with that of its shape.
    V_over_V0_jump_momentum = 1 - u_P / v_S_momentum (+ _err): the jump condition
    with the momentum front's speed, beside V_over_V0_jump from the half-height one.
    """
    x_mom = momentum_fronts(edges, u_x, piston, u_p)
    tw = t[window]
    v_m, v_m_err = fit_trajectory(tw, x_mom[window])
    gap = front[window] - x_mom[window]
    d, d_err = fit_trajectory(tw, gap)
    return {"v_S_momentum": v_m, "v_S_momentum_err": v_m_err,
            "V_over_V0_jump_momentum": 1.0 - u_p / v_m if v_m > 0 else NAN,
            "V_over_V0_jump_momentum_err": u_p * v_m_err / v_m**2 if v_m > 0 else NAN,
            "v_S_difference": d if math.isfinite(d) else v_s - v_m,
            "v_S_difference_err": d_err, "front_offset_momentum": float(np.mean(gap)),
            "front_momentum": x_mom.tolist()}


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


def _fit_dict(fit) -> dict | None:
    if fit is None:
        return None
    return {"x0": fit.x0, "p": list(fit.p), "residual_rms": fit.residual_rms,
            "width": fit.width, "asymmetry": fit.asymmetry, "converged": fit.converged,
            "status": fit.status, "reason": fit.reason}


def profile_shape(grid: np.ndarray, mean_u: np.ndarray, u_p: float) -> dict:
    """Width and asymmetry of the steady profile: the 1- and 3-term fits and the raw data.

    ``width`` is the three-term fit's when that fit converged, else the data's
    u_P / max(-du/dX) (``width_source``: fit3, data or none); ``asymmetry``
    likewise the fit's Q or the data's direct integral (``asymmetry_source``).
    A fit at a bound, at its starting guess, failed or rejected is never
    quoted (``fit1_status``, ``fit3_status`` and their ``_reason``); a profile
    without a front has no data values either. The profile is the average over
    the steady window in the co-moving frame, so for a front that is still
    spreading (``width_steady`` false) the width is a time average over the
    window and depends on the box: see :mod:`granshock_cli.analysis.width`.
    """
    fit1 = fit_profile(grid, mean_u, u_p, 1)
    fit3 = fit_profile(grid, mean_u, u_p, 3)
    good = np.isfinite(mean_u)
    w_data, q_data = NAN, NAN
    if good.sum() > 3 and not front_problem(grid[good], mean_u[good], u_p):
        w_data, q_data = width_and_asymmetry(grid[good], mean_u[good], u_p)

    def pick(fit_value, data_value):
        if fit3 is not None and fit3.converged and math.isfinite(fit_value):
            return fit_value, "fit3"
        return (data_value, "data") if math.isfinite(data_value) else (NAN, "none")

    width, width_source = pick(fit3.width if fit3 else NAN, w_data)
    q, q_source = pick(fit3.asymmetry if fit3 else NAN, q_data)
    return {
        "width": width, "width_source": width_source, "asymmetry": q,
        "asymmetry_source": q_source, "width_data": w_data, "asymmetry_data": q_data,
        "width_fit1": fit1.width if fit1 is not None else NAN,
        "fit1_status": fit1.status if fit1 is not None else "too few points",
        "fit1_reason": fit1.reason if fit1 is not None else "",
        "fit3_status": fit3.status if fit3 is not None else "too few points",
        "fit3_reason": fit3.reason if fit3 is not None else "",
        "fit1": _fit_dict(fit1), "fit3": _fit_dict(fit3),
        "profile": {"X": grid.tolist(), "u": mean_u.tolist()},
    }


def thermal_comparison(temperature: float, delta_s: float, delta0: float, chain,
                       alpha: float, dim: int = 2) -> dict:
    """Fluctuation kinetic energy per grain behind the front vs the paper's U_thermal.

    temperature: per grain and degree of freedom [E* d^3], so ``dim`` T per grain
    (2 for disks, 3 for spheres); chain: (R, mass, eps) of the 1D chain of mean
    grains the theory uses, whose U_thermal per grain is taken as it is in any
    dimension. The theory needs delta_S > delta0 >= 0; NaN otherwise.
    """
    r, _, eps = (float(v) for v in chain)
    if math.isfinite(delta_s) and delta_s > delta0 >= 0:
        u_th = float(theory.thermal_energy(delta_s, delta0, alpha=alpha, R=r, eps=eps,
                                           per="grain"))
    else:
        u_th = NAN
    kinetic = dim * temperature
    return {"thermal_kinetic_per_grain": kinetic, "thermal_theory_per_grain": u_th,
            "thermal_ratio": kinetic / u_th if u_th and u_th > 0 else NAN}


def front_roughness(strips: np.ndarray, window: list[int]) -> dict:
    """Delta_x(t) from the strip fronts ((n_records, n_strips), or a sphere run's
    (n_records, n_y, n_z) columns) and its late-window plateau."""
    rough_t = roughness_series(strips)
    return {"roughness": plateau(rough_t, window), "roughness_series": rough_t.tolist()}


# The bins' profile fields the shocked state reads, and the CG field standing in for each.
CG_STATE = {"density": "cg_density", "u_x": "cg_u_x", "sigma_xx": "cg_sigma_xx",
            "sigma_yy": "cg_sigma_yy", "sigma_xy": "cg_sigma_xy",
            "kinetic_xx": "cg_kinetic_xx", "kinetic_yy": "cg_kinetic_yy"}


def state_profiles(profiles: dict, fields: str) -> dict:
    """The profiles the shocked state and the Hugoniot are read from.

    ``bins``: the bins' own. ``cg``: density, u_x, the contact and kinetic
    stresses replaced by the coarse-grained fields averaged over the bins
    (:mod:`granshock_cli.analysis.coarse`, recorded with ``analysis.fields: cg``),
    the pressure their mean normal stress; count, packing fraction, overlap and
    temperature stay the bins'.
    """
    if fields != "cg":
        return profiles
    if "cg_density" not in profiles:
        raise InputError("analysis.fields: cg needs a run recorded with analysis.fields: cg "
                         "(this run file has no cg_* profiles)")
    out = dict(profiles)
    out.update({name: np.asarray(profiles[cg], float) for name, cg in CG_STATE.items()})
    out["pressure"] = 0.5 * (out["sigma_xx"] + out["sigma_yy"])
    return out


def mach_number(v_s: float, c0: float | None, c0_err: float | None, summary: dict) -> dict:
    """c0 and M = v_S / c0 (NaN when c0 is unknown or 0), the theory's values beside them."""
    return {
        "c0": c0 if c0 is not None else NAN,
        "c0_err": c0_err if c0_err is not None else NAN,
        "mach": v_s / c0 if c0 else NAN,
        "c0_theory": float(summary.get("c0_theory", NAN)),
        "v_s_theory": float(summary.get("v_s_theory", NAN)),
    }


def analyze_shock(run, c0: float | None, options, c0_source: str = "",
            c0_err: float | None = None) -> dict:
    """All shock summary keys (docs/reference/summary.md) and the details behind them.

    run: :class:`granshock_cli.storage.RunData`; c0: the packing's sound speed
    (None if unknown; 0 for a sonic vacuum) and c0_err its standard error (None if
    it has none, e.g. taken from the theory); options: the config's analysis section.
    """
    t = np.asarray(run.series["time"], float)
    front = np.asarray(run.series["front"], float)
    piston = np.asarray(run.series["piston_position"], float)
    u_x = np.asarray(run.profiles["u_x"], float)
    box, excl = run.box, options.piston_exclusion
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    end = wall_approach_index(run.series, options.wall_fraction)
    fit = front_speed(t, front, end, box.x_lo, box.x_hi, excl, options.steady_tol)
    u_p = float(run.summary["piston_speed"])
    out: dict = {"piston_speed": u_p,
                 "delta0": float(run.packing_diagnostics.get("delta0", NAN)),
                 "n_records_used": 0, "window_end_record": end, "c0_source": c0_source}
    if fit is None:
        out.update({"v_S": NAN, "v_S_err": NAN, "steady": False, "mach_excess_resolved": None,
                    "warning": "too few records with the front away from piston and wall"})
        return _nan_to_none(out)
    window = steady_window(t, end, fit)
    out.update(speed_summary(fit, window, c0, options.steady_tol))
    out.update(momentum_front_speed(run.edges, u_x, piston, t, front, window, u_p, fit.v_s))
    grid, mean_u = steady_profile(run.edges, u_x, front, piston, window, box.x_hi)
    out.update(profile_shape(grid, mean_u, u_p))
    step = 0.5 * float(np.diff(run.edges).mean())
    out.update(width_evolution(subwindow_widths(centres, u_x, front, piston, t, window,
                                                box.x_hi, u_p, step)))
    fields = getattr(options, "fields", "bins")
    state_prof = state_profiles(run.profiles, fields)
    out["fields"] = fields
    # the width the CG fields were recorded with (the run's config), not the analysis'
    recorded = (run.config.get("analysis") or {}).get("cg_width", NAN)
    out["cg_width"] = float(recorded) if fields == "cg" and recorded is not None else NAN
    mean, err = shocked_state(centres, state_prof, piston, front, window, excl, out["width"])
    bulk = undisturbed_state(centres, state_prof["density"][0], box.x_lo, box.x_hi, excl,
                             run.packing_diagnostics)
    out.update(shocked_summary(mean, err, bulk, u_p, fit.v_s, fit.v_s_err))
    out.update(thermal_comparison(mean["temperature"], mean["overlap"], out["delta0"],
                                  run.plan["chain"], run.alpha, box.dim))
    out.update(front_roughness(run.strips, window))
    out.update(mach_number(fit.v_s, c0, c0_err, run.summary))
    out.update({key: run.summary.get(key) for key in RUN_KEYS})
    return _nan_to_none(out)
