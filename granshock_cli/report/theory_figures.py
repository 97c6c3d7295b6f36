"""Figures of App. B's theory at the conditions of the runs: Fig. 11 (the effective
potential W(delta, v_S)) and Fig. 12 (the steady solutions of the wave equation,
beside a measured co-moving profile).

The theory is the 1D Hertz chain's (:mod:`granshock_cli.theory`) on the run's own
chain parameters (R, m, eps) and contact exponent. A disordered packing's c0 is
not the chain's (about 0.63 of it), so the theory is drawn at the run's delta0 and
at its measured Mach number M = v_S/c0, i.e. at v_S = M c0 of the chain: the
comparison the master curve of Fig. 5b makes. Without a run, a stated default
(:data:`DELTA0`, :data:`DEFAULT_MACHS`) is drawn instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli import theory
from granshock_cli.report import style
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R

DELTA0 = 1e-3  # [d] the default when no run is loaded
DEFAULT_MACHS = (1.1, 1.3, 1.6, 2.0)  # v_S/c0 of the default Fig. 11
DEFAULT_MACH = 1.3  # v_S/c0 of the default Fig. 12
MIN_MACH = 1.001  # a steady shock of the theory needs v_S > c0; closer is not resolved


@dataclass(frozen=True)
class Condition:
    """One state the theory is drawn at, and what the run measured there.

    delta0 [d], mach [-] (v_S/c0); delta_s, delta_s_err [d]: the measured mean overlap
    behind the front (nan without a run); label: how the legend names it.
    """

    delta0: float
    mach: float
    delta_s: float = math.nan
    delta_s_err: float = math.nan
    label: str = ""


@dataclass(frozen=True)
class Chain:
    """The chain the theory runs on: R [d], m [mass], eps [E* d^(1/2)], alpha."""

    R: float = DEFAULT_R
    m: float = DEFAULT_MASS
    eps: float = DEFAULT_EPS
    alpha: float = 2.5

    def kw(self) -> dict:
        return {"alpha": self.alpha, "R": self.R, "m": self.m, "eps": self.eps}

    def c0(self, delta0: float) -> float:
        return float(theory.sound_speed(delta0, **self.kw()))


def default_conditions() -> tuple[Condition, ...]:
    """Fig. 11's default states: :data:`DELTA0` at :data:`DEFAULT_MACHS`."""
    return tuple(Condition(DELTA0, m) for m in DEFAULT_MACHS)


def plot_potential(conditions=None, chain=Chain(), ax=None):
    """W(delta, v_S) at v_S = M c0 for each condition (one delta0), normalised by its
    depth |W(delta_S)| so that weak and strong shocks share one axis: delta0 is a
    maximum (W = 0), delta_S the minimum (-1, filled dot), the solitary wave's peak
    delta_sol the next zero (open dot); a measured delta_S is marked on its curve
    (square, with its error). delta/delta0 on a log axis. Without ``conditions``, the
    default ones (:func:`default_conditions`)."""
    _, ax = style.new_axes(ax)
    conditions = conditions or default_conditions()
    kw = chain.kw()
    d0 = conditions[0].delta0
    sol = [float(theory.solitary_overlap(c.mach * chain.c0(d0), d0, **kw)) for c in conditions]
    hi = 1.6 * max(sol) / d0
    x = np.geomspace(0.5, hi, 600)
    n = len(conditions)
    for i, (c, d_sol) in enumerate(zip(conditions, sol, strict=True)):
        v = c.mach * chain.c0(d0)
        d_s = float(theory.overlap_from_shock_speed(v, d0, **kw))
        depth = abs(float(theory.effective_potential(d_s, v, d0, **kw)))
        colour = style.CMAP(0.1 + 0.8 * i / max(n - 1, 1))
        ax.plot(x, theory.effective_potential(x * d0, v, d0, **kw) / depth, color=colour,
                label=c.label or rf"$v_S = {c.mach:.3g}\,c_0$")
        ax.plot([d_s / d0], [-1.0], "o", color=colour, ms=5)
        ax.plot([d_sol / d0], [0.0], "o", mfc="white", color=colour, ms=5)
        if math.isfinite(c.delta_s):
            w = float(theory.effective_potential(c.delta_s, v, d0, **kw)) / depth
            ax.errorbar([c.delta_s / d0], [w], xerr=[c.delta_s_err / d0]
                        if math.isfinite(c.delta_s_err) else None, fmt="s", mfc="none",
                        color=colour, ms=7, elinewidth=0.8)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xscale("log")
    ax.set_ylim(-1.4, 1.6)
    ax.set_xlabel(r"$\delta / \delta_0$")
    ax.set_ylabel(r"$W(\delta, v_S)\, /\, |W(\delta_S, v_S)|$")
    ax.plot([], [], "o", color="0.4", ls="none", label=r"$\delta_S$ (minimum of $W$)")
    ax.plot([], [], "o", color="0.4", mfc="white", ls="none",
            label=r"$\delta_{\rm sol}$ ($W = 0$)")
    if any(math.isfinite(c.delta_s) for c in conditions):
        ax.plot([], [], "s", color="0.4", mfc="none", ls="none", label=r"$\delta_S$ measured")
    # beside the axes: the steep walls of the weak shocks' wells fill the upper left
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    ax.set_title(style.fmt_delta(d0))
    return ax


FRICTIONS = ((0.3, "C0", "oscillatory"), (2.0, "C3", "monotonic"))  # eta / eta_c, colour


def plot_steady_solutions(condition=None, chain=Chain(), ax=None):
    """delta(t~)/delta0 at v_S = M c0: the solitary wave (no friction) and the shocks
    with friction below (0.3 eta_c, oscillatory) and above (2 eta_c, monotonic) the
    critical viscosity, all settling at the minimum delta_S of W. Without
    ``condition``: :data:`DELTA0` at :data:`DEFAULT_MACH`."""
    _, ax = style.new_axes(ax)
    condition = condition or Condition(DELTA0, DEFAULT_MACH)
    kw = chain.kw()
    d0 = condition.delta0
    v = condition.mach * chain.c0(d0)
    eta_c = float(theory.critical_viscosity(v, d0, **kw))
    sol = theory.steady_profile(v, d0, 0.0, **kw)
    ax.plot(sol.t, sol.delta / d0, "k-", label="no friction: solitary wave")
    for f, colour, kind in FRICTIONS:
        s = theory.steady_profile(v, d0, f * eta_c, t_span=(0.0, 6.0 * sol.t[-1]), **kw)
        ax.plot(s.t, s.delta / d0, color=colour, label=rf"$\eta = {f}\,\eta_c$: {kind} shock")
    ax.axhline(theory.overlap_from_shock_speed(v, d0, **kw) / d0, color="0.5", ls=":", lw=1,
               label=r"$\delta_S$ (minimum of $W$)")
    if math.isfinite(condition.delta_s):
        ax.axhline(condition.delta_s / d0, color="0.2", ls="--", lw=1,
                   label=r"$\delta_S$ measured")
    ax.set_xlabel(r"$\tilde t = t - x / v_S\ [d\,\sqrt{\rho/E^*}]$")
    ax.set_ylabel(r"$\delta / \delta_0$")
    ax.legend(fontsize=7)
    ax.set_title(rf"$v_S = {condition.mach:.3g}\,c_0$, " + style.fmt_delta(d0))
    return ax


def steady_front(condition, eta: float, chain=Chain()):
    """The theory's steady shock at ``condition`` with friction ``eta`` [1/t] as
    (X [d], u/u_S): x = -v_S t~ in the chain (its grains 2R apart), shifted so that
    u = u_S/2 at X = 0, as the measured profiles are centred."""
    kw = chain.kw()
    v = condition.mach * chain.c0(condition.delta0)
    s = theory.steady_profile(v, condition.delta0, eta, **kw)
    u = s.u / s.u[-1]
    half = float(np.interp(0.5, u, s.t)) if np.all(np.diff(u) >= 0) else \
        float(s.t[np.argmax(u >= 0.5)])
    return -v * (s.t - half), u


def plot_profile_vs_theory(run, condition, eta: float, chain=Chain(), ax=None):
    """A run's co-moving mean profile u/u_P against X = x - x_front beside the theory's
    steady shock u/u_S at the run's delta0 and Mach number with friction ``eta``."""
    _, ax = style.new_axes(ax)
    prof = (run.data.analysis or {}).get("profile") or {}
    X = np.array(prof.get("X", []), float)
    u = np.array([np.nan if v is None else v for v in prof.get("u", [])], float)
    ax.plot(X, u / run.get("piston_speed"), ".", ms=3, color="0.35",
            label=rf"run: $M = {condition.mach:.3g}$ (co-moving average)")
    xt, ut = steady_front(condition, eta, chain)
    eta_c = float(theory.critical_viscosity(condition.mach * chain.c0(condition.delta0),
                                            condition.delta0, **chain.kw()))
    ratio = "" if abs(eta / eta_c - 1) < 1e-6 else f"{eta / eta_c:.2g}\\,"
    ax.plot(xt, ut, "C3-", label=rf"chain theory, $\eta = {ratio}\eta_c$")
    w = run.get("width")
    span = 10.0 * (w if math.isfinite(w) and w > 0 else 10.0)
    ax.set_xlim(-span, 0.6 * span)
    ax.set_xlabel(r"$X = x - x_{\rm front}\ [d]$")
    ax.set_ylabel(r"$u/u_P$ (run), $u/u_S$ (theory)")
    ax.legend(fontsize=7, loc="upper right")
    return ax
