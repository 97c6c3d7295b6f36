"""What the report says, as data: sections of blocks, computed once from
``ReportData`` and the figures, and rendered to HTML and Markdown by
``report.render``.

To add a section, write a function here that returns it and list it in
``sections``; both renderers draw it without change.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from granshock_cli import theory
from granshock_cli.report.data import ReportData, by_delta0

if TYPE_CHECKING:
    from granshock_cli.report.figures import Figure

PAPER = {"c0_exponent": ("c0 ~ delta0^a", theory.sound_speed_exponent(2.5)),
         "ustar_exponent": ("u_P* ~ delta0^b", theory.crossover_exponent(2.5)),
         "strong_exponent": ("v_S ~ u_P^s (strong shocks)", theory.strong_shock_exponent(2.5))}

RUN_COLUMNS = (("delta0", "delta0 [d]"), ("piston_speed", "u_P"), ("speed_ratio", "u_P/u_P*"),
               ("v_S", "v_S"), ("v_S_err", "err"), ("mach", "M"), ("width", "width [d]"),
               ("asymmetry", "Q"), ("roughness", "rough. [d]"), ("u_behind", "u behind"),
               ("mass_residual", "mass res."), ("momentum_residual", "mom. res."),
               ("energy_balance_error", "energy err."), ("steady", "steady"),
               ("wall_seconds", "s"))

FIT_HEAD = ("fit", "granshock", "paper", "(granshock - paper)/err")
DELTA_HEAD = ("delta0", "c0", "err", "u_P* (fit)", "u_P* (theory)", "collapse rms",
              "Dyakov stable")

HTML, MD = "html", "md"  # values of a block's ``only``


# ---- the document model ----

@dataclass(frozen=True)
class Code:
    """Inline literal text (a path, a version)."""

    text: str


@dataclass(frozen=True)
class Em:
    """Inline emphasis (a title of a paper)."""

    text: str


Inline = str | Code | Em


@dataclass(frozen=True)
class Para:
    text: Sequence[Inline]
    only: str = ""  # HTML or MD: the block is left out of the other rendering


@dataclass(frozen=True)
class Bullets:
    items: Sequence[Sequence[Inline]]
    kind: str = ""  # "warn" for warnings
    only: str = ""


@dataclass(frozen=True)
class Table:
    head: Sequence[str]
    rows: Sequence[Sequence[str]]
    only: str = ""


@dataclass(frozen=True)
class Pre:
    """Preformatted text, kept as it is (a config file)."""

    text: str
    only: str = ""


@dataclass(frozen=True)
class Note:
    """A remark set apart from the text (a figure that was skipped)."""

    text: str
    only: str = ""


@dataclass(frozen=True)
class Image:
    """A figure: its PNG shown, its PDF linked, file names relative to the report."""

    name: str
    title: str
    caption: str
    png: str
    pdf: str
    only: str = ""


Block = Para | Bullets | Table | Pre | Note | Image


@dataclass(frozen=True)
class Section:
    title: str
    blocks: Sequence[Block]
    level: int = 2  # 1 for the document's title


def shown(section: Section, fmt: str) -> list[Block]:
    """The blocks of a section that appear in format ``fmt`` (HTML or MD)."""
    return [b for b in section.blocks if b.only in ("", fmt)]


# ---- numbers as text ----

def _f(v, digits=4):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if not math.isfinite(v):
            return ""
        return f"{v:.{digits}g}"
    return str(v)


def fit_rows(data: ReportData) -> list[list[str]]:
    c = data.collapse or {}
    rows = []
    for key, (what, paper) in PAPER.items():
        if c.get(key) is None:
            continue
        err = _f(c.get(key + "_err"), 2) or "n/a"
        rows.append([what, f"{c[key]:.3f} +- {err}", f"{paper:.3f}",
                     f"{(c[key] - paper) / c[key + '_err']:+.1f}" if c.get(key + "_err") else ""])
    return rows


def delta_rows(data: ReportData) -> list[list[str]]:
    out = []
    per = (data.collapse or {}).get("per_delta0", {}).values()
    for g in sorted(per, key=lambda g: g["delta0"]):
        out.append([_f(g["delta0"], 3), _f(g["c0"]), _f(g.get("c0_err"), 2), _f(g["u_star"]),
                    _f(g.get("u_star_theory")), _f(g.get("collapse_residual"), 2),
                    _f(g.get("dyakov", {}).get("stable"))])
    return out


def run_rows(data: ReportData) -> list[list[str]]:
    rows = []
    for _, runs in by_delta0(data.runs).items():
        for r in runs:
            rows.append([_f(r.summary.get(k)) for k, _ in RUN_COLUMNS])
    return rows


def warnings(data: ReportData) -> list[str]:
    out = []
    for r in data.runs:
        if r.summary.get("steady") is False:
            out.append(f"not steady: {r.path.name} (delta0 = {_f(r.get('delta0'), 3)}, u_P = "
                       f"{_f(r.get('piston_speed'), 3)}): the two halves of the fit window "
                       "disagree; its v_S is less reliable")
        e = r.summary.get("energy_balance_error")
        if e is not None and e > 1e-3:
            out.append(f"energy balance error {e:.2g} in {r.path.name}")
    refused = [f for f in data.failed if f["status"] == "refused"]
    for f in data.failed:
        if f["status"] == "refused":
            continue
        out.append(f"{f['status']}: {_point(f)}: {f.get('error', '')}")
    if refused:
        out.append(f"{len(refused)} grid points refused before running: the 1D theory predicts "
                   "a shocked overlap above integration.max_overlap (Hertz contacts need "
                   "overlaps small against the radius): " + "; ".join(_point(f) for f in refused))
    return out


def _point(f: dict) -> str:
    return ", ".join(f"{k} = {_f(v, 3)}" for k, v in f.items()
                     if k not in ("run_id", "status", "error"))


# ---- the sections, in the order of the report ----

def title() -> Section:
    # the page cites the paper in full, the Markdown summary in short
    return Section("granshock report", [
        Para(["Piston-compression shocks in jammed granular packings, measured against "
              "L. R. Gomez, A. M. Turner and V. Vitelli, ",
              Em("Uniform shock waves in disordered granular matter"),
              ", Phys. Rev. E 86, 041302 (2012)."], only=HTML),
        Para(["Piston-compression shocks in jammed granular packings, against Gomez, Turner & "
              "Vitelli, PRE 86, 041302 (2012)."], only=MD)], level=1)


def provenance(data: ReportData) -> Section:
    items = [["input: ", Code(s)] for s in data.sources]
    items += [[f"{k}: ", Code(v)] for k, v in data.provenance().items()]
    items.append([f"runs: {len(data.runs)} finished, {len(data.failed)} failed or refused"])
    return Section("Provenance", [Bullets(items)])


def exponents(data: ReportData) -> list[Section]:
    rows = fit_rows(data)
    return [Section("Exponents", [Table(FIT_HEAD, rows)])] if rows else []


def per_overlap(data: ReportData) -> list[Section]:
    rows = delta_rows(data)
    return [Section("Per overlap", [Table(DELTA_HEAD, rows)])] if rows else []


def warnings_section(data: ReportData) -> Section:
    warns = warnings(data)
    if warns:
        return Section("Warnings", [Bullets([[w] for w in warns], kind="warn")])
    return Section("Warnings", [Para(["None: every run finished, steady."], only=HTML),
                                Para(["None."], only=MD)])


def figure_block(fig: Figure) -> Block:
    """An Image of a drawn figure, a Note of a skipped one."""
    if fig.skipped:
        return Note(f"{fig.title}: skipped ({fig.skipped}).")
    png = next(Path(f).name for f in fig.files if f.endswith(".png"))
    pdf = next(Path(f).name for f in fig.files if f.endswith(".pdf"))
    return Image(fig.name, fig.title, fig.caption, png, pdf)


def figures_section(figs: Sequence[Figure]) -> Section:
    return Section("Figures", [figure_block(f) for f in figs])


def runs_section(data: ReportData) -> Section:
    return Section("Runs", [Table([h for _, h in RUN_COLUMNS], run_rows(data))])


def sweep_configs(data: ReportData) -> list[Section]:
    # on the page only, as before: report.md stays a summary short enough to read
    return [Section(f"Sweep config: {src}", [Pre(cfg, only=HTML)])
            for src, cfg in data.sweep_configs.items()]


def sections(data: ReportData, figs: Sequence[Figure]) -> list[Section]:
    """The whole report, in order; ``figs`` as figures.build_all returns them."""
    return [title(), provenance(data), *exponents(data), *per_overlap(data),
            warnings_section(data), figures_section(figs), runs_section(data),
            *sweep_configs(data)]
