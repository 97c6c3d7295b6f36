"""The front's statements, run by run: steady, the state behind it, the jump
conditions, its width (Fig. 7b), asymmetry (Fig. 7c) and roughness (Fig. 10)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from granshock_cli.analysis.paper.common import REGIME_TEXT, n_runs, regime, value_range
from granshock_cli.analysis.stats import mean_error
from granshock_cli.analysis.verdicts import (
    AGREE_SIGMA,
    APPROX_REL,
    Claim,
    Verdict,
    approximately,
    bound,
    consistency,
    finite,
    fmt_pm,
    not_measured,
    number,
    pool,
    present_errors,
    two_sided,
)

# ---- width (Fig. 7b) ----

def _steady_widths(sel):
    """The runs with a steady width and their pooled plateau (value, error)."""
    steady = [r for r in sel if r.get("width_steady") and finite(r.get("width_plateau"))]
    v, e = pool([r["width_plateau"] for r in steady],
                [number(r, "width_plateau_err") for r in steady])
    return steady, v, e


def _bounded_width(sel, direction: str, expected: float, allowance: float):
    """Runs whose width still grows (a lower bound) or shrinks (an upper bound).

    Returns (runs, measured text, verdict, note) or None without such runs.
    The last sub-window's width bounds the steady one: it can show the paper's
    value wrong (differs), never confirm it (not measured).
    """
    runs = [r for r in sel if r.get("width_verdict") == direction
            and finite(r.get("width_late"))]
    if not runs:
        return None
    late, late_err = pool([r["width_late"] for r in runs])
    g = value_range([r.get("width_growth_exponent") for r in runs])
    side, kind = ("upper", "lower") if direction == "growing" else ("lower", "upper")
    limit = expected + allowance if direction == "growing" else expected - allowance
    verdict = bound(late, late_err, limit, side)
    if verdict.agrees is not False:
        verdict = not_measured(f"still {direction} (g = {g})")
    note = (f"{len(runs)} of {n_runs(len(sel))}: the width is still {direction} as t^g, g = {g}; "
            f"the last sub-window's width is a {kind} bound of the steady one")
    return runs, f"{fmt_pm(late, late_err)} d (late, {direction})", verdict, note


def width_claim(runs: Sequence[dict], per_delta0: dict | None, which: str,
                expected: float) -> Claim:
    """Width ~ expected grains in one regime, from widths the analysis could call steady.

    Steady widths (``width_steady``: the plateau of the sub-window widths) are
    compared two-sided with the paper's "~" allowance. Without one, the
    majority of growing or shrinking fronts gives a bound
    (:func:`_bounded_width`); a width whose growth was not resolved is the
    window average, its error the runs' spread and the fit-data difference of
    the width definitions.
    """
    what, where = f"Width ~{expected:g} grains for {which} shocks", "Sec. III.D, Fig. 7b"
    sel = regime(runs, per_delta0, which)
    exp_text, allowance = f"~{expected:g} d", APPROX_REL * expected

    def claim(measured, verdict, note=""):
        return Claim(f"width_{which}", what, where, exp_text, measured, verdict, note)

    if not sel:
        return claim("n/a", not_measured(f"no run with {REGIME_TEXT[which]}"))
    steady, v, e = _steady_widths(sel)
    if steady:
        return claim(fmt_pm(v, e) + " d (steady)", approximately(v, e, expected),
                     f"{len(steady)} of {n_runs(len(sel))} with {REGIME_TEXT[which]} have a "
                     f"steady width; the paper's ~ read as the band +-{APPROX_REL:.0%}")
    open_ = [r for r in sel if r.get("width_verdict") in ("unresolved", "unmeasured")
             and finite(r.get("width"))]
    bounded = [b for b in (_bounded_width(sel, d, expected, allowance)
                           for d in ("growing", "shrinking")) if b is not None]
    if bounded:
        runs_b, text, verdict, note = max(bounded, key=lambda b: len(b[0]))
        if len(runs_b) >= len(open_):
            return claim(text, verdict, note)
    if open_:
        v, stat = pool([r["width"] for r in open_])
        syst = float(np.mean([abs(r["width"] - r["width_data"]) for r in open_
                              if finite(r.get("width_data"))] or [math.nan]))
        sig = math.hypot(*(present_errors(stat, syst) or [math.nan]))
        return claim(fmt_pm(v, stat, syst) + " d", approximately(v, sig, expected),
                     f"{len(open_)} of {n_runs(len(sel))} whose width growth is not resolved: "
                     "the window average (syst: fit against data definition)")
    return claim("n/a", not_measured("no quotable width (every profile fit failed)"))


# ---- asymmetry (Fig. 7c) ----

def _asymmetries(sel) -> tuple[float, float, float]:
    """Mean Q of the runs, the spread of the runs (stat) and the mean |Q_fit - Q_data| (syst).

    The fitted Q and the data's direct integral are two definitions of one
    number; their difference is how far the profile fit can be trusted on Q.
    """
    q = [number(r, "asymmetry") for r in sel]
    v, stat = pool(q)
    diff = [abs(number(r, "asymmetry") - number(r, "asymmetry_data")) for r in sel
            if r.get("asymmetry_source") == "fit3" and finite(r.get("asymmetry_data"))]
    syst = float(np.mean(diff)) if diff else math.nan
    return v, stat, syst


def asymmetry_claims(runs: Sequence[dict], per_delta0: dict | None) -> list[Claim]:
    """Q ~ 1 for weak shocks, Q < 1 for strong ones."""
    out = []
    where = "Sec. III.D, Fig. 7c"
    for which, what, exp_text in (("weak", "Weak shocks are symmetric, Q ~ 1", "~1"),
                                  ("strong", "Strong shocks are asymmetric, Q < 1", "< 1")):
        sel = [r for r in regime(runs, per_delta0, which) if finite(r.get("asymmetry"))]
        if not sel:
            out.append(Claim(f"asymmetry_{which}", what, where, exp_text, "n/a",
                             not_measured(f"no run with {REGIME_TEXT[which]} and a Q")))
            continue
        v, stat, syst = _asymmetries(sel)
        sig = math.hypot(*(present_errors(stat, syst) or [math.nan]))
        verdict = (approximately(v, sig, 1.0) if which == "weak"
                   else bound(v, sig, 1.0, "upper"))
        q_range = value_range([number(r, "asymmetry") for r in sel])
        out.append(Claim(
            f"asymmetry_{which}", what, where, exp_text, fmt_pm(v, stat, syst), verdict,
            f"{n_runs(len(sel))} with {REGIME_TEXT[which]}, Q = {q_range}; "
            "syst: the fitted Q against the data's integral"
            + (f"; the paper's ~ read as the band +-{APPROX_REL:.0%}" if which == "weak"
               else "")))
    return out


# ---- pooled per-run statements ----

def _label(run: dict) -> str:
    return f"delta0 = {number(run, 'delta0'):.3g}, u_P = {number(run, 'piston_speed'):.3g}"


def _worst(runs, values, errs, expected) -> str:
    """The run farthest from ``expected`` in its own errors, as text."""
    k = [abs(v - expected) / e if finite(v) and finite(e) and e > 0 else -1.0
         for v, e in zip(values, errs, strict=True)]
    if not k or max(k) < 0:
        return ""
    i = int(np.argmax(k))
    return f"; farthest run {k[i]:.1f} sigma ({_label(runs[i])})"


def pooled_claim(key: str, statement: str, where: str, runs: Sequence[dict], values, errs,
                 expected: float, expected_text: str, note: str) -> Claim:
    """A statement about every run: the runs' pooled value (:func:`pool`) as the
    measurement, judged by :func:`consistency`, so that runs scattered to both
    sides of the statement cannot average into agreement."""
    values, errs = list(values), list(errs)
    ok = [i for i, v in enumerate(values) if finite(v)]
    if not ok:
        return Claim(key, statement, where, expected_text, "n/a", not_measured("no run has it"))
    runs = [runs[i] for i in ok]
    values, errs = [values[i] for i in ok], [errs[i] for i in ok]
    v, e = pool(values, errs)
    chi2, n, k = consistency(values, errs, expected)
    if n:
        verdict = Verdict(True, "agrees", k) if k <= AGREE_SIGMA else \
            Verdict(False, f"differs by {k:.1f} sigma", k)
        test = f"chi2 = {chi2:.3g} for {n_runs(n)} against {expected:g}, the verdict its p-value"
    else:
        verdict, test = two_sided(v, e, expected), "no run has an error: the mean is judged"
    return Claim(key, statement, where, expected_text, fmt_pm(v, e), verdict,
                 f"{n_runs(len(values))}, weighted mean (error scaled by sqrt(chi2/dof) when they "
                 f"scatter); {test}; {note}" + _worst(runs, values, errs, expected))


def behind_claim(runs: Sequence[dict]) -> Claim:
    """Behind the front the grains move at u_P (Fig. 2b)."""
    u_p = [number(r, "piston_speed") for r in runs]
    return pooled_claim(
        "u_behind", "Behind the front the grains move at u_P", "Sec. III.A, Fig. 2b", runs,
        [number(r, "u_behind") / u for r, u in zip(runs, u_p, strict=True)],
        [number(r, "u_behind_err") / u for r, u in zip(runs, u_p, strict=True)], 1.0,
        "u_behind/u_P = 1", "mass-weighted u of the shocked bins over u_P")


def jump_claims(runs: Sequence[dict]) -> list[Claim]:
    """Mass and momentum jump conditions across the front (Eq. 3, Sec. III.B)."""
    where = "Sec. III.B, Eq. (3)"
    return [
        pooled_claim("mass_jump", "Mass is conserved across the front: rho_S (v_S - u) = "
                     "rho0 v_S", where, runs, [number(r, "mass_residual") for r in runs],
                     [number(r, "mass_residual_err") for r in runs], 0.0, "residual 0",
                     "residual (1 - u/v_S)/(V/V0) - 1 with V/V0 measured against the same "
                     "bins at record 0"),
        pooled_claim("momentum_jump", "Momentum is conserved across the front: sigma_S - "
                     "sigma_0 = rho0 v_S u", where, runs,
                     [number(r, "momentum_residual") for r in runs],
                     [number(r, "momentum_residual_err") for r in runs], 0.0, "residual 0",
                     "residual of the measured normal-stress jump (contact + kinetic) over "
                     "rho0 v_S u"),
    ]


def steady_claim(runs: Sequence[dict]) -> Claim:
    """After the transient the front moves linearly in time (Fig. 2c)."""
    v = [number(r, "v_S") for r in runs]
    n_steady = sum(1 for r in runs if r.get("steady"))
    return pooled_claim(
        "steady_front", "After the transient the front moves at constant speed v_S",
        "Sec. III.A, Fig. 2c", runs,
        [number(r, "steady_drift") / s for r, s in zip(runs, v, strict=True)],
        [number(r, "steady_drift_err") / s for r, s in zip(runs, v, strict=True)], 0.0,
        "drift 0",
        "drift = (slope of the second half of the fit window - the first's)/v_S; "
        f"{n_steady} of {n_runs(len(runs))} steady (drift <= tol x v_S)")


# ---- roughness (Fig. 10) ----

def plateau_error(series, time, t_start: float, t_end: float) -> float:
    """Standard error of the roughness plateau: the late half of the fit window's records.

    The plateau (:func:`granshock_cli.analysis.roughness.plateau`) is the mean of
    that half; its records are correlated, hence :func:`mean_error`.
    series, time ((n_records,)); t_start, t_end: the fit window [t].
    """
    s, t = np.asarray(series, float), np.asarray(time, float)
    idx = np.nonzero((t >= t_start) & (t <= t_end))[0]
    late = idx[len(idx) // 2:]
    return mean_error(s[late]).err if len(late) >= 2 else math.nan


def _less_rough_when_stronger(runs: Sequence[dict]) -> str:
    """At how many delta0 the strongest shock's front is less rough than the weakest's."""
    groups: dict[str, list[dict]] = {}
    for r in runs:
        if finite(r.get("roughness")) and finite(r.get("mach")):
            groups.setdefault(f"{number(r, 'delta0'):.3g}", []).append(r)
    pairs = [(min(g, key=lambda r: r["mach"]), max(g, key=lambda r: r["mach"]))
             for g in groups.values() if len(g) >= 2]
    if not pairs:
        return ""
    n = sum(1 for weak, strong in pairs if strong["roughness"] < weak["roughness"])
    return (f"; the strongest shock is less rough than the weakest at {n} of {len(pairs)} "
            "delta0 (the paper: the more nonlinear, the less rough)")


def roughness_claim(runs: Sequence[dict], limit: float = 6.0) -> Claim:
    """The roughness plateau stays below 5-6 grains (Fig. 10): the roughest run against 6."""
    what, where = "The front roughness plateaus below 5-6 grains", "Sec. III.E, Fig. 10"
    # a front taken on a single strip or column has a roughness of 0 by construction
    sel = [r for r in runs if finite(r.get("roughness")) and r["roughness"] > 0]
    if not sel:
        why = ("no run with a roughness" if not any(finite(r.get("roughness")) for r in runs)
               else "every run's front was taken on a single strip or column (record.strips "
               "1, a box less than two 5 d strips across), so it has no spread to judge")
        return Claim("roughness", what, where, f"< {limit:g} d", "n/a", not_measured(why))
    top = max(sel, key=lambda r: r["roughness"])
    err = number(top, "roughness_err")
    return Claim("roughness", what, where, f"< {limit:g} d",
                 fmt_pm(top["roughness"], err) + " d (largest)",
                 bound(top["roughness"], err, limit, "upper"),
                 f"largest plateau of {n_runs(len(sel))} ({_label(top)}), the upper end of the "
                 "paper's 5-6; error from the late records' correlated scatter"
                 + _less_rough_when_stronger(sel))
