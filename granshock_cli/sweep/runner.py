"""Running a sweep: packings, c0 runs and shock runs as a small task graph.

Layout of the output directory::

    sweep.yaml            the sweep as given (resolved)
    packings/<id>.h5      one per distinct pack config (shared by its runs;
                          c0 is cached inside)
    runs/<id>.h5          one per grid point, named by the config's hash
    runs/<id>.failed.json the error of a failed run
    table.parquet/.csv    one row per run; table_mean.* seed-averaged
    collapse.json         exponents, u_P* and c0 per delta0, Hugoniot, Dyakov

Idempotent: a run whose file is complete is never recomputed; a killed run
resumes from its checkpoint; failed runs are rerun only with ``retry_failed``.
A worker that dies takes its task with it: the pool is restarted and the task
resubmitted (at most MAX_ATTEMPTS times).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage, theory
from granshock_cli.errors import InputError
from granshock_cli.experiment.plan import refusal
from granshock_cli.experiment.sound import c0_key
from granshock_cli.experiment.source import packing_cache_path
from granshock_cli.sweep import table as tables
from granshock_cli.sweep.grid import Point, SweepConfig, axis_values, expand
from granshock_cli.sweep.tasks import c0_task, pack_task, run_task

MAX_ATTEMPTS = 3


@dataclass
class SweepResult:
    points: list[Point]
    status: dict[str, str]  # run_id -> finished | failed | pending
    errors: dict[str, str] = field(default_factory=dict)
    collapse: dict | None = None
    wall_seconds: float = 0.0
    out_dir: Path | None = None

    @property
    def counts(self) -> dict:
        out = {"finished": 0, "failed": 0, "refused": 0, "pending": 0}
        for s in self.status.values():
            out[s] = out.get(s, 0) + 1
        return out


def _write_json(path: Path, data) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True, allow_nan=False,
                  default=lambda o: None)
    os.replace(tmp, path)


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def run_path(out_dir: Path, p: Point) -> Path:
    return out_dir / "runs" / f"{p.run_id}.h5"


def failed_path(out_dir: Path, p: Point) -> Path:
    return out_dir / "runs" / f"{p.run_id}.failed.json"


def is_finished(path: Path) -> bool:
    try:
        storage.read_run(path)
        return True
    except InputError:
        return False


def run_sweep(sweep: SweepConfig, out_dir: Path, executor, *, retry_failed: bool = False,
              log=None, on_progress=None, source: str = "sweep") -> SweepResult:
    """Run every unfinished point of ``sweep`` into ``out_dir`` on ``executor``."""
    log = log or (lambda msg: None)
    t0 = time.perf_counter()
    points = expand(sweep, source)
    out_dir = Path(out_dir)
    (out_dir / "runs").mkdir(parents=True, exist_ok=True)
    (out_dir / "packings").mkdir(parents=True, exist_ok=True)
    (out_dir / "sweep.yaml").write_text(cfgmod.to_yaml(sweep.model_dump(mode="json")))

    status: dict[str, str] = {}
    errors: dict[str, str] = {}
    todo: list[Point] = []
    for p in points:
        why = _refusal(p)
        if why is not None:
            status[p.run_id] = "refused"
            errors[p.run_id] = why
        elif is_finished(run_path(out_dir, p)):
            status[p.run_id] = "finished"
        elif failed_path(out_dir, p).exists() and not retry_failed:
            status[p.run_id] = "failed"
            errors[p.run_id] = json.loads(failed_path(out_dir, p).read_text()).get("error", "")
        else:
            failed_path(out_dir, p).unlink(missing_ok=True)
            status[p.run_id] = "pending"
            todo.append(p)
    n_total = len(points)
    n_refused = sum(1 for s in status.values() if s == "refused")
    log(f"{n_total} runs: {n_total - len(todo) - n_refused} already done or failed, "
        f"{n_refused} refused, {len(todo)} to run, on {executor.name} with "
        f"{executor.workers} workers")
    for rid, why in errors.items():
        if status[rid] == "refused":
            log(f"refused {rid}: {why}")

    # tasks: key -> (function, args, dependencies)
    tasks: dict[str, tuple] = {}
    pack_of: dict[str, str] = {}
    for p in todo:
        if p.cfg_packing_file is not None:
            continue
        path = packing_cache_path(out_dir, p.pack_id)
        pkey = f"pack:{p.pack_id}"
        if pkey not in tasks and not path.exists():
            tasks[pkey] = (pack_task, (cfgmod.resolved(p.config.pack_config()), str(path)), ())
        pack_of[p.run_id] = pkey if pkey in tasks else ""
    c0_of: dict[str, str] = {}
    for p in todo:
        if p.config.analysis.c0 != "measure":
            continue
        ppath = p.cfg_packing_file or str(packing_cache_path(out_dir, p.pack_id))
        ckey = f"c0:{p.pack_id}:{c0_key(p.config.analysis, p.config)}"
        if ckey not in tasks:
            if Path(ppath).exists():
                cached = storage.read_c0(ppath, c0_key(p.config.analysis, p.config))
                if cached is not None:
                    continue
            deps = (pack_of.get(p.run_id),) if pack_of.get(p.run_id) else ()
            tasks[ckey] = (c0_task, (cfgmod.resolved(p.config), ppath), deps)
        c0_of[p.run_id] = ckey
    for p in todo:
        deps = tuple(k for k in (pack_of.get(p.run_id), c0_of.get(p.run_id)) if k)
        tasks[f"run:{p.run_id}"] = (run_task, (cfgmod.resolved(p.config), str(run_path(out_dir, p)),
                                               str(out_dir)), deps)
    by_run = {p.run_id: p for p in points}

    done_keys: set[str] = set()
    failed_keys: dict[str, str] = {}
    attempts: dict[str, int] = {}
    running: dict = {}

    def ready(key):
        return all(d in done_keys for d in tasks[key][2])

    def blocked(key):
        return next((failed_keys[d] for d in tasks[key][2] if d in failed_keys), None)

    def submit(key):
        fn, args, _ = tasks[key]
        attempts[key] = attempts.get(key, 0) + 1
        running[executor.submit(fn, *args)] = key

    waiting = list(tasks)
    finished_runs = n_total - len(todo)  # includes the refused ones
    try:
        while waiting or running:
            for key in list(waiting):
                why = blocked(key)
                if why is not None:
                    waiting.remove(key)
                    failed_keys[key] = f"dependency failed: {why}"
                    if key.startswith("run:"):
                        rid = key[4:]
                        _record_failure(out_dir, by_run[rid], failed_keys[key])
                        status[rid] = "failed"
                        errors[rid] = failed_keys[key]
                elif ready(key):
                    waiting.remove(key)
                    submit(key)
            if not running:
                continue
            done, _ = executor.wait_first(set(running))
            for fut in done:
                key = running.pop(fut)
                try:
                    result = fut.result()
                except Exception as exc:
                    if executor.worker_died(exc) and attempts[key] < MAX_ATTEMPTS:
                        log(f"a worker died while running {key}; restarting the pool")
                        lost = [running.pop(f) for f in list(running)]
                        executor.restart()
                        for k in [key, *lost]:
                            submit(k)
                        break
                    msg = f"{type(exc).__name__}: {exc}"
                    failed_keys[key] = msg
                    if key.startswith("run:"):
                        rid = key[4:]
                        _record_failure(out_dir, by_run[rid], msg,
                                        "".join(traceback.format_exception(exc)))
                        status[rid] = "failed"
                        errors[rid] = msg
                        finished_runs += 1
                        log(f"run {rid} failed: {msg}")
                    else:
                        log(f"{key} failed: {msg}")
                    if on_progress:
                        on_progress(finished_runs, n_total, None)
                    continue
                done_keys.add(key)
                if key.startswith("run:"):
                    rid = key[4:]
                    status[rid] = "finished"
                    finished_runs += 1
                    if on_progress:
                        on_progress(finished_runs, n_total, (by_run[rid], result))
    except KeyboardInterrupt:
        executor.shutdown()
        raise
    result = SweepResult(points, status, errors, out_dir=out_dir)
    result.collapse = write_results(sweep, points, status, errors, out_dir)
    result.wall_seconds = time.perf_counter() - t0
    return result


def _refusal(p: Point) -> str | None:
    """Points the model refuses (too fast a piston), found before anything runs."""
    cfg = p.config
    if cfg.packing is not None:
        diag = storage.read_packing(cfg.packing).diagnostics
        delta0, law = float(diag.get("delta0", 0.0)), storage.read_packing(cfg.packing).law
        alpha, pref, eps, mass = law.alpha, law.prefactor, law.eps, "disk"
    else:
        t = cfg.target
        alpha, pref, eps, mass = (cfg.contact.alpha, cfg.contact.prefactor, cfg.contact.eps,
                                  cfg.contact.mass)
        if t.delta0 is not None:
            delta0 = float(t.delta0)
        else:
            from granshock_cli.scenes.disordered import law_from, overlap_guess

            delta0 = overlap_guess(law_from(cfg.pack_config()), t.pressure)
    chain = theory.chain_parameters(alpha, pref, eps, mass)
    return refusal(cfg, delta0, chain, alpha)


def _record_failure(out_dir: Path, p: Point, msg: str, tb: str = "") -> None:
    _write_json(failed_path(out_dir, p), {"run_id": p.run_id, "values": _clean(p.values),
                                          "error": msg, "traceback": tb})


def write_results(sweep: SweepConfig, points: list[Point], status: dict, errors: dict,
                  out_dir: Path) -> dict | None:
    """table.*, table_mean.* and collapse.json from what is on disk."""
    from granshock_cli.analysis.collapse import collapse

    swept = list(axis_values(sweep))
    if sweep.seeds is not None:
        swept.append("scene.seed")
    rows = []
    for p in points:
        row = {k: p.values.get(k) for k in swept}
        seed = p.config.scene.seed if p.config.scene is not None else None
        row.update(run_id=p.run_id, pack_id=p.pack_id, status=status[p.run_id],
                   error=errors.get(p.run_id, ""), seed=seed, group=_group(p))
        if status[p.run_id] == "finished":
            summ = storage.read_run(run_path(out_dir, p)).summary
            row.update({k: v for k, v in summ.items() if isinstance(v, (int, float, str, bool))
                        or v is None})
        rows.append(row)
    frame = tables.rows_to_frame(rows)
    tables.write(frame, out_dir / "table")
    mean = tables.aggregate(frame, swept)
    if not mean.empty:
        tables.write(mean, out_dir / "table_mean")
    done = mean if not mean.empty else None
    if done is None or "v_S" not in done or "c0" not in done:
        return None
    done = done[done["c0"].notna() & done["v_S"].notna() & (done["c0"] > 0)].copy()
    if done.empty:
        return None
    done["delta0_group"] = done["group"]
    alpha = float(points[0].config.contact.alpha) if points[0].config.contact else 2.5
    result = _clean(collapse(done, alpha))
    result["n_runs"] = len(points)
    result["n_finished"] = sum(1 for s in status.values() if s == "finished")
    _write_json(out_dir / "collapse.json", result)
    return result


def _group(p: Point) -> float | str:
    """The delta0 (or pressure) a point's packing targets: the collapse groups by it."""
    t = p.config.target
    if t is None:
        return "file"
    return float(t.delta0) if t.delta0 is not None else float(t.pressure)
