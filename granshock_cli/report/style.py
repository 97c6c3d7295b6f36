"""One look for every figure: sizes, fonts, colours by delta0 (as in the paper)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed anywhere

import matplotlib.pyplot as plt
from matplotlib import cm, colors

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
