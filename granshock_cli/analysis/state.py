"""The shocked state behind the front, measured against the same bins at record 0.

At each record of the steady window the shocked bins run from ``piston_exclusion``
ahead of the piston to two shock widths behind the front (:func:`behind_front`).
Their averages (:func:`bins_state`) are compared with those of *the same bins at
record 0*, the undisturbed packing that occupied the region: the mass in a fixed
region changes only by what crosses its ends, so the packing's structural
fluctuations (a few 0.1 % between regions of a few hundred grains) cancel in
V/V0 = rho(bins, 0) / rho(bins, k) and in the stress jumps. With the exact
(area-split) density profile this resolves compressions of ~1e-5. Per-record values
are averaged over the window with errors that count their autocorrelation
(:mod:`granshock_cli.analysis.stats`).

Older run files have a centre-binned density, recognised from the data: more than
:data:`QUANTIZED_FRACTION` of the shocked bins keep exactly the previous record's
value (a bin changes only when a centre crosses its edge). ``density_binning`` is
then ``centre`` and the error of V/V0 includes the rounding of the region's mass to
whole steps at its ends, sqrt(1/6) s / N for N grains (uniform +-s/2 at each end),
s the median nonzero change of a bin's grain count (1 in a disordered packing, a
column in a crystal); an offset that records do not average away.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.analysis.stats import mean_error

NAN = float("nan")
QUANTIZED_FRACTION = 0.05  # shocked bins unchanged from the record before: centre-binned

# The shocked-state averages of one record's bins, in summary order (:func:`bins_state`).
STATE_NAMES = ("u", "rho", "phi", "sigma_xx", "sigma_yy", "pressure", "kinetic_xx", "overlap",
               "temperature")

# The same bins at record 0 and the paired comparisons (:func:`paired_state`).
PAIRED_NAMES = ("rho_ref", "sigma_xx_ref", "pressure_ref", "volume_ratio", "sigma_jump",
                "pressure_jump")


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
    the densities and stresses are plain bin means (equal bins: region totals
    over the region's area).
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


def paired_state(profiles: dict, k: int, sel: np.ndarray) -> dict:
    """:func:`bins_state` of record k on ``sel`` and its comparison with record 0.

    rho_ref, sigma_xx_ref, pressure_ref: the same bins at record 0;
    volume_ratio: V/V0 = rho_ref / rho; sigma_jump: the normal-stress jump
    (contact + kinetic) - sigma_xx_ref; pressure_jump: pressure - pressure_ref.
    """
    now = bins_state({name: profiles[name][k][sel] for name in profiles})
    ref = {name: float(np.mean(profiles[name][0][sel]))
           for name in ("density", "sigma_xx", "pressure")}
    now.update({
        "rho_ref": ref["density"], "sigma_xx_ref": ref["sigma_xx"],
        "pressure_ref": ref["pressure"],
        "volume_ratio": ref["density"] / now["rho"] if now["rho"] > 0 else NAN,
        "sigma_jump": now["sigma_xx"] + now["kinetic_xx"] - ref["sigma_xx"],
        "pressure_jump": now["pressure"] - ref["pressure"],
    })
    return now


def shocked_state(centres: np.ndarray, profiles: dict, piston: np.ndarray, front: np.ndarray,
                  window: list[int], exclusion: float, width: float) -> tuple[dict, dict]:
    """Mean and standard error over ``window`` of :func:`paired_state` behind the front.

    profiles: field -> (n_records, n_bins), record 0 the undisturbed packing;
    piston, front ((n_records,)) [d]; width: the shock width [d] (10 d of margin
    when it is not finite). Records with fewer than two shocked bins are
    skipped; all NaN when none is left. Each record is weighted by its number
    of shocked bins (the region grows with the front: early records average a
    few bins next to the piston, late ones the whole shocked region), and the
    errors count the records' autocorrelation
    (:func:`granshock_cli.analysis.stats.mean_error`); the
    mean dict also holds ``n_state_records``, ``tau_volume_ratio`` (the
    correlation time of V/V0 in records), ``density_binning`` (area or centre,
    see the module docstring) and ``grain_resolution`` (sqrt(1/6) s / N, the
    centre-binned rounding; 0 for the area split), which the V/V0 error includes.
    """
    back = 2.0 * width if math.isfinite(width) else 10.0
    names = STATE_NAMES + PAIRED_NAMES
    density = profiles["density"]
    rows, sizes, same, seen, grains, steps = [], [], 0, 0, [], []
    for k in window:
        sel = behind_front(centres, piston[k], front[k], exclusion, back)
        if sel.sum() < 2:
            continue
        rows.append(paired_state(profiles, k, sel))
        sizes.append(float(sel.sum()))
        if k > 0:
            same += int(np.count_nonzero(density[k][sel] == density[k - 1][sel]))
            seen += int(sel.sum())
            moved = np.abs(profiles["count"][k][sel] - profiles["count"][k - 1][sel])
            steps.extend(moved[moved > 0].tolist())
        grains.append(max(float(profiles["count"][0][sel].sum()), 1.0))
    if not rows:
        mean = dict.fromkeys(names, NAN)
        err = dict.fromkeys(names, NAN)
        mean.update({"n_state_records": 0, "tau_volume_ratio": NAN, "density_binning": "",
                     "grain_resolution": NAN})
        return mean, err
    stats = {name: mean_error([r[name] for r in rows], sizes) for name in names}
    mean = {name: s.mean for name, s in stats.items()}
    err = {name: s.err for name, s in stats.items()}
    centre = seen > 0 and same > QUANTIZED_FRACTION * seen
    step = float(np.median(steps)) if steps else 1.0
    resolution = (math.sqrt(1.0 / 6.0) * step * float(np.average(1.0 / np.asarray(grains),
                                                                  weights=sizes))
                  if centre else 0.0)
    err["volume_ratio"] = math.hypot(err["volume_ratio"], resolution)
    mean.update({"n_state_records": len(rows), "tau_volume_ratio": stats["volume_ratio"].tau,
                 "density_binning": "centre" if centre else "area",
                 "grain_resolution": resolution})
    return mean, err


def undisturbed_state(centres: np.ndarray, density0: np.ndarray, x_lo: float, x_hi: float,
                      exclusion: float, diagnostics: dict) -> dict:
    """rho0, P0 and sigma_xx0 of the whole packing ahead of the shock.

    rho0 from the first record's bins ``exclusion`` away from both walls (the box
    average would include the sparse layers at the walls); P0 and sigma_xx0 from
    the packing diagnostics (sigma_xx0 = P0 when only P0 is known).
    """
    bulk = (centres > x_lo + exclusion) & (centres < x_hi - exclusion)
    rho0 = float(density0[bulk].mean())
    p0 = float(diagnostics.get("pressure", NAN))
    return {"rho0": rho0, "P0": p0, "sigma_xx0": float(diagnostics.get("sigma_xx", p0))}


def hugoniot_point(mean: dict, err: dict, u_p: float, v_s: float, v_s_err: float) -> dict:
    """The measured state on the Hugoniot beside the jump conditions' prediction.

    Measured (paired with record 0, errors from the records): V_over_V0,
    sigma_jump (normal stress, contact + kinetic), P_jump (mean stress). From the
    jump conditions with the measured v_S (errors from v_S_err):
    V_over_V0_jump = 1 - u_P / v_S and sigma_jump_rh = rho0 u_P v_S, rho0 the
    same bins at record 0. The residuals of the mass and momentum conditions
    from these paired values, with errors from both sides. NaN for the jump
    values unless v_S > 0.
    """
    if not v_s > 0:
        v_s = NAN
    vr, vr_err = mean["volume_ratio"], err["volume_ratio"]
    rho_ref, u = mean["rho_ref"], mean["u"]
    vj = 1.0 - u_p / v_s
    vj_err = u_p * v_s_err / v_s**2
    sj_rh = rho_ref * u_p * v_s
    # mass: rho_S (v_S - u) = rho0 v_S, i.e. (1 - u / v_S) / (V/V0) = 1
    mass = (1.0 - u / v_s) / vr
    mass_err = math.hypot(mass * vr_err / vr, u * v_s_err / (v_s**2 * vr))
    # momentum: sigma jump = rho0 v_S u
    mom = mean["sigma_jump"] / (rho_ref * v_s * u) if u else NAN
    rel = [err["sigma_jump"] / mean["sigma_jump"] if mean["sigma_jump"] else NAN,
           err["u"] / u if u else NAN, v_s_err / v_s]
    mom_err = abs(mom) * math.sqrt(sum(r * r for r in rel))
    return {
        "V_over_V0": vr, "V_over_V0_err": vr_err, "V_over_V0_jump": vj,
        "V_over_V0_jump_err": vj_err,
        "sigma_jump": mean["sigma_jump"], "sigma_jump_err": err["sigma_jump"],
        "sigma_jump_rh": sj_rh, "sigma_jump_rh_err": sj_rh * v_s_err / v_s,
        "P_jump": mean["pressure_jump"], "P_jump_err": err["pressure_jump"],
        "mass_residual": mass - 1.0, "mass_residual_err": mass_err,
        "momentum_residual": mom - 1.0, "momentum_residual_err": mom_err,
        "n_state_records": mean["n_state_records"],
        "tau_volume_ratio": mean["tau_volume_ratio"],
        "density_binning": mean["density_binning"],
        "V_over_V0_resolution": mean["grain_resolution"],
    }


def shocked_summary(mean: dict, err: dict, bulk: dict, u_p: float, v_s: float,
                    v_s_err: float) -> dict:
    """The shocked-state keys: the state behind the front, ahead of it, the Hugoniot point.

    rho0, P0, sigma_xx0 are the shocked bins at record 0 (averaged over the
    window), the reference the jump conditions need; the whole packing's values
    (:func:`undisturbed_state`, ``bulk``) are rho0_bulk, P0_packing and
    sigma_xx0_packing, and stand in when no record has shocked bins.
    """
    paired = math.isfinite(mean["rho_ref"])
    out = {
        "u_behind": mean["u"], "u_behind_err": err["u"], "rho_S": mean["rho"],
        "rho_S_err": err["rho"], "phi_S": mean["phi"], "phi_S_err": err["phi"],
        "P_S": mean["pressure"], "P_S_err": err["pressure"], "sigma_xx_S": mean["sigma_xx"],
        "sigma_xx_S_err": err["sigma_xx"], "sigma_yy_S": mean["sigma_yy"],
        "kinetic_xx_S": mean["kinetic_xx"],
        "sigma_xx_total_S": mean["sigma_xx"] + mean["kinetic_xx"], "delta_S": mean["overlap"],
        "delta_S_err": err["overlap"], "temperature_S": mean["temperature"],
        "temperature_S_err": err["temperature"],
        "rho0": mean["rho_ref"] if paired else bulk["rho0"],
        "P0": mean["pressure_ref"] if paired else bulk["P0"],
        "sigma_xx0": mean["sigma_xx_ref"] if paired else bulk["sigma_xx0"],
        "rho0_bulk": bulk["rho0"], "P0_packing": bulk["P0"],
        "sigma_xx0_packing": bulk["sigma_xx0"],
    }
    out.update(hugoniot_point(mean, err, u_p, v_s, v_s_err))
    return out
