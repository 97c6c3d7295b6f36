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
    "c0_weak_ratio",
)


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
