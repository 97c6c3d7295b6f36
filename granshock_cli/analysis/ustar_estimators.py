"""u_P* across delta0: the common window, every estimator's exponent, the systematic error.

The estimators themselves are described in :mod:`granshock_cli.analysis.ustar`.
Each returns, per delta0 key, u_P* with its error (or nan and a reason), and
the exponent b of u_P* ~ delta0^b fitted with those errors.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from granshock_cli.analysis.powerlaw import power_law
from granshock_cli.analysis.ustar import (
    C0_STEP,
    CROSSING_MACH,
    Curve,
    c0_refits,
    c0_sensitivity,
    crossing_speed,
    fit_ustar,
    fit_ustar_shape,
    template_crossing,
    total_error,
)

MAX_WINDOW_ITER = 20
ESTIMATORS = ("definition", "template_all", "template_window", "template_shape", "crossing")
# The exponent's estimator, chosen by the validation on 2D-like synthetic sweeps
# (tests/validation/ustar_validation.py; the biases are in docs/validation.md):
# only the shape-free fit is unbiased when the shape drifts as in 2D.
PRIMARY = "template_shape"
# per-delta0 u_P* (regimes, the collapse residual, the strong branch, Dyakov):
# the chain template's scale, the same u_P/u_P* for every delta0
SCALE_ESTIMATOR = "template_window"
# The estimators the systematic compares with the primary. Left out: definition
# (its exponent is 1 + c0's, another measured exponent) and template_all (its
# bias from how far each delta0's grid reaches is what template_window removes).
SYST_ESTIMATORS = ("template_window", "template_shape", "crossing")
# Correlation of each estimator's exponent with the primary's over the
# realisations of the fig5-like family (ustar_validation.json, fig5_plus):
# the estimators share the points and c0, so a difference has the spread
# sqrt(s0^2 + si^2 - 2 rho s0 si), not their quadrature sum.
CORRELATION = {"definition": 0.62, "template_all": 0.33, "template_window": 0.57,
               "crossing": 0.75}
# What the validation cannot exclude of the primary's own bias: its largest
# |bias| over the 2D-like families in quadrature with that bias's error
# (-0.016 +- 0.016, fig5_plus).
VALIDATION_SYST = 0.023
PRIMARY_REASON = (
    "template_shape: u_P* and alpha_eff of the master curve fitted together per delta0 on a "
    "u_P/u_P* window common to every delta0, so that the shape may change with delta0 as "
    "it does in 2D (alpha_eff 2.54 to 2.82 in fig5); on synthetic sweeps with that drift "
    "it is the only estimator without a bias beyond its statistical error (-0.016 +- "
    "0.016 against template_window's -0.101, crossing's -0.085; "
    "benchmarks/results/ustar_validation.json); 'definition' only restates c0's exponent")
SYST_RULE = (
    "the estimators " + ", ".join(k for k in SYST_ESTIMATORS if k != PRIMARY) + " against "
    "the primary, each difference in its own spread sqrt(s0^2 + si^2 - 2 rho s0 si) (the "
    "estimators share the data; rho from the validation): those within 2 of it are the "
    "primary's cluster and add their excess sqrt(max(0, d^2 - s_d^2)); those beyond form "
    "other clusters, quoted beside the value and not folded into it; in quadrature the "
    "validation's bound on the primary's own bias")

# fit(curve, mask) -> dict with u_star, u_star_err (and whatever else the fit gives)
WindowFit = Callable[[Curve, np.ndarray], dict]


@dataclass
class Window:
    """The common window [lo, hi] in u_P/u_P* and the fits made on it."""

    lo: float = math.nan
    hi: float = math.nan
    converged: bool = False
    cycle: bool = False
    iterations: int = 0
    fits: dict = field(default_factory=dict)
    masks: dict = field(default_factory=dict)
    reasons: dict = field(default_factory=dict)

    def describe(self) -> dict:
        return {"lo": self.lo, "hi": self.hi, "converged": self.converged,
                "cycle": self.cycle, "iterations": self.iterations}


def _in_window(y: np.ndarray, lo: float, hi: float) -> np.ndarray:
    # the edges are set by some delta0's own extreme points: keep them
    return (y >= lo * (1.0 - 1e-9)) & (y <= hi * (1.0 + 1e-9))


def _draw(active: list[Curve], u_star: dict) -> tuple[float, float, dict]:
    """The window [lo, hi] all active curves cover, and each curve's points inside it."""
    lo = max(float(np.min(c.u_p / u_star[c.key])) for c in active)
    hi = min(float(np.max(c.u_p / u_star[c.key])) for c in active)
    return lo, hi, {c.key: _in_window(c.u_p / u_star[c.key], lo, hi) for c in active}


def _limiting(active: list[Curve], u_star: dict) -> Curve:
    """Of the curves that set the window's edges, the one with the narrowest range."""
    lo_c = max(active, key=lambda c: float(np.min(c.u_p / u_star[c.key])))
    hi_c = min(active, key=lambda c: float(np.max(c.u_p / u_star[c.key])))
    return min((lo_c, hi_c), key=lambda c: float(np.log(c.u_p.max() / c.u_p.min())))


def _fit_all(win: Window, active: list[Curve], fit: WindowFit, masks: dict) -> list[Curve]:
    """Fit every active curve on its mask; returns the curves whose fit worked."""
    win.masks = masks
    win.fits = {c.key: fit(c, masks[c.key]) for c in active}
    failed = [c for c in active if not math.isfinite(win.fits[c.key]["u_star"])]
    win.reasons.update({c.key: "the fit on the window failed" for c in failed})
    return [c for c in active if c not in failed]


def common_window(curves: list[Curve], fit: WindowFit, start: dict, n_min: int) -> Window:
    """Fit every delta0 on the u_P/u_P* range all of them cover, until the window holds.

    The window is [max over delta0 of the smallest y, min of the largest y],
    y = u_P / u_P* with each delta0's current u_P* (``start`` first). While a
    delta0 has fewer than ``n_min`` points inside, the delta0 that limits the
    window (of the two setting its edges, the one with the narrower range) is
    dropped with a reason and the window drawn again. Stops when the points
    inside no longer change (``converged``). On a coarse grid an edge point can
    go in and out for ever (a cycle): then each delta0 keeps the points inside
    in every state of the cycle and is fitted once more on them; ``lo``, ``hi``
    are then the range those points cover in common, and ``converged`` is False.
    """
    win = Window()
    u_star = dict(start)
    active = [c for c in curves if math.isfinite(u_star.get(c.key, math.nan))]
    win.reasons.update({c.key: "no starting u_P*" for c in curves if c not in active})
    history: list[dict] = []
    while active and win.iterations < MAX_WINDOW_ITER:
        win.iterations += 1
        win.lo, win.hi, new = _draw(active, u_star)
        if not win.hi > win.lo:
            win.reasons.update({c.key: "the delta0 have no u_P/u_P* range in common"
                                for c in active})
            active = []
            break
        if any(new[c.key].sum() < n_min for c in active):
            out = _limiting(active, u_star)
            win.reasons[out.key] = (
                f"its u_P/u_P* range limits the common window to [{win.lo:.3g}, {win.hi:.3g}], "
                f"where a delta0 has fewer than {n_min} points")
            active = [c for c in active if c is not out]
            continue
        same = [h for h in history if h.keys() == new.keys()
                and all(np.array_equal(h[k], new[k]) for k in new)]
        if same and same[0] is history[-1]:
            win.converged = True
            break
        if same:
            cycle = history[next(i for i, h in enumerate(history) if h is same[0]):]
            new = {k: np.logical_and.reduce([h[k] for h in cycle]) for k in new}
            win.cycle = True
            win.reasons.update({c.key: f"fewer than {n_min} points stay in the cycling window"
                                for c in active if new[c.key].sum() < n_min})
            active = [c for c in active if new[c.key].sum() >= n_min]
            active = _fit_all(win, active, fit, new)
            if active:
                ys = [c.u_p[new[c.key]] / win.fits[c.key]["u_star"] for c in active]
                win.lo, win.hi = max(y.min() for y in ys), min(y.max() for y in ys)
            break
        history.append(new)
        active = _fit_all(win, active, fit, new)
        u_star.update({c.key: win.fits[c.key]["u_star"] for c in active})
    win.fits = {c.key: win.fits[c.key] for c in active if c.key in win.fits}
    return win


def _entry(description: str) -> dict:
    return {"description": description, "u_star": {}, "u_star_err": {}, "sens_c0": {},
            "fit_err_rel": {}, "reasons": {}}


def _store(entry: dict, curve: Curve, u_star: float, fit_rel: float, sens: float) -> None:
    entry["u_star"][curve.key] = u_star
    entry["fit_err_rel"][curve.key] = fit_rel
    entry["sens_c0"][curve.key] = sens
    entry["u_star_err"][curve.key] = total_error(u_star, fit_rel, sens, curve)


def _null(entry: dict, curve: Curve, reason: str) -> None:
    for k in ("u_star", "u_star_err", "sens_c0", "fit_err_rel"):
        entry[k][curve.key] = math.nan
    entry["reasons"][curve.key] = reason


def definition(curves: list[Curve], r: float) -> dict:
    """u_P* = c0 delta0 / (2R), the error that of c0 in the c0 law."""
    e = _entry("c0 delta0 / (2R) with the measured c0 (theory.crossover_speed's definition)")
    for c in curves:
        us = c.c0 * c.delta0 / (2.0 * r)
        e["u_star"][c.key] = us
        e["fit_err_rel"][c.key] = 0.0
        e["sens_c0"][c.key] = 1.0
        law = c.c0_err_law if math.isfinite(c.c0_err_law) else 0.0
        e["u_star_err"][c.key] = us * law
    return e


def template_window(curves: list[Curve], alpha: float, r: float,
                    start: dict) -> tuple[dict, Window]:
    """The one-parameter template fit on the common window, errors with the c0 sensitivity."""
    def fit(c, mask):
        return fit_ustar(c.u_p[mask], c.mach[mask], alpha, c.delta0, r)

    win = common_window(curves, fit, start, 2)
    e = _entry("chain master curve fitted on a u_P/u_P* window common to every delta0")
    e["window"], e["n_points"] = win.describe(), {}
    for c in curves:
        f = win.fits.get(c.key)
        if f is None:
            _null(e, c, win.reasons.get(c.key, "not fitted"))
            continue
        mask = win.masks[c.key]
        sens = c0_sensitivity(lambda u, m, c=c: fit_ustar(u, m, alpha, c.delta0, r),
                              c.u_p[mask], c.mach[mask])
        _store(e, c, f["u_star"], f["u_star_err"] / f["u_star"], sens)
        e["n_points"][c.key] = int(mask.sum())
    return e, win


def template_shape(curves: list[Curve], alpha: float, r: float, win: Window,
                   start: dict) -> dict:
    """u_P* and alpha_eff per delta0 on the points of template_window's common window.

    The window is template_window's and is not redrawn: this u_P* is tied to
    its own alpha_eff, so its u_P/u_P* is not the same scale across delta0.
    A fit whose alpha_eff ends on a bound is not a measurement (null).
    """
    e = _entry("master curve with u_P* and alpha_eff free per delta0, on template_window's "
               "common window")
    e["alpha_eff"], e["alpha_eff_err"], e["n_points"] = {}, {}, {}
    for c in curves:
        e["alpha_eff"][c.key] = e["alpha_eff_err"][c.key] = math.nan
        mask = win.masks.get(c.key) if c.key in win.fits else None
        if mask is None or mask.sum() < 3:
            _null(e, c, win.reasons.get(c.key, "fewer than 3 points in the common window"))
            continue
        u, m = c.u_p[mask], c.mach[mask]
        f = fit_ustar_shape(u, m, alpha, c.delta0, r, u_start=start.get(c.key))
        if f["at_bound"] or not math.isfinite(f["u_star"]):
            _null(e, c, f"alpha_eff ran to its bound ({f['alpha_eff']:.3g}): the window "
                  "does not separate the shape from the scale")
            continue
        # the refits start at the answer: the shifted minimum is close by
        up, down = c0_refits(
            lambda u, m, c=c, us=f["u_star"]: fit_ustar_shape(u, m, alpha, c.delta0, r,
                                                              u_start=us), u, m)
        sens = math.log(up["u_star"] / down["u_star"]) / (2.0 * C0_STEP)
        _store(e, c, f["u_star"], f["u_star_err"] / f["u_star"], sens)
        # alpha_eff moves with c0 too (it is the curve's shape against M - 1)
        sens_a = (up["alpha_eff"] - down["alpha_eff"]) / (2.0 * C0_STEP)
        norm = c.c0_err_norm if math.isfinite(c.c0_err_norm) else 0.0
        e["alpha_eff"][c.key] = f["alpha_eff"]
        e["alpha_eff_err"][c.key] = math.hypot(f["alpha_eff_err"], sens_a * norm)
        e["n_points"][c.key] = int(mask.sum())
    return e


def template_all(curves: list[Curve], alpha: float, r: float) -> dict:
    """The one-parameter template fit on every point of each delta0."""
    e = _entry("chain master curve fitted to every point of each delta0")
    for c in curves:
        f = fit_ustar(c.u_p, c.mach, alpha, c.delta0, r)
        if not math.isfinite(f["u_star"]):
            _null(e, c, f"{f['n']} usable points")
            continue
        sens = c0_sensitivity(lambda u, m, c=c: fit_ustar(u, m, alpha, c.delta0, r),
                              c.u_p, c.mach)
        _store(e, c, f["u_star"], f["u_star_err"] / f["u_star"], sens)
    return e


def crossing(curves: list[Curve], alpha: float, r: float, m_c: float = CROSSING_MACH) -> dict:
    """u_P* = u_c / y_c, u_c where M first reaches m_c, y_c the template's crossing."""
    e = _entry(f"u_P where M first reaches {m_c}, log-interpolated, over the template's "
               f"own u_P/u_P* at M = {m_c}")
    e["mach_crossing"] = m_c
    e["y_crossing"] = {}
    for c in curves:
        y_c = template_crossing(m_c, alpha, c.delta0, r)
        e["y_crossing"][c.key] = y_c
        x = crossing_speed(c.u_p, c.mach, c.mach_err, m_c)
        if not math.isfinite(x["u_cross"]):
            _null(e, c, x["reason"])
            continue
        _store(e, c, x["u_cross"] / y_c, x["err_rel"], x["sens_c0"])
    return e


def add_exponent(entry: dict, curves: list[Curve]) -> dict:
    """The exponent of u_P* ~ delta0^b over the delta0 this estimator could measure."""
    use = [c for c in curves if math.isfinite(entry["u_star"].get(c.key, math.nan))]
    entry["n"] = len(use)
    fit = power_law([c.delta0 for c in use], [entry["u_star"][c.key] for c in use],
                    [entry["u_star_err"][c.key] for c in use])
    entry["exponent"], entry["exponent_err"] = fit["exponent"], fit["exponent_err"]
    if len(use) < 2:
        entry["exponent_reason"] = f"u_P* measured at {len(use)} delta0, needs 2"
    return entry


def _difference_spread(b0_err: float, name: str, err: float) -> float:
    """The spread of b_name - b_primary for estimators on the same data (rho = CORRELATION)."""
    rho = CORRELATION.get(name, 0.0)
    return math.sqrt(max(b0_err**2 + err**2 - 2.0 * rho * b0_err * err, 0.0))


def systematic(estimators: dict, primary: str = PRIMARY, n_sigma: float = 2.0,
               validation: float = VALIDATION_SYST) -> dict:
    """ustar_exponent_syst and the clusters the estimators fall into.

    For each estimator i of SYST_ESTIMATORS (not the primary) with an
    exponent: d_i = b_i - b_primary and its spread s_d (:func:`_difference_spread`:
    the estimators share points and c0, correlations from the validation),
    ``sigma`` = |d_i| / s_d. Within ``n_sigma`` the estimator is in the
    primary's cluster and adds its excess sqrt(max(0, d_i^2 - s_d^2)); beyond,
    it is in another cluster (``split``), whose exponent is quoted beside the
    primary's, not folded into a symmetric error that would cover whatever
    lies between. syst = the largest in-cluster excess in quadrature with
    ``validation`` (the validated bound on the primary's own bias); ``farthest``
    names the estimator of that excess (None if there is none).
    """
    b0 = estimators[primary]["exponent"]
    s0 = estimators[primary]["exponent_err"]
    s0 = s0 if math.isfinite(s0) else 0.0
    dev = {}
    for k in SYST_ESTIMATORS:
        if k == primary or not math.isfinite(estimators[k]["exponent"]):
            continue
        err = estimators[k]["exponent_err"]
        err = err if math.isfinite(err) else 0.0
        d = estimators[k]["exponent"] - b0
        sd = _difference_spread(s0, k, err)
        dev[k] = {"deviation": d, "exponent_err": err, "difference_err": sd,
                  "sigma": abs(d) / sd if sd > 0 else (0.0 if d == 0 else math.inf)}
    if not math.isfinite(b0):
        return {"syst": math.nan, "farthest": None, "deviations": dev, "clusters": [],
                "split": False, "validation": validation}
    inside = {k: v for k, v in dev.items() if v["sigma"] <= n_sigma}
    for k, v in dev.items():
        v["cluster"] = "primary" if k in inside else "other"
        v["excess"] = math.sqrt(max(0.0, v["deviation"] ** 2 - v["difference_err"] ** 2))
    far = max(inside, key=lambda k: inside[k]["excess"]) if inside else None
    excess = inside[far]["excess"] if far else 0.0
    clusters = [{"estimators": [primary, *inside], "exponents": [b0] + [
        estimators[k]["exponent"] for k in inside]}]
    out = sorted((k for k in dev if k not in inside), key=lambda k: estimators[k]["exponent"])
    for side in (-1, 1):
        names = [k for k in out if side * dev[k]["deviation"] > 0]
        if names:
            clusters.append({"estimators": names,
                             "exponents": [estimators[k]["exponent"] for k in names]})
    return {"syst": math.hypot(excess, validation), "farthest": far, "deviations": dev,
            "clusters": clusters, "split": len(clusters) > 1, "validation": validation}


def estimate(curves: list[Curve], alpha: float, r: float = 0.5) -> dict:
    """Every estimator of :data:`ESTIMATORS`, with its exponent; and the systematic error."""
    est = {"definition": definition(curves, r), "template_all": template_all(curves, alpha, r)}
    est["template_window"], win = template_window(curves, alpha, r,
                                                  est["template_all"]["u_star"])
    est["template_shape"] = template_shape(curves, alpha, r, win,
                                           est["template_window"]["u_star"])
    est["crossing"] = crossing(curves, alpha, r)
    for e in est.values():
        add_exponent(e, curves)
    return {"estimators": est, "systematic": systematic(est)}
