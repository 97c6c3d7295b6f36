"""A sweep's plan and predicted cost, with nothing built or written.

Every point is classified as the sweep would (refused, finished, failed,
pending); each pending point gets its run plan and cost
(:func:`granshock_cli.experiment.dryrun.shock_plan`), each packing to build and
each c0 to measure is priced once, and the wall time is the makespan of the
task graph on the workers (list scheduling in the order the sweep submits,
each worker paying one process start-up).
"""

from __future__ import annotations

from pathlib import Path

from granshock_cli import storage
from granshock_cli.config.sweep import SweepConfig
from granshock_cli.errors import InputError
from granshock_cli.experiment import dryrun
from granshock_cli.experiment.calibration import Calibration
from granshock_cli.sweep import folder
from granshock_cli.sweep.grid import Point, expand
from granshock_cli.sweep.plan import classify


def _source(p: Point, out_dir: Path, cal: Calibration, known: dict) -> dryrun.Source:
    """The point's packing, once per pack id: its file, the sweep's copy, or an estimate."""
    if p.pack_id not in known:
        path = folder.packing_path(out_dir, p)
        src = None
        if path.exists():
            try:
                src = dryrun.Source(storage.read_packing(path), str(path), "cached")
            except InputError:
                src = None
        if src is None:
            if p.cfg_packing_file is not None:
                raise InputError(f"{p.cfg_packing_file}: packing file not found (config key "
                                 "packing)")
            src = dryrun.estimate_source(p.config.pack_config(), cal)
        known[p.pack_id] = src
    return known[p.pack_id]


def makespan(tasks: list[tuple[str, float, tuple[str, ...]]], workers: int,
             startup: float) -> float:
    """Wall time of (key, seconds, deps) tasks, in submission order, on ``workers``."""
    free = [0.0] * max(1, workers)
    started = [False] * len(free)
    done: dict[str, float] = {}
    pending = list(tasks)
    while pending:
        w = min(range(len(free)), key=free.__getitem__)
        t = free[w]
        ready = [task for task in pending if all(done.get(d, float("inf")) <= t
                                                 for d in task[2])]
        if not ready:
            later = [v for v in done.values() if v > t]
            free[w] = min(later) if later else t
            if not later:  # a dependency that is not in the graph: treat as done
                ready = [pending[0]]
            else:
                continue
        key, seconds, _ = ready[0]
        if not started[w]:
            seconds += startup
            started[w] = True
        done[key] = t + seconds
        free[w] = t + seconds
        pending.remove(ready[0])
    return max(done.values(), default=0.0)


def sweep_dimensions(sweep: SweepConfig, source: str = "sweep") -> set[int]:
    """The grain dimensions (2: disks, 3: spheres) the sweep's points run."""
    return {dryrun.dimension_of(p.config) for p in expand(sweep, source)}


def sweep_plan(sweep: SweepConfig, out_dir: Path, workers: int,
               cal: Calibration | dict[int, Calibration], *, retry_failed: bool = False,
               source: str = "sweep") -> dict:
    """The plan of every point and the predicted cost of the sweep (plain data).

    ``cal``: the calibration, or one per grain dimension of the points (a sweep of
    disks and spheres is priced with each one's)."""
    cals = cal if isinstance(cal, dict) else {2: cal}
    first = cals[min(cals)]
    points = expand(sweep, source)
    cls = classify(points, out_dir, retry_failed, dry=True)
    rows, tasks, known = [], [], {}
    packs, c0s = set(), set()
    for p in points:
        row = {"values": p.values, "run_id": p.run_id, "status": cls.status[p.run_id]}
        if row["status"] != "pending":
            row["reason"] = cls.errors.get(p.run_id, "")
            rows.append(row)
            continue
        here = cals.get(dryrun.dimension_of(p.config), first)
        src = _source(p, out_dir, here, known)
        plan = dryrun.shock_plan(p.config, here, src=src, threads=1)
        deps = []
        if src.status == "to build":
            deps.append(f"pack:{p.pack_id}")
            if deps[-1] not in packs:
                packs.add(deps[-1])
                tasks.append((deps[-1], src.pack_seconds, ()))
        if plan["c0_run"]:
            key = f"c0:{p.pack_id}"
            if key not in c0s:
                c0s.add(key)
                tasks.append((key, plan["c0_seconds"], tuple(deps)))
            deps.append(key)
        tasks.append((f"run:{p.run_id}", plan["seconds"], tuple(deps)))
        rows.append({**row, **{k: plan[k] for k in (
            "dt", "steps", "records", "particle_steps", "seconds", "packing_status")}})
    tasks.sort(key=lambda t: ("pack:", "c0:", "run:").index(t[0][: t[0].index(":") + 1]))
    cpu = sum(t[1] for t in tasks)
    return {
        "output": str(out_dir), "runs": len(points), "workers": workers,
        **{s: cls.count(s) for s in ("pending", "finished", "failed", "refused")},
        "packings_to_build": len(packs), "c0_runs": len(c0s),
        "particle_steps": sum(r.get("particle_steps", 0.0) for r in rows),
        "cpu_seconds": cpu,
        # the sweep's own process starts (imports) before its workers do
        "predicted_wall_seconds": (first.startup_s + makespan(tasks, workers, first.startup_s)
                                   if tasks else 0.0),
        "prediction": "; ".join(c.describe() for _, c in sorted(cals.items())),
        "points": rows,
    }
