"""Figures of single runs: Fig. 2 (profiles, front), Fig. 6 (shapes), Fig. 10
(roughness) and a snapshot of the grains.

Spheres (a 3D run) are drawn in their section by the mid-plane z = Lz / 2 on the
x-y plane: each sphere the plane cuts as the circle where it cuts it, of radius
sqrt(R^2 - dz^2) (dz: the centre's distance from the plane, across the z period),
so the picture is the packing's true cross-section, not an overlapping projection.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection

from granshock_cli.analysis.shape import front_model
from granshock_cli.report import style


def _records(run, n=5):
    """Record indices spread over the fit window (or the whole run)."""
    a = run.data.analysis or {}
    t = run.data.series["time"]
    fit = a.get("speed_fit") or {}
    lo, hi = fit.get("t_start", t[0]), fit.get("t_end", t[-1])
    idx = np.nonzero((t >= lo) & (t <= hi))[0]
    idx = idx if len(idx) >= n else np.arange(len(t))
    return idx[np.linspace(0, len(idx) - 1, n).round().astype(int)]


def plot_profiles(run, field="pressure", ax=None, normalise=False):
    """A binned profile (``field``) at several times of one run."""
    _, ax = style.new_axes(ax)
    d = run.data
    x = 0.5 * (d.edges[1:] + d.edges[:-1])
    u_p = run.get("piston_speed")
    recs = _records(run)
    for i, k in enumerate(recs):
        y = d.profiles[field][k] / (u_p if normalise else 1.0)
        ax.plot(x, y, color=style.CMAP(0.15 + 0.7 * i / max(len(recs) - 1, 1)),
                label=rf"$t = {d.series['time'][k]:.0f}$")
    ax.set_xlabel(style.X)
    ax.set_ylabel(r"$u/u_P$" if normalise else {"pressure": style.P}.get(field, field))
    ax.legend(loc="upper right")
    return ax


def plot_front(run, ax=None):
    """Front position against time with the linear fit of the steady window."""
    _, ax = style.new_axes(ax)
    d = run.data
    t, x = d.series["time"], d.series["front"]
    ax.plot(t, x, ".", ms=3, color="0.3", label="front")
    fit = (d.analysis or {}).get("speed_fit")
    if fit:
        tt = np.array([fit["t_start"], fit["t_end"]])
        ax.plot(tt, fit["x0"] + fit["v_s"] * tt, "-", color="C3",
                label=rf"$v_S = {fit['v_s']:.4g} \pm {fit['v_s_err']:.1g}$")
    ax.set_xlabel(style.T)
    ax.set_ylabel(r"$x_{\rm front}\ [d]$")
    ax.legend(loc="upper left")
    return ax


def plot_shape(run, ax=None, terms=(1, 3)):
    """The co-moving mean profile u(X)/u_P with the fitted front model(s)."""
    _, ax = style.new_axes(ax)
    a = run.data.analysis or {}
    prof = a.get("profile")
    u_p = run.get("piston_speed")
    if prof:
        X = np.array(prof["X"], float)
        u = np.array([np.nan if v is None else v for v in prof["u"]], float)
        ax.plot(X, u / u_p, ".", ms=3, color="0.35", label="data (co-moving average)")
        fine = np.linspace(np.nanmin(X), np.nanmax(X), 2000)
        for n_terms, colour in zip(terms, ("C0", "C3"), strict=False):
            f = a.get(f"fit{n_terms}")
            if f:
                ax.plot(fine, front_model(fine, 1.0, f["x0"], *f["p"]), color=colour,
                        label=f"fit, {n_terms} term{'s' if n_terms > 1 else ''}")
        w = a.get("width")
        ax.set_xlim(-8 * (w or 10), 6 * (w or 10))
    ax.set_xlabel(r"$X = x - x_{\rm front}\ [d]$")
    ax.set_ylabel(r"$u/u_P$")
    ax.set_title(rf"$M = {run.get('mach'):.2f}$, $\Delta = {run.get('width'):.1f}\,d$, "
                 rf"$Q = {run.get('asymmetry'):.2f}$")
    ax.legend(loc="upper right")
    return ax


def plot_roughness(runs, ax=None):
    """Front roughness Delta_x(t) for several runs, labelled by Mach number."""
    _, ax = style.new_axes(ax)
    for i, r in enumerate(sorted(runs, key=lambda r: r.get("mach"))):
        a = r.data.analysis or {}
        rough = a.get("roughness_series")
        if not rough:
            continue
        rough = np.asarray(rough, float)
        k = min(9, len(rough))  # running mean over 9 records: the strips are few and noisy
        smooth = np.convolve(rough, np.ones(k) / k, mode="same")
        colour = style.CMAP(0.1 + 0.8 * i / max(len(runs) - 1, 1))
        t = r.data.series["time"]
        ax.plot(t, rough, color=colour, lw=0.5, alpha=0.35)
        ax.plot(t, smooth, color=colour, label=rf"$M = {r.get('mach'):.2f}$")
    ax.set_xlabel(style.T)
    ax.set_ylabel(r"$\Delta x\ [d]$")
    ax.legend(loc="upper left")
    return ax


def snapshot_size(run) -> tuple[float, float]:
    """A figure size that fits the box's aspect ratio (plus room for the colour bar)."""
    box = run.data.box
    width = 10.0
    return width, min(8.0, max(2.2, 1.3 + 0.85 * width * box.ly / box.lx))


def section_radius(pos: np.ndarray, radius: np.ndarray, lz: float) -> np.ndarray:
    """The radius [d] of each sphere's circle in the plane z = lz / 2: sqrt(R^2 - dz^2)
    with dz the centre's distance from the plane across the z period, 0 for a sphere
    the plane misses (|dz| >= R)."""
    dz = pos[:, 2] - 0.5 * lz
    dz = dz - lz * np.round(dz / lz)  # the nearest image of the plane
    return np.sqrt(np.maximum(radius * radius - dz * dz, 0.0))


def plane_view(pos: np.ndarray, radius: np.ndarray, box) -> tuple[np.ndarray, np.ndarray]:
    """What is drawn of the grains on the x-y plane: (centres (N, 2), radii (N,)) [d].
    Disks as they are (the arrays given); spheres by their mid-plane section
    (:func:`section_radius`; radius 0 for those the plane misses, drawn as nothing)."""
    if box.lz is None:
        return pos, radius
    return np.ascontiguousarray(pos[:, :2]), section_radius(pos, radius, box.lz)


SECTION_NOTE = ("Spheres in the section by the mid-plane z = Lz/2 = {z:.3g} d: each sphere "
                "the plane cuts drawn as its circle there, of radius sqrt(R^2 - dz^2) (dz: "
                "its centre's distance from the plane).")


def section_note(box) -> str:
    """The caption's sentence on what a 3D picture shows; empty for disks."""
    return "" if box.lz is None else " " + SECTION_NOTE.format(z=0.5 * box.lz)


def plot_snapshot(run, ax=None):
    """The last stored frame: grains coloured by u_x / u_P, the front marked; spheres
    in their mid-plane section (:func:`plane_view`)."""
    fig, ax = style.new_axes(ax, figsize=snapshot_size(run))
    d = run.frames
    vel_x = _frame_velocity(run)
    u_p = run.get("piston_speed")
    pos, radius = plane_view(d.positions[-1], d.radius, d.box)
    coll = grain_collection(ax, radius, pos, d.box)
    coll.set_array(np.clip(vel_x / u_p, -0.5, 2.0))
    ax.axvline(d.series["front"][-1], color="k", lw=1.2, ls="--", label="front")
    ax.axvline(d.series["piston_position"][-1], color="0.2", lw=3, label="piston")
    fig.colorbar(coll, ax=ax, label=r"$u_x/u_P$", pad=0.01, fraction=0.02, aspect=10)
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.01), ncol=2, fontsize=8)
    where = "" if d.box.lz is None else rf", section $z = {0.5 * d.box.lz:.3g}\,d$"
    ax.set_title(rf"$t = {d.frames_time[-1]:.0f}\ d\,\sqrt{{\rho/E^*}}${where}", loc="left",
                 fontsize=10)
    return ax


def grain_collection(ax, radius, pos, box) -> EllipseCollection:
    """The grains as disks of their true size on axes spanning the box, coloured by
    the values set with ``set_array`` (u_x / u_P on 0 to 1.5, coolwarm): the
    snapshot and the movie draw them alike."""
    coll = EllipseCollection(2 * radius, 2 * radius, np.zeros_like(radius), units="xy",
                             offsets=pos, offset_transform=ax.transData, cmap="coolwarm",
                             edgecolors="none")
    coll.set_array(np.zeros_like(radius))
    coll.set_clim(0.0, 1.5)
    ax.add_collection(coll)
    ax.set_xlim(box.x_lo - 1, box.x_hi + 1)
    ax.set_ylim(0, box.ly)
    ax.set_aspect("equal")
    ax.set_xlabel(style.X)
    ax.set_ylabel(r"$y\ [d]$")
    return coll


def _frame_velocity(run):
    from granshock_cli import storage  # the velocities are only needed here

    with storage.h5_dataset(run.path, "particles/all/velocity/value", index=-1) as v:
        return v[:, 0]
