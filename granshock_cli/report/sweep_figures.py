"""Figures across runs: Fig. 5 (speed and master curve), Fig. 7 (width and
asymmetry), Fig. 8 (Hugoniot), Fig. 9 (Dyakov)."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import NullFormatter

from granshock_cli import theory
from granshock_cli.report import style
from granshock_cli.report.data import by_delta0


def _groups(runs):
    return {d: rs for d, rs in by_delta0(runs).items() if d > 0}


def plot_speed(runs, collapse, ax=None):
    """Fig. 5a: v_S against u_P per delta0, the theory with the fitted c0, u_P*;
    inset: c0 against delta0 with the delta0^(1/4) line."""
    _, ax = style.new_axes(ax)
    groups = _groups(runs)
    colours = style.Delta0Colours(list(groups))
    per = (collapse or {}).get("per_delta0", {})
    alpha = (collapse or {}).get("alpha", 2.5)
    for d0, rs in groups.items():
        u = np.array([r.get("piston_speed") for r in rs])
        v = np.array([r.get("v_S") for r in rs])
        e = np.array([r.get("v_S_err", 0.0) for r in rs])
        ax.errorbar(u, v, yerr=e, fmt="o", color=colours(d0), label=style.fmt_delta(d0), ms=4)
        g = next((g for g in per.values() if abs(g["delta0"] / d0 - 1) < 0.02), None)
        if g and g.get("u_star"):
            uu = np.geomspace(u.min() / 2, u.max() * 2, 200)
            ax.plot(uu, g["c0"] * theory.master_curve(uu / g["u_star"], alpha=alpha,
                                                       delta0=g["delta0"]),
                    color=colours(d0), lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(style.U_P)
    ax.set_ylabel(style.V_S)
    ax.legend(loc="upper left", fontsize=7)
    if per:
        _inset_power_law(ax, per, "c0", theory.sound_speed_exponent(alpha), r"$c_0$")
    return ax


def _inset_power_law(ax, per, key, exponent, title):
    """Inset: ``key`` per delta0 with the theory's power law through the middle point."""
    ins = ax.inset_axes([0.62, 0.1, 0.34, 0.34])
    d = np.array([g["delta0"] for g in per.values()])
    y = np.array([g[key] for g in per.values()])
    ins.loglog(d, y, "o", color="k", ms=3)
    dd = np.geomspace(d.min() / 2, d.max() * 2, 50)
    mid = len(d) // 2
    frac = {0.25: "1/4", 1.25: "5/4"}.get(round(exponent, 6), f"{exponent:.3g}")
    ins.loglog(dd, y[mid] * (dd / d[mid]) ** exponent, "-", color="C3", lw=1,
               label=rf"$\delta_0^{{{frac}}}$")
    ins.set_xlabel(r"$\delta_0$", fontsize=8)
    ins.set_title(title, fontsize=8)
    ins.yaxis.set_minor_formatter(NullFormatter())  # minor labels ran into the main axes
    ins.tick_params(labelsize=7)
    ins.legend(fontsize=7)


def plot_collapse(runs, collapse, ax=None):
    """Fig. 5b: M = v_S / c0 against u_P / u_P*, the theory's master curve and
    the u_P^(1/5) line; inset: u_P* against delta0 with delta0^(5/4)."""
    _, ax = style.new_axes(ax)
    per = (collapse or {}).get("per_delta0", {})
    alpha = (collapse or {}).get("alpha", 2.5)
    colours = style.Delta0Colours([g["delta0"] for g in per.values()])
    ymin, ymax = np.inf, 0.0
    for g in sorted(per.values(), key=lambda g: g["delta0"]):
        if not g.get("u_star"):
            continue
        y = np.array(g["u_p"]) / g["u_star"]
        ax.plot(y, g["mach"], "o", color=colours(g["delta0"]), ms=4,
                label=style.fmt_delta(g["delta0"]))
        ymin, ymax = min(ymin, y.min()), max(ymax, y.max())
    if ymax > 0:
        yy = np.geomspace(ymin / 3, ymax * 3, 300)
        ax.plot(yy, theory.master_curve(yy, alpha=alpha), "k-", lw=1.2, label="theory (Sec. IV)")
        k = theory.strong_shock_exponent(alpha)
        strong = yy[yy > 3]
        if len(strong):
            ax.plot(strong, theory.master_curve_strong_limit(strong[-1], alpha=alpha)
                    * (strong / strong[-1]) ** k, "k--", lw=1,
                    label=r"$\propto u_P^{1/5}$" if alpha == 2.5 else rf"$\propto u_P^{{{k:.3g}}}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$u_P / u_P^*$")
    ax.set_ylabel(r"$M = v_S / c_0$")
    ax.legend(loc="upper left", fontsize=7)
    if per:
        _inset_power_law(ax, per, "u_star", theory.crossover_exponent(alpha), r"$u_P^*$")
    return ax


def plot_shape_vs_mach(runs, key="width", ax=None):
    """Fig. 7: shock width (in diameters) or asymmetry Q against Mach number."""
    _, ax = style.new_axes(ax)
    groups = _groups(runs)
    colours = style.Delta0Colours(list(groups))
    for d0, rs in groups.items():
        m = np.array([r.get("mach") for r in rs])
        y = np.array([r.get(key) for r in rs])
        ax.plot(m, y, "o", color=colours(d0), label=style.fmt_delta(d0), ms=4)
    ax.set_xlabel(r"$M = v_S / c_0$")
    ax.set_ylabel(r"$\Delta\ [d]$" if key == "width" else r"$Q$")
    if key == "width":
        ax.set_yscale("log")
    ax.legend(fontsize=7)
    return ax


def plot_hugoniot(runs, ax=None):
    """Fig. 8: the Hugoniot in the P-V plane from the jump conditions (filled) and
    from the measured shocked states (open), with the Rayleigh lines."""
    _, ax = style.new_axes(ax)
    groups = _groups(runs)
    colours = style.Delta0Colours(list(groups))
    for d0, rs in groups.items():
        u = np.array([r.get("piston_speed") for r in rs])
        v = np.array([r.get("v_S") for r in rs])
        rho0 = np.array([r.get("rho0") for r in rs])
        p0 = np.array([r.get("sigma_xx0", r.get("P0")) for r in rs])  # normal stress ahead
        hug = theory.hugoniot(u, v, rho0, p0)
        col = colours(d0)
        ax.plot(hug.volume_ratio, hug.pressure, "o-", color=col, ms=4, label=style.fmt_delta(d0))
        meas_v = rho0 / np.array([r.get("rho_S") for r in rs])
        meas_p = np.array([r.get("sigma_xx_S") + r.get("kinetic_xx_S", 0.0) for r in rs])
        ax.plot(meas_v, meas_p, "o", mfc="none", color=col, ms=6)
        for vv, pp, p00 in zip(hug.volume_ratio, hug.pressure, p0, strict=True):
            ax.plot([1.0, vv], [p00, pp], "-", color=col, lw=0.5, alpha=0.5)
    ax.set_yscale("log")
    ax.set_xlabel(r"$V / V_0$")
    ax.set_ylabel(r"$P\ [E^*]$ (normal stress $\sigma_{xx}$)")
    ax.legend(fontsize=7, title="filled: jump conditions; open: measured", title_fontsize=7)
    return ax


def plot_dyakov(collapse, ax=None):
    """Fig. 9: Dyakov's diagram, L = j^2 dV/dP against the Mach number behind the
    front, with the stability bounds -1 < L < 1 + 2 M_S."""
    _, ax = style.new_axes(ax)
    per = (collapse or {}).get("per_delta0", {})
    colours = style.Delta0Colours([g["delta0"] for g in per.values()])
    mmax = 1.0
    for g in per.values():
        dy = g.get("dyakov")
        if not dy:
            continue
        m = np.array(dy["mach_behind"])
        ax.plot(m, dy["L"], "o", color=colours(g["delta0"]), ms=4,
                label=style.fmt_delta(g["delta0"]))
        ax.plot(m, dy["L_data"], "x", color=colours(g["delta0"]), ms=4, alpha=0.6)
        mmax = max(mmax, float(np.nanmax(m)))
    mm = np.linspace(0, 1.2 * mmax, 50)
    ax.fill_between(mm, -1.0, 1.0 + 2.0 * mm, color="C2", alpha=0.12, label="stable")
    ax.plot(mm, 1.0 + 2.0 * mm, "k-", lw=1)
    ax.axhline(-1.0, color="k", lw=1)
    ax.set_xlim(0, 1.2 * mmax)
    ax.set_ylim(-2.0, 3.0)
    ax.set_xlabel(r"$M_S$ (behind the front)")
    ax.set_ylabel(r"$L = j^2\, dV/dP$")
    ax.text(0.03, 0.04, "splitting", transform=ax.transAxes, fontsize=8)
    ax.text(0.03, 0.92, "corrugation", transform=ax.transAxes, fontsize=8)
    ax.legend(fontsize=7, loc="center right", title="o: fit, x: data", title_fontsize=7)
    return ax
