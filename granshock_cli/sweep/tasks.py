"""The units of work a sweep submits: plain data in, plain data out (picklable).

Each writes its files atomically and is idempotent: a finished result on disk
is returned, never recomputed. They are thin: the work is the experiment
pipeline's, the same code the ``pack`` and ``shock`` commands run.
"""

from __future__ import annotations

import os
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import interrupts, storage
from granshock_cli.errors import InputError
from granshock_cli.experiment import pipeline, sound, source
from granshock_cli.md.jit import set_threads


def _one_thread() -> None:
    # A sweep already uses every core with its workers; threads inside would fight.
    set_threads(int(os.environ.get("GRANSHOCK_WORKER_THREADS", "1")))


def worker_init() -> None:
    _one_thread()
    # a SIGTERM or SIGINT passed on by the sweep makes a run checkpoint and stop
    interrupts.install()


def pack_task(pack_cfg: dict, path: str) -> dict:
    """Build the packing of ``pack_cfg`` into ``path`` unless it is there."""
    _one_thread()
    p = Path(path)
    if p.exists():
        try:
            return storage.read_packing(p).diagnostics
        except InputError:
            pass
    cfg = cfgmod.validate(cfgmod.PackConfig, pack_cfg, "sweep packing")
    return source.build_and_write(cfg, p, threads=1).diagnostics


def c0_task(shock_cfg: dict, packing_path: str) -> dict:
    """Measure (or read the cached) c0 of a packing."""
    _one_thread()
    cfg = cfgmod.validate(cfgmod.ShockConfig, shock_cfg, "sweep c0")
    return sound.measure_c0(storage.read_packing(packing_path), packing_path, cfg)


def run_task(shock_cfg: dict, out: str, cache_dir: str) -> dict:
    """One shock run (resumed from its checkpoint if an earlier attempt died)."""
    _one_thread()
    p = Path(out)
    if p.exists():
        try:
            return storage.read_run(p).summary
        except InputError:
            pass
    cfg = cfgmod.validate(cfgmod.ShockConfig, shock_cfg, "sweep run")
    return pipeline.shock(cfg, p, resume=True, cache_dir=Path(cache_dir))
