"""What a granshock file or sweep folder is and holds (``granshock info``), as plain data.

A packing, a run or a checkpoint: its format version and provenance, its
resolved config and summary, and for a run its frames and records. A file
granshock wrote but cannot fully read (incomplete, damaged, edited) is still
described, with ``readable: false`` and the reason; summaries list their public
keys (summary.py) first. A sweep folder: the sweep, its grid, every point's
status, the packings, the collapse's exponents and the provenance of its runs.
Anything else (a missing path, a directory that is not a sweep folder, a file
that is not HDF5 or that granshock did not write) is an InputError naming it.
``cli/info.py`` renders what :func:`describe` returns.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.config import config_hash
from granshock_cli.config import sweep as sweep_config
from granshock_cli.errors import InputError
from granshock_cli.summary import PACK_KEYS, SHOCK_KEYS, SWEEP_COLLAPSE_KEYS, ordered
from granshock_cli.sweep import folder, grid, plan

PROVENANCE = ("granshock_version", "git_revision", "created_utc", "host", "cpu", "command",
              "python", "numpy", "numba", "threads", "imported_from", "import_sha256",
              "piston_speed_source")
KINDS = ("packing", "run", "checkpoint")


def describe_file(path) -> dict:
    """A packing, run or checkpoint file described; InputError for anything else."""
    path = Path(path)
    kind = storage.file_kind(path)
    if kind not in KINDS:
        raise InputError(f"{path}: a granshock file of an unknown kind {kind!r} (this "
                         f"version knows {', '.join(KINDS)}): upgrade granshock")
    layout = storage.file_layout(path)
    attrs, par = layout["attrs"], layout["parameters"]
    out = {"path": str(path), "kind": kind, "format_version": attrs.get("format_version"),
           "complete": bool(attrs.get("complete", False)), "bytes": path.stat().st_size,
           "readable": True}
    if kind == "checkpoint":
        return {**out, **_checkpoint(path, layout)}
    out["provenance"] = {k: par[k] for k in PROVENANCE if k in par}
    out.update(_config(par))
    out["box"] = _box(par)
    out["contact_law"] = par.get("contact_law")
    try:
        out.update(_packing(path) if kind == "packing" else _run(path, layout, par))
    except InputError as exc:  # described as far as it goes, and why no further
        out.update(readable=False, problem=str(exc))
    return out


def _box(par: dict) -> dict:
    """The walls and periods [d]; a 3D file's also its z period lz, its dimension and
    its volume lx ly lz [d^3] (a 2D file's box is described as it always was)."""
    box = {k: par.get(k) for k in ("x_lo", "x_hi", "ly")}
    if par.get("lz") is not None and None not in box.values():
        box.update(lz=par["lz"], dimension=3,
                   volume=(box["x_hi"] - box["x_lo"]) * box["ly"] * par["lz"])
    return box


def _config(par: dict) -> dict:
    if "config_json" not in par:
        return {"config": None, "config_hash": None, "config_hash_ok": False}
    config = json.loads(par["config_json"])
    stored = par.get("config_hash")
    return {"config": config, "config_hash": stored,
            "config_hash_ok": stored is not None and config_hash(config) == stored}


def _packing(path: Path) -> dict:
    p = storage.read_packing(path)
    return {"scene_kind": p.kind, "n_particles": p.n,
            "summary": ordered(p.diagnostics, PACK_KEYS)}


def _run(path: Path, layout: dict, par: dict) -> dict:
    run = storage.read_run(path)
    frames = layout["frames"]
    trajectory = bool(run.config.get("record", {}).get("trajectory", False))
    return {
        "scene_kind": run.scene_kind,
        "n_particles": frames["n_particles"],
        "packing_source": par.get("packing_source"),
        "summary": ordered(run.summary, SHOCK_KEYS),
        "analysed": run.analysis is not None,
        "analysis_config": storage.analysis_config(path),
        "frames": {"count": len(frames["step"]), "trajectory": trajectory,
                   "step": frames["step"], "time": frames["time"],
                   "note": "the initial and final states, and a frame every "
                           f"{run.config['record']['trajectory_every']} records"
                   if trajectory else "the initial and final states only (record."
                   "trajectory: false)"},
        "records": {"count": layout["records"]["n"], "series": layout["records"]["series"],
                    "profiles": layout["records"]["profiles"],
                    "n_bins": layout["records"]["n_bins"],
                    "time": [float(run.series["time"][0]), float(run.series["time"][-1])]},
        "plan": layout.get("plan", {}),
    }


def _checkpoint(path: Path, layout: dict) -> dict:
    attrs = {k: v for k, v in layout["attrs"].items()
             if k not in ("granshock_file", "complete")}
    run = path.with_name(path.name.removesuffix(".ckpt"))
    return {"state": attrs, "arrays": layout.get("arrays", {}),
            "run_file": str(run), "note": f"continue the run with granshock shock CONFIG -o "
            f"{run} --resume"}

def describe(path) -> dict:
    """A granshock file or a sweep folder described (see the module's docstring)."""
    path = Path(path)
    if path.is_dir():
        return describe_sweep(path)
    if not path.exists():
        raise InputError(f"{path}: no such file or directory")
    return describe_file(path)


def describe_sweep(out_dir) -> dict:
    """A sweep folder described; InputError naming it if it is not one."""
    d = Path(out_dir)
    spec = d / "sweep.yaml"
    if not spec.is_file():
        raise InputError(f"{d}: a directory, but not a sweep folder (no sweep.yaml); info "
                         "takes a packing, run or checkpoint file or a sweep folder")
    sweep = sweep_config.load(spec)
    points = grid.expand(sweep, str(spec))
    status = plan.classify(points, d, dry=True)
    runs = [folder.run_path(d, p) for p in points if status.status[p.run_id] == "finished"]
    versions = sorted({int(_attrs(r).get("format_version", 0)) for r in runs})
    first = describe_file(runs[0]) if runs else {}
    interrupted = [p.run_id for p in points
                   if (folder.run_path(d, p).with_name(f"{p.run_id}.h5.ckpt")).exists()]
    return {
        "path": str(d), "kind": "sweep", "format_version": versions,
        "name": sweep.name or d.name,
        "config": cfgmod.read_yaml(spec),
        "grid": {"points": len(points), "axes": grid.axis_values(sweep),
                 "seeds": sweep.seeds},
        "status": dict(Counter(status.status.values())),
        "interrupted": interrupted,
        "errors": dict(status.errors),
        "packings": len(list((d / "packings").glob("*.h5"))),
        "table": (d / "table.parquet").is_file(),
        "collapse": _collapse(d / "collapse.json"),
        "provenance": first.get("provenance", {}),
    }


def _attrs(path: Path) -> dict:
    with storage.h5_attrs(path) as attrs:
        return attrs


def _collapse(path: Path) -> dict | None:
    if not path.is_file():
        return None
    data = json.loads(path.read_text())
    return {k: data.get(k) for k in SWEEP_COLLAPSE_KEYS if k in data}
