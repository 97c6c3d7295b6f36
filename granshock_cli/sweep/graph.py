"""The sweep's task graph: packings, then c0 runs, then shock runs.

Each distinct packing is built once, each packing's c0 is measured once (per
set of c0-relevant settings), and a run waits for both. Work already on disk
(a packing file, a cached c0) gets no task.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.experiment.sound import c0_key
from granshock_cli.sweep import folder
from granshock_cli.sweep.grid import Point
from granshock_cli.sweep.tasks import c0_task, pack_task, run_task


@dataclass(frozen=True)
class Task:
    """A unit of work: ``fn(*args)`` once every task named in ``deps`` is done."""

    fn: Callable
    args: tuple
    deps: tuple[str, ...] = ()


def run_key(p: Point) -> str:
    return f"run:{p.run_id}"


def run_of(key: str) -> str | None:
    """The run id of a run task's key (None for packing and c0 tasks)."""
    return key[4:] if key.startswith("run:") else None


def _pack_tasks(todo: list[Point], out_dir: Path, tasks: dict[str, Task]) -> dict[str, str]:
    """Packing tasks for the points whose packing is not built yet; run id -> its key."""
    pack_of = {}
    for p in todo:
        if p.cfg_packing_file is not None:
            continue
        path = folder.packing_path(out_dir, p)
        key = f"pack:{p.pack_id}"
        if key not in tasks and not path.exists():
            tasks[key] = Task(pack_task, (cfgmod.resolved(p.config.pack_config()), str(path)))
        if key in tasks:
            pack_of[p.run_id] = key
    return pack_of


def _c0_tasks(todo: list[Point], out_dir: Path, tasks: dict[str, Task],
              pack_of: dict[str, str]) -> dict[str, str]:
    """c0 tasks for packings whose c0 is measured and not cached; run id -> its key."""
    c0_of = {}
    for p in todo:
        if p.config.analysis.c0 != "measure":
            continue
        path = folder.packing_path(out_dir, p)
        ckey = c0_key(p.config.analysis, p.config)
        key = f"c0:{p.pack_id}:{ckey}"
        if key not in tasks:
            if path.exists() and storage.read_c0(path, ckey) is not None:
                continue
            deps = (pack_of[p.run_id],) if p.run_id in pack_of else ()
            tasks[key] = Task(c0_task, (cfgmod.resolved(p.config), str(path)), deps)
        c0_of[p.run_id] = key
    return c0_of


def build_tasks(todo: list[Point], out_dir: Path) -> dict[str, Task]:
    """Every task the pending points need, keyed ``pack:ID``, ``c0:ID:KEY``, ``run:ID``."""
    tasks: dict[str, Task] = {}
    pack_of = _pack_tasks(todo, out_dir, tasks)
    c0_of = _c0_tasks(todo, out_dir, tasks, pack_of)
    for p in todo:
        deps = tuple(d[p.run_id] for d in (pack_of, c0_of) if p.run_id in d)
        tasks[run_key(p)] = Task(run_task, (cfgmod.resolved(p.config),
                                            str(folder.run_path(out_dir, p)), str(out_dir)), deps)
    return tasks
