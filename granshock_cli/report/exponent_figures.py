"""Figures of the exponents across delta0: c0 (the laws, the local slopes, the
weak-piston cross-check, c_longitudinal) and u_P* (its ratio to c0 delta0 / 2R
by every estimator, and the template's alpha_eff), all from collapse.json."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.ticker import NullFormatter

from granshock_cli.report import style

MARKERS = {"definition": "D", "template_all": "v", "template_window": "o",
           "template_shape": "s", "crossing": "^"}


def _groups(collapse):
    return sorted((collapse or {}).get("per_delta0", {}).values(), key=lambda g: g["delta0"])


def _arr(values):
    return np.array([math.nan if v is None else v for v in values], float)


def _log_delta0(ax, d) -> None:
    """A log delta0 axis over the sweep's delta0, set explicitly: with every value of a
    panel missing matplotlib could not choose log limits from the data."""
    d = d[np.isfinite(d) & (d > 0)]
    ax.set_xscale("log")
    if len(d):
        ax.set_xlim(d.min() / 1.5, d.max() * 1.5)
    ax.xaxis.set_minor_formatter(NullFormatter())  # within a decade they run into each other
    ax.set_xlabel(style.DELTA0)


def _missing(ax, values, why: str) -> None:
    """Say on the panel that it has no point, and why."""
    if not np.isfinite(values).any():
        ax.text(0.5, 0.75, why, transform=ax.transAxes, ha="center", va="center", fontsize=8,
                wrap=True, bbox={"facecolor": "white", "edgecolor": "0.7"})


def plot_c0(collapse, c_long=None, ax=None):
    """c0 / delta0^(1/4) against delta0 (flat for the leading law): the weak-piston c0,
    v_S extrapolated to u_P -> 0 and the packings' c_longitudinal, with the pure power
    law and the corrected law. Compensated so that a few per cent show."""
    _, ax = style.new_axes(ax)
    gs = _groups(collapse)
    lead = float(collapse.get("c0_exponent_theory") or 0.25)
    d = _arr([g["delta0"] for g in gs])
    comp = d**lead
    ax.errorbar(d, _arr([g.get("c0") for g in gs]) / comp,
                yerr=_arr([g.get("c0_err") for g in gs]) / comp, fmt="o", color="k", ms=5,
                label="weak-piston c0")
    weak = [g.get("c0_weak_limit") or {} for g in gs]
    ax.errorbar(d * 1.05, _arr([w.get("c0_extrapolated") for w in weak]) / comp,
                yerr=_arr([w.get("c0_extrapolated_err") for w in weak]) / comp, fmt="^",
                mfc="none", color="C0", ms=5, label=r"$v_S(u_P \to 0)$ of the sweep")
    if c_long:
        dl = np.array(sorted(c_long))
        ax.plot(dl / 1.05, [c_long[x] / x**lead for x in dl], "s", mfc="none", color="C2",
                ms=6, label=r"$c_{\rm long} = \sqrt{(B+G)/\rho}$ (packing)")
    dd = np.geomspace(d.min() / 1.5, d.max() * 1.5, 100)
    c = collapse
    if c.get("c0_prefactor") and c.get("c0_exponent") is not None:
        ax.plot(dd, c["c0_prefactor"] * dd ** (c["c0_exponent"] - lead), "-", color="C3", lw=1,
                label=rf"$\propto \delta_0^{{{c['c0_exponent']:.3f}}}$ (pure power law)")
    corr = c.get("c0_corrected") or {}
    if corr.get("B") is not None and corr.get("C") is not None:
        ax.plot(dd, corr["B"] * (1 + corr["C"] * dd ** corr.get("correction_exponent", 0.5)),
                "--", color="0.3", lw=1, label=r"$B\,\delta_0^{1/4}(1 + C\,\delta_0^{1/2})$")
    _log_delta0(ax, d)
    ax.set_ylabel(rf"$c_0 / \delta_0^{{{lead:g}}}$")
    ax.legend(fontsize=7, loc="upper left")
    return ax


def plot_c0_slopes(collapse, ax=None):
    """dlog c0 / dlog delta0 between neighbouring delta0, with the leading 1/4 and
    the corrected law's own local slope."""
    _, ax = style.new_axes(ax)
    slopes = [s for s in collapse.get("c0_local_slopes") or [] if s.get("slope") is not None]
    if slopes:
        mid = np.sqrt(_arr([s["delta0_lo"] for s in slopes]) * _arr([s["delta0_hi"]
                                                                     for s in slopes]))
        ax.errorbar(mid, _arr([s["slope"] for s in slopes]),
                    yerr=_arr([s.get("slope_err") for s in slopes]), fmt="o", color="k", ms=5,
                    label="local slope of the data")
    d = _arr([g["delta0"] for g in _groups(collapse)])
    dd = np.geomspace(d.min(), d.max(), 100) if len(d) else np.array([1e-4, 1e-2])
    lead = float(collapse.get("c0_exponent_theory") or 0.25)
    ax.axhline(lead, color="C3", lw=1, label=rf"leading exponent {lead:g}")
    corr = collapse.get("c0_corrected") or {}
    if corr.get("C") is not None:
        x = corr["C"] * dd ** corr.get("correction_exponent", 0.5)
        ax.plot(dd, lead + corr.get("correction_exponent", 0.5) * x / (1 + x), "--",
                color="0.3", lw=1, label="corrected law")
    a = collapse.get("c0_exponent")
    if a is not None:
        ax.axhline(a, color="C0", lw=1, ls=":", label=rf"pure power law {a:.3f}")
    _log_delta0(ax, d)
    ax.set_ylabel(r"$d\ln c_0 / d\ln \delta_0$")
    ax.legend(fontsize=7)
    return ax


def estimator_ratios(collapse) -> dict[str, np.ndarray]:
    """u_P* / (c0 delta0 / 2R) per delta0 (sorted) of every estimator but the primary
    and the definition (1 by construction), as drawn open in the u_P* figure."""
    items = sorted((collapse.get("per_delta0") or {}).items(), key=lambda kv: kv[1]["delta0"])
    keys = [k for k, _ in items]
    est = collapse.get("ustar_estimators") or {}
    definition = (est.get("definition") or {}).get("u_star") or {}
    others = [n for n in est if n not in (collapse.get("ustar_method"), "definition")]
    return {name: np.array([_ratio(est[name].get("u_star", {}).get(k), definition.get(k))
                            for k in keys], float) for name in others}


def has_ustar_ratio(collapse) -> bool:
    """Whether the u_P* ratio panel has a point: the primary's or another estimator's."""
    primary = _arr([g.get("ustar_over_c0_delta0") for g in _groups(collapse)])
    return bool(np.isfinite(primary).any()
                or any(np.isfinite(r).any() for r in estimator_ratios(collapse).values()))


def has_alpha_eff(collapse) -> bool:
    return bool(np.isfinite(_arr([g.get("alpha_eff") for g in _groups(collapse)])).any())


def alpha_eff_reason(collapse) -> str:
    """Why template_shape fitted no alpha_eff, as the estimator says."""
    reasons = ((collapse.get("ustar_estimators") or {}).get("template_shape") or {}).get(
        "reasons") or {}
    return next(iter(reasons.values()), "template_shape fitted no delta0")


def plot_ustar_ratio(collapse, ax=None):
    """u_P* / (c0 delta0 / 2R) against delta0: the primary estimator with its errors
    (filled), the others as open symbols; 1 is the chain's u_P*."""
    _, ax = style.new_axes(ax)
    gs = _groups(collapse)
    d = _arr([g["delta0"] for g in gs])
    primary = collapse.get("ustar_method")
    # u_P* / (c0 delta0 / 2R) of an estimator is its u_P* over the definition's; the
    # definition is 1 by construction; the primary is drawn below with its errors
    others = estimator_ratios(collapse)
    for i, (name, ratio) in enumerate(others.items()):
        if not np.isfinite(ratio).any():
            continue  # it measured no delta0: the Exponents section says why
        shift = 1.0 + 0.06 * (i - (len(others) - 1) / 2)  # side by side, not on top
        ax.plot(d * shift, ratio, MARKERS.get(name, "x"), mfc="none", ms=6, alpha=0.8,
                label=name)
    ax.errorbar(d, _arr([g.get("ustar_over_c0_delta0") for g in gs]),
                yerr=_arr([g.get("ustar_over_c0_delta0_err") for g in gs]), fmt="o",
                color="k", ms=6, label=f"{primary} (primary)", zorder=3)
    ax.axhline(1.0, color="0.5", lw=1, ls="--", label=r"chain: $u_P^* = c_0\delta_0/2R$")
    _missing(ax, _arr([g.get("ustar_over_c0_delta0") for g in gs]),
             f"no u_P* from {primary}: see the Exponents section")
    _log_delta0(ax, d)
    ax.set_ylabel(r"$u_P^* / (c_0\,\delta_0 / 2R)$")
    ax.legend(fontsize=7)
    return ax


def _ratio(u_star, definition) -> float:
    ok = all(isinstance(v, (int, float)) and math.isfinite(v) for v in (u_star, definition))
    return u_star / definition if ok and definition else math.nan


def plot_alpha_eff(collapse, ax=None):
    """The effective contact exponent of the master curve fitted per delta0, with errors."""
    _, ax = style.new_axes(ax)
    gs = _groups(collapse)
    d, a = _arr([g["delta0"] for g in gs]), _arr([g.get("alpha_eff") for g in gs])
    ok = np.isfinite(a)
    ax.errorbar(d[ok], a[ok], yerr=_arr([g.get("alpha_eff_err") for g in gs])[ok], fmt="s",
                color="k", ms=5, label=r"$\alpha_{\rm eff}$ (template_shape)")
    alpha = float(collapse.get("alpha") or 2.5)
    ax.axhline(alpha, color="C3", lw=1, label=rf"contact law $\alpha = {alpha:g}$")
    _missing(ax, a, "no alpha_eff: " + alpha_eff_reason(collapse))
    _log_delta0(ax, d)
    ax.set_ylabel(r"$\alpha_{\rm eff}$")
    ax.legend(fontsize=7)
    return ax
