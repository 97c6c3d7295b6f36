"""The shock width against time: is it steady, and if not, how does it grow?

A weak front can still be spreading when it reaches the far wall, so one
width for the whole steady window is a time average that depends on where in
the box (and so on the box length) it is measured. Here the window is cut
into consecutive sub-windows of at least :data:`MIN_RECORDS` records; in each,
the profile is averaged in the co-moving frame and fitted with one term
(:func:`granshock_cli.analysis.shape.fit_profile`; the one-term width 4 / p_1
is the robust one on a sub-window's noisier profile), giving widths w_j at
mean times t_j (time since the piston started) and mean front positions.

The growth law w = w_ref (t / t_ref)^g is a least-squares line in
(log t, log w), its error from the scatter about the line (the sub-window
widths carry no error of their own that would be independent). Verdict
(``width_verdict``), with the 95 % interval g +- 2 sigma_g:

* ``unmeasured``: fewer than :data:`MIN_SUBWINDOWS` sub-windows with a converged fit;
* ``unresolved``: 2 sigma_g ln(t_last / t_first) > ln(1 + :data:`RESOLUTION`), i.e.
  the data could not tell a width change of 50 % across the window from none;
* ``growing`` / ``shrinking``: g - 2 sigma_g > 0 / g + 2 sigma_g < 0;
* ``steady``: otherwise: no growth detected by a test that could have seen it.

``width_steady`` is ``width_verdict == "steady"``; the steady width
(``width_plateau``) is then the mean of the sub-window widths and its error
their standard error.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from granshock_cli.analysis.shape import comoving_profile, fit_profile

MIN_RECORDS = 8  # records per sub-window
MAX_SUBWINDOWS = 8
MIN_SUBWINDOWS = 4  # for a growth law with at least two degrees of freedom
RESOLUTION = 0.5  # the smallest relative width change across the window a verdict needs

NAN = float("nan")


def subwindows(window: list[int], min_records: int = MIN_RECORDS,
               max_count: int = MAX_SUBWINDOWS) -> list[list[int]]:
    """``window`` cut into up to ``max_count`` consecutive parts of >= ``min_records``."""
    n = min(max_count, len(window) // min_records)
    if n < 1:
        return []
    bounds = np.linspace(0, len(window), n + 1).round().astype(int)
    return [list(window[a:b]) for a, b in itertools.pairwise(bounds)]


def subwindow_widths(centres: np.ndarray, u_x: np.ndarray, front: np.ndarray,
                     piston: np.ndarray, t: np.ndarray, window: list[int], x_hi: float,
                     u_p: float, step: float) -> dict:
    """One-term fit width of the co-moving profile of each sub-window of ``window``.

    centres ((n_bins,)) [d]; u_x ((n_records, n_bins)) [d/t]; front, piston, t
    ((n_records,)); step: the co-moving grid step [d]. Returns lists: t (mean
    time), front (mean front position [d]), width [d] (NaN unless the fit
    converged) and status (the fit's).
    """
    out: dict = {"t": [], "front": [], "width": [], "status": []}
    for part in subwindows(window):
        grid, mean_u, _ = comoving_profile(centres, u_x, front, part, lambda k: piston[k],
                                           x_hi, step)
        fit = fit_profile(grid, mean_u, u_p, 1)
        out["t"].append(float(np.mean(t[part])))
        out["front"].append(float(np.mean(front[part])))
        out["width"].append(fit.width if fit is not None else NAN)
        out["status"].append(fit.status if fit is not None else "too few points")
    return out


def growth_law(t, w) -> dict:
    """w = w_ref (t / t_ref)^g by least squares in logs; t_ref the geometric mean time.

    The error of g is the ordinary least-squares one from the residual scatter
    (NaN with fewer than 3 points, where there is no scatter to estimate).
    """
    t = np.asarray(t, float)
    w = np.asarray(w, float)
    ok = np.isfinite(t) & np.isfinite(w) & (t > 0) & (w > 0)
    lt, lw = np.log(t[ok]), np.log(w[ok])
    n = len(lt)
    if n < 2:
        return {"exponent": NAN, "exponent_err": NAN, "width_ref": NAN, "t_ref": NAN}
    d = lt - lt.mean()
    sxx = float(d @ d)
    g = float(d @ (lw - lw.mean())) / sxx
    res = lw - lw.mean() - g * d
    err = math.sqrt(float(res @ res) / (n - 2) / sxx) if n > 2 else NAN
    return {"exponent": g, "exponent_err": err, "width_ref": float(math.exp(lw.mean())),
            "t_ref": float(math.exp(lt.mean()))}


def width_verdict(law: dict, t_first: float, t_last: float, n_points: int) -> str:
    """The verdict of the module docstring on a growth law over [t_first, t_last]."""
    g, err = law["exponent"], law["exponent_err"]
    if n_points < MIN_SUBWINDOWS or not (math.isfinite(g) and math.isfinite(err)):
        return "unmeasured"
    if 2.0 * err * math.log(t_last / t_first) > math.log(1.0 + RESOLUTION):
        return "unresolved"
    if g - 2.0 * err > 0:
        return "growing"
    if g + 2.0 * err < 0:
        return "shrinking"
    return "steady"


def width_evolution(series: dict) -> dict:
    """The width-against-time keys from :func:`subwindow_widths` output.

    width_growth_exponent (+ _err): g; width_ref, width_ref_time, width_ref_front:
    the law's width at its reference time and the front position then (so that
    runs of different boxes compare at one distance); width_late, width_late_front:
    the last sub-window's; width_verdict, width_steady, width_plateau (+ _err);
    width_series: the sub-window lists themselves.
    """
    t = np.asarray(series["t"], float)
    w = np.asarray(series["width"], float)
    fr = np.asarray(series["front"], float)
    ok = np.isfinite(w) & (w > 0)
    law = growth_law(t[ok], w[ok])
    verdict = (width_verdict(law, float(t[ok][0]), float(t[ok][-1]), int(ok.sum()))
               if ok.sum() >= 2 else "unmeasured")
    steady = verdict == "steady"
    t_ref = law["t_ref"]
    return {
        "width_growth_exponent": law["exponent"], "width_growth_exponent_err": law["exponent_err"],
        "width_ref": law["width_ref"], "width_ref_time": t_ref,
        "width_ref_front": float(np.interp(t_ref, t, fr)) if math.isfinite(t_ref) else NAN,
        "width_late": float(w[ok][-1]) if ok.any() else NAN,
        "width_late_front": float(fr[ok][-1]) if ok.any() else NAN,
        "width_verdict": verdict, "width_steady": steady,
        "width_plateau": float(w[ok].mean()) if steady else NAN,
        "width_plateau_err": float(w[ok].std(ddof=1) / math.sqrt(ok.sum())) if steady else NAN,
        "width_series": {k: list(v) for k, v in series.items()},
    }
