"""Power laws across delta0: pure, with a leading correction, and local slopes.

All fits are in log y with relative errors sigma_y / y, under the error rule
of :mod:`granshock_cli.analysis.fitting`.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.analysis.fitting import linear_fit, nonlinear_fit, usable_sigma


def _positive(x, y, yerr):
    """Finite positive (x, y) pairs, with the relative errors of y (None if any is missing)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    rel = None
    if yerr is not None:
        rel = usable_sigma(np.asarray(yerr, float)[ok] / y[ok], int(ok.sum()))
    return x[ok], y[ok], rel


def power_law(x, y, yerr=None) -> dict:
    """Fit y = A x^b in log-log: exponent b, its standard error, A and its error.

    Errors of y (absolute) weight the points when every point has one; the
    error of b then follows the rule of :mod:`~granshock_cli.analysis.fitting`.
    """
    x, y, rel = _positive(x, y, yerr)
    if len(x) < 2:
        return {"exponent": math.nan, "exponent_err": math.nan, "prefactor": math.nan,
                "prefactor_err": math.nan, "n": len(x)}
    fit = linear_fit(np.column_stack([np.ones_like(x), np.log(x)]), np.log(y), rel)
    a0 = float(np.exp(fit.params[0]))
    return {"exponent": float(fit.params[1]), "exponent_err": fit.err(1), "prefactor": a0,
            "prefactor_err": a0 * fit.err(0), "n": len(x)}


def local_slopes(x, y, yerr=None) -> list[dict]:
    """dlog y / dlog x between neighbouring points (sorted by x), with errors.

    The error is the two points' relative errors in quadrature over the step in
    log x (nan without errors): the slopes are what the data say locally, with
    no model.
    """
    order = np.argsort(np.asarray(x, float))
    x = np.asarray(x, float)[order]
    y = np.asarray(y, float)[order]
    rel = (np.asarray(yerr, float)[order] / y if yerr is not None
           else np.full(len(x), math.nan))
    out = []
    for i in range(len(x) - 1):
        step = math.log(x[i + 1] / x[i])
        out.append({"delta0_lo": float(x[i]), "delta0_hi": float(x[i + 1]),
                    "slope": math.log(y[i + 1] / y[i]) / step,
                    "slope_err": math.hypot(rel[i], rel[i + 1]) / step})
    return out


def corrected_power_law(x, y, yerr=None, *, leading: float, correction: float = 0.5,
                        free_leading: bool = False) -> dict:
    """Fit y = B x^a (1 + C x^c) with c = ``correction`` fixed.

    a is ``leading`` (fixed) unless ``free_leading``. Returns B, C, a with their
    errors (a_err nan when fixed), n, dof and chi2/dof; with fewer points than
    parameters every value is nan and ``reason`` says why.
    """
    x, y, rel = _positive(x, y, yerr)
    k = 3 if free_leading else 2
    out = {"leading_exponent": leading, "correction_exponent": correction, "n": len(x),
           "free_leading": free_leading}
    if len(x) < k or (rel is None and len(x) == k):
        out.update(B=math.nan, B_err=math.nan, C=math.nan, C_err=math.nan,
                   exponent=math.nan, exponent_err=math.nan, dof=len(x) - k,
                   chi2_dof=math.nan,
                   reason=f"{len(x)} points for {k} parameters"
                   + ("" if rel is not None else " (and no errors to propagate)"))
        return out
    lx, ly, xc = np.log(x), np.log(y), x**correction
    w = 1.0 / rel if rel is not None else np.ones_like(x)

    def model(p):
        a = p[1] if free_leading else leading
        return p[0] + a * lx + np.log1p(p[-1] * xc)

    # 1 + C x^c must stay positive over the data
    c_min = -0.999 / float(xc.max())
    lo = [-np.inf] * (k - 1) + [c_min]
    p0 = [float(np.mean(ly - leading * lx)), leading, 0.0] if free_leading else \
        [float(np.mean(ly - leading * lx)), 0.0]
    fit = nonlinear_fit(lambda p: (ly - model(p)) * w, p0, weighted=rel is not None,
                        bounds=(lo, [np.inf] * k))
    b = float(np.exp(fit.params[0]))
    out.update(B=b, B_err=b * fit.err(0), C=float(fit.params[-1]), C_err=fit.err(k - 1),
               exponent=float(fit.params[1]) if free_leading else leading,
               exponent_err=fit.err(1) if free_leading else math.nan,
               dof=fit.dof, chi2_dof=fit.chi2_dof)
    return out
