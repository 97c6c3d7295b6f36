"""Every figure of the report, each from data when the data exist.

The report's figures are the table ``SPECS``: one ``FigureSpec`` per figure,
in the order of the report. To add a figure, write its ``plot_x(data, ax)`` in
one of the ``*_figures`` modules, a selector here that picks its data from
``ReportData`` (or returns ``Skip`` with the reason), and a row in ``SPECS``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
from matplotlib.axes import Axes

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
    fills the ``ncols`` axes of one row; caption and size are fixed or functions
    of the chosen data. When ``select`` skips, ``fallback`` (a simpler figure
    under the same name) is tried before the figure is skipped.
    """

    name: str
    title: str
    select: Callable[[ReportData], Any]
    draw: Callable[[Any, Sequence[Axes]], object]
    caption: str | Callable[[Any], str]
    size: Size | Callable[[Any], Size] = (6.4, 4.4)
    ncols: int = 1
    letters: str = ""
    fallback: FigureSpec | None = None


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
    return "" if tier == "steady" else f" ({TIERS[tier]}.)"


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
    return spread(rough) if rough else Skip("no run with several y strips")


def theory_only(data: ReportData) -> None:
    """The theory figures need nothing from the data."""
    return None


# ---- how they are drawn ----

def draw_fig2(pick: Pick, ax: Sequence[Axes]) -> None:
    run = pick.run
    rf.plot_profiles(run, "pressure", ax[0])
    rf.plot_profiles(run, "u_x", ax[1], normalise=True)
    rf.plot_front(run, ax[2])


def draw_fig3(chosen: tuple[Run | None, list[Run]], ax: Sequence[Axes]) -> None:
    undamped, damped = chosen
    if undamped is not None:
        cf.plot_crystal_undamped(undamped, ax[0])
    else:
        ax[0].set_axis_off()
    if damped:
        cf.plot_crystal_damped(damped, ax[1])
    else:
        ax[1].set_axis_off()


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


def draw_ustar(collapse: dict, ax: Sequence[Axes]) -> None:
    ef.plot_ustar_ratio(collapse, ax[0])
    ef.plot_alpha_eff(collapse, ax[1])


def draw_fig8(dis: list[Run], ax: Sequence[Axes]) -> None:
    sf.plot_hugoniot(dis, ax[0])
    sf.plot_hugoniot(dis, ax[1], compression=True)


def draw_fig7(dis: list[Run], ax: Sequence[Axes]) -> None:
    sf.plot_shape_vs_mach(dis, "width", ax[0])
    sf.plot_shape_vs_mach(dis, "asymmetry", ax[1])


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
            "from the initial state; (b) P - P0 against 1 - V/V0 on log axes, where the weak "
            "shocks' compressions of 1e-5 and their errors can be seen.")
    centre = [r for r in dis if r.summary.get("density_binning") == "centre"]
    old = [r for r in dis if "V_over_V0" not in r.summary]
    if centre:
        text += (f" {len(centre)} runs have a centre-binned density (older run files): their "
                 "measured V/V0 is resolved to whole grains crossing the region's ends, which "
                 "their error bars include.")
    if old:
        text += (f" {len(old)} runs predate the paired V/V0: their open symbols are rho0/rho_S "
                 "and sigma_xx_S without errors.")
    return text


def fig9_caption(collapse: dict) -> str:
    stable = collapse.get("dyakov_stable")
    margin = collapse.get("dyakov_margin")
    verdict = {True: "every point stable", False: "unstable points circled",
               None: "not judged"}[stable]
    tail = f", smallest margin {margin:+.2f} sigma" if isinstance(margin, float) else ""
    return ("L = j^2 dV/dP along each delta0's Hugoniot (o: the fitted master curve; x: "
            "finite differences of the measured v_S(u_P), with propagated errors) against the "
            "Mach number behind the front; stable between -1 and 1 + 2 M_S. The data's "
            f"verdict by the {collapse.get('dyakov_sigma', 3):g}-sigma rule: {verdict}{tail}.")


FIG6_ONE = FigureSpec(
    "fig6", "Fig. 6: a shock profile", select_typical,
    lambda pick, ax: rf.plot_shape(pick.run, ax[0]), fig6_caption)

SPECS: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig2", "Fig. 2: phenomenology of a shock", select_typical, draw_fig2, fig2_caption,
        size=(13.0, 3.8), ncols=3, letters="abc"),
    FigureSpec(
        "snapshot", "Snapshot of the shocked packing", select_typical,
        lambda pick, ax: rf.plot_snapshot(pick.run, ax[0]),
        "The last frame of the Fig. 2 run: grains coloured by u_x/u_P, the piston and the "
        "front (dashed).", size=lambda pick: rf.snapshot_size(pick.run)),
    FigureSpec(
        "fig3", "Fig. 3: shocks in a granular crystal", select_crystal, draw_fig3,
        "Hexagonal crystal at delta0 = 0: (b) u/u_P without dissipation, ringing behind the "
        "front; (c) with a normal dashpot below (thin) and above (thick) the critical "
        "viscosity of App. B.", size=(11.0, 4.0), ncols=2, letters="bc"),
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
        "ustar", "The crossover u_P* across delta0", select_ustar, draw_ustar,
        "(a) u_P* over the chain's c0 delta0/(2R) with the measured c0: the primary "
        "estimator with its errors (filled), the other estimators open (their exponents and "
        "errors are in the Exponents section); a constant ratio would mean u_P* ~ "
        "delta0^(1 + c0's exponent), as for the chain. (b) "
        "The effective contact exponent alpha_eff when the master curve's shape is fitted "
        "per delta0 (template_shape), against the contact law's alpha.",
        size=(11.0, 4.2), ncols=2, letters="ab"),
    FigureSpec(
        "fig6", "Fig. 6: weak and strong shock profiles", select_weak_strong, draw_fig6,
        fig6_caption, size=(11.0, 4.0), ncols=2, letters="ab", fallback=FIG6_ONE),
    FigureSpec(
        "fig7", "Fig. 7: width and asymmetry against Mach number", select_several, draw_fig7,
        "(a) Shock width Delta = u_P / max(du/dx) in diameters and (b) asymmetry Q, coloured "
        "by delta0. Circles: from the three-term fit, squares: from the data directly (the "
        "fit was not usable). Filled: a steady width (the plateau of the sub-window widths, "
        "with its error); open: a width still changing over the run, shown as the mean over "
        "the fit window, which depends on the box. Q's bars: the fitted Q against the data's "
        "own integral.", size=(11.0, 4.0), ncols=2, letters="bc"),
    FigureSpec(
        "fig8", "Fig. 8: the Hugoniot", select_several, draw_fig8, fig8_caption,
        size=(12.0, 4.4), ncols=2, letters="ab"),
    FigureSpec(
        "fig9", "Fig. 9: Dyakov stability", select_dyakov,
        lambda collapse, ax: sf.plot_dyakov(collapse, ax[0]), fig9_caption),
    FigureSpec(
        "fig10", "Fig. 10: front roughness", select_roughness,
        lambda runs, ax: rf.plot_roughness(runs, ax[0]),
        "Delta_x(t), the spread of the front over y strips, for shocks of several Mach "
        "numbers at one delta0."),
    FigureSpec(
        "fig11", "Fig. 11: the effective potential W(delta, v_S)", theory_only,
        lambda _, ax: tf.plot_potential(ax=ax[0]),
        "App. B: W for several v_S/c0 at delta0 = 1e-3; above c0 the initial state delta0 "
        "becomes a maximum and travelling waves exist."),
    FigureSpec(
        "fig12", "Fig. 12: steady solutions of the wave equation", theory_only,
        lambda _, ax: tf.plot_steady_solutions(ax=ax[0]),
        "App. B ODE at v_S = 1.3 c0: the solitary wave without friction, and shocks with "
        "friction below (oscillatory) and above (monotonic) the critical viscosity."),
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


def draw(spec: FigureSpec, chosen: Any, out: Path) -> Figure:
    """Draw one figure into out/<name>.png and .pdf."""
    size = spec.size(chosen) if callable(spec.size) else spec.size
    caption = spec.caption(chosen) if callable(spec.caption) else spec.caption
    fig, axes = plt.subplots(1, spec.ncols, figsize=size, squeeze=False)
    spec.draw(chosen, axes[0])
    for ax, lab in zip(axes[0], spec.letters, strict=False):
        style.letter(ax, lab)
    fig.tight_layout()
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
