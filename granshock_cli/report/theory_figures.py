"""Figures of the theory alone: Fig. 11 (W(delta, v_S)) and Fig. 12 (solitary
and shock solutions of the Appendix B ODE)."""

from __future__ import annotations

import numpy as np

from granshock_cli import theory
from granshock_cli.report import style

DELTA0 = 1e-3


def plot_potential(delta0=DELTA0, ratios=(0.8, 1.0, 1.2, 1.5), ax=None):
    """W(delta, v_S) for several v_S / c0: delta0 turns from a minimum into a maximum."""
    _, ax = style.new_axes(ax)
    c0 = float(theory.sound_speed(delta0))
    d_max = max(float(theory.overlap_from_shock_speed(max(ratios) * c0, delta0)), 3 * delta0)
    d = np.linspace(0.0, 1.4 * d_max, 400)
    for i, q in enumerate(ratios):
        w = theory.effective_potential(d, q * c0, delta0)
        ax.plot(d / delta0, w, color=style.CMAP(0.1 + 0.8 * i / (len(ratios) - 1)),
                label=rf"$v_S/c_0 = {q}$")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\delta / \delta_0$")
    ax.set_ylabel(r"$W(\delta, v_S)\ [d^2/t^2]$")
    ax.legend(fontsize=8)
    ax.set_title(rf"$\delta_0 = {delta0:g}$")
    return ax


def plot_steady_solutions(delta0=DELTA0, ratio=1.3, ax=None):
    """delta(t~): a solitary wave (no friction) and shocks below and above eta_c."""
    _, ax = style.new_axes(ax)
    c0 = float(theory.sound_speed(delta0))
    v = ratio * c0
    eta_c = float(theory.critical_viscosity(v, delta0))
    sol = theory.steady_profile(v, delta0, 0.0)
    ax.plot(sol.t, sol.delta / delta0, "k-", label="no friction: solitary wave")
    for f, colour in ((0.3, "C0"), (2.0, "C3")):
        s = theory.steady_profile(v, delta0, f * eta_c, t_span=(0.0, 6.0 * sol.t[-1]))
        kind = "oscillatory" if f < 1 else "monotonic"
        ax.plot(s.t, s.delta / delta0, color=colour,
                label=rf"$\eta = {f}\,\eta_c$: {kind} shock")
    ax.axhline(theory.overlap_from_shock_speed(v, delta0) / delta0, color="0.5", ls=":", lw=1,
               label=r"$\delta_S$ (minimum of $W$)")
    ax.set_xlabel(r"$\tilde t = t - x / v_S$")
    ax.set_ylabel(r"$\delta / \delta_0$")
    ax.legend(fontsize=7)
    ax.set_title(rf"$v_S = {ratio}\,c_0$, $\delta_0 = {delta0:g}$")
    return ax
