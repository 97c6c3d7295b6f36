"""The section "The paper, line by line": analysis.paper's statements on this report's data.

This module only gathers the inputs (run summaries, the roughness series'
errors, the crystal runs' co-moving profiles and chains) from ``ReportData``;
the verdicts are :func:`granshock_cli.analysis.paper.claims`'.
"""

from __future__ import annotations

import math

from granshock_cli.analysis import paper, verdicts
from granshock_cli.analysis.paper import common as paper_common
from granshock_cli.analysis.paper import front as paper_front
from granshock_cli.analysis.strong import STRONG_MIN
from granshock_cli.report.data import ReportData, Run
from granshock_cli.report.document import Para, Section, Table

INTRO = (
    "Each quantitative statement of Sec. III and IV beside what these runs measure. A value "
    f"agrees when it is within {verdicts.AGREE_SIGMA:g} combined errors of the paper's "
    f"(stat and syst added in quadrature), an approximate one (\"~\") when within the "
    f"band +-{verdicts.APPROX_REL:.0%} it states (beyond an edge by more than "
    f"{verdicts.AGREE_SIGMA:g} errors it differs); a bound is broken only "
    f"beyond {verdicts.AGREE_SIGMA:g} errors. Weak shocks are those with u_P/u_P* <= "
    f"{paper_common.WEAK_MAX:g}, strong ones u_P/u_P* >= {STRONG_MIN:g}, with each delta0's "
    "measured u_P*. \"not measured\" says why the data cannot decide.")


def _analysed(data: ReportData) -> list[Run]:
    return [r for r in data.disordered if math.isfinite(r.get("v_S"))]


def run_input(run: Run) -> dict:
    """A disordered run's summary, with the error of its roughness plateau when its file
    has the series (:func:`granshock_cli.analysis.paper.front.plateau_error`)."""
    s = dict(run.summary)
    s.setdefault("dimension", run.dimension)
    a = run.data.analysis or {}
    t0, t1 = run.get("window_start_time"), run.get("window_end_time")
    if a.get("roughness_series") and math.isfinite(t0) and math.isfinite(t1):
        s["roughness_err"] = paper_front.plateau_error(a["roughness_series"],
                                                       run.data.series["time"], t0, t1)
    return s


def crystal_input(run: Run) -> dict:
    """A crystal run's summary with its co-moving profile and its chain (R, m, eps)."""
    a = run.data.analysis or {}
    prof = a.get("profile") or {}
    u = [math.nan if v is None else v for v in prof.get("u", [])]
    return {**run.summary, "X": prof.get("X"), "u": u if u else None,
            "chain": run.data.plan["chain"], "alpha": run.data.alpha, "name": run.path.name}


def rows(data: ReportData) -> list[verdicts.Claim]:
    alpha = (data.collapse or {}).get("alpha", 2.5)
    return paper.claims(data.collapse, [run_input(r) for r in _analysed(data)],
                        [crystal_input(r) for r in data.crystal], alpha)


DIMENSION_NOTE = (
    "These runs are sphere packings (3D); the paper's runs are disks (2D) and its theory the "
    "1D Hertz chain. Dimension-free, and judged as stated: the exponents (c0 ~ delta0^(1/4) "
    "and u_P* ~ delta0^(5/4) from the Hertz law alone, v_S ~ u_P^(1/5) as u_P/u_P* -> inf), "
    "strong shocks not feeling delta0, steady fronts, u_behind = u_P, the jump conditions, "
    "asymmetric strong fronts and Dyakov's criterion. Not dimension-free, so a difference "
    "there is a measurement of spheres rather than a failure: the chain master curve's "
    "shape (the template slope and the template's h are the chain's), the widths (~50 and "
    "~10 grains are the 2D paper's), the 5-6 grain roughness (of a 1D front line; here a "
    "front surface) and U_thermal (one contact per grain; a sphere has about 3).")


def is_3d(data: ReportData) -> bool:
    return any(r.dimension == 3 for r in data.disordered)


def section(data: ReportData) -> list[Section]:
    """The paper's statements table ([] without any run to judge them on)."""
    if not (_analysed(data) or data.crystal):
        return []
    claims = rows(data)
    counts = {k: sum(1 for c in claims if c.verdict.agrees is v)
              for k, v in (("agree", True), ("differ", False), ("not measured", None))}
    tally = ", ".join(f"{n} {k}" for k, n in counts.items())
    return [Section("The paper, line by line", [
        Para([INTRO]), *([Para([DIMENSION_NOTE])] if is_3d(data) else []),
        Para([f"{len(claims)} statements: {tally}."]),
        Table(verdicts.HEAD, [c.row() for c in claims], kind="text")])]
