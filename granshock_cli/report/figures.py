"""Every figure of the report, each from data when the data exist."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt

from granshock_cli.report import crystal_figures as cf
from granshock_cli.report import run_figures as rf
from granshock_cli.report import style
from granshock_cli.report import sweep_figures as sf
from granshock_cli.report import theory_figures as tf
from granshock_cli.report.data import ReportData, by_delta0, pick_typical


@dataclass
class Figure:
    name: str
    title: str
    caption: str
    files: list[str] = field(default_factory=list)
    skipped: str = ""  # why there is no figure (no data)


def _make(out: Path, name, title, caption, draw, figsize=(6.4, 4.4), ncols=1,
          letters: str = "") -> Figure:
    fig, axes = plt.subplots(1, ncols, figsize=figsize, squeeze=False)
    draw(fig, axes[0])
    for ax, lab in zip(axes[0], letters, strict=False):
        style.letter(ax, lab)
    fig.tight_layout()
    return Figure(name, title, caption, style.save(fig, str(out / name)))


def build_all(data: ReportData, out: Path) -> list[Figure]:
    out.mkdir(parents=True, exist_ok=True)
    figs: list[Figure] = []
    dis = [r for r in data.disordered if r.get("v_S") == r.get("v_S")]  # analysed ones
    typical = pick_typical(dis)

    def skip(name, title, why):
        figs.append(Figure(name, title, "", skipped=why))

    if typical is not None:
        figs.append(_make(out, "fig2", "Fig. 2: phenomenology of a shock",
                          f"A run at M = {typical.get('mach'):.2f} (delta0 = "
                          f"{typical.get('delta0'):.3g}, u_P = {typical.get('piston_speed'):.3g}):"
                          " (a) contact pressure and (b) u/u_P on x bins at five times of the "
                          "steady window; (c) front position and its linear fit.",
                          lambda f, a: (rf.plot_profiles(typical, "pressure", a[0]),
                                        rf.plot_profiles(typical, "u_x", a[1], normalise=True),
                                        rf.plot_front(typical, a[2])),
                          figsize=(13.0, 3.8), ncols=3, letters="abc"))
        figs.append(_make(out, "snapshot", "Snapshot of the shocked packing",
                          "The last frame of the Fig. 2 run: grains coloured by u_x/u_P, the "
                          "piston and the front (dashed).",
                          lambda f, a: rf.plot_snapshot(typical, a[0]),
                          figsize=rf.snapshot_size(typical)))
    else:
        skip("fig2", "Fig. 2: phenomenology of a shock", "no analysed disordered run")
        skip("snapshot", "Snapshot of the shocked packing", "no analysed disordered run")

    undamped, damped = cf.split(data.crystal)
    if undamped is not None or damped:
        figs.append(_make(out, "fig3", "Fig. 3: shocks in a granular crystal",
                          "Hexagonal crystal at delta0 = 0: (b) u/u_P without dissipation, "
                          "ringing behind the front; (c) with a normal dashpot below (thin) "
                          "and above (thick) the critical viscosity of App. B.",
                          lambda f, a: (cf.plot_crystal_undamped(undamped, a[0]) if undamped
                                        else a[0].set_axis_off(),
                                        cf.plot_crystal_damped(damped, a[1]) if damped
                                        else a[1].set_axis_off()),
                          figsize=(11.0, 4.0), ncols=2, letters="bc"))
    else:
        skip("fig3", "Fig. 3: shocks in a granular crystal",
             "no hexagonal-crystal runs among the inputs (run configs/sweep_crystal.yaml)")

    if data.collapse and dis:
        figs.append(_make(out, "fig5", "Fig. 5: shock speed and the master curve",
                          "(a) v_S against u_P for each delta0 with the theory using the fitted "
                          "c0 and u_P*; inset c0(delta0) and delta0^(1/4). (b) The collapse "
                          "M(u_P/u_P*) on the theory's master curve, and u_P^(1/5); inset "
                          "u_P*(delta0) and delta0^(5/4).",
                          lambda f, a: (sf.plot_speed(dis, data.collapse, a[0]),
                                        sf.plot_collapse(dis, data.collapse, a[1])),
                          figsize=(12.0, 4.8), ncols=2, letters="ab"))
    else:
        skip("fig5", "Fig. 5: shock speed and the master curve",
             "needs a sweep over delta0 and u_P (collapse.json)")

    groups = by_delta0(dis)
    mid = list(groups.values())[len(groups) // 2] if groups else []
    steady = [r for r in mid if r.summary.get("steady")]
    if len(steady) >= 2:
        weak = min(steady, key=lambda r: r.get("mach"))
        strong = max(steady, key=lambda r: r.get("mach"))
        figs.append(_make(out, "fig6", "Fig. 6: weak and strong shock profiles",
                          "Co-moving mean profiles of (a) the weakest and (b) the strongest "
                          "steady shock at one delta0, with the fits u_P/(1 + sum exp(p_i "
                          "(X - X0))) with one and three terms.",
                          lambda f, a: (rf.plot_shape(weak, a[0]), rf.plot_shape(strong, a[1])),
                          figsize=(11.0, 4.0), ncols=2, letters="ab"))
    elif typical is not None:
        figs.append(_make(out, "fig6", "Fig. 6: a shock profile",
                          "Co-moving mean profile of one run with the 1- and 3-term fits.",
                          lambda f, a: rf.plot_shape(typical, a[0])))
    else:
        skip("fig6", "Fig. 6: weak and strong shock profiles", "no analysed disordered run")

    if len(dis) >= 2:
        figs.append(_make(out, "fig7", "Fig. 7: width and asymmetry against Mach number",
                          "(a) Shock width Delta = u_P / max(du/dx) in diameters and (b) "
                          "asymmetry Q, from the three-term fits, coloured by delta0.",
                          lambda f, a: (sf.plot_shape_vs_mach(dis, "width", a[0]),
                                        sf.plot_shape_vs_mach(dis, "asymmetry", a[1])),
                          figsize=(11.0, 4.0), ncols=2, letters="bc"))
        figs.append(_make(out, "fig8", "Fig. 8: the Hugoniot",
                          "P-V states behind the front from the jump conditions V/V0 = 1 - "
                          "u_P/v_S, P - P0 = rho0 u_P v_S (filled) and measured sigma_xx and "
                          "density (open), with Rayleigh lines from the initial state. Binning "
                          "grains by centre resolves measured V/V0 to about 1 % in narrow "
                          "boxes, so the "
                          "open symbols of the weakest shocks scatter around V/V0 = 1.",
                          lambda f, a: sf.plot_hugoniot(dis, a[0])))
    else:
        skip("fig7", "Fig. 7: width and asymmetry against Mach number", "needs several runs")
        skip("fig8", "Fig. 8: the Hugoniot", "needs several runs")

    if data.collapse and any("dyakov" in g for g in data.collapse.get("per_delta0", {}).values()):
        figs.append(_make(out, "fig9", "Fig. 9: Dyakov stability",
                          "L = j^2 dV/dP along each delta0's Hugoniot (o: from the fitted "
                          "master curve, x: finite differences of the data) against the Mach "
                          "number behind the front; stable between -1 and 1 + 2 M_S.",
                          lambda f, a: sf.plot_dyakov(data.collapse, a[0])))
    else:
        skip("fig9", "Fig. 9: Dyakov stability", "needs a sweep over u_P (collapse.json)")

    rough = [r for r in (mid or ([typical] if typical else []))
             if (r.data.analysis or {}).get("roughness_series")]
    if rough:
        pick = rough if len(rough) <= 5 else [rough[i] for i in
                                              sorted({round(j * (len(rough) - 1) / 4)
                                                      for j in range(5)})]
        figs.append(_make(out, "fig10", "Fig. 10: front roughness",
                          "Delta_x(t), the spread of the front over y strips, for shocks of "
                          "several Mach numbers at one delta0.",
                          lambda f, a: rf.plot_roughness(pick, a[0])))
    else:
        skip("fig10", "Fig. 10: front roughness", "no run with several y strips")

    figs.append(_make(out, "fig11", "Fig. 11: the effective potential W(delta, v_S)",
                      "App. B: W for several v_S/c0 at delta0 = 1e-3; above c0 the initial "
                      "state delta0 becomes a maximum and travelling waves exist.",
                      lambda f, a: tf.plot_potential(ax=a[0])))
    figs.append(_make(out, "fig12", "Fig. 12: steady solutions of the wave equation",
                      "App. B ODE at v_S = 1.3 c0: the solitary wave without friction, and "
                      "shocks with friction below (oscillatory) and above (monotonic) the "
                      "critical viscosity.",
                      lambda f, a: tf.plot_steady_solutions(ax=a[0])))
    return figs
