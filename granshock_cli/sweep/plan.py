"""Before anything runs: which grid points the model refuses, which are done,
which failed before, and which are to run."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from granshock_cli import storage
from granshock_cli.experiment.limits import config_refusal, of_packing, refusal
from granshock_cli.sweep import folder
from granshock_cli.sweep.grid import Point


@dataclass
class Classification:
    """Every point's status (finished | failed | refused | pending), the reasons
    for the failed and refused ones, and the pending points in grid order."""

    status: dict[str, str] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)
    todo: list[Point] = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(1 for s in self.status.values() if s == status)


def point_refusal(p: Point, packings: dict[str, object] | None = None) -> str | None:
    """Why the model refuses point ``p`` (:mod:`granshock_cli.experiment.limits`), or None.

    A point with a ``packing:`` file is judged on that packing's own numbers, as
    ``experiment.plan.make_plan`` will judge it; ``packings`` caches the files read. Otherwise on
    what its config implies before the packing is built (the target delta0, or the
    overlap a target pressure is expected to give, the expected box).
    """
    cfg = p.config
    if cfg.packing is not None:
        cache = packings if packings is not None else {}
        if cfg.packing not in cache:
            cache[cfg.packing] = storage.read_packing(cfg.packing)
        return refusal(cfg, of_packing(cache[cfg.packing]))
    return config_refusal(cfg)


def classify(points: list[Point], out_dir: Path, retry_failed: bool = False,
             dry: bool = False) -> Classification:
    """Sort the grid into refused, finished, failed (kept unless ``retry_failed``)
    and pending points. A failed record of a point to be retried is removed
    (unless ``dry``: a dry run writes and removes nothing)."""
    out = Classification()
    packings: dict[str, object] = {}
    for p in points:
        why = point_refusal(p, packings)
        failed = folder.failed_path(out_dir, p)
        if why is not None:
            out.status[p.run_id] = "refused"
            out.errors[p.run_id] = why
        elif folder.is_finished(folder.run_path(out_dir, p)):
            out.status[p.run_id] = "finished"
        elif failed.exists() and not retry_failed:
            out.status[p.run_id] = "failed"
            out.errors[p.run_id] = folder.read_failure(out_dir, p)
        else:
            if not dry:
                failed.unlink(missing_ok=True)
            out.status[p.run_id] = "pending"
            out.todo.append(p)
    return out
