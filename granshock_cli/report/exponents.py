"""The exponents section: u_P* with its statistical and systematic errors and every
estimator beside it, the strong branch against the template's own slope, and c0
in full (power law, corrected law, local slopes, weak-piston cross-check and the
packings' c_longitudinal), all from collapse.json and the runs' packings."""

from __future__ import annotations

import math

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.verdicts import fmt_pm
from granshock_cli.report.data import ReportData, by_delta0
from granshock_cli.report.document import Para, Section, Table

# units as content.UNITS defines them; exponents are pure numbers
SUMMARY_HEAD = ("exponent", "granshock (+- stat +- syst) [-]", "reference [-]",
                "(granshock - reference)/err [sigma]")
ESTIMATOR_HEAD = ("estimator", "b in u_P* ~ delta0^b [-]", "number of delta0",
                  "b - b_primary [-]", "beyond its error [-]", "what it is / why it has none")
C0_HEAD = ("delta0 [d]", "c0 (weak piston) [d/t]", "v_S(u_P -> 0) [d/t]", "ratio [-]",
           "c_longitudinal [d/t]", "c_longitudinal / c0 [-]")


def _num(d: dict | None, key: str) -> float:
    v = (d or {}).get(key)
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else math.nan


def _sigmas(value, err, ref) -> str:
    if not (math.isfinite(value) and math.isfinite(err) and err > 0 and math.isfinite(ref)):
        return ""
    return f"{(value - ref) / err:+.1f}"


def _reference(c: dict, key: str) -> float:
    """The paper's exponent as collapse.json has it, else from the theory at its alpha."""
    ref = _num(c, key + "_theory")
    if math.isfinite(ref):
        return ref
    alpha = float(c.get("alpha") or 2.5)
    return float({"c0_exponent": theory.sound_speed_exponent,
                  "ustar_exponent": theory.crossover_exponent,
                  "strong_exponent": theory.strong_shock_exponent}[key](alpha))


def summary_rows(c: dict) -> list[list[str]]:
    """One row per exponent; u_P*'s distance in stat and syst combined, the strong
    branch against the template's slope on its window and against 1/5."""
    rows = []
    a, a_err = _num(c, "c0_exponent"), _num(c, "c0_exponent_err")
    if math.isfinite(a):
        ref = _reference(c, "c0_exponent")
        rows.append(["c0 ~ delta0^a", fmt_pm(a, a_err), f"{ref:.3f}", _sigmas(a, a_err, ref)])
    b, stat, syst = (_num(c, k) for k in ("ustar_exponent", "ustar_exponent_err",
                                          "ustar_exponent_syst"))
    if math.isfinite(b):
        ref = _reference(c, "ustar_exponent")
        both = math.hypot(*[e for e in (stat, syst) if math.isfinite(e)] or [math.nan])
        rows.append(["u_P* ~ delta0^b", fmt_pm(b, stat, syst), f"{ref:.3f}",
                     _sigmas(b, both, ref) + (" (stat, syst combined)" if math.isfinite(syst)
                                              else "")])
    s, s_err = _num(c, "strong_exponent"), _num(c, "strong_exponent_err")
    if math.isfinite(s):
        tmpl, asym = _num(c, "strong_exponent_template"), _reference(c, "strong_exponent")
        if math.isfinite(tmpl):
            rows.append(["v_S ~ u_P^s (strong shocks)", fmt_pm(s, s_err),
                         f"{tmpl:.3f} (template on the window)", _sigmas(s, s_err, tmpl)])
        rows.append(["" if math.isfinite(tmpl) else "v_S ~ u_P^s (strong shocks)",
                     "" if math.isfinite(tmpl) else fmt_pm(s, s_err), f"{asym:.3f} (asymptote)",
                     _sigmas(s, s_err, asym)])
    h, h_err = _num(c, "strong_delta0_exponent"), _num(c, "strong_delta0_exponent_err")
    if math.isfinite(h):
        tmpl = _num(c, "strong_delta0_template")
        rows.append(["v_S ~ delta0^h at fixed u_P (strong shocks)", fmt_pm(h, h_err),
                     f"{tmpl:.3f} (template on the points)", _sigmas(h, h_err, tmpl)])
        weak = _reference(c, "c0_exponent")
        rows.append(["", "", f"{weak:.3f} (weak shocks, as c0)", _sigmas(h, h_err, weak)])
    return rows


def ustar_line(c: dict) -> Para | None:
    """u_P* ~ delta0^b as value +- stat +- syst with the method named."""
    b, stat, syst = (_num(c, k) for k in ("ustar_exponent", "ustar_exponent_err",
                                          "ustar_exponent_syst"))
    method = c.get("ustar_method") or "?"
    if not math.isfinite(b):
        if "ustar_exponent" not in c:
            return None
        entry = (c.get("ustar_estimators") or {}).get(method) or {}
        why = _estimator_note(entry) if entry else "no estimate"
        return Para([f"u_P* ~ delta0^b: b not measured by {method}, the primary estimator: "
                     f"{why}."])
    ref = _reference(c, "ustar_exponent")
    text = (f"u_P* ~ delta0^b: b = {fmt_pm(b, stat, syst, labels=True)} by {method} "
            f"(paper: {ref:g}). ")
    if math.isfinite(syst):
        far, val = c.get("ustar_syst_farthest"), _num(c, "ustar_syst_validation")
        by = f"set by {far}" if far else "set"
        if math.isfinite(val) and val > 0:
            by += (" and" if far else " by") + (f" the validated bound on {method}'s bias "
                                                f"({val:.3g})")
        text += (f"The systematic error is {syst:.3g}, {by}: "
                 + (c.get("ustar_syst_rule") or "") + ".")
        apart = [cl for cl in (c.get("ustar_syst_clusters") or [])[1:]
                 if cl.get("estimators")]
        if apart:
            text += (" Apart from it, not folded into the error: " + "; ".join(
                ", ".join(f"{n} {x:.3f}" for n, x in zip(cl["estimators"], cl["exponents"],
                                                         strict=False)) for cl in apart)
                     + " (see the estimator table).")
    else:
        text += "No systematic error: fewer than two estimators measured the exponent."
    return Para([text])


def _estimator_note(e: dict) -> str:
    if e.get("exponent_reason"):
        reasons = "; ".join(f"delta0 {k}: {v}" for k, v in (e.get("reasons") or {}).items())
        return e["exponent_reason"] + (f" ({reasons})" if reasons else "")
    note = e.get("description", "")
    if e.get("reasons"):
        note += "; left out: " + "; ".join(f"delta0 {k}: {v}" for k, v in e["reasons"].items())
    return note


def estimator_rows(c: dict) -> list[list[str]]:
    """Every u_P* estimator side by side, the primary first."""
    est = c.get("ustar_estimators") or {}
    primary = c.get("ustar_method")
    dev = c.get("ustar_syst_deviations") or {}
    rows = []
    for name in sorted(est, key=lambda n: (n != primary, n)):
        e = est[name]
        b, b_err = _num(e, "exponent"), _num(e, "exponent_err")
        d = dev.get(name) or {}
        shift = "primary" if name == primary else (
            f"{d['deviation']:+.3f}" if math.isfinite(_num(d, "deviation")) else "")
        excess = f"{d['excess']:.3f}" if math.isfinite(_num(d, "excess")) else (
            "" if name == primary else "not in the syst")
        if d.get("cluster") == "other":
            excess = f"other cluster ({_num(d, 'sigma'):.1f} sigma_d), not in the syst"
        rows.append([name, fmt_pm(b, b_err) if math.isfinite(b) else "none",
                     str(e.get("n", "")), shift, excess, _estimator_note(e)])
    return rows


def strong_line(c: dict) -> Para | None:
    s, s_err = _num(c, "strong_exponent"), _num(c, "strong_exponent_err")
    if not math.isfinite(s):
        return None
    tmpl, asym = _num(c, "strong_exponent_template"), _reference(c, "strong_exponent")
    lo, hi = (c.get("strong_window") or [None, None])[:2]
    window = (f" with u_P/u_P* from {lo:.3g} to {hi:.3g}"
              if isinstance(lo, float) and isinstance(hi, float) else "")
    text = (f"Strong shocks: v_S ~ u_P^s with s = {fmt_pm(s, s_err)} from "
            f"{c.get('strong_points')} points{window}. ")
    if math.isfinite(tmpl):
        text += (f"The chain's master curve on the same points has the apparent slope "
                 f"{tmpl:.3f} ({_sigmas(s, s_err, tmpl)} sigma), the reference for this "
                 "window; ")
    text += (f"the asymptote {asym:g} ({_sigmas(s, s_err, asym)} sigma) is only reached as "
             "u_P/u_P* -> inf.")
    h, h_err = _num(c, "strong_delta0_exponent"), _num(c, "strong_delta0_exponent_err")
    if math.isfinite(h):
        tmpl, weak = _num(c, "strong_delta0_template"), _reference(c, "c0_exponent")
        text += (f" At a fixed u_P the strong branch goes as delta0^h with h = "
                 f"{fmt_pm(h, h_err)} over {c.get('strong_delta0_groups')} delta0 (0 if "
                 f"strong shocks did not feel the precompression at all). The master curve has "
                 f"h = {tmpl:.3f} "
                 f"on the same points ({_sigmas(h, h_err, tmpl)} sigma); weak shocks go as c0, "
                 f"h = {weak:g} ({_sigmas(h, h_err, weak)} sigma).")
    return Para([text])


def _law(fit: dict, free: bool) -> str:
    if not math.isfinite(_num(fit, "B")):
        return "not fitted (" + (fit.get("reason") or "too few delta0") + ")"
    text = f"B = {fmt_pm(fit['B'], fit.get('B_err'))}, C = {fmt_pm(fit['C'], fit.get('C_err'))}"
    if free:
        text = f"a = {fmt_pm(fit.get('exponent'), fit.get('exponent_err'))}, " + text
    chi = _num(fit, "chi2_dof")
    dof = fit.get("dof")
    return text + (f" (chi2/dof = {chi:.3g})" if math.isfinite(chi) else
                   f" ({dof} degrees of freedom: exact through the points)")


def c0_line(c: dict) -> Para | None:
    """The c0 law four ways and the weak-piston cross-check."""
    a = _num(c, "c0_exponent")
    if not math.isfinite(a):
        return None
    slopes = "; ".join(
        f"{s['delta0_lo']:.3g} to {s['delta0_hi']:.3g}: {fmt_pm(s['slope'], s.get('slope_err'))}"
        for s in c.get("c0_local_slopes") or [] if math.isfinite(_num(s, "slope")))
    ratio, ratio_err = _num(c, "c0_weak_ratio"), _num(c, "c0_weak_ratio_err")
    return Para([
        f"c0 ~ delta0^a: pure power law a = {fmt_pm(a, c.get('c0_exponent_err'))}, prefactor "
        f"{fmt_pm(c.get('c0_prefactor'), c.get('c0_prefactor_err'))}. With the delta0^(1/2) "
        "correction of a jammed packing, c0 = B delta0^(1/4) (1 + C delta0^(1/2)): "
        f"{_law(c.get('c0_corrected') or {}, False)}; with the leading exponent free: "
        f"{_law(c.get('c0_corrected_free') or {}, True)}. Local slopes: {slopes or 'none'}. "
        "Weak-piston cross-check (each delta0's slowest runs extrapolated to u_P -> 0 over the "
        f"weak-piston c0, the straight line's bias on the template divided out): "
        f"{fmt_pm(ratio, ratio_err)}."])


def c_longitudinal(data: ReportData) -> dict[float, float]:
    """The packings' c_longitudinal per delta0 (mean over packings), where they have it."""
    out = {}
    for d0, runs in by_delta0(data.disordered).items():
        seen = {}
        for r in runs:
            diag = r.data.packing_diagnostics or {}
            c = diag.get("c_longitudinal")
            if isinstance(c, (int, float)) and math.isfinite(c):
                seen[r.summary.get("packing", r.path.name)] = float(c)
        if seen:
            out[d0] = float(np.mean(list(seen.values())))
    return out


def c0_rows(c: dict, c_long: dict[float, float]) -> list[list[str]]:
    rows = []
    for g in sorted((c.get("per_delta0") or {}).values(), key=lambda g: g["delta0"]):
        w = g.get("c0_weak_limit") or {}
        cl = next((v for d, v in c_long.items() if d and abs(d / g["delta0"] - 1) < 0.02),
                  math.nan)
        rows.append([f"{g['delta0']:.3g}", fmt_pm(g.get("c0"), g.get("c0_err")),
                     fmt_pm(w.get("c0_extrapolated"), w.get("c0_extrapolated_err")),
                     fmt_pm(w.get("ratio"), w.get("ratio_err")) + (
                         f" ({w['reason']})" if w.get("reason") else ""),
                     f"{cl:.4g}" if math.isfinite(cl) else "not in the packing",
                     fmt_pm(cl / g["c0"], cl * _num(g, "c0_err") / g["c0"] ** 2)
                     if math.isfinite(cl) and g.get("c0") else ""])
    return rows


def section(data: ReportData) -> list[Section]:
    """The Exponents section ([] without a collapse)."""
    c = data.collapse or {}
    rows = summary_rows(c)
    if not rows:
        return []
    blocks = [Table(SUMMARY_HEAD, rows)]
    blocks += [p for p in (ustar_line(c),) if p is not None]
    if c.get("ustar_method_reason"):
        blocks.append(Para(["Why this method: " + c["ustar_method_reason"] + "."]))
    est = estimator_rows(c)
    if est:
        blocks.append(Table(ESTIMATOR_HEAD, est, kind="text"))
    blocks += [p for p in (strong_line(c), c0_line(c)) if p is not None]
    c0 = c0_rows(c, c_longitudinal(data))
    if c0:
        blocks.append(Table(C0_HEAD, c0))
    return [Section("Exponents", blocks)]
