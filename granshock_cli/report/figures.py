"""Every figure of the report, each from data when the data exist.

The report's figures are the table ``SPECS``: one ``FigureSpec`` per figure,
in the order of the report. To add a figure, write its ``plot_x(data, ax)`` in
one of the ``*_figures`` modules, a selector here that picks its data from
``ReportData`` (or returns ``Skip`` with the reason), and a row in ``SPECS``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.figure import Figure as MplFigure

from granshock_cli import theory
from granshock_cli.report import crystal_figures as cf
from granshock_cli.report import exponent_figures as ef
from granshock_cli.report import run_figures as rf
from granshock_cli.report import style
from granshock_cli.report import sweep_figures as sf
from granshock_cli.report import theory_figures as tf
from granshock_cli.report.data import TIERS, ReportData, Run, by_delta0, pick_typical, reliable
from granshock_cli.report.exponents import c_longitudinal

NO_RUN = "no analysed disordered run"
SEVERAL = "needs several runs"


@dataclass
class Figure:
    name: str
    title: str
    caption: str
    files: list[str] = field(default_factory=list)
    skipped: str = ""  # why there is no figure (no data)


@dataclass(frozen=True)
class Skip:
    """A selector's answer when the data for its figure are missing."""

    reason: str


Size = tuple[float, float]


@dataclass(frozen=True)
class FigureSpec:
    """How one figure is made.

    select(data) returns what ``draw`` needs, or a ``Skip``; draw(chosen, axes)
    fills the ``ncols`` axes of one row. caption, size, ncols and letters (the
    panel labels drawn, one letter per column, or "" for none) are fixed or
    functions of the chosen data, so that a caption names exactly the panels drawn.
    When ``select`` skips, ``fallback`` (a simpler figure under the same name) is
    tried before the figure is skipped.
    """

    name: str
    title: str
    select: Callable[[ReportData], Any]
    draw: Callable[[Any, Sequence[Axes]], object]
    caption: str | Callable[[Any], str]
    size: Size | Callable[[Any], Size] = (6.4, 4.4)
    ncols: int | Callable[[Any], int] = 1
    letters: str | Callable[[Any], str] = ""
    fallback: FigureSpec | None = None

    def layout(self, chosen: Any) -> tuple[Size, int, str, str]:
        """(size, ncols, letters, caption) for the chosen data."""
        def value(v):
            return v(chosen) if callable(v) else v
        return value(self.size), value(self.ncols), value(self.letters), value(self.caption)


# ---- what the figures are drawn from ----

def analysed(data: ReportData) -> list[Run]:
    """Disordered runs whose analysis measured a shock speed (NaN when it failed)."""
    return [r for r in data.disordered if not math.isnan(r.get("v_S"))]


@dataclass(frozen=True)
class Pick:
    """Runs a figure of single runs was drawn from, and the tier of :data:`TIERS`
    they came from (said in the caption when it is not "steady")."""

    runs: tuple[Run, ...]
    tier: str

    @property
    def run(self) -> Run:
        return self.runs[0]


def tier_note(tier: str) -> str:
    """The caption's sentence on how the runs were chosen ("" for steady runs)."""
    return "" if tier == "steady" else f" {TIERS[tier]}."


def typical(data: ReportData) -> Run | None:
    return pick_typical(analysed(data))


def middle_group(data: ReportData) -> list[Run]:
    """The analysed runs at the middle delta0, sorted by u_P; [] without runs."""
    groups = list(by_delta0(analysed(data)).values())
    return groups[len(groups) // 2] if groups else []


def spread(runs: list, n: int = 5) -> list:
    """At most n of the runs, evenly spaced over the list and including both ends."""
    if len(runs) <= n:
        return runs
    return [runs[i] for i in sorted({round(j * (len(runs) - 1) / (n - 1)) for j in range(n)})]


def select_typical(data: ReportData) -> Pick | Skip:
    run = typical(data)
    return Skip(NO_RUN) if run is None else Pick((run,), reliable(analysed(data))[1])


def select_crystal(data: ReportData) -> tuple[Run | None, list[Run]] | Skip:
    undamped, damped = cf.split(data.crystal)
    if undamped is None and not damped:
        return Skip("no hexagonal-crystal runs among the inputs (run configs/sweep_crystal.yaml)")
    return undamped, damped


def select_sweep(data: ReportData) -> tuple[list[Run], dict] | Skip:
    dis = analysed(data)
    if not (data.collapse and dis):
        return Skip("needs a sweep over delta0 and u_P (collapse.json)")
    return dis, data.collapse


def select_weak_strong(data: ReportData) -> Pick | Skip:
    """The weakest and the strongest shock at the middle delta0, of the best tier
    (:func:`~granshock_cli.report.data.reliable`) with two runs there."""
    group = middle_group(data)
    runs, tier = reliable(group, n_min=2)
    if len(runs) < 2:
        return Skip("needs two runs at one delta0")
    return Pick((min(runs, key=lambda r: r.get("mach")), max(runs, key=lambda r: r.get("mach"))),
                tier)


def select_several(data: ReportData) -> list[Run] | Skip:
    dis = analysed(data)
    return dis if len(dis) >= 2 else Skip(SEVERAL)


def select_c0(data: ReportData) -> tuple[dict, dict] | Skip:
    """collapse.json with c0 at two delta0 or more, and the packings' c_longitudinal."""
    per = (data.collapse or {}).get("per_delta0", {})
    if sum(1 for g in per.values() if g.get("c0")) < 2:
        return Skip("needs c0 at two delta0 or more (collapse.json)")
    return data.collapse, c_longitudinal(data)


def select_ustar(data: ReportData) -> dict | Skip:
    per = (data.collapse or {}).get("per_delta0", {})
    if not any(g.get("ustar_over_c0_delta0") is not None or g.get("alpha_eff") is not None
               for g in per.values()):
        return Skip("needs u_P* per delta0 from the estimators (collapse.json)")
    return data.collapse


def select_dyakov(data: ReportData) -> dict | Skip:
    per = (data.collapse or {}).get("per_delta0", {})
    if not any("dyakov" in g for g in per.values()):
        return Skip("needs a sweep over u_P (collapse.json)")
    return data.collapse


def select_roughness(data: ReportData) -> list[Run] | Skip:
    """Up to five runs with a roughness series: the middle delta0, else the typical run."""
    one = typical(data)
    candidates = middle_group(data) or ([one] if one else [])
    rough = [r for r in candidates if (r.data.analysis or {}).get("roughness_series")]
    return spread(rough) if rough else Skip(
        "no run with several y strips (y-z columns for spheres)")


@dataclass(frozen=True)
class TheoryPick:
    """Where Figs. 11 and 12 draw App. B's theory: at the runs' delta0 and measured Mach
    numbers on their chain, or (``default`` says why) at the stated default."""

    conditions: tuple[tf.Condition, ...]
    chain: tf.Chain = field(default_factory=tf.Chain)
    run: Run | None = None  # the run whose measured profile is drawn beside the theory
    eta: float = 0.0  # its dashpot as the paper's eta = eta_dashpot/m [1/t]
    default: str = ""
    whose: str = "the Fig. 2 run's"  # how the captions name the run the theory is drawn at


def _chain(run: Run) -> tf.Chain:
    r, m, eps = (float(v) for v in run.data.plan["chain"])
    return tf.Chain(r, m, eps, float(run.data.alpha))


def _condition(run: Run) -> tf.Condition:
    return tf.Condition(run.get("delta0"), run.get("mach"), run.get("delta_S"),
                        run.get("delta_S_err"), rf"$M = {run.get('mach'):.3g}$")


def _supersonic(run: Run | None) -> bool:
    return run is not None and run.get("mach") > tf.MIN_MACH and run.get("delta0", 0.0) > 0


def theory_run(data: ReportData) -> tuple[Run | None, str]:
    """The run the theory figures are drawn at, and how their captions name it: the
    Fig. 2 run, or when it is not faster than sound, the typical one of those that are."""
    run = typical(data)
    if _supersonic(run):
        return run, "the Fig. 2 run's"
    run = pick_typical([r for r in analysed(data) if _supersonic(r)])
    return (run, "a supersonic run's") if run is not None else (None, "")


def select_potential(data: ReportData) -> TheoryPick:
    """Fig. 11 at the Fig. 2 run's delta0, one curve per run there (at most five)."""
    run, whose = theory_run(data)
    if run is None:
        return TheoryPick(tf.default_conditions(), default=NO_SUPERSONIC)
    key = float(f"{run.get('delta0'):.3g}")
    group = by_delta0([r for r in analysed(data) if _supersonic(r)]).get(key, [run])
    group = spread(sorted(group, key=lambda r: r.get("mach")))
    d0 = run.get("delta0")
    return TheoryPick(tuple(replace(_condition(r), delta0=d0) for r in group), _chain(run),
                      run, whose=whose)


def select_steady(data: ReportData) -> TheoryPick:
    """Fig. 12 at the Fig. 2 run's delta0 and Mach number, its profile beside."""
    run, whose = theory_run(data)
    if run is None or not (run.data.analysis or {}).get("profile"):
        return TheoryPick((tf.Condition(tf.DELTA0, tf.DEFAULT_MACH),), default=NO_SUPERSONIC)
    chain = _chain(run)
    eta = float(theory.damping_from_dashpot(
        (run.data.config.get("dissipation") or {}).get("eta", 0.0), chain.m))
    return TheoryPick((_condition(run),), chain, run, eta, whose=whose)


NO_SUPERSONIC = "no analysed disordered run faster than sound among the inputs"


def default_note(pick: TheoryPick, what: str) -> str:
    return (f" There is {pick.default}, so the theory is drawn at a default: {what}; it "
            "is not compared with any run.")


def fig11_caption(pick: TheoryPick) -> str:
    d0 = pick.conditions[0].delta0
    machs = ", ".join(f"{c.mach:.3g}" for c in pick.conditions)
    if pick.default:
        at = f"delta0 = {d0:g} and v_S/c0 = {machs}"
        head = "App. B's effective potential W(delta, v_S) of the 1D Hertz chain."
    else:
        n = len(pick.conditions)
        at = ""
        head = (f"App. B's effective potential W(delta, v_S) of the 1D Hertz chain at "
                f"{pick.whose} delta0 = {d0:.3g}, at v_S = M c0 (the chain's c0) for the "
                f"measured Mach numbers M = {machs} of {plural(n, 'run')} there: the theory "
                "is compared at equal M, as the master curve of Fig. 5b does.")
    text = (head + " Each W is divided by its depth |W(delta_S)|. Above c0 the initial state "
            "delta0 is a maximum of W (W = 0) and travelling waves exist: filled dots mark the "
            "minimum delta_S, the shocked state of Sec. IV, open dots the solitary wave's peak "
            "delta_sol (W = 0).")
    if any(math.isfinite(c.delta_s) for c in pick.conditions):
        text += " Squares: the runs' measured mean overlap behind the front, on their curves."
    return text + (default_note(pick, at) if pick.default else "")


def fig12_panels(pick: TheoryPick) -> str:
    return "a" if pick.run is None else "ab"


def draw_fig11(pick: TheoryPick, ax: Sequence[Axes]) -> None:
    tf.plot_potential(pick.conditions, pick.chain, ax[0])


def draw_fig12(pick: TheoryPick, ax: Sequence[Axes]) -> None:
    c = pick.conditions[0]
    tf.plot_steady_solutions(c, pick.chain, ax[0])
    if pick.run is not None:
        tf.plot_profile_vs_theory(pick.run, c, _fig12_eta(pick), pick.chain, ax[1])


def _fig12_eta(pick: TheoryPick) -> float:
    """The run's own friction, or eta_c for a run without a dashpot."""
    return pick.eta if pick.eta > 0 else _fig12_eta_c(pick)


def fig12_caption(pick: TheoryPick) -> str:
    c = pick.conditions[0]
    solutions = ("without friction the solitary wave, with friction eta below (0.3 eta_c, "
                 "oscillatory) and above (2 eta_c, monotonic) the critical viscosity "
                 "eta_c = sqrt(W''(delta_S))/6, both settling at the minimum delta_S of W "
                 "(dotted)")
    if pick.default:
        return ("Steady solutions delta(t~) of App. B's wave equation for the 1D Hertz chain: "
                + solutions + "." + default_note(pick, f"delta0 = {c.delta0:g}, v_S = "
                                                 f"{c.mach:g} c0"))
    if pick.eta > 0:
        eta = (f"the run's own dashpot, eta = eta_dashpot/m = {pick.eta:.3g} = "
               f"{pick.eta / _fig12_eta_c(pick):.2g} eta_c")
    else:
        eta = ("eta = eta_c: the run has no dashpot (its dissipation comes from the "
               "disorder), and eta_c gives the chain's narrowest steady shock without "
               "overshoot")
    return (f"(a) Steady solutions delta(t~) of App. B's wave equation for the 1D Hertz chain "
            f"at {pick.whose} delta0 = {c.delta0:.3g} and measured Mach number M = "
            f"{c.mach:.3g} (v_S = M c0 of the chain): {solutions}; dashed: the run's measured "
            "mean overlap behind the front. (b) The run's co-moving mean profile u/u_P "
            f"beside the chain's steady shock u/u_S at the same delta0 and M with {eta}; both "
            "centred where u is half its value behind the front.")


def _fig12_eta_c(pick: TheoryPick) -> float:
    c = pick.conditions[0]
    return float(theory.critical_viscosity(c.mach * pick.chain.c0(c.delta0), c.delta0,
                                           **pick.chain.kw()))


# ---- how they are drawn ----

def draw_fig2(pick: Pick, ax: Sequence[Axes]) -> None:
    run = pick.run
    rf.plot_profiles(run, "pressure", ax[0])
    rf.plot_profiles(run, "u_x", ax[1], normalise=True)
    rf.plot_front(run, ax[2])


def panels_text(parts: dict[str, str]) -> str:
    """A caption's panel descriptions: "(a) ...; (b) ..." for several panels, the one
    description alone (its first letter raised) for a figure of one panel."""
    if len(parts) == 1:
        text = next(iter(parts.values()))
        return text[0].upper() + text[1:]
    return "; ".join(f"({k}) {v}" for k, v in parts.items())


def several(panels: str) -> str:
    """The letters drawn for these panels: none on a figure of one panel."""
    return panels if len(panels) > 1 else ""


PAPER_LETTERS = ("Panels are lettered as in the paper's Fig. {n}, whose panel a is a sketch "
                 "of {what}.")


def fig3_panels(chosen: tuple[Run | None, list[Run]]) -> str:
    """The paper's letters of the panels the crystal runs give: b without dissipation,
    c with a dashpot."""
    undamped, damped = chosen
    return ("b" if undamped is not None else "") + ("c" if damped else "")


def draw_fig3(chosen: tuple[Run | None, list[Run]], ax: Sequence[Axes]) -> None:
    undamped, damped = chosen
    axes = iter(ax)
    if undamped is not None:
        cf.plot_crystal_undamped(undamped, next(axes))
    if damped:
        cf.plot_crystal_damped(damped, next(axes))


def fig3_caption(chosen: tuple[Run | None, list[Run]]) -> str:
    undamped, damped = chosen
    parts = {}
    if undamped is not None:
        parts["b"] = "u/u_P at three times without dissipation, ringing behind the front"
    if damped:
        ratios = [r.get("eta") / cf.critical_eta(r) for r in damped]
        below, above = sum(q < 1 for q in ratios), sum(q > 1 for q in ratios)
        sides = [t for t, k in (("below (thin)", below), ("above (thick)", above)) if k]
        parts["c"] = ("the front with a normal dashpot " + " and ".join(sides)
                      + " the critical viscosity eta_c of App. B")
    text = "Hexagonal crystal at delta0 = 0: " + panels_text(parts) + "."
    if len(parts) > 1:
        text += " " + PAPER_LETTERS.format(n=3, what="the set-up")
    return text


def draw_fig5(chosen: tuple[list[Run], dict], ax: Sequence[Axes]) -> None:
    dis, collapse = chosen
    sf.plot_speed(dis, collapse, ax[0])
    sf.plot_collapse(dis, collapse, ax[1])


def draw_fig6(pick: Pick, ax: Sequence[Axes]) -> None:
    rf.plot_shape(pick.runs[0], ax[0])
    rf.plot_shape(pick.runs[1], ax[1])


def draw_c0(chosen: tuple[dict, dict], ax: Sequence[Axes]) -> None:
    collapse, c_long = chosen
    ef.plot_c0(collapse, c_long, ax[0])
    ef.plot_c0_slopes(collapse, ax[1])


def ustar_panels(collapse: dict) -> str:
    """a: u_P*/(c0 delta0/2R) when some estimator has a value; b: alpha_eff when
    template_shape fitted one."""
    return ("a" if ef.has_ustar_ratio(collapse) else "") + \
        ("b" if ef.has_alpha_eff(collapse) else "")


def draw_ustar(collapse: dict, ax: Sequence[Axes]) -> None:
    axes = iter(ax)
    panels = ustar_panels(collapse)
    if "a" in panels:
        ef.plot_ustar_ratio(collapse, next(axes))
    if "b" in panels:
        ef.plot_alpha_eff(collapse, next(axes))


def ustar_caption(collapse: dict) -> str:
    panels = ustar_panels(collapse)
    parts = {}
    if "a" in panels:
        parts["a"] = ("u_P* over the chain's c0 delta0/(2R) with the measured c0: the primary "
                      "estimator with its errors (filled), the other estimators open (their "
                      "exponents and errors are in the Exponents section); a constant ratio "
                      "would mean u_P* ~ delta0^(1 + c0's exponent), as for the chain")
    if "b" in panels:
        parts["b"] = ("the effective contact exponent alpha_eff when the master curve's shape "
                      "is fitted per delta0 (template_shape), against the contact law's alpha")
    text = panels_text(parts) + "."
    if "b" not in panels:
        text += f" No alpha_eff is drawn: {ef.alpha_eff_reason(collapse)}."
    if "a" not in panels:
        text += " No estimator measured u_P* at any delta0 (see the Exponents section)."
    return text


def draw_fig8(dis: list[Run], ax: Sequence[Axes]) -> None:
    sf.plot_hugoniot(dis, ax[0])
    sf.plot_hugoniot(dis, ax[1], compression=True)


def draw_fig7(dis: list[Run], ax: Sequence[Axes]) -> None:
    sf.plot_shape_vs_mach(dis, "width", ax[0])
    sf.plot_shape_vs_mach(dis, "asymmetry", ax[1])


def fig7_caption(dis: list[Run]) -> str:
    """What Fig. 7 shows, said only of the kinds of points drawn."""
    runs = [r for r in dis if r.get("delta0", 0.0) > 0]
    width = [sf.shape_point(r, "width") for r in runs]
    q = [sf.shape_point(r, "asymmetry") for r in runs]
    sources = {p[2] for p in width + q}
    steady = [p[3] for p in width]
    text = (f"(b) Shock width Delta = u_P / max(du/dx) in diameters and (c) asymmetry Q "
            f"against the Mach number for {plural(len(runs), 'run')}, coloured by delta0. "
            + PAPER_LETTERS.format(n=7, what="the two definitions"))
    marks = []
    if "fit3" in sources:
        marks.append("circles: from the three-term fit")
    if "data" in sources:
        marks.append("squares: from the data directly (the three-term fit was not usable)")
    if any(steady):
        marks.append("filled: a steady width (the plateau of the sub-window widths, with its "
                     "error)")
    if not all(steady):
        marks.append("open: a width still changing over the run, shown as the mean over the "
                     "fit window, which depends on the box")
    if any(math.isfinite(p[1]) for p in q):
        marks.append("Q's bars: the fitted Q against the data's own integral")
    return text + "".join(" " + m[0].upper() + m[1:] + "." for m in marks)


def plural(n: int, word: str) -> str:
    """"1 run", "2 runs"."""
    return f"{n} {word}" + ("" if n == 1 else "s")


def fig10_caption(runs: list[Run]) -> str:
    machs = sorted(r.get("mach") for r in runs)
    d0 = sorted({float(f"{r.get('delta0'):.3g}") for r in runs})
    at = " and ".join(f"{d:.3g}" for d in d0)
    mach = (f"M = {machs[0]:.2f}" if len(runs) == 1 else
            f"M = {machs[0]:.2f} to {machs[-1]:.2f}")
    cells = "y-z columns" if any(r.dimension == 3 for r in runs) else "y strips"
    return (f"Delta_x(t), the spread of the front position over the {cells}, for "
            f"{plural(len(runs), 'shock')} at delta0 = {at} ({mach}); thin lines: every "
            "record, thick: the running mean over 9 records.")


def snapshot_caption(pick: Pick) -> str:
    t = float(pick.run.data.frames_time[-1])
    return (f"The last stored frame of the Fig. 2 run, at t = {t:.0f} (time unit "
            "d sqrt(rho/E*)) after the piston started: grains coloured by u_x/u_P, the piston "
            f"and the front (dashed).{rf.section_note(pick.run.data.box)}")


def fig2_caption(pick: Pick) -> str:
    run = pick.run
    return (f"A run at M = {run.get('mach'):.2f} (delta0 = {run.get('delta0'):.3g}, u_P = "
            f"{run.get('piston_speed'):.3g}): (a) contact pressure and (b) u/u_P on x bins at "
            "five times of the fit window; (c) front position and its linear fit."
            + tier_note(pick.tier))


def fig6_caption(pick: Pick) -> str:
    if len(pick.runs) == 1:
        return "Co-moving mean profile of one run with the 1- and 3-term fits." + \
            tier_note(pick.tier)
    return ("Co-moving mean profiles of (a) the weakest and (b) the strongest shock at one "
            "delta0, with the fits u_P/(1 + sum exp(p_i (X - X0))) with one and three terms."
            + tier_note(pick.tier))


def fig8_caption(dis: list[Run]) -> str:
    text = ("States behind the front from the jump conditions V/V0 = 1 - u_P/v_S, P - P0 = "
            "rho0 u_P v_S (filled) and measured (open): V/V0 from the density of the shocked "
            "bins against the same bins at record 0, P = sigma_xx0 + the measured normal-stress "
            "jump (contact + kinetic), with error bars. (a) The P-V plane with Rayleigh lines "
            "from the initial state; (b) P - P0 against 1 - V/V0 on log axes")
    compression = [1.0 - r.get("V_over_V0_jump") for r in dis]
    compression = [c for c in compression if math.isfinite(c) and c > 0]
    text += (f", where the compressions from {min(compression):.1g} to {max(compression):.1g} "
             "and their errors can be seen." if compression else ".")
    centre = [r for r in dis if r.summary.get("density_binning") == "centre"]
    old = [r for r in dis if "V_over_V0" not in r.summary]
    if centre:
        text += (f" {plural(len(centre), 'run')} with a density binned by grain centres: "
                 "the measured V/V0 is resolved to whole grains crossing the region's ends, "
                 "which the error bars include.")
    if old:
        text += (f" {plural(len(old), 'run')} without the paired V/V0: open symbols "
                 "rho0/rho_S and sigma_xx_S, without errors.")
    return text


def fig9_caption(collapse: dict) -> str:
    stable = collapse.get("dyakov_stable")
    margin = collapse.get("dyakov_margin")
    if stable is None:
        verdict = "not judged"
    elif stable:
        verdict = "every point stable"
    elif collapse.get("dyakov_verdict") == "unresolved":
        verdict = ("no point unstable; the points circled in grey are not resolved (neither "
                   "stable nor unstable within the errors)")
    else:
        verdict = "unstable points circled in red"
    tail = f", smallest margin {margin:+.2f} sigma" if isinstance(margin, float) else ""
    return ("L = j^2 dV/dP along each delta0's Hugoniot (o: the fitted master curve; x: "
            "the measured Hugoniot, V/V0 and the stress jump of the runs, with bootstrap "
            "errors) against the Mach number behind the front; stable between -1 and "
            f"1 + 2 M_S. The data's verdict by the {collapse.get('dyakov_sigma', 3):g}-sigma "
            f"rule: {verdict}{tail}.")


FIG6_ONE = FigureSpec(
    "fig6", "Fig. 6: a shock profile", select_typical,
    lambda pick, ax: rf.plot_shape(pick.run, ax[0]), fig6_caption)

SPECS: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig2", "Fig. 2: phenomenology of a shock", select_typical, draw_fig2, fig2_caption,
        size=(13.0, 3.8), ncols=3, letters="abc"),
    FigureSpec(
        "snapshot", "Snapshot of the shocked packing", select_typical,
        lambda pick, ax: rf.plot_snapshot(pick.run, ax[0]), snapshot_caption,
        size=lambda pick: rf.snapshot_size(pick.run)),
    FigureSpec(
        "fig3", "Fig. 3: shocks in a granular crystal", select_crystal, draw_fig3,
        fig3_caption, size=lambda c: (5.5 * len(fig3_panels(c)), 4.0),
        ncols=lambda c: len(fig3_panels(c)), letters=lambda c: several(fig3_panels(c))),
    FigureSpec(
        "fig5", "Fig. 5: shock speed and the master curve", select_sweep, draw_fig5,
        "(a) v_S against u_P for each delta0 with the theory using the fitted c0 and u_P*; "
        "inset c0(delta0) and delta0^(1/4). (b) The collapse M(u_P/u_P*) on the theory's "
        "master curve, and u_P^(1/5); inset u_P*(delta0) and delta0^(5/4).",
        size=(12.0, 4.8), ncols=2, letters="ab"),
    FigureSpec(
        "c0", "The sound speed c0 across delta0", select_c0, draw_c0,
        "(a) The weak-piston c0 per delta0 with the pure power law and the corrected law "
        "B delta0^(1/4)(1 + C delta0^(1/2)); triangles: the sweep's slowest runs extrapolated "
        "to u_P -> 0 (the weak-piston cross-check); squares, where the packings have them: "
        "c_longitudinal = sqrt((B + G)/rho) from their elastic moduli. (b) Local slopes "
        "dln c0/dln delta0 between neighbouring delta0 against the leading 1/4.",
        size=(11.0, 4.2), ncols=2, letters="ab"),
    FigureSpec(
        "ustar", "The crossover u_P* across delta0", select_ustar, draw_ustar, ustar_caption,
        size=lambda c: (5.5 * len(ustar_panels(c)), 4.2), ncols=lambda c: len(ustar_panels(c)),
        letters=lambda c: several(ustar_panels(c))),
    FigureSpec(
        "fig6", "Fig. 6: weak and strong shock profiles", select_weak_strong, draw_fig6,
        fig6_caption, size=(11.0, 4.0), ncols=2, letters="ab", fallback=FIG6_ONE),
    FigureSpec(
        "fig7", "Fig. 7: width and asymmetry against Mach number", select_several, draw_fig7,
        fig7_caption, size=(11.0, 4.0), ncols=2, letters="bc"),
    FigureSpec(
        "fig8", "Fig. 8: the Hugoniot", select_several, draw_fig8, fig8_caption,
        size=(12.0, 4.4), ncols=2, letters="ab"),
    FigureSpec(
        "fig9", "Fig. 9: Dyakov stability", select_dyakov,
        lambda collapse, ax: sf.plot_dyakov(collapse, ax[0]), fig9_caption),
    FigureSpec(
        "fig10", "Fig. 10: front roughness", select_roughness,
        lambda runs, ax: rf.plot_roughness(runs, ax[0]), fig10_caption),
    FigureSpec(
        "fig11", "Fig. 11: the effective potential W(delta, v_S)", select_potential,
        draw_fig11, fig11_caption, size=(8.0, 4.4)),
    FigureSpec(
        "fig12", "Fig. 12: steady solutions of the wave equation", select_steady, draw_fig12,
        fig12_caption, size=lambda p: (6.4 * len(fig12_panels(p)), 4.4),
        ncols=lambda p: len(fig12_panels(p)), letters=lambda p: several(fig12_panels(p))),
)


# ---- the loop ----

def resolve(spec: FigureSpec, data: ReportData) -> tuple[FigureSpec, Any]:
    """The spec that will be drawn (spec or one of its fallbacks) and its data.

    When every one skips, returns ``spec`` itself (its title names the figure)
    with the last reason, the one of the simplest variant.
    """
    variant: FigureSpec | None = spec
    chosen: Any = None
    while variant is not None:
        chosen = variant.select(data)
        if not isinstance(chosen, Skip):
            return variant, chosen
        variant = variant.fallback
    return spec, chosen


def render(spec: FigureSpec, chosen: Any) -> tuple[MplFigure, str]:
    """One figure drawn in memory, with its caption (the caller closes it)."""
    size, ncols, letters, caption = spec.layout(chosen)
    fig, axes = plt.subplots(1, ncols, figsize=size, squeeze=False)
    spec.draw(chosen, axes[0])
    for ax, lab in zip(axes[0], letters, strict=False):
        style.letter(ax, lab)
    style.readable_log_ticks(fig)
    fig.tight_layout()
    return fig, caption


def draw(spec: FigureSpec, chosen: Any, out: Path) -> Figure:
    """Draw one figure into out/<name>.png and .pdf."""
    fig, caption = render(spec, chosen)
    return Figure(spec.name, spec.title, caption, style.save(fig, str(out / spec.name)))


def build(spec: FigureSpec, data: ReportData, out: Path) -> Figure:
    variant, chosen = resolve(spec, data)
    if isinstance(chosen, Skip):
        return Figure(spec.name, spec.title, "", skipped=chosen.reason)
    return draw(variant, chosen, out)


def build_all(data: ReportData, out: Path, specs: Sequence[FigureSpec] = SPECS) -> list[Figure]:
    """Every figure of ``specs`` in order: drawn into ``out``, or skipped with its reason."""
    out.mkdir(parents=True, exist_ok=True)
    return [build(spec, data, out) for spec in specs]
