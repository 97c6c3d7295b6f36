"""What a report is made from: sweep directories and run files, read once."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from granshock_cli import storage
from granshock_cli.errors import InputError


@dataclass
class Run:
    path: Path
    summary: dict
    values: dict = field(default_factory=dict)  # the swept keys of a sweep point

    @cached_property
    def data(self) -> storage.RunData:
        return storage.read_run(self.path)

    @cached_property
    def frames(self) -> storage.RunData:
        return storage.read_run(self.path, frames=True)

    @property
    def kind(self) -> str:
        return self.summary.get("scene_kind", "")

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
        if not self.runs:
            return {}
        with storage.h5_attrs(self.runs[0].path, "parameters") as par:
            keys = ("granshock_version", "git_revision", "created_utc", "host", "numpy",
                    "numba", "python", "contact_law")
            return {k: str(par[k]) for k in keys if k in par}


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


def load(inputs: list[Path]) -> ReportData:
    """Read sweep directories (with table.parquet) and run files; InputError otherwise."""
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
    return ReportData([str(s) for s in inputs], runs, table, mean, collapse, configs, failed)


def by_delta0(runs: list[Run]) -> dict[float, list[Run]]:
    """Runs grouped by their packing's delta0 (rounded to 3 digits), sorted by u_P."""
    groups: dict[float, list[Run]] = {}
    for r in runs:
        d = float(f"{r.get('delta0', 0.0):.3g}")
        groups.setdefault(d, []).append(r)
    return {d: sorted(v, key=lambda r: r.get("piston_speed")) for d, v in sorted(groups.items())}


def pick_typical(runs: list[Run], mach: float = 1.5) -> Run | None:
    """A steady run near a given Mach number at the middle delta0 (Fig. 2 and snapshot)."""
    groups = by_delta0([r for r in runs if r.summary.get("steady")] or runs)
    if not groups:
        return None
    keys = list(groups)
    mid = groups[keys[len(keys) // 2]]
    return min(mid, key=lambda r: abs(np.log(max(r.get("mach", 1.0), 1e-9) / mach)))
