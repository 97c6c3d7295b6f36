"""The exponents of Fig. 5 (c0, u_P*, the strong branch) and Dyakov's stability
(Fig. 9), from the sweep's collapse."""

from __future__ import annotations

import math

from granshock_cli import theory
from granshock_cli.analysis.strong import STRONG_MIN
from granshock_cli.analysis.verdicts import (
    AGREE_SIGMA,
    Claim,
    Verdict,
    finite,
    fmt_pm,
    not_measured,
    number,
    present_errors,
    two_sided,
)

# ---- the exponents (Fig. 5) ----

def c0_claim(collapse: dict) -> Claim:
    """c0 ~ delta0^(1/4) (Fig. 5a inset): the pure power law's exponent."""
    b, err, lead = (number(collapse, k) for k in ("c0_exponent", "c0_exponent_err",
                                                "c0_exponent_theory"))
    corr = collapse.get("c0_corrected") or {}
    slopes = [s["slope"] for s in collapse.get("c0_local_slopes") or [] if finite(s.get("slope"))]
    note = "pure power law over the sweep's delta0, statistical error only"
    if finite(corr.get("B")):
        b_txt, c_txt = fmt_pm(corr["B"], corr.get("B_err")), fmt_pm(corr["C"], corr.get("C_err"))
        note += f"; with the delta0^(1/2) correction (leading 1/4 fixed) B = {b_txt}, C = {c_txt}"
    if slopes:
        note += "; local slopes " + ", ".join(f"{s:.3f}" for s in slopes)
    verdict = two_sided(b, err, lead) if finite(b) else not_measured("c0 at fewer than 2 delta0")
    return Claim("c0_exponent", "c0 ~ delta0^(1/4)", "Sec. III.C, Fig. 5a inset",
                 f"{lead:.3g}" if finite(lead) else "1/4", fmt_pm(b, err), verdict, note)


def _other_clusters(collapse: dict) -> str:
    """The clusters of estimators away from the primary, as text ('' if none)."""
    parts = []
    dev = collapse.get("ustar_syst_deviations") or {}
    for cl in (collapse.get("ustar_syst_clusters") or [])[1:]:
        names = cl.get("estimators") or []
        vals = ", ".join(f"{n} {b:.3f} ({number(dev.get(n), 'sigma'):.1f} sigma)"
                         for n, b in zip(names, cl.get("exponents") or [], strict=False))
        parts.append(vals)
    return "; ".join(parts)


def ustar_claim(collapse: dict) -> Claim:
    """u_P* ~ delta0^(5/4) (Fig. 5b inset), judged on stat and syst in quadrature.

    The syst (:func:`granshock_cli.analysis.ustar_estimators.systematic`) holds
    the spread of the estimators in the primary's cluster and the validated
    bound on its bias; estimators in other clusters are named in the note with
    their distance in the spread of their difference, not folded into the error
    (which would let any primary agree with a paper value between clusters).
    """
    b, stat, syst, lead = (number(collapse, k) for k in (
        "ustar_exponent", "ustar_exponent_err", "ustar_exponent_syst", "ustar_exponent_theory"))
    method = collapse.get("ustar_method") or "?"
    note = (f"method {method}; stat and syst combined in quadrature for the verdict; syst: "
            "the spread of the estimators that agree with it beyond their errors, and the "
            "validated bound on its bias")
    if not finite(syst):
        note = f"method {method}; no systematic error (fewer than two estimators measured it)"
    others = _other_clusters(collapse)
    if others:
        note += ("; estimators apart from it (not in the syst; the distance in the spread of "
                 f"each difference): {others}")
    errs = present_errors(stat, syst)
    err = math.hypot(*errs) if errs else math.nan
    verdict = (two_sided(b, err, lead) if finite(b)
               else not_measured("u_P* at fewer than 2 delta0"))
    return Claim("ustar_exponent", "u_P* ~ delta0^(5/4)", "Sec. III.C, Fig. 5b inset",
                 f"{lead:.3g}" if finite(lead) else "5/4",
                 fmt_pm(b, stat, syst, labels=True), verdict, note)


def strong_claims(collapse: dict) -> list[Claim]:
    """v_S ~ u_P^(1/5) for strong shocks: against the template on the same window, and 1/5."""
    s, err = number(collapse, "strong_exponent"), number(collapse, "strong_exponent_err")
    tmpl = number(collapse, "strong_exponent_template")
    asym = number(collapse, "strong_exponent_theory")
    win = collapse.get("strong_window") or [math.nan, math.nan]
    n = collapse.get("strong_points") or 0
    where = "Sec. III.C, Fig. 5b"
    if not finite(s):
        why = (f"{n} points with u_P/u_P* >= {STRONG_MIN:g}: a common slope with one offset "
               "per delta0 needs two points more than the delta0 it spans")
        return [Claim("strong_exponent", "v_S ~ u_P^(1/5) for strong shocks", where, "1/5",
                      "n/a", not_measured(why))]
    span = (f"{n} points, u_P/u_P* {win[0]:.3g} to {win[1]:.3g}"
            if all(finite(w) for w in win) else f"{n} points")
    return [
        Claim("strong_exponent_template", "v_S ~ u_P^(1/5) for strong shocks: the chain's "
              "master curve on the same points", where, f"{tmpl:.3f} (template slope)",
              fmt_pm(s, err), two_sided(s, err, tmpl),
              f"common slope of log v_S on log u_P, {span}; the template's apparent slope "
              "there is the reference (1/5 is only reached as u_P/u_P* -> inf)"),
        Claim("strong_exponent_asymptote", "v_S ~ u_P^(1/5) for strong shocks: the asymptote",
              where, f"{asym:.3g}", fmt_pm(s, err), two_sided(s, err, asym),
              f"the same slope against the asymptotic exponent ({span})"),
    ]


def strong_delta0_claim(collapse: dict) -> Claim:
    """Strong shocks do not feel the precompression: at a fixed u_P the strong
    branch's v_S ~ delta0^h with h the master curve's own (-> 0), while weak
    shocks go as c0 ~ delta0^(1/4).

    The verdict can say no: h away from the template's differs (a weak-like
    1/4 among them); an error too large to tell the template's h from the weak
    branch's 1/4 is not measured, since agreeing with both would say nothing.
    """
    h, err = number(collapse, "strong_delta0_exponent"), number(collapse,
                                                                "strong_delta0_exponent_err")
    tmpl, weak = number(collapse, "strong_delta0_template"), number(collapse,
                                                                    "c0_exponent_theory")
    weak = weak if finite(weak) else theory.sound_speed_exponent(collapse.get("alpha") or 2.5)
    what = ("Strong shocks do not feel the precompression: v_S at a fixed u_P independent of "
            "delta0 (delta >> delta0), unlike c0 ~ delta0^(1/4)")
    where = "Sec. III.C (the strong-shock scaling)"
    n_d0 = collapse.get("strong_delta0_groups") or 0
    if not finite(h):
        why = (f"strong points (u_P/u_P* >= {STRONG_MIN:g}) at {n_d0} delta0: h needs them at "
               "two delta0 or more, and four points")
        return Claim("strong_delta0", what, where, "0", "n/a", not_measured(why))
    note = (f"h in log v_S = s log u_P + h log delta0 + const over the strong points of "
            f"{n_d0} delta0; the reference is the master curve's h on the same points "
            f"({tmpl:.3f}: 1/4 - (5/4) x its apparent slope, -> 0 as u_P/u_P* -> inf); "
            f"weak shocks would give {weak:g} ({abs(h - weak) / err:.1f} sigma away)"
            if finite(err) and err > 0 else "")
    if not (finite(err) and abs(weak - tmpl) > AGREE_SIGMA * err):
        return Claim("strong_delta0", what, where, f"{tmpl:.3f} (template)", fmt_pm(h, err),
                     not_measured(f"the error of h ({fmt_pm(h, err)}) cannot tell the "
                                  f"template's {tmpl:.3f} from the weak branch's {weak:g}"),
                     note)
    return Claim("strong_delta0", what, where, f"{tmpl:.3f} (template)", fmt_pm(h, err),
                 two_sided(h, err, tmpl), note)


def dyakov_claim(collapse: dict) -> Claim:
    """All shocks stable (Fig. 9), judged on the measured Hugoniot: every point's
    L = j^2 dV/dP farther than the rule's sigmas inside both bounds (stable), or
    beyond one (unstable), or neither (unresolved: stability not shown)."""
    stable = collapse.get("dyakov_stable")
    verdict = collapse.get("dyakov_verdict")
    margin = number(collapse, "dyakov_margin")
    n_sig = number(collapse, "dyakov_sigma")
    bad = collapse.get("dyakov_unstable_points") or []
    unresolved = collapse.get("dyakov_unresolved_points") or []
    where, what = "Sec. III.E, Fig. 9", "Shocks are stable (Dyakov: -1 < j^2 dV/dP < 1 + 2 M_S)"
    note = (f"L from the measured Hugoniot (V/V0 and the stress jump of the runs), errors by "
            f"bootstrap; a point is stable more than {n_sig:g} sigma inside both bounds, "
            f"unstable more than {n_sig:g} sigma beyond one; smallest margin {margin:+.2f} "
            "sigma")
    if stable is None:
        return Claim("dyakov", what, where, "stable", "n/a",
                     not_measured("no delta0 with the 3 u_P a finite difference needs"))
    theory_ok = collapse.get("dyakov_stable_theory")
    if theory_ok is not None:
        note += f"; on the fitted template: {'stable' if theory_ok else 'unstable'}"
    if stable:
        return Claim("dyakov", what, where, "stable", f"stable, margin {margin:+.2f} sigma",
                     Verdict(True, "agrees", margin), note)
    if bad:
        kinds = sorted({p.get("violation", "") for p in bad} - {""})
        return Claim("dyakov", what, where, "stable",
                     f"{len(bad)} unstable point{'s' if len(bad) != 1 else ''}",
                     Verdict(False, f"differs ({', '.join(kinds) or 'a bound'})", margin), note)
    n = len(unresolved)
    shown = f"{n} point{'s' if n != 1 else ''} neither shown stable nor unstable"
    return Claim("dyakov", what, where, "stable", shown if n else str(verdict or "unresolved"),
                 not_measured(f"stability not resolved at {shown} (the weakest pistons: L "
                              "within the errors of the bound -1 of a linear wave)"), note)
