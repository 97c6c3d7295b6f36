"""What a report is made from: sweep directories and run files, read once."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from granshock_cli import provenance as prov
from granshock_cli import storage
from granshock_cli.errors import InputError

# The provenance attributes of a run file the report shows (imported_from: the file,
# format and sha256 an imported run was read from, ingest.to_run).
PROVENANCE_KEYS = ("granshock_version", "git_revision", "created_utc", "host", "cpu", "numpy",
                   "numba", "python", "contact_law", "imported_from")


@dataclass
class Run:
    path: Path
    summary: dict
    values: dict = field(default_factory=dict)  # the swept keys of a sweep point
    recorded: dict | None = None  # its file's provenance attributes, read on first use

    def provenance(self) -> dict:
        """The file's :data:`PROVENANCE_KEYS` attributes as text ({} if unreadable)."""
        if self.recorded is None:
            try:
                with storage.h5_attrs(self.path, "parameters") as par:
                    self.recorded = {k: str(par[k]) for k in PROVENANCE_KEYS if k in par}
            except InputError:
                self.recorded = {}
        return self.recorded

    @cached_property
    def data(self) -> storage.RunData:
        return storage.read_run(self.path)

    @cached_property
    def frames(self) -> storage.RunData:
        return storage.read_run(self.path, frames=True)

    @property
    def kind(self) -> str:
        return self.summary.get("scene_kind", "")

    @property
    def dimension(self) -> int:
        """3 for a run of spheres (its box has a z period), else 2."""
        box = getattr(self.data, "box", None)
        return 2 if box is None else box.dim

    def get(self, key, default=math.nan):
        v = self.summary.get(key)
        return default if v is None else v


@dataclass
class ReportData:
    sources: list[str]
    runs: list[Run]
    table: pd.DataFrame
    table_mean: pd.DataFrame | None
    collapse: dict | None
    sweep_configs: dict[str, str]
    failed: list[dict]

    @property
    def disordered(self) -> list[Run]:
        return [r for r in self.runs if r.kind == "disordered"]

    @property
    def crystal(self) -> list[Run]:
        return [r for r in self.runs if r.kind == "hexagonal"]

    def provenance(self) -> dict:
        """The first run's provenance; a version key the runs disagree on (see
        :meth:`version_mix`) shows every value with its count of runs."""
        if not self.runs:
            return {}
        out = dict(self.runs[0].provenance())
        for key, values in self.version_mix().items():
            out[key] = "mixed: " + "; ".join(
                f"{v} ({len(names)} run{'s' if len(names) != 1 else ''})"
                for v, names in values.items())
        return out

    def version_mix(self) -> dict[str, dict[str, list[str]]]:
        """The granshock version, git revision, numba and numpy versions the runs
        disagree on (:func:`granshock_cli.provenance.version_mix`), by file name."""
        return prov.version_mix({r.path.name: r.provenance() for r in self.runs})


def _load_sweep(d: Path):
    table = pd.read_parquet(d / "table.parquet")
    mean = pd.read_parquet(d / "table_mean.parquet") if (d / "table_mean.parquet").exists() \
        else None
    coll = json.loads((d / "collapse.json").read_text()) if (d / "collapse.json").exists() \
        else None
    swept = [c for c in table.columns if "." in c]
    runs, failed = [], []
    for _, row in table.iterrows():
        if row["status"] == "finished":
            path = d / "runs" / f"{row['run_id']}.h5"
            try:
                summ = storage.read_run(path).summary
            except InputError:
                continue
            runs.append(Run(path, summ, {k: row[k] for k in swept}))
        else:
            failed.append({"run_id": row["run_id"], "status": row["status"],
                           "error": row.get("error", ""), **{k: row[k] for k in swept}})
    cfg = (d / "sweep.yaml").read_text() if (d / "sweep.yaml").exists() else ""
    return table, mean, coll, runs, failed, cfg


def load(inputs: list[Path], log=None) -> ReportData:
    """Read sweep directories (with table.parquet) and run files; InputError otherwise.

    ``log(message)`` is told when the runs come from different software versions
    (the report's warnings and provenance say so too)."""
    runs, tables, means, failed, configs = [], [], [], [], {}
    collapse = None
    for src in inputs:
        src = Path(src)
        if src.is_dir():
            if not (src / "table.parquet").exists():
                raise InputError(f"{src}: not a sweep directory (no table.parquet; run "
                                 "granshock sweep first)")
            table, mean, coll, rs, fl, cfg = _load_sweep(src)
            tables.append(table)
            if mean is not None and not mean.empty:
                means.append(mean)
            collapse = collapse or coll
            runs += rs
            failed += fl
            configs[str(src)] = cfg
        elif src.exists():
            data = storage.read_run(src)
            runs.append(Run(src, data.summary))
            tables.append(pd.DataFrame([{**{k: v for k, v in data.summary.items()
                                            if not isinstance(v, (dict, list))},
                                         "status": "finished", "run_id": src.stem}]))
        else:
            raise InputError(f"{src}: no such sweep directory or run file")
    if not runs and not failed:
        raise InputError("nothing to report: no finished runs in " + ", ".join(map(str, inputs)))
    table = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    mean = pd.concat(means, ignore_index=True) if means else None
    data = ReportData([str(s) for s in inputs], runs, table, mean, collapse, configs, failed)
    mix = prov.describe_mix(data.version_mix(), "runs")
    if mix and log is not None:
        log(f"warning: {mix}")
    return data


def by_delta0(runs: list[Run]) -> dict[float, list[Run]]:
    """Runs grouped by their packing's delta0 (rounded to 3 digits), sorted by u_P."""
    groups: dict[float, list[Run]] = {}
    for r in runs:
        d = float(f"{r.get('delta0', 0.0):.3g}")
        groups.setdefault(d, []).append(r)
    return {d: sorted(v, key=lambda r: r.get("piston_speed")) for d, v in sorted(groups.items())}


# How reliable a run's front speed is, best first: the runs a figure of single
# runs prefers (see :func:`reliable`).
TIERS = {
    "steady": "Steady on its own scale",
    "speed": "Too few runs are steady on the scale of M - 1, so the runs shown are chosen "
             "among those whose front speed is constant to steady_tol of v_S (their v_S is "
             "well defined, their M - 1 less so)",
    "all": "Too few runs have a front speed constant even to steady_tol of v_S, so the runs "
           "shown are chosen among all analysed runs",
}


def speed_defined(run: Run) -> bool:
    """The front speed is constant to steady_tol of v_S itself.

    The drift of the two half-window slopes against tol x v_S, where ``steady``
    takes tol x |v_S - c0|: a weak front can fail that and still have a
    well-defined v_S. False for summaries without the drift.
    """
    drift, tol, v = run.get("steady_drift"), run.get("steady_tol"), run.get("v_S")
    if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in (drift, tol, v)):
        return False
    return abs(drift) <= tol * abs(v)


def reliable(runs: list[Run], n_min: int = 1) -> tuple[list[Run], str]:
    """The runs of the best tier of :data:`TIERS` that holds at least ``n_min`` runs."""
    steady = [r for r in runs if r.summary.get("steady")]
    if len(steady) >= n_min:
        return steady, "steady"
    speed = [r for r in runs if speed_defined(r)]
    if len(speed) >= n_min:
        return speed, "speed"
    return list(runs), "all"


def pick_typical(runs: list[Run], mach: float = 1.5) -> Run | None:
    """A reliable run (:func:`reliable`) near a given Mach number at the middle delta0
    (Fig. 2 and snapshot)."""
    groups = by_delta0(reliable(runs)[0])
    if not groups:
        return None
    keys = list(groups)
    mid = groups[keys[len(keys) // 2]]
    return min(mid, key=lambda r: abs(np.log(max(r.get("mach", 1.0), 1e-9) / mach)))
