"""report.html (self-contained page, figures beside it) and report.md."""

from __future__ import annotations

import html
import math

from granshock_cli import theory
from granshock_cli.report.data import ReportData, by_delta0

PAPER = {"c0_exponent": ("c0 ~ delta0^a", theory.sound_speed_exponent(2.5)),
         "ustar_exponent": ("u_P* ~ delta0^b", theory.crossover_exponent(2.5)),
         "strong_exponent": ("v_S ~ u_P^s (strong shocks)", theory.strong_shock_exponent(2.5))}

RUN_COLUMNS = (("delta0", "delta0 [d]"), ("piston_speed", "u_P"), ("speed_ratio", "u_P/u_P*"),
               ("v_S", "v_S"), ("v_S_err", "err"), ("mach", "M"), ("width", "width [d]"),
               ("asymmetry", "Q"), ("roughness", "rough. [d]"), ("u_behind", "u behind"),
               ("mass_residual", "mass res."), ("momentum_residual", "mom. res."),
               ("energy_balance_error", "energy err."), ("steady", "steady"),
               ("wall_seconds", "s"))


def _f(v, digits=4):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if not math.isfinite(v):
            return ""
        return f"{v:.{digits}g}"
    return str(v)


def fit_rows(data: ReportData) -> list[list[str]]:
    c = data.collapse or {}
    rows = []
    for key, (what, paper) in PAPER.items():
        if c.get(key) is None:
            continue
        err = _f(c.get(key + "_err"), 2) or "n/a"
        rows.append([what, f"{c[key]:.3f} +- {err}", f"{paper:.3f}",
                     f"{(c[key] - paper) / c[key + '_err']:+.1f}" if c.get(key + "_err") else ""])
    return rows


def delta_rows(data: ReportData) -> list[list[str]]:
    out = []
    per = (data.collapse or {}).get("per_delta0", {}).values()
    for g in sorted(per, key=lambda g: g["delta0"]):
        out.append([_f(g["delta0"], 3), _f(g["c0"]), _f(g.get("c0_err"), 2), _f(g["u_star"]),
                    _f(g.get("u_star_theory")), _f(g.get("collapse_residual"), 2),
                    _f(g.get("dyakov", {}).get("stable"))])
    return out


def run_rows(data: ReportData) -> list[list[str]]:
    rows = []
    for _, runs in by_delta0(data.runs).items():
        for r in runs:
            rows.append([_f(r.summary.get(k)) for k, _ in RUN_COLUMNS])
    return rows


def warnings(data: ReportData) -> list[str]:
    out = []
    for r in data.runs:
        if r.summary.get("steady") is False:
            out.append(f"not steady: {r.path.name} (delta0 = {_f(r.get('delta0'), 3)}, u_P = "
                       f"{_f(r.get('piston_speed'), 3)}): the two halves of the fit window "
                       "disagree; its v_S is less reliable")
        e = r.summary.get("energy_balance_error")
        if e is not None and e > 1e-3:
            out.append(f"energy balance error {e:.2g} in {r.path.name}")
    refused = [f for f in data.failed if f["status"] == "refused"]
    for f in data.failed:
        if f["status"] == "refused":
            continue
        out.append(f"{f['status']}: {_point(f)}: {f.get('error', '')}")
    if refused:
        out.append(f"{len(refused)} grid points refused before running: the 1D theory predicts "
                   "a shocked overlap above integration.max_overlap (Hertz contacts need "
                   "overlaps small against the radius): " + "; ".join(_point(f) for f in refused))
    return out


def _point(f: dict) -> str:
    return ", ".join(f"{k} = {_f(v, 3)}" for k, v in f.items()
                     if k not in ("run_id", "status", "error"))


def _table(head, rows) -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _md_table(head, rows) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines)


CSS = """
body{font-family:system-ui,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em} h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;
margin-top:1.8em} figure{margin:1.2em 0} figure img{max-width:100%;height:auto;
border:1px solid #eee} figcaption{font-size:.9em;color:#444} table{border-collapse:collapse;
font-size:.82em;margin:.6em 0} td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f3f3f3} .warn{color:#8a4b00} .skip{color:#777;font-style:italic}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.8em}
"""


def write(data: ReportData, figs, out) -> tuple[str, str]:
    """Write report.html and report.md in ``out``; returns their paths."""
    prov = data.provenance()
    fits = fit_rows(data)
    deltas = delta_rows(data)
    runs = run_rows(data)
    warns = warnings(data)
    fit_head = ["fit", "granshock", "paper", "(granshock - paper)/err"]
    d_head = ["delta0", "c0", "err", "u_P* (fit)", "u_P* (theory)", "collapse rms", "Dyakov stable"]
    run_head = [h for _, h in RUN_COLUMNS]

    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>granshock report</title><style>{CSS}</style></head><body>",
             "<h1>granshock report</h1>",
             "<p>Piston-compression shocks in jammed granular packings, measured against "
             "L. R. Gomez, A. M. Turner and V. Vitelli, <i>Uniform shock waves in disordered "
             "granular matter</i>, Phys. Rev. E 86, 041302 (2012).</p>",
             "<h2>Provenance</h2><ul>"]
    parts += [f"<li>input: <code>{html.escape(s)}</code></li>" for s in data.sources]
    parts += [f"<li>{html.escape(k)}: <code>{html.escape(v)}</code></li>" for k, v in prov.items()]
    parts.append(f"<li>runs: {len(data.runs)} finished, {len(data.failed)} failed or "
                 "refused</li></ul>")
    if fits:
        parts += ["<h2>Exponents</h2>", _table(fit_head, fits)]
    if deltas:
        parts += ["<h2>Per overlap</h2>", _table(d_head, deltas)]
    parts.append("<h2>Warnings</h2>")
    parts.append("<ul>" + "".join(f"<li class=\"warn\">{html.escape(w)}</li>" for w in warns)
                 + "</ul>" if warns else "<p>None: every run finished, steady.</p>")
    parts.append("<h2>Figures</h2>")
    for fg in figs:
        if fg.skipped:
            parts.append(f"<p class=\"skip\">{html.escape(fg.title)}: skipped ("
                         f"{html.escape(fg.skipped)}).</p>")
            continue
        png = next(f for f in fg.files if f.endswith(".png")).split("/")[-1]
        pdf = next(f for f in fg.files if f.endswith(".pdf")).split("/")[-1]
        parts.append(f"<figure id=\"{fg.name}\"><img src=\"{png}\" alt=\"{html.escape(fg.title)}"
                     f"\"><figcaption><b>{html.escape(fg.title)}.</b> {html.escape(fg.caption)} "
                     f"(<a href=\"{pdf}\">PDF</a>)</figcaption></figure>")
    parts += ["<h2>Runs</h2>", _table(run_head, runs)]
    for src, cfg in data.sweep_configs.items():
        parts.append(f"<h2>Sweep config: {html.escape(src)}</h2><pre>{html.escape(cfg)}</pre>")
    parts.append("</body></html>\n")
    html_path = f"{out}/report.html"
    with open(html_path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(parts))

    md = ["# granshock report", "",
          "Piston-compression shocks in jammed granular packings, against Gomez, Turner & "
          "Vitelli, PRE 86, 041302 (2012).", "", "## Provenance", ""]
    md += [f"- input: `{s}`" for s in data.sources]
    md += [f"- {k}: `{v}`" for k, v in prov.items()]
    md += [f"- runs: {len(data.runs)} finished, {len(data.failed)} failed or refused", ""]
    if fits:
        md += ["## Exponents", "", _md_table(fit_head, fits), ""]
    if deltas:
        md += ["## Per overlap", "", _md_table(d_head, deltas), ""]
    md += ["## Warnings", ""] + ([f"- {w}" for w in warns] or ["None."]) + ["", "## Figures", ""]
    for fg in figs:
        if fg.skipped:
            md.append(f"*{fg.title}: skipped ({fg.skipped}).*\n")
        else:
            png = next(f for f in fg.files if f.endswith(".png")).split("/")[-1]
            md += [f"![{fg.title}]({png})", "", f"**{fg.title}.** {fg.caption}", ""]
    md += ["## Runs", "", _md_table(run_head, runs), ""]
    md_path = f"{out}/report.md"
    with open(md_path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(md))
    return html_path, md_path
