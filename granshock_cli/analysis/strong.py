"""The strong-shock branch v_S ~ u_P^s, measured and as the template has it on the same points.

The asymptotic exponent (alpha - 2)/alpha (1/5 for Hertz) is only reached for
u_P/u_P* -> inf; on the points a sweep has (u_P/u_P* from 10 to a few hundred)
the master curve's own apparent slope is 0.17-0.19. So the measured slope is
compared with the slope the same fit gives on the template at the same
u_P/u_P* (``strong_exponent_template``), beside the asymptote.

Strong shocks do not feel the precompression (the sonic vacuum, delta >>
delta0: v_S depends on u_P alone), while c0 ~ delta0^(1/4) does: at a fixed u_P
the strong branch's v_S ~ delta0^h with h -> 0, against 1/4 for weak shocks
(van den Wildenberg et al., PRL 111, 218003 (2013), saw it in 3D).
:func:`strong_delta0_exponent` measures h on the strong points of every delta0
at once; :func:`strong_delta0_template` is the master curve's own h on the same
points (small, not zero: 1/4 - (5/4) times its apparent slope there).
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory

STRONG_MIN = 10.0  # u_P / u_P* above which a shock counts as strong


def _strong_points(groups):
    """(log u_P, log v_S, group index, u_P/u_P*) of the strong points of every group
    (u_P, v_S, u_P*, ...): u_P/u_P* >= STRONG_MIN and a finite positive v_S."""
    cols = [[], [], [], []]
    for g, (u_p, v_s, u_star, *_) in enumerate(groups):
        u_p, v_s = np.asarray(u_p, float), np.asarray(v_s, float)
        ok = (u_p / u_star >= STRONG_MIN) & (v_s > 0) & np.isfinite(v_s)
        for col, vals in zip(cols, (np.log(u_p[ok]), np.log(v_s[ok]), np.full(ok.sum(), g),
                                    u_p[ok] / u_star), strict=True):
            col.append(vals)
    return [np.concatenate(c) if c else np.array([]) for c in cols]


def strong_exponent(groups: list[tuple[np.ndarray, np.ndarray, float]]) -> dict:
    """Common slope of log v_S vs log u_P over the strong points of every group.

    groups: (u_P, v_S, u_P*) per delta0. Each group gets its own intercept.
    y_min, y_max: the range of u_P/u_P* of the points used.
    """
    x, y, gi, ratios = _strong_points(groups)
    gi = gi.astype(int)
    groups_used = np.unique(gi)
    out = {"exponent": math.nan, "exponent_err": math.nan, "n": len(x),
           "min_ratio": STRONG_MIN, "y_min": math.nan, "y_max": math.nan}
    if len(x) < len(groups_used) + 2:
        return out
    cols = [x] + [(gi == g).astype(float) for g in groups_used]
    a_mat = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(a_mat, y, rcond=None)
    res = y - a_mat @ coef
    dof = max(len(x) - a_mat.shape[1], 1)
    cov = np.linalg.pinv(a_mat.T @ a_mat) * float(res @ res) / dof
    out.update(exponent=float(coef[0]), exponent_err=float(math.sqrt(cov[0, 0])),
               y_min=float(ratios.min()), y_max=float(ratios.max()))
    return out


def template_groups(groups: list[tuple[np.ndarray, float, float]], alpha: float,
                    r: float = 0.5) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """(u_P, M(u_P/u_P*), u_P*, delta0) per group (u_P, u_P*, delta0): the master curve
    on the sweep's points, for the ``*_template`` references."""
    return [(np.asarray(u, float),
             theory.master_curve(np.asarray(u, float) / us, alpha=alpha, delta0=d0, R=r),
             us, d0) for u, us, d0 in groups]


def strong_exponent_template(tmpl: list[tuple[np.ndarray, np.ndarray, float, float]]) -> dict:
    """The slope :func:`strong_exponent` finds on the master curve at the same points.

    tmpl: :func:`template_groups`; v_S is the template's M(u_P/u_P*) (c0 drops
    out with the intercepts). No noise, so no error.
    """
    out = strong_exponent(tmpl)
    return {"exponent": out["exponent"], "n": out["n"]}


def strong_delta0_exponent(groups: list[tuple[np.ndarray, np.ndarray, float, float]]) -> dict:
    """h in log v_S = s log u_P + h log delta0 + const over the strong points.

    groups: (u_P, v_S, u_P*, delta0) per delta0. One intercept for all, so h
    carries how the strong branches of different delta0 sit relative to each
    other at the same u_P. Needs strong points at two delta0 or more and one
    point more than the three coefficients.
    """
    x, y, gi, _ = _strong_points(groups)
    ld = np.log([g[3] for g in groups])[gi.astype(int)] if len(x) else np.array([])
    n_groups = len(np.unique(gi))
    out = {"exponent": math.nan, "exponent_err": math.nan, "slope": math.nan,
           "n": len(x), "n_delta0": n_groups}
    if n_groups < 2 or len(x) < 4:
        return out
    a_mat = np.column_stack([x, ld, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(a_mat, y, rcond=None)
    res = y - a_mat @ coef
    cov = np.linalg.pinv(a_mat.T @ a_mat) * float(res @ res) / (len(x) - 3)
    out.update(exponent=float(coef[1]), exponent_err=float(math.sqrt(cov[1, 1])),
               slope=float(coef[0]))
    return out


def strong_delta0_template(tmpl: list[tuple[np.ndarray, np.ndarray, float, float]],
                           alpha: float) -> dict:
    """The h of :func:`strong_delta0_exponent` on the master curve at the same points.

    tmpl: :func:`template_groups`; v_S = delta0^a M(u_P/u_P*) with a the c0
    exponent (alpha - 2)/2 (c0's prefactor cancels in h). No noise.
    """
    a = theory.sound_speed_exponent(alpha)
    out = strong_delta0_exponent([(u, d0**a * m, us, d0) for u, m, us, d0 in tmpl])
    return {"exponent": out["exponent"], "n": out["n"]}
