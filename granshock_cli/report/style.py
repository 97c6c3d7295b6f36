"""One look for every figure: sizes, fonts, colours by delta0 (as in the paper)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed anywhere

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import cm, colors
from matplotlib.ticker import LogFormatterSciNotation

RC = {
    "figure.figsize": (6.4, 4.4),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "font.size": 10,
    "axes.labelsize": 11,
    "axes.titlesize": 11,
    "legend.fontsize": 8.5,
    "legend.frameon": False,
    "axes.grid": False,
    "lines.linewidth": 1.4,
    "lines.markersize": 5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
}
plt.rcParams.update(RC)

CMAP = matplotlib.colormaps["viridis"]

# axis labels with units (project units: d, rho = 1, E* = 1)
X = r"$x\ [d]$"
T = r"$t\ [d\,\sqrt{\rho/E^*}]$"
U_P = r"$u_P\ [\sqrt{E^*/\rho}]$"
V_S = r"$v_S\ [\sqrt{E^*/\rho}]$"
P = r"$P\ [E^*]$"
DELTA0 = r"$\delta_0\ [d]$"


class Delta0Colours:
    """A colour per delta0, on a log scale over the values present."""

    def __init__(self, values):
        vals = [v for v in values if v and v > 0]
        lo, hi = (min(vals), max(vals)) if vals else (1e-4, 1e-2)
        if lo == hi:
            lo, hi = lo / 2, hi * 2
        self.norm = colors.LogNorm(vmin=lo, vmax=hi)

    def __call__(self, value):
        return CMAP(0.9 * self.norm(value)) if value and value > 0 else "0.3"

    def colorbar(self, fig, ax, label=DELTA0):
        sm = cm.ScalarMappable(norm=self.norm, cmap=colors.ListedColormap(CMAP(
            [0.9 * i / 255 for i in range(256)])))
        return fig.colorbar(sm, ax=ax, label=label, pad=0.02)


def fmt_delta(d: float) -> str:
    """delta0 = 4.5 x 10^-4 style label (two significant digits)."""
    if not d:
        return r"$\delta_0 = 0$"
    e = math.floor(math.log10(d))
    m = float(f"{d / 10**e:.2g}")
    if m >= 10:  # 9.99e-5 rounds up to 10 x 10^-5
        m, e = m / 10, e + 1
    if m == 1:
        return rf"$\delta_0 = 10^{{{e}}}$"
    return rf"$\delta_0 = {m:g}\times10^{{{e}}}$"


def letter(ax, text: str) -> None:
    """Panel label (a), (b), ... in the upper left corner, outside the data."""
    ax.text(-0.12, 1.02, f"({text})", transform=ax.transAxes, fontsize=11, fontweight="bold",
            va="bottom")


# ---- log-axis tick labels ----

PLAIN_DECADES = 2.0  # a log axis spanning at most this many decades is labelled in plain numbers


class PlainLogFormatter(LogFormatterSciNotation):
    """matplotlib's log labels (the same ticks labelled), written as plain numbers
    (0.2, 1, 1.5) when the axis spans at most :data:`PLAIN_DECADES` decades:
    on a short range the default writes 1.2x10^0, which nobody reads at a glance."""

    def __call__(self, x, pos=None):
        text = super().__call__(x, pos)
        if not text:
            return text
        lo, hi = self.axis.get_view_interval()
        if lo > 0 and hi > 0 and abs(math.log10(hi / lo)) <= PLAIN_DECADES:
            return self.fix_minus(plain_number(x))
        return text


def plain_number(x: float) -> str:
    """A tick value in three significant digits, without a times-ten factor."""
    return f"{x:.3g}"


def readable_log_ticks(fig) -> None:
    """Plain-number labels (:class:`PlainLogFormatter`) on every log axis of ``fig``,
    insets included, where matplotlib's own log labels are in use (a panel that set
    its own formatter keeps it)."""
    for ax in all_axes(fig):
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() != "log":
                continue
            if type(axis.get_major_formatter()) is LogFormatterSciNotation:
                axis.set_major_formatter(PlainLogFormatter(labelOnlyBase=True))
            if type(axis.get_minor_formatter()) is LogFormatterSciNotation:
                axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False))


def all_axes(fig) -> list:
    """The axes of a figure with their insets (matplotlib keeps insets apart)."""
    out = []
    for ax in fig.axes:
        out.append(ax)
        out += [c for c in ax.child_axes if c not in out]
    return out


# ---- insets where they hide nothing ----

def drawn_points(ax, per_segment: int = 40) -> np.ndarray:
    """The points the lines and markers of ``ax`` pass through, in axes coordinates
    (each straight segment sampled, so a two-point line is seen along its length;
    filled areas are not counted: a band behind the data may be covered)."""
    to_axes = ax.transAxes.inverted()
    parts = []

    def add(xy_display):
        xy = to_axes.transform(xy_display)
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) > 1:
            s = np.linspace(0.0, 1.0, per_segment, endpoint=False)[:, None, None]
            seg = xy[:-1][None] + s * (xy[1:] - xy[:-1])[None]
            parts.append(seg.reshape(-1, 2))
        parts.append(xy)

    for line in ax.lines:
        xy = np.asarray(line.get_xydata(), float)
        if len(xy) == 0:
            continue
        if line.get_linestyle() in ("None", "none", "", " "):
            parts.append(to_axes.transform(ax.transData.transform(xy)))
        else:
            add(ax.transData.transform(xy))
    for coll in ax.collections:
        if hasattr(coll, "get_segments"):  # error bars
            for seg in coll.get_segments():
                if len(seg):
                    add(ax.transData.transform(np.asarray(seg, float)))
        elif type(coll).__name__ == "PathCollection":  # scatter markers
            offs = np.asarray(coll.get_offsets(), float)
            if len(offs):
                parts.append(to_axes.transform(ax.transData.transform(offs)))
    if not parts:
        return np.zeros((0, 2))
    pts = np.concatenate(parts)
    return pts[np.isfinite(pts).all(axis=1)]


# room around an inset's frame for its tick labels (left, below) and title (above),
# in axes fractions: (left, bottom, right, top)
INSET_PAD = (0.07, 0.09, 0.01, 0.06)


def covered(points: np.ndarray, rect, pad=INSET_PAD) -> int:
    """How many of ``points`` (axes coordinates) fall in rect = (x, y, w, h) with the
    room ``pad`` of its labels around it."""
    x, y, w, h = rect
    left, bottom, right, top = pad
    inside = ((points[:, 0] >= x - left) & (points[:, 0] <= x + w + right)
              & (points[:, 1] >= y - bottom) & (points[:, 1] <= y + h + top))
    return int(inside.sum())


def free_inset(ax, candidates, room=None):
    """An inset on the first of ``candidates`` (axes-coordinate rects) that covers
    no line or marker of ``ax``. When every one covers some, the inset goes on
    ``room`` (a rect along the bottom) after the y range is extended downwards so
    that the data move up, clear of it; without ``room``, on the least covered."""
    ax.autoscale_view()
    pts = drawn_points(ax)
    counts = [covered(pts, r) for r in candidates]
    if 0 in counts:
        return ax.inset_axes(list(candidates[counts.index(0)]))
    if room is None:
        return ax.inset_axes(list(candidates[counts.index(min(counts))]))
    _, y, _, h = room
    top = y + h + INSET_PAD[3] + 0.02  # the data must sit above this fraction
    lo, hi = ax.get_ylim()
    for _ in range(4):  # once is enough unless a point sits below the old range
        if covered(drawn_points(ax), room) == 0:
            break
        if ax.get_yscale() == "log":
            ax.set_ylim(lo / (hi / lo) ** (top / (1 - top)), hi)
        else:
            ax.set_ylim(lo - (hi - lo) * top / (1 - top), hi)
        lo, hi = ax.get_ylim()
    return ax.inset_axes(list(room))


def new_axes(ax=None, figsize=None):
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize)
    return fig, ax


def save(fig, stem) -> list[str]:
    """PNG and PDF beside each other; returns the file names written."""
    out = []
    for ext in ("png", "pdf"):
        path = f"{stem}.{ext}"
        fig.savefig(path)
        out.append(path)
    plt.close(fig)
    return out
