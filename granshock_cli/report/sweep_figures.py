"""Figures across runs: Fig. 5 (speed and master curve), Fig. 7 (width and
asymmetry), Fig. 8 (Hugoniot), Fig. 9 (Dyakov)."""

from __future__ import annotations

import math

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


# where the insets of Fig. 5 may go (axes fractions): lower right first
# (high enough above the bottom that the inset's x label clears the panel's tick labels)
INSET_PLACES = ((0.62, 0.13, 0.34, 0.32), (0.66, 0.13, 0.3, 0.27), (0.62, 0.58, 0.34, 0.34),
                (0.14, 0.3, 0.3, 0.3))
INSET_ROOM = (0.66, 0.13, 0.3, 0.27)  # cleared by extending the y range when all are taken


def _inset_power_law(ax, per, key, exponent, title):
    """Inset: ``key`` per delta0 with the theory's power law through the middle point,
    on the first place of :data:`INSET_PLACES` where it covers none of the panel's
    points and curves; failing all, the y range is extended downwards to make room
    in the lower right."""
    ins = style.free_inset(ax, INSET_PLACES, room=INSET_ROOM)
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


# Fig. 7: how each width and Q was measured
SOURCE_MARKER = {"fit3": "o", "data": "s"}


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def shape_point(run, key: str) -> tuple[float, float, str, bool]:
    """(value, error, source, steady) of one run's width or asymmetry for Fig. 7.

    A steady width is the plateau of the sub-window widths with its error; any
    other is the fit window's mean width, no error. Q's error bar is the
    difference between the fitted Q and the data's own integral.
    """
    s = run.summary
    steady = bool(s.get("width_steady"))
    if key == "width":
        if steady and _finite(s.get("width_plateau")):
            return s["width_plateau"], run.get("width_plateau_err"), \
                s.get("width_source", "fit3"), True
        return run.get("width"), math.nan, s.get("width_source", "fit3"), False
    q, q_data = run.get("asymmetry"), run.get("asymmetry_data")
    source = s.get("asymmetry_source", "fit3")
    err = abs(q - q_data) if source == "fit3" and _finite(q_data) else math.nan
    return q, err, source, steady


def plot_shape_vs_mach(runs, key="width", ax=None):
    """Fig. 7: shock width (in diameters) or asymmetry Q against Mach number.

    Colour: delta0; symbol: how the value was measured (circle: 3-term fit,
    square: the data directly); filled: a steady width, open: a width still
    changing over the run (its value is the fit window's mean).
    """
    _, ax = style.new_axes(ax)
    groups = _groups(runs)
    colours = style.Delta0Colours(list(groups))
    sources, steadiness = set(), set()
    for d0, rs in groups.items():
        col = colours(d0)
        for r in rs:
            y, err, source, steady = shape_point(r, key)
            sources.add(source)
            steadiness.add(steady)
            ax.errorbar([r.get("mach")], [y], yerr=[err] if _finite(err) else None,
                        fmt=SOURCE_MARKER.get(source, "x"), color=col, ms=5,
                        mfc=col if steady else "none", elinewidth=0.8)
        ax.plot([], [], "o", color=col, label=style.fmt_delta(d0), ms=4)
    # the key names only the kinds of points drawn
    if "fit3" in sources:
        ax.plot([], [], "o", color="0.4", mfc="none", ls="none", label="3-term fit")
    if "data" in sources:
        ax.plot([], [], "s", color="0.4", mfc="none", ls="none", label="data")
    if True in steadiness:
        ax.plot([], [], "o", color="0.4", ls="none", label="steady width")
    ax.set_xlabel(r"$M = v_S / c_0$")
    ax.set_ylabel(r"$\Delta\ [d]$" if key == "width" else r"$Q$")
    if key == "width":
        ax.set_yscale("log")
    title = ("open: still changing" if False in steadiness else "") if key == "width" \
        else "bar: fit against data"
    ax.legend(fontsize=7, title=title or None, title_fontsize=7)
    return ax


def hugoniot_points(rs) -> dict:
    """Measured and jump-condition states of some runs, with errors (Fig. 8).

    Measured: V/V0 against the same bins at record 0 and the normal stress
    sigma_xx0 + sigma_jump (contact + kinetic); jump conditions: V/V0 = 1 - u_P/v_S
    and sigma_xx0 + rho0 u_P v_S. Run files from before these keys: the jump
    states from theory.hugoniot and the measured rho0/rho_S, sigma_xx_S, no errors.
    """
    def col(key):
        return np.array([r.get(key) for r in rs], float)

    p0 = col("sigma_xx0")
    p0 = np.where(np.isfinite(p0), p0, col("P0"))
    if all("V_over_V0" in r.summary for r in rs):
        return {"p0": p0, "v_jump": col("V_over_V0_jump"), "v_jump_err": col("V_over_V0_jump_err"),
                "dp_jump": col("sigma_jump_rh"), "dp_jump_err": col("sigma_jump_rh_err"),
                "v_meas": col("V_over_V0"), "v_meas_err": col("V_over_V0_err"),
                "dp_meas": col("sigma_jump"), "dp_meas_err": col("sigma_jump_err")}
    hug = theory.hugoniot(col("piston_speed"), col("v_S"), col("rho0"), p0)
    nan = np.full(len(rs), np.nan)
    return {"p0": p0, "v_jump": hug.volume_ratio, "v_jump_err": nan,
            "dp_jump": hug.pressure - p0, "dp_jump_err": nan,
            "v_meas": col("rho0") / col("rho_S"), "v_meas_err": nan,
            "dp_meas": col("sigma_xx_S") + np.nan_to_num(col("kinetic_xx_S")) - p0,
            "dp_meas_err": nan}


def plot_hugoniot(runs, ax=None, compression=False):
    """Fig. 8: the Hugoniot from the jump conditions (filled) and from the measured
    shocked states (open), with error bars; in the P-V plane with the Rayleigh
    lines, or (``compression``) as P - P0 against 1 - V/V0 on log axes, where
    the weak shocks' errors can be seen."""
    _, ax = style.new_axes(ax)
    groups = _groups(runs)
    colours = style.Delta0Colours(list(groups))
    points = {d0: hugoniot_points(rs) for d0, rs in groups.items()}
    for d0, h in points.items():
        col = colours(d0)
        if compression:
            x_j, x_m, y_j, y_m = 1 - h["v_jump"], 1 - h["v_meas"], h["dp_jump"], h["dp_meas"]
        else:
            x_j, x_m = h["v_jump"], h["v_meas"]
            y_j, y_m = h["p0"] + h["dp_jump"], h["p0"] + h["dp_meas"]
            for vv, pp, p00 in zip(x_j, y_j, h["p0"], strict=True):
                ax.plot([1.0, vv], [p00, pp], "-", color=col, lw=0.5, alpha=0.5)
        ax.errorbar(x_j, y_j, xerr=h["v_jump_err"], yerr=h["dp_jump_err"], fmt="o-", color=col,
                    ms=4, lw=1, elinewidth=0.8, label=style.fmt_delta(d0))
        ax.errorbar(x_m, y_m, xerr=h["v_meas_err"], yerr=h["dp_meas_err"], fmt="o", mfc="none",
                    color=col, ms=7, elinewidth=0.8)
    ax.set_yscale("log")
    if compression:
        # a weak shock's measured V/V0 can come out above 1 within its error: such points
        # fall off the log axis, and with none left matplotlib could not place one
        if any(np.nanmax(1 - h[k], initial=-1.0) > 0 for h in points.values()
               for k in ("v_meas", "v_jump")):
            ax.set_xscale("log")
        ax.set_xlabel(r"$1 - V / V_0$")
        ax.set_ylabel(r"$P - P_0\ [E^*]$ (normal stress)")
    else:
        ax.set_xlabel(r"$V / V_0$")
        ax.set_ylabel(r"$P\ [E^*]$ (normal stress $\sigma_{xx}$)")
    ax.legend(fontsize=7, title="filled: jump conditions; open: measured", title_fontsize=7)
    return ax


def plot_dyakov(collapse, ax=None):
    """Fig. 9: Dyakov's diagram, L = j^2 dV/dP against the Mach number behind the
    front, with the stability bounds -1 < L < 1 + 2 M_S: the data's L with its
    error bars; the points the 3-sigma rule calls unstable circled in red, those it
    can call neither stable nor unstable (unresolved) in grey."""
    _, ax = style.new_axes(ax)
    per = (collapse or {}).get("per_delta0", {})
    colours = style.Delta0Colours([g["delta0"] for g in per.values()])
    mmax, marked = 1.0, set()
    for g in per.values():
        dy = g.get("dyakov")
        if not dy:
            continue
        col = colours(g["delta0"])
        m = np.array(dy["mach_behind"], float)
        ax.plot(m, np.array(dy["L"], float), "o", color=col, ms=4, mfc="none",
                label=style.fmt_delta(g["delta0"]))
        ax.errorbar(m, np.array(dy["L_data"], float),
                    yerr=np.array(dy.get("L_data_err") or [np.nan] * len(m), float), fmt="x",
                    color=col, ms=5, elinewidth=0.8)
        verdicts = np.array(dy.get("point_verdict") or
                            ["stable" if s else "unstable"
                             for s in (dy.get("stable_points") or [True] * len(m))])
        l_data = np.array(dy["L_data"], float)
        for kind, colour in (("unstable", "red"), ("unresolved", "0.5")):
            sel = verdicts == kind
            if sel.any():
                ax.plot(m[sel], l_data[sel], "o", ms=12, mfc="none", mec=colour, mew=1.5,
                        label=None if kind in marked else f"{kind} (3-sigma rule)")
                marked.add(kind)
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
    ax.legend(fontsize=7, loc="center right", title="o: template, x: data", title_fontsize=7)
    _dyakov_zoom(ax, per, colours)
    return ax


# where the zoom of Fig. 9 may go: between the two bounds on the left, else above
DYAKOV_ZOOM_PLACES = ((0.1, 0.31, 0.4, 0.2), (0.1, 0.45, 0.42, 0.36), (0.55, 0.1, 0.4, 0.3))


def _dyakov_zoom(ax, per, colours):
    """An inset on the data's points, where their error bars can be seen."""
    pts = [(np.array(g["dyakov"]["mach_behind"], float), np.array(g["dyakov"]["L_data"], float),
            np.array(g["dyakov"].get("L_data_err") or [np.nan] * len(g["dyakov"]["L_data"]),
                     float), g["delta0"]) for g in per.values() if g.get("dyakov")]
    if not pts:
        return
    m = np.concatenate([p[0] for p in pts])
    lo = np.concatenate([p[1] - np.nan_to_num(p[2]) for p in pts])
    hi = np.concatenate([p[1] + np.nan_to_num(p[2]) for p in pts])
    if not (np.isfinite(m).any() and np.isfinite(lo).any()):
        return
    ins = style.free_inset(ax, DYAKOV_ZOOM_PLACES)
    for mach, lpar, err, d0 in pts:
        ins.errorbar(mach, lpar, yerr=err, fmt="x", color=colours(d0), ms=4, elinewidth=0.8)
    pad_m = 0.05 * max(np.nanmax(m) - np.nanmin(m), 0.1)
    pad_l = 0.1 * max(np.nanmax(hi) - np.nanmin(lo), 0.1)
    ins.set_xlim(np.nanmin(m) - pad_m, np.nanmax(m) + pad_m)
    ins.set_ylim(min(np.nanmin(lo) - pad_l, -1.05), np.nanmax(hi) + pad_l)
    ins.axhline(-1.0, color="k", lw=1)
    ins.tick_params(labelsize=7)
    ins.set_title("data with errors", fontsize=7)
