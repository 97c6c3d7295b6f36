"""c0 across delta0 in full: the power law, its delta0^(1/2) correction, local slopes,
and each packing's weak-piston c0 against the same sweep's slowest runs.

The leading exponent is :func:`granshock_cli.theory.sound_speed_exponent`,
(alpha - 2)/2 (1/4 for Hertz). In a 2D packing the longitudinal modulus is
B + G, and the shear modulus over the bulk one, like the excess contact number
z - z_iso, grows as delta0^(1/2) whatever alpha (the geometry of jamming), so
c0 = B delta0^((alpha-2)/2) (1 + C delta0^(1/2)) and a pure power law sees an
apparent exponent above the leading one (0.268 against 1/4 in our fig5 runs).
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.fitting import linear_fit
from granshock_cli.analysis.powerlaw import corrected_power_law, local_slopes, power_law

CORRECTION_EXPONENT = 0.5
# weak points for the extrapolation u_P -> 0: u_P/u_P* up to 2, the end of the
# weak regime; a straight line through the template there meets u_P = 0 about
# 1 % high (1.009 on the fig5 grid), which is reported as ratio_template
WEAK_MAX = 2.0


def c0_fits(delta0, c0, c0_err, alpha: float) -> dict:
    """The pure power law, the corrected law (leading exponent fixed, and free), local slopes."""
    lead = float(theory.sound_speed_exponent(alpha))
    return {
        "power_law": power_law(delta0, c0, c0_err),
        "corrected": corrected_power_law(delta0, c0, c0_err, leading=lead,
                                         correction=CORRECTION_EXPONENT),
        "corrected_free": corrected_power_law(delta0, c0, c0_err, leading=lead,
                                              correction=CORRECTION_EXPONENT,
                                              free_leading=True),
        "local_slopes": local_slopes(delta0, c0, c0_err),
    }


def _intercept(u, v, sigma) -> tuple[float, float]:
    fit = linear_fit(np.column_stack([np.ones_like(u), u]), v, sigma)
    return float(fit.params[0]), fit.err(0)


def weak_limit(u_p, v_s, v_err, *, c0: float, c0_rel_err: float, u_star: float,
               alpha: float, delta0: float, r: float = 0.5, y_max: float = WEAK_MAX) -> dict:
    """v_S extrapolated to u_P -> 0 from the weakest runs, against the weak-piston c0.

    A straight line v_S = v0 + b u_P (M - 1 linear in u_P/u_P*) through the
    points with u_P/u_P* <= y_max (the two weakest if fewer qualify), weighted
    by v_err; ratio = v0 / c0 with both errors. ratio_template is the same
    line through the master curve at the same u_P/u_P*: the bias of a straight
    line on a curve that bends (1 for a straight template).
    """
    u = np.asarray(u_p, float)
    v = np.asarray(v_s, float)
    e = np.asarray(v_err, float)
    ok = np.isfinite(v) & (u > 0)
    u, v, e = u[ok], v[ok], e[ok]
    out = {"c0_extrapolated": math.nan, "c0_extrapolated_err": math.nan, "ratio": math.nan,
           "ratio_err": math.nan, "ratio_template": math.nan, "n_points": 0,
           "y_max_used": math.nan, "reason": None}
    if len(u) < 2 or not math.isfinite(u_star):
        out["reason"] = f"{len(u)} points" if len(u) < 2 else "no u_P*"
        return out
    y = u / u_star
    pick = y <= y_max
    if pick.sum() < 2:
        pick = np.argsort(y)[:2]
        out["reason"] = f"fewer than 2 points with u_P/u_P* <= {y_max}: the two weakest"
    u, v, e, y = u[pick], v[pick], e[pick], y[pick]
    v0, v0_err = _intercept(u, v, e)
    m_t = theory.master_curve(y, alpha=alpha, delta0=delta0, R=r)
    t0, _ = _intercept(u, m_t, None)
    rel = c0_rel_err if math.isfinite(c0_rel_err) else 0.0
    out.update(c0_extrapolated=v0, c0_extrapolated_err=v0_err, ratio=v0 / c0,
               ratio_err=abs(v0 / c0) * math.hypot(v0_err / v0, rel), ratio_template=t0,
               n_points=len(u), y_max_used=float(y.max()))
    return out
