"""What a granshock file is and holds (``granshock info``): a packing, a run or a
checkpoint, its format version and provenance, its resolved config and summary,
and for a run its frames and records, as plain data.

A file granshock wrote but cannot fully read (incomplete, damaged, edited) is
still described, with ``readable: false`` and the reason; summaries list
their public keys (summary.py) first; anything else (not a
file, not HDF5, an HDF5 file of another program) is an InputError naming it.
"""

from __future__ import annotations

import json
from pathlib import Path

from granshock_cli import storage
from granshock_cli.config import config_hash
from granshock_cli.errors import InputError
from granshock_cli.summary import PACK_KEYS, SHOCK_KEYS, ordered

PROVENANCE = ("granshock_version", "git_revision", "created_utc", "host", "command",
              "python", "numpy", "numba", "threads")
KINDS = ("packing", "run", "checkpoint")


def describe(path) -> dict:
    """A granshock file described (see the module's docstring); InputError otherwise."""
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
    out["box"] = {k: par.get(k) for k in ("x_lo", "x_hi", "ly")}
    out["contact_law"] = par.get("contact_law")
    try:
        out.update(_packing(path) if kind == "packing" else _run(path, layout, par))
    except InputError as exc:  # described as far as it goes, and why no further
        out.update(readable=False, problem=str(exc))
    return out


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
