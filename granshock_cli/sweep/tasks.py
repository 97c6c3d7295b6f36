"""The units of work a sweep submits: plain data in, plain data out (picklable).

Each writes its files atomically and is idempotent: a finished result on disk
is returned, never recomputed.
"""

from __future__ import annotations

import os
from pathlib import Path


def _one_thread() -> None:
    # A sweep already uses every core with its workers; threads inside would fight.
    from granshock_cli.md.jit import set_threads

    set_threads(int(os.environ.get("GRANSHOCK_WORKER_THREADS", "1")))


def worker_init() -> None:
    _one_thread()


def pack_task(pack_cfg: dict, path: str) -> dict:
    """Build the packing of ``pack_cfg`` into ``path`` unless it is there."""
    _one_thread()
    from granshock_cli import config as cfgmod
    from granshock_cli import provenance, storage
    from granshock_cli.errors import InputError
    from granshock_cli.scenes import build

    p = Path(path)
    if p.exists():
        try:
            return storage.read_packing(p).diagnostics
        except InputError:
            pass
    cfg = cfgmod.validate(cfgmod.PackConfig, pack_cfg, "sweep packing")
    packing = build(cfg)
    resolved = cfgmod.resolved(cfg)
    packing.config = resolved
    packing.config_hash = cfgmod.content_hash(resolved)
    p.parent.mkdir(parents=True, exist_ok=True)
    storage.write_packing(p, packing, cfgmod.to_yaml(resolved), packing.config_hash,
                          provenance.record(1))
    return packing.diagnostics


def c0_task(shock_cfg: dict, packing_path: str) -> dict:
    """Measure (or read the cached) c0 of a packing."""
    _one_thread()
    from granshock_cli import config as cfgmod
    from granshock_cli import storage
    from granshock_cli.experiment.sound import measure_c0

    cfg = cfgmod.validate(cfgmod.ShockConfig, shock_cfg, "sweep c0")
    return measure_c0(storage.read_packing(packing_path), packing_path, cfg)


def run_task(shock_cfg: dict, out: str, cache_dir: str) -> dict:
    """One shock run (resumed from its checkpoint if an earlier attempt died)."""
    _one_thread()
    from granshock_cli import config as cfgmod
    from granshock_cli import storage
    from granshock_cli.cli.shock import execute
    from granshock_cli.errors import InputError

    p = Path(out)
    if p.exists():
        try:
            return storage.read_run(p).summary
        except InputError:
            pass
    cfg = cfgmod.validate(cfgmod.ShockConfig, shock_cfg, "sweep run")
    return execute(cfg, p, resume=True, cache_dir=Path(cache_dir), analyze_at_end=True)
