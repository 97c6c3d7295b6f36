"""``granshock info``: what a granshock file or sweep folder is and holds."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from granshock_cli.cli.common import console, handle_errors


@handle_errors
def info(
    path: Annotated[Path, typer.Argument(
        metavar="PATH", help="A packing, run or checkpoint file, or a sweep folder.")],
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print everything as one JSON object on stdout.")] = False,
) -> None:
    """Say what a granshock file or sweep folder is and what it holds.

    Its kind (packing, run, checkpoint, sweep), format version and provenance
    (granshock version, git revision, host, command), its resolved config and
    summary; for a run its frames and records, for a sweep its grid and the
    status of every point. A damaged or incomplete granshock file is described
    with the reason it cannot be read. Exit 2 for anything else: a missing path,
    a file that is not HDF5, an HDF5 file granshock did not write.

    Example:

        granshock info results/run.h5
        granshock info results/sweep_smoke --json
    """
    from granshock_cli import api

    data = api.info(path)
    if as_json:
        sys.stdout.write(json.dumps(data, allow_nan=False) + "\n")
        return
    out = console()
    out.print(f"[bold]{data['kind']}[/] {escape(data['path'])}", soft_wrap=True)
    for line in headline(data):
        out.print(f"  {escape(line)}", soft_wrap=True)
    for title, body in sections(data):
        out.print(f"[bold]{escape(title)}[/]")
        for line in body:
            out.print(f"  {escape(line)}", soft_wrap=True)


def _yaml(data) -> str:
    from granshock_cli.config import to_yaml

    return to_yaml(data)


def _range(values: list) -> str:
    return f"{values[0]:.6g} to {values[-1]:.6g}" if values else "none"


def headline(d: dict) -> list[str]:
    """The few lines that say what the thing is."""
    lines = []
    if d["kind"] == "sweep":
        g = d["grid"]
        lines.append(f"name {d['name']}: {g['points']} points, axes "
                     + ", ".join(f"{k} ({len(v)})" for k, v in g["axes"].items())
                     + (f", seeds {g['seeds']}" if g["seeds"] else ""))
        lines.append("status: " + ", ".join(f"{v} {k}" for k, v in d["status"].items()))
        lines.append(f"{d['packings']} packings; run file format {d['format_version']}")
        return lines
    state = "complete" if d["complete"] else "INCOMPLETE"
    lines.append(f"format {d['format_version']}, {state}, {d['bytes'] / 1e3:.1f} kB")
    if not d["readable"]:
        lines.append(f"cannot be read: {d['problem']}")
    if d.get("config_hash") is not None:
        ok = "matches its config" if d["config_hash_ok"] else "does NOT match its config"
        lines.append(f"config hash {d['config_hash']} ({ok})")
    if "n_particles" in d:
        box = d["box"]
        periods = (f"y period {box['ly']:.6g} d" if "lz" not in box else
                   f"3D, y and z periods {box['ly']:.6g} and {box['lz']:.6g} d, volume "
                   f"{box['volume']:.6g} d^3")
        lines.append(f"{d['scene_kind']}, N = {d['n_particles']}, walls at x = "
                     f"{box['x_lo']:.6g} and {box['x_hi']:.6g} d, {periods}")
    if d["kind"] == "run":
        f, r = d["frames"], d["records"]
        lines.append(f"frames: {f['count']} at t = {_range(f['time'])} ({f['note']})")
        lines.append(f"records: {r['count']} at t = {_range(r['time'])}, {r['n_bins']} x bins")
        lines.append(f"packing: {d['packing_source']}; analysed: {d['analysed']}")
        if d.get("analysis_config"):
            opts = ", ".join(f"{k} {v}" for k, v in d["analysis_config"].items())
            lines.append(f"its summary comes from the analysis config: {opts}")
    if d["kind"] == "checkpoint":
        lines.append(f"step {d['state'].get('step')} of {d['run_file']}: {d['note']}")
    return lines


def _pairs(mapping: dict) -> list[str]:
    width = max((len(k) for k in mapping), default=0)
    return [f"{k:<{width}}  {v:.6g}" if isinstance(v, float) else f"{k:<{width}}  {v}"
            for k, v in mapping.items() if not isinstance(v, (dict, list))]


def sections(d: dict) -> list[tuple[str, list[str]]]:
    """(title, lines) of the details: provenance, records, summary, config."""
    out = []
    if d.get("provenance"):
        out.append(("provenance", _pairs(d["provenance"])))
    if d["kind"] == "run":
        r = d["records"]
        out.append(("series [unit]", [", ".join(f"{k} [{u}]" for k, u in r["series"].items())]))
        out.append(("profiles [unit]", [", ".join(f"{k} [{u}]" for k, u in
                                                  r["profiles"].items())]))
    if d["kind"] == "checkpoint":
        out.append(("state", _pairs(d["state"])))
        out.append(("arrays", [f"{k} {v}" for k, v in d["arrays"].items()]))
    if d["kind"] == "sweep":
        if d["collapse"]:
            out.append(("collapse", _pairs(d["collapse"])))
        if d["errors"]:
            out.append(("failed or refused", [f"{k}: {v}" for k, v in d["errors"].items()]))
    if d.get("summary"):
        out.append(("summary", _pairs(d["summary"])))
    if d.get("config"):
        out.append(("config (resolved)" if d["kind"] != "sweep" else "sweep.yaml",
                    _yaml(d["config"]).rstrip("\n").splitlines()))
    return out
