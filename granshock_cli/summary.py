"""The summary keys (docs/reference/summary.md) and the plain-data form summaries take.

Every command's summary, the Python API's return values and the sweep table
use these lists: they are a public contract, so keys are added, never renamed.
"""

from __future__ import annotations

import math

PACK_KEYS = (
    "n_particles", "delta0", "pressure", "packing_fraction", "contact_number",
    "contact_number_no_rattlers", "rattler_fraction", "force_residual", "stress_anisotropy",
    "wall_seconds", "bulk_modulus", "shear_modulus", "c_longitudinal", "excess_contacts",
)

SHOCK_KEYS = (
    "piston_speed", "delta0", "v_S", "v_S_err", "c0", "mach", "u_behind", "rho_S", "P_S",
    "delta_S", "width", "asymmetry", "roughness", "energy_balance_error", "steady", "dt",
    "n_steps", "wall_seconds",
)

SWEEP_KEYS = ("output", "runs", "finished", "failed", "refused", "pending", "wall_seconds")

# collapse.json entries repeated in the sweep's own summary
SWEEP_COLLAPSE_KEYS = (
    "c0_exponent", "c0_exponent_err", "ustar_exponent", "ustar_exponent_err",
    "strong_exponent", "strong_exponent_err", "collapse_residual", "dyakov_stable",
    "ustar_exponent_syst", "ustar_method", "strong_exponent_template", "dyakov_margin",
    "c0_weak_ratio", "strong_delta0_exponent", "strong_delta0_exponent_err",
    "strong_delta0_template",
)


# What each public key means, for docs/reference/summary.md: (its unit where
# storage.UNITS, which also labels the stored datasets, has none; the meaning).
MEANINGS = {
    # pack
    "n_particles": ("1", "number of grains"),
    "delta0": (None, "mean overlap over the contacts between grains that are not rattlers "
               "(the force network); in a shock summary, the packing's"),
    "pressure": (None, "(sigma_xx + sigma_yy) / 2 of the relaxed packing's contact virial "
                 "over its area, a force per length (spheres: (sigma_xx + sigma_yy + "
                 "sigma_zz) / 3 over the volume, a force per area; a chain: the mean contact "
                 "force)"),
    "packing_fraction": ("1", "area fraction of the grains in the box (spheres: volume "
                         "fraction)"),
    "contact_number": ("1", "mean number of contacts per grain, wall contacts included"),
    "contact_number_no_rattlers": ("1", "the same over the grains that are not rattlers "
                                   "(grains with fewer than 3 contacts among non-rattlers, "
                                   "removed iteratively; 4 for spheres, 2 on a chain)"),
    "rattler_fraction": ("1", "fraction of grains that are rattlers"),
    "force_residual": ("1", "largest net force on a grain over the mean contact force "
                       "(wall contacts included)"),
    "stress_anisotropy": ("1", "|sigma_xx - sigma_yy| / P of the relaxed box (spheres: the "
                          "largest difference of sigma_xx, sigma_yy, sigma_zz over P)"),
    "wall_seconds": (None, "wall-clock time of the packing, of the run's loop, or of the "
                     "sweep"),
    "bulk_modulus": (None, "2D bulk modulus B from small strains relaxed by a Newton step on "
                     "the sparse Hessian, measured on the bulk away from the walls"),
    "shear_modulus": (None, "2D shear modulus G, measured the same way"),
    "c_longitudinal": (None, "longitudinal sound speed sqrt((B + G) / rho) of the bulk"),
    "excess_contacts": (None, "contacts above the isostatic count, walls included"),
    # shock
    "piston_speed": (None, "u_P, the piston's speed"),
    "v_S": (None, "shock front speed: slope of a linear fit of the half-height front over "
            "the data-driven window"),
    "v_S_err": (None, "standard error of v_S, corrected for correlated residuals"),
    "c0": (None, "the packing's sound speed the Mach number uses (source in c0_source)"),
    "mach": ("1", "Mach number M = v_S / c0 (null when c0 is 0 or unknown)"),
    "u_behind": (None, "mean particle velocity u_x in the shocked region"),
    "rho_S": (None, "density of the shocked region"),
    "P_S": (None, "pressure of the shocked region"),
    "delta_S": (None, "mean overlap in the shocked region"),
    "width": (None, "width of the averaged co-moving profile (three-term fit if it "
              "converged, else the data's u_P / max|du/dX|; width_source says which)"),
    "asymmetry": ("1", "asymmetry Q of the front profile (fit or data, asymmetry_source)"),
    "roughness": (None, "plateau of the spread of the front positions over y strips"),
    "energy_balance_error": ("1", "|W - dE_kin - dE_el - E_diss| / W over the run: the "
                             "piston's work against the change of energy and the dissipated "
                             "energy"),
    "steady": ("true/false", "the front moves at a constant speed: the drift of its speed "
               "between the halves of the fit window is within steady_tol of v_S (whether it "
               "is also within steady_tol of abs(v_S - c0), the excess M - 1 measures, is "
               "mach_excess_resolved)"),
    "dt": (None, "time step"),
    "n_steps": ("1", "number of time steps"),
    # sweep
    "output": ("path", "the sweep folder"),
    "runs": ("1", "points of the grid"),
    "finished": ("1", "runs finished (this time or before)"),
    "failed": ("1", "runs that failed (runs/ID.failed.json; rerun with --retry-failed)"),
    "refused": ("1", "points refused before their first step (the reason in the table)"),
    "pending": ("1", "points not finished, failed or refused (an interrupted sweep)"),
    # collapse
    "c0_exponent": ("1", "exponent of c0 ~ delta0^a over the sweep's delta0"),
    "c0_exponent_err": ("1", "its standard error"),
    "ustar_exponent": ("1", "exponent b of the crossover u_P* ~ delta0^b (the paper: 5/4)"),
    "ustar_exponent_err": ("1", "its statistical error"),
    "ustar_exponent_syst": ("1", "its systematic error: the spread of the estimators in the "
                            "primary's cluster, each difference judged in its own correlated "
                            "spread, plus the validated bound on the primary's bias; "
                            "estimators in other clusters are quoted beside it "
                            "(ustar_syst_clusters)"),
    "ustar_method": ("text", "the estimator of ustar_exponent"),
    "strong_exponent": ("1", "exponent of v_S ~ u_P^g on the strong branch (asymptotically "
                        "1/5 for Hertz)"),
    "strong_exponent_err": ("1", "its standard error"),
    "strong_exponent_template": ("1", "the apparent slope of the chain's master curve on the "
                                 "same u_P / u_P* window"),
    "strong_delta0_exponent": ("1", "exponent h of v_S ~ delta0^h at a fixed u_P on the "
                               "strong branch (strong shocks do not feel the "
                               "precompression: h -> 0, against 1/4 for weak shocks)"),
    "strong_delta0_exponent_err": ("1", "its standard error"),
    "strong_delta0_template": ("1", "the same h on the chain's master curve at the same "
                               "points (small, not zero, at a finite u_P / u_P*)"),
    "collapse_residual": ("1", "rms of log(M / M_theory(u_P / u_P*)) over all points"),
    "dyakov_stable": ("true/false", "every point of the measured Hugoniot is stable by "
                      "Dyakov's test, -1 < j^2 dV/dP < 1 + 2 M_S, by more than dyakov_sigma "
                      "bootstrap spreads (false: some point unstable or unresolved, "
                      "dyakov_verdict says which)"),
    "dyakov_margin": ("1", "the smallest distance of a point to the nearer Dyakov bound, in "
                      "bootstrap spreads (negative: beyond it)"),
    "c0_weak_ratio": ("1", "the slowest runs extrapolated to u_P -> 0, over the weak-piston "
                      "c0"),
}


def ordered(summary: dict, keys: tuple[str, ...], scalars_only: bool = False) -> dict:
    """``keys`` first (those present), then the rest in their own order.

    scalars_only: leave out nested values (lists, dicts), as ``analyze`` prints.
    """
    out = {k: summary[k] for k in keys if k in summary}
    for k, v in summary.items():
        if k not in out and not (scalars_only and isinstance(v, (dict, list, tuple))):
            out[k] = v
    return out


def plain(value):
    """JSON-ready data: numpy scalars to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
