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
from granshock_cli.report import run_figures as rf
from granshock_cli.report import style
from granshock_cli.report import sweep_figures as sf
from granshock_cli.report import theory_figures as tf
from granshock_cli.report.data import ReportData, Run, by_delta0, pick_typical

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


def select_typical(data: ReportData) -> Run | Skip:
    run = typical(data)
    return Skip(NO_RUN) if run is None else run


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


def select_weak_strong(data: ReportData) -> tuple[Run, Run] | Skip:
    """The weakest and the strongest steady shock at the middle delta0."""
    steady = [r for r in middle_group(data) if r.summary.get("steady")]
    if len(steady) < 2:
        return Skip("needs two steady runs at one delta0")
    return (min(steady, key=lambda r: r.get("mach")), max(steady, key=lambda r: r.get("mach")))


def select_several(data: ReportData) -> list[Run] | Skip:
    dis = analysed(data)
    return dis if len(dis) >= 2 else Skip(SEVERAL)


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

def draw_fig2(run: Run, ax: Sequence[Axes]) -> None:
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


def draw_fig6(chosen: tuple[Run, Run], ax: Sequence[Axes]) -> None:
    rf.plot_shape(chosen[0], ax[0])
    rf.plot_shape(chosen[1], ax[1])


def draw_fig7(dis: list[Run], ax: Sequence[Axes]) -> None:
    sf.plot_shape_vs_mach(dis, "width", ax[0])
    sf.plot_shape_vs_mach(dis, "asymmetry", ax[1])


def fig2_caption(run: Run) -> str:
    return (f"A run at M = {run.get('mach'):.2f} (delta0 = {run.get('delta0'):.3g}, u_P = "
            f"{run.get('piston_speed'):.3g}): (a) contact pressure and (b) u/u_P on x bins at "
            "five times of the steady window; (c) front position and its linear fit.")


FIG6_ONE = FigureSpec(
    "fig6", "Fig. 6: a shock profile", select_typical,
    lambda run, ax: rf.plot_shape(run, ax[0]),
    "Co-moving mean profile of one run with the 1- and 3-term fits.")

SPECS: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig2", "Fig. 2: phenomenology of a shock", select_typical, draw_fig2, fig2_caption,
        size=(13.0, 3.8), ncols=3, letters="abc"),
    FigureSpec(
        "snapshot", "Snapshot of the shocked packing", select_typical,
        lambda run, ax: rf.plot_snapshot(run, ax[0]),
        "The last frame of the Fig. 2 run: grains coloured by u_x/u_P, the piston and the "
        "front (dashed).", size=rf.snapshot_size),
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
        "fig6", "Fig. 6: weak and strong shock profiles", select_weak_strong, draw_fig6,
        "Co-moving mean profiles of (a) the weakest and (b) the strongest steady shock at one "
        "delta0, with the fits u_P/(1 + sum exp(p_i (X - X0))) with one and three terms.",
        size=(11.0, 4.0), ncols=2, letters="ab", fallback=FIG6_ONE),
    FigureSpec(
        "fig7", "Fig. 7: width and asymmetry against Mach number", select_several, draw_fig7,
        "(a) Shock width Delta = u_P / max(du/dx) in diameters and (b) asymmetry Q, from the "
        "three-term fits, coloured by delta0.", size=(11.0, 4.0), ncols=2, letters="bc"),
    FigureSpec(
        "fig8", "Fig. 8: the Hugoniot", select_several,
        lambda dis, ax: sf.plot_hugoniot(dis, ax[0]),
        "P-V states behind the front from the jump conditions V/V0 = 1 - u_P/v_S, P - P0 = "
        "rho0 u_P v_S (filled) and measured sigma_xx and density (open), with Rayleigh lines "
        "from the initial state. Binning grains by centre resolves measured V/V0 to about 1 % "
        "in narrow boxes, so the open symbols of the weakest shocks scatter around V/V0 = 1."),
    FigureSpec(
        "fig9", "Fig. 9: Dyakov stability", select_dyakov,
        lambda collapse, ax: sf.plot_dyakov(collapse, ax[0]),
        "L = j^2 dV/dP along each delta0's Hugoniot (o: from the fitted master curve, x: "
        "finite differences of the data) against the Mach number behind the front; stable "
        "between -1 and 1 + 2 M_S."),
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
