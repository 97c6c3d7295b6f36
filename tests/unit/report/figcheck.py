"""What every figure of the report must be, checked on the drawn matplotlib figure.

* each panel shows data: an artist with finite values in data coordinates (a line
  of two points or more, markers, grains), not only a text box or a reference line;
* each panel has both axes labelled (an inset: its x axis or a title);
* the panel letters drawn are the letters the caption names, and a figure of one
  panel has none;
* an inset covers no line or marker of its panel;
* a log axis over at most two decades is labelled in plain numbers (no "x10^0").

Written apart from the report's own helpers (style.drawn_points and friends), so
that a mistake there cannot hide itself.
"""

from __future__ import annotations

import math
import re

import numpy as np
from matplotlib.collections import Collection, LineCollection, PolyCollection

LETTER = re.compile(r"^\(([a-z])\)$")
# "(b) Shock width ...", "... and (c) asymmetry": a letter in parentheses standing alone
# (not Delta_x(t), a function's argument)
CAPTION_LETTER = re.compile(r"(?:^|(?<=[\s;,.]))\(([a-z])\)(?=\s)")


def panels(fig) -> list:
    """The main axes of a figure: not colour bars, not insets."""
    insets = {c for ax in fig.axes for c in ax.child_axes}
    return [ax for ax in fig.axes if ax not in insets and not hasattr(ax, "_colorbar")
            and ax.get_label() != "<colorbar>"]


def finite_points(ax) -> np.ndarray:
    """Every vertex of the lines, markers and collections of ``ax`` drawn in data
    coordinates, as display coordinates (lines densified along their segments)."""
    out = []
    for line in ax.lines:
        if line.get_transform() != ax.transData:
            continue  # axhline, axvline: a reference, not data
        xy = np.asarray(line.get_xydata(), float)
        xy = xy[np.isfinite(xy).all(axis=1)] if len(xy) else xy
        if len(xy) == 0:
            continue
        d = ax.transData.transform(xy)
        if line.get_linestyle() not in ("None", "none", "", " ") and len(d) > 1:
            s = np.linspace(0, 1, 25, endpoint=False)[:, None, None]
            d = np.concatenate([(d[:-1][None] + s * (d[1:] - d[:-1])[None]).reshape(-1, 2), d])
        out.append(d)
    for coll in ax.collections:
        if isinstance(coll, PolyCollection):
            continue  # a band (fill_between): drawn behind the data
        if isinstance(coll, LineCollection):
            for seg in coll.get_segments():
                seg = np.asarray(seg, float)
                seg = seg[np.isfinite(seg).all(axis=1)]
                if len(seg):
                    out.append(ax.transData.transform(seg))
        elif isinstance(coll, Collection):
            offs = np.asarray(coll.get_offsets(), float)
            offs = offs[np.isfinite(offs).all(axis=1)] if offs.ndim == 2 else offs[:0]
            if len(offs):
                out.append(ax.transData.transform(offs))
    return np.concatenate(out) if out else np.zeros((0, 2))


def has_data(ax) -> bool:
    return len(finite_points(ax)) >= 2


def letters_drawn(ax) -> list[str]:
    return [m.group(1) for t in ax.texts if (m := LETTER.match(t.get_text()))]


def tick_texts(axis) -> list[str]:
    """The labels of the ticks in view (major and minor) that have a text."""
    lo, hi = sorted(axis.get_view_interval())
    out = []
    for minor in (False, True):
        for loc, label in zip(axis.get_ticklocs(minor=minor), axis.get_ticklabels(minor=minor),
                              strict=False):
            if lo <= loc <= hi and label.get_visible() and label.get_text():
                out.append(label.get_text())
    return out


def as_number(label: str) -> float | None:
    text = label.replace("$", "").replace("\\mathdefault{", "").replace("}", "")
    text = text.replace("\u2212", "-").strip()
    try:
        return float(text)
    except ValueError:
        return None


def log_problems(ax, where: str) -> list[str]:
    out = []
    lims = {"x": ax.get_xlim(), "y": ax.get_ylim()}
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        if axis.get_scale() != "log":
            continue
        lo, hi = sorted(lims[name])
        texts = tick_texts(axis)
        for t in texts:
            if "times10^{0}" in t.replace("\\", "").replace(" ", ""):
                out.append(f"{where}: {name} tick label {t!r} is a times-ten-to-the-zero")
        if lo > 0 and math.log10(hi / lo) <= 2.0:
            bad = [t for t in texts if as_number(t) is None]
            if bad:
                out.append(f"{where}: {name} axis over {math.log10(hi / lo):.2f} decades "
                           f"labelled {bad}, not plain numbers")
    return out


def inset_problems(ax, where: str) -> list[str]:
    out = []
    pts = finite_points(ax)
    for ins in ax.child_axes:
        box = ins.get_window_extent()
        inside = ((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0)
                  & (pts[:, 1] < box.y1))
        if inside.any():
            out.append(f"{where}: the inset covers {int(inside.sum())} points of its panel")
        if not (ins.get_xlabel() or ins.get_title()):
            out.append(f"{where}: an inset without a label or a title")
        out += log_problems(ins, where + " inset")
    return out


def problems(fig, caption: str) -> list[str]:
    """Everything wrong with one drawn figure and its caption ([] when it is right)."""
    fig.canvas.draw()  # tick labels and inset positions are set at drawing time
    out = []
    axes = panels(fig)
    drawn = []
    for i, ax in enumerate(axes):
        where = f"panel {i + 1}"
        if not has_data(ax):
            out.append(f"{where}: no data drawn (only text or reference lines)")
        if not ax.get_xlabel() or not ax.get_ylabel():
            out.append(f"{where}: axis label missing ({ax.get_xlabel()!r}, {ax.get_ylabel()!r})")
        drawn += letters_drawn(ax)
        out += log_problems(ax, where) + inset_problems(ax, where)
    named = sorted(set(CAPTION_LETTER.findall(caption)))
    if sorted(drawn) != named:
        out.append(f"panel letters drawn {drawn}, caption names {named}")
    if len(axes) > 1 and len(drawn) != len(axes):
        out.append(f"{len(axes)} panels but {len(drawn)} letters")
    if len(axes) == 1 and drawn:
        out.append(f"one panel, lettered {drawn}")
    if not caption.strip():
        out.append("no caption")
    return out
