"""The admitted (delta0, u_P) envelope of the extremes grid
(``python -m tests.validation.extremes``).

An envelope is what :func:`granshock_cli.experiment.limits.config_refusal` says on a
regular grid of (delta0, u_P) for one packing config: a reason code per cell (0:
admitted, else the index of the refusal in ``reasons``). The points are the rows of
``benchmarks/results/extremes.json``: the grid's runs, refusals and failures. Each
dimension is its own panel (:func:`by_dimension`): disks' limits and spheres' differ.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D

from granshock_cli.report import style

SHADES = ("#ffffff", "#f4a582", "#ca0020", "#92c5de", "#bababa", "#999999")
ALPHA_COLOURS = {2.0: "tab:green", 2.5: "tab:blue", 3.0: "tab:purple"}
MARKERS = {"disordered": "o", "hexagonal": "s", "chain": "D", "fcc": "^"}


def vacuum_x(envelope: dict) -> float:
    """Where delta0 = 0 is drawn: a third of a decade left of the envelope's edge."""
    return float(envelope["delta0"][0]) / 10.0 ** 0.75


def plot_envelope(envelopes: list[dict], points: list[dict], ax=None):
    """The first envelope's refusals shaded by reason, every envelope's admitted region
    outlined in its alpha's colour, u_P = u_P* dashed, and the grid's points: filled
    if they ran, crosses if refused, red squares if they failed; delta0 = 0 (the sonic
    vacuum, no u_P*) in a strip at the left."""
    _, ax = style.new_axes(ax)
    first = envelopes[0]
    d0 = np.asarray(first["delta0"], float)
    u = np.asarray(first["u_p"], float)
    codes = np.asarray(first["codes"], int)
    n_reasons = len(first["reasons"])
    cmap = ListedColormap(SHADES[:n_reasons])
    ax.pcolormesh(d0, u, codes, cmap=cmap, vmin=-0.5, vmax=n_reasons - 0.5, shading="nearest",
                  rasterized=True)
    handles = [Line2D([], [], ls="none", marker="s", ms=9, mfc=SHADES[i], mec="0.5",
                      label=f"refused ({first['alpha']:g}): {first['reasons'][i]}")
               for i in sorted(set(codes.ravel().tolist()) - {0})]
    for env in envelopes:
        colour = ALPHA_COLOURS.get(env["alpha"], "k")
        ax.contour(np.asarray(env["delta0"]), np.asarray(env["u_p"]),
                   (np.asarray(env["codes"]) == 0).astype(float), levels=[0.5],
                   colors=[colour], linewidths=1.2)
        ax.plot(env["delta0"], env["u_star"], "--", color=colour, lw=0.8)
        handles.append(Line2D([], [], color=colour, label=rf"admitted, $\alpha$ = "
                              f"{env['alpha']:g} (dashed: $u_P^*$)"))
    draw_points(ax, points, vacuum_x(first))
    ax.axvline(vacuum_x(first) * 10.0 ** 0.4, color="0.3", lw=0.6)
    ax.text(vacuum_x(first), math.sqrt(u[0] * u[-1]), r"$\delta_0 = 0$ (sonic vacuum)",
            ha="center", va="center", rotation=90, fontsize=7)
    handles += [Line2D([], [], ls="none", marker=MARKERS[k], color="0.3", label=f"ran: {k}")
                for k in MARKERS if any(p["scene"] == k and p["outcome"] == "ran"
                                        for p in points)]
    handles += [Line2D([], [], ls="none", marker="o", color="0.3", label="grid point: ran"),
                Line2D([], [], ls="none", marker="x", color="0.3", label="grid point: refused"),
                Line2D([], [], ls="none", marker="s", mfc="none", mec="red",
                       label="grid point: failed")]
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(vacuum_x(first) / 10.0 ** 0.4, d0[-1])
    ax.set_ylim(u[0], u[-1])
    ax.set_xlabel(r"$\delta_0\ [d]$")
    ax.set_ylabel(style.U_P)
    what = "spheres" if first.get("dimension", 2) == 3 else "disks"
    ax.set_title(f"Admitted piston speeds, disordered {what} N = {first['n_particles']} "
                 f"(aspect {first.get('aspect_ratio', 4.0):g}), "
                 f"max_overlap {first['max_overlap']:g}", fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0),
              framealpha=0.9)
    return ax


def by_dimension(envelopes: list[dict], points: list[dict]) -> dict:
    """{dimension: (its envelopes, its points)} for each dimension with an envelope, in
    order (rows and envelopes without a dimension are 2D: files from before 3D)."""
    dims = sorted({e.get("dimension", 2) for e in envelopes})
    return {d: ([e for e in envelopes if e.get("dimension", 2) == d],
                [p for p in points if p.get("dimension", 2) == d]) for d in dims}


def draw_points(ax, points: list[dict], x_vacuum: float) -> None:
    """The grid's points at (delta0, u_P); those without a u_P (a speed_ratio where
    u_P* = 0) are left out."""
    for p in points:
        u = p.get("piston_speed") or p.get("u_p_requested")
        if u is None or not math.isfinite(u) or u <= 0:
            continue
        d = p.get("delta0") if p.get("delta0") is not None else p["delta0_target"]
        x = d if d > 0 else x_vacuum
        colour = ALPHA_COLOURS.get(p["alpha"], "k")
        marker = MARKERS.get(p["scene"], "o")
        if p["outcome"] == "ran":
            ax.plot(x, u, marker, color=colour, ms=4, mec="k", mew=0.3)
        elif p["outcome"] == "refused":
            ax.plot(x, u, "x", color=colour, ms=5)
        else:
            ax.plot(x, u, "s", mfc="none", mec="red", ms=7)
