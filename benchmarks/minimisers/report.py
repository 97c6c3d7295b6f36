"""Verdicts, medians over seeds and the markdown table of the minimiser benchmark.

The issue's criterion for "the same minimum" as the default candidate's on the
same snapshot: both tolerances met (as the harness measures them) and the
candidate believes it converged, the mean network overlap within
DELTA0_TOL (relative), and the contact and rattler counts within their seed
scatter (the sample standard deviation over seeds of the default's minima at
the same N, delta0 and level). With fewer than two seeds there is no scatter,
and a candidate that passes the rest has verdict None ("?").
"""

from __future__ import annotations

import statistics
from collections import defaultdict

DELTA0_TOL = 1e-4


def _group(rec: dict) -> tuple:
    return rec["n"], rec.get("dim", 2), rec["delta0"], rec["level"]


def seed_scatter(rows: list[dict]) -> dict:
    """{(n, dim, delta0, level): (contacts std, rattlers std, seeds)} of the default's
    minima."""
    by = defaultdict(list)
    for r in rows:
        if r["candidate"] == "default":
            by[_group(r)].append(r["minimum"])
    out = {}
    for key, ms in by.items():
        if len(ms) < 2:
            out[key] = (None, None, len(ms))
        else:
            out[key] = (statistics.stdev(m["n_contacts"] for m in ms),
                        statistics.stdev(m["n_rattlers"] for m in ms), len(ms))
    return out


def verdict(rec: dict, scatter: dict) -> bool | None:
    """Whether ``rec`` reached the default's minimum (module doc); None: undecided."""
    if not (rec["converged"] and rec["minimum"]["tolerances_met"]):
        return False
    vs = rec.get("vs_default")
    if vs is None:
        return None
    if vs["delta0_rel"] > DELTA0_TOL:
        return False
    s_contacts, s_rattlers, _ = scatter.get(_group(rec), (None, None, 0))
    if s_contacts is None:
        return None
    return abs(vs["d_contacts"]) <= s_contacts and abs(vs["d_rattlers"]) <= s_rattlers


def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def _max_abs(xs):
    xs = [abs(x) for x in xs if x is not None]
    return max(xs) if xs else None


def summarise(rows: list[dict]) -> tuple[list[dict], list[dict]]:
    """(the seed scatter, one row per (N, delta0, level, candidate)): medians
    over seeds; the speedup is the median of the per-snapshot CPU ratios
    default / candidate (both measured in the same run)."""
    scatter = seed_scatter(rows)
    cpu_default = {r["snapshot"]: r["cpu_seconds"] for r in rows if r["candidate"] == "default"}
    for r in rows:
        r["same_minimum"] = verdict(r, scatter)
    by = defaultdict(list)
    for r in rows:
        by[(*_group(r), r["candidate"])].append(r)
    summary = []
    for (n, dim, delta0, level, cand), rs in sorted(by.items(), key=lambda kv: (
            kv[0][:4], kv[0][4] != "default", kv[0][4])):
        vs = [r.get("vs_default") or {} for r in rs]
        summary.append({
            "n": n, "dim": dim, "delta0": delta0, "level": level, "candidate": cand,
            "seeds": sorted(r["seed"] for r in rs),
            "iterations": _median([r["iterations"] for r in rs]),
            "force_evals": _median([r["force_evals"] for r in rs]),
            "cpu_seconds": _median([r["cpu_seconds"] for r in rs]),
            "us_per_eval": _median([1e6 * r["cpu_seconds"] / r["force_evals"] for r in rs
                                    if r["force_evals"]]),
            "speedup": _median([cpu_default[r["snapshot"]] / r["cpu_seconds"]
                                for r in rs if r["snapshot"] in cpu_default]),
            "converged": sum(bool(r["converged"] and r["minimum"]["tolerances_met"])
                             for r in rs),
            "same_minimum": sum(r["same_minimum"] is True for r in rs),
            "undecided": sum(r["same_minimum"] is None for r in rs),
            "paths": sorted({r["path"] for r in rs}),
            "max_delta0_rel": _max_abs([v.get("delta0_rel") for v in vs]),
            "max_d_contacts": _max_abs([v.get("d_contacts") for v in vs]),
            "max_d_rattlers": _max_abs([v.get("d_rattlers") for v in vs]),
            "median_position_diff": _median([v.get("median_position_diff") for v in vs]),
        })
    listed = [{"n": k[0], "dim": k[1], "delta0": k[2], "level": k[3], "contacts_std": v[0],
               "rattlers_std": v[1], "seeds": v[2]} for k, v in sorted(scatter.items())]
    return listed, summary


def _g(x, fmt="{:.3g}"):
    return "-" if x is None else fmt.format(x)


def _size(row: dict) -> str:
    """N, marked for spheres (rows from before spheres are disks)."""
    return f"{row['n']} spheres" if row.get("dim", 2) == 3 else str(row["n"])


def line(rec: dict) -> str:
    vs = rec.get("vs_default") or {}
    return (f"{rec['snapshot']} {rec['candidate']}: {rec['iterations']} it, "
            f"{rec['force_evals']} evals, {rec['cpu_seconds']:.2f} CPU s, {rec['path']}, "
            f"converged {rec['converged']}, residual {rec['minimum']['force_residual']:.3g}, "
            f"delta0 {rec['minimum']['delta0']:.6g} (rel. diff {_g(vs.get('delta0_rel'))}), "
            f"contacts {rec['minimum']['n_contacts']} ({_g(vs.get('d_contacts'), '{:+d}')}), "
            f"rattlers {rec['minimum']['n_rattlers']}")


def markdown(doc: dict, env: dict) -> str:
    out = [
        "# Minimiser benchmark (issue 23)", "",
        f"CPU: {env['cpu']} ({env['cores']} cores, one Numba thread per run, shared machine), "
        f"written {env['date']}, git {env['git_revision']}. `python -m "
        "benchmarks.minimisers.run`; records in `minimisers.json`.", "",
        "Medians over seeds. us/eval: CPU microseconds per counted force evaluation (all "
        "of the candidate's work, divided). Speedup: median over seeds of "
        "CPU(default) / CPU(candidate), "
        "both measured in the same run. Same minimum (k/n seeds): tolerances met, delta0 "
        f"within {DELTA0_TOL:g} of the default's, contact and rattler counts within the "
        "default's seed scatter (std over seeds); '?' = undecided (one seed).", "",
        "| N | delta0 | level | candidate | seeds | iterations | force evals | CPU s | "
        "us/eval | speedup | converged | same min. | max rel. d delta0 | max d contacts | "
        "max d rattlers | median d pos [d] | path |",
        "|" + "---|" * 17,
    ]
    for s in doc["summary"]:
        k = len(s["seeds"])
        same = f"{s['same_minimum']}/{k}" + (f" ({s['undecided']} ?)" if s["undecided"] else "")
        out.append(
            f"| {_size(s)} | {s['delta0']:.0e} | {s['level']} | {s['candidate']} | "
            f"{','.join(map(str, s['seeds']))} | {_g(s['iterations'], '{:.0f}')} | "
            f"{_g(s['force_evals'], '{:.0f}')} | {_g(s['cpu_seconds'], '{:.2f}')} | "
            f"{_g(s['us_per_eval'], '{:.0f}')} | {_g(s['speedup'], '{:.2f}')} | "
            f"{s['converged']}/{k} | {same} | "
            f"{_g(s['max_delta0_rel'], '{:.1e}')} | {_g(s['max_d_contacts'], '{:.0f}')} | "
            f"{_g(s['max_d_rattlers'], '{:.0f}')} | {_g(s['median_position_diff'], '{:.1e}')} "
            f"| {', '.join(s['paths'])} |")
    out += ["", "Per snapshot:", "",
            "| snapshot | candidate | iterations | force evals | CPU s | speedup | converged | "
            "same min. | residual / tol | delta0 | rel. d delta0 | contacts (d) | "
            "rattlers (d) | median d pos [d] | path |",
            "|" + "---|" * 15]
    cpu_default = {r["snapshot"]: r["cpu_seconds"] for r in doc["records"]
                   if r["candidate"] == "default"}
    for r in sorted(doc["records"], key=lambda r: (r.get("dim", 2), r["n"], r["delta0"],
                                                   r["level"], r["seed"],
                                                   r["candidate"] != "default")):
        m, vs = r["minimum"], r.get("vs_default") or {}
        ref = cpu_default.get(r["snapshot"])
        same = {True: "yes", False: "no", None: "?"}[r.get("same_minimum")]
        out.append(
            f"| {r['snapshot']} | {r['candidate']} | {r['iterations']} | {r['force_evals']} | "
            f"{r['cpu_seconds']:.2f} | {_g(ref / r['cpu_seconds'] if ref else None, '{:.2f}')} | "
            f"{'yes' if r['converged'] and m['tolerances_met'] else 'no'} | {same} | "
            f"{m['force_residual'] / r['force_tol']:.2g} | {m['delta0']:.6g} | "
            f"{_g(vs.get('delta0_rel'), '{:.1e}')} | "
            f"{m['n_contacts']} ({_g(vs.get('d_contacts'), '{:+d}')}) | "
            f"{m['n_rattlers']} ({_g(vs.get('d_rattlers'), '{:+d}')}) | "
            f"{_g(vs.get('median_position_diff'), '{:.1e}')} | {r['path']} |")
    out += ["", "Seed scatter of the default's minima:", "",
            "| N | delta0 | level | seeds | contacts std | rattlers std |",
            "|---|---|---|---|---|---|"]
    for s in doc["seed_scatter"]:
        out.append(f"| {_size(s)} | {s['delta0']:.0e} | {s['level']} | {s['seeds']} | "
                   f"{_g(s['contacts_std'], '{:.1f}')} | {_g(s['rattlers_std'], '{:.1f}')} |")
    out += ["", "Runs:", ""]
    out += [f"- {r['started']} on {r['cpu']}: {len(r['specs'])} snapshots asked x "
            f"{', '.join(r['candidates'])}"
            + (f"; not built, skipped: {', '.join(r['skipped'])}" if r.get("skipped") else "")
            for r in doc["runs"]]
    return "\n".join(out) + "\n"
