"""The minimiser benchmark: every candidate on every saved state, to the same minimum?

    python -m benchmarks.minimisers.run [--sizes 2000 10000 40000] [--deltas 1e-5 1e-3]
        [--seeds 1 2 3] [--levels [start] r1e-3 r1e-5] [--dim 2|3] [--only NAME ...]
        [--make] [--redo]

``--dim 3``: sphere packings (``scene.dimension: 3``), their own snapshots.

Candidates are collected from ``benchmarks/minimisers/cand_*.py`` (the
contract is in :mod:`benchmarks.minimisers`). For each snapshot and candidate
the harness loads a fresh copy, runs the candidate on one Numba thread (the
JIT warmed up first on a small snapshot), times its CPU seconds
(``time.process_time``, the candidate's call only), counts its force
evaluations, then measures the minimum reached itself
(:mod:`~benchmarks.minimisers.minimum`) and keeps the final state for the
comparison with the ``default`` candidate's.

Force evaluations are counted the same way for every candidate, while it runs:

- each call of ``System.compute_forces`` is one (Newton's residual at every
  line-search try, anything a candidate evaluates through the System);
- each call of ``granshock_cli.md.fire.minimize`` counts its FIRE kernel's:
  one per iteration (the iteration's forces, also after a neighbour-list
  rebuild), plus one at the start and one at each restart (the forces of the
  starting state, evaluated before the first step);
- ``own_force_evals`` from the candidate's result: evaluations in a kernel of
  its own, which the harness cannot see.

Newton's Hessian assembly and the harness's own measurements are not counted.

Results go to ``benchmarks/results/minimisers.json`` (and a markdown table
``minimisers.md``), rewritten after every measurement so that a long run can
be read while it runs; a rerun skips the (snapshot, candidate) pairs already
measured unless ``--redo``. Snapshots not built yet are skipped unless
``--make`` (building one at N = 10^4, delta0 = 1e-5 takes minutes).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from benchmarks.common import RESULTS, environment, write
from granshock_cli.md import fire
from granshock_cli.md.jit import set_threads
from granshock_cli.md.system import System

from . import minimum, report, snapshots

NAME = "minimisers"
WARMUP = (300, 1e-3, 1, "r1e-3")  # the snapshot the JIT is warmed up on


def unavailable() -> dict[str, str]:
    """Candidates a ``cand_*.py`` module cannot offer here (its ``SKIPPED``: a
    library it needs is absent), with the reason."""
    found: dict[str, str] = {}
    for path in sorted(Path(__file__).parent.glob("cand_*.py")):
        mod = importlib.import_module(f"{__package__}.{path.stem}")
        found.update(getattr(mod, "SKIPPED", {}))
    return found


def candidates() -> dict[str, Callable]:
    """Every ``CANDIDATES`` of the ``cand_*.py`` modules, ``default`` first."""
    found: dict[str, Callable] = {}
    for path in sorted(Path(__file__).parent.glob("cand_*.py")):
        mod = importlib.import_module(f"{__package__}.{path.stem}")
        for name, fn in mod.CANDIDATES.items():
            if name in found:
                raise ValueError(f"candidate {name!r} defined twice ({path.name})")
            found[name] = fn
    return dict(sorted(found.items(), key=lambda kv: kv[0] != "default"))


@dataclass
class Counter:
    compute_forces: int = 0
    fire_calls: int = 0
    fire_iterations: int = 0
    fire_restarts: int = 0

    @property
    def force_evals(self) -> int:
        return self.compute_forces + self.fire_iterations + self.fire_calls + self.fire_restarts


@contextmanager
def counting():
    """A :class:`Counter` of force evaluations while the block runs (see the
    module doc). ``minimize`` is replaced wherever a module imported it by
    name, so the protocol's own calls are counted too."""
    counter = Counter()
    plain_forces = System.compute_forces
    plain_minimize = fire.minimize

    def compute_forces(self, *args, **kwargs):
        counter.compute_forces += 1
        return plain_forces(self, *args, **kwargs)

    def minimize(*args, **kwargs):
        res = plain_minimize(*args, **kwargs)
        counter.fire_calls += 1
        counter.fire_iterations += res.iterations
        counter.fire_restarts += res.restarts
        return res

    holders = [m for m in list(sys.modules.values())
               if getattr(m, "minimize", None) is plain_minimize]
    System.compute_forces = compute_forces
    for m in holders:
        m.minimize = minimize
    try:
        yield counter
    finally:
        System.compute_forces = plain_forces
        for m in holders:
            m.minimize = plain_minimize


def _plain(value):
    """A candidate's result entry as JSON can hold it."""
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def measure_one(path: Path, name: str, fn: Callable, state_dir: Path) -> dict:
    """Run candidate ``name`` on a fresh copy of the snapshot at ``path``."""
    snap = snapshots.load(path)
    with counting() as count:
        cpu = time.process_time()
        out = fn(snap)
        cpu = time.process_time() - cpu
    system = snap.system
    system.vel[:] = 0.0
    reached = minimum.measure(system, snap.pressure, snap.box_mode, snap.force_tol,
                              snap.stress_tol)
    minimum.save_state(state_dir / f"{path.stem}__{name}.npz", system)
    return {
        "snapshot": path.stem, "n": snap.n, "dim": snap.dim, "delta0": snap.delta0,
        "seed": snap.seed,
        "level": snap.level, "candidate": name,
        "cpu_seconds": cpu,
        "iterations": int(out["iterations"]),
        "force_evals": count.force_evals + int(out.get("own_force_evals", 0)),
        "counted": {"compute_forces": count.compute_forces, "fire_calls": count.fire_calls,
                    "fire_iterations": count.fire_iterations,
                    "fire_restarts": count.fire_restarts,
                    "own": int(out.get("own_force_evals", 0))},
        "converged": bool(out["converged"]),
        "status": str(out["status"]),
        "path": str(out["path"]),
        "reported": {k: _plain(v) for k, v in out.items()},
        "force_tol": snap.force_tol, "stress_tol": snap.stress_tol,
        "snapshot_build_seconds": snap.build_seconds,
        "snapshot_build_iterations": snap.build_iterations,
        "minimum": reached,
    }


def compare(records: dict, state_dir: Path) -> None:
    """Fill each record's ``vs_default`` where the default's minimum is known; a
    record whose final states are no longer on disk keeps the comparison it has."""
    for rec in records.values():
        ref = records.get((rec["snapshot"], "default"))
        if ref is None:
            rec["vs_default"] = None
            continue
        mine, theirs = state_path(state_dir, rec), state_path(state_dir, ref)
        if not (mine.exists() and theirs.exists()):
            continue
        rec["vs_default"] = minimum.differences(rec["minimum"], ref["minimum"],
                                                minimum.load_state(mine),
                                                minimum.load_state(theirs))


def state_path(state_dir: Path, rec: dict) -> Path:
    """Where the final state of a record's run is kept (the cache: it may be gone)."""
    return state_dir / f"{rec['snapshot']}__{rec['candidate']}.npz"


def _load(results_dir: Path) -> dict:
    path = results_dir / f"{NAME}.json"
    if not path.exists():
        return {"runs": [], "records": []}
    doc = json.loads(path.read_text())
    doc.pop("environment", None)  # write() records the current one
    return doc


def save(doc: dict, records: dict, results_dir: Path) -> None:
    rows = list(records.values())
    doc["records"] = rows
    doc["seed_scatter"], doc["summary"] = report.summarise(rows)
    write(NAME, doc, results_dir)
    (results_dir / f"{NAME}.md").write_text(report.markdown(doc, environment()))


def run(specs: list[tuple[int, float, int, str]], names: list[str] | None = None,
        redo: bool = False, make: bool = False, snapshot_dir: Path | None = None,
        results_dir: Path = RESULTS, warmup: bool = True, log=print, dim: int = 2) -> dict:
    """Measure ``names`` (default: every candidate) on the snapshots ``specs``
    (n, delta0, seed, level) of dimension ``dim``; the results document, also
    written to disk."""
    set_threads(1)
    snapshot_dir = Path(snapshot_dir or snapshots.DIR)
    state_dir = snapshot_dir / "minima"
    registry, absent = candidates(), unavailable()
    names = list(registry) if not names else ["default", *[n for n in names if n != "default"]]
    unknown = [n for n in names if n not in registry and n not in absent]
    if unknown:
        raise SystemExit(f"unknown candidates {unknown}; known: {sorted(registry)}")
    skipped = [f"{n}: {absent[n]}" for n in names if n in absent]
    for why in skipped:
        log(f"skip candidate {why}")
    names = [n for n in names if n in registry]
    doc = _load(results_dir)
    records = {(r["snapshot"], r["candidate"]): r for r in doc["records"]}
    this_run = {"started": environment()["date"], "cpu": environment()["cpu"],
                "specs": [list(s) for s in specs], "dim": dim, "candidates": names,
                "skipped": skipped}
    doc["runs"].append(this_run)
    if warmup:
        wpath = snapshots.make(*WARMUP[:3], log=log, directory=snapshot_dir,
                               dim=dim, need=(WARMUP[3],))[WARMUP[3]]
        for name in names:
            measure_one(wpath, name, registry[name], state_dir / "warmup")
    for n, delta0, seed, level in specs:
        path = snapshots.path_of(n, delta0, seed, level, snapshot_dir, dim)
        if not path.exists():
            if not make:
                log(f"skip {path.name}: not built (--make builds it)")
                this_run["skipped"].append(path.stem)
                continue
            snapshots.make(n, delta0, seed, log=log, directory=snapshot_dir, dim=dim,
                           need=(level,))
        for name in names:
            done = records.get((path.stem, name))
            # a pair is measured again if its final state is gone from the cache:
            # the candidates measured later are compared with it
            if done is not None and not redo and state_path(state_dir, done).exists():
                continue
            rec = measure_one(path, name, registry[name], state_dir)
            records[(path.stem, name)] = rec
            compare(records, state_dir)
            save(doc, records, results_dir)
            log(report.line(rec))
    compare(records, state_dir)
    save(doc, records, results_dir)
    return doc


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 10000, 40000])
    ap.add_argument("--deltas", type=float, nargs="+", default=[1e-5, 1e-3])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    # "start" (all of round 1) is asked for by name: the default levels are the
    # ones the 2D study measured
    ap.add_argument("--levels", nargs="+", default=["r1e-3", "r1e-5"],
                    choices=list(snapshots.LEVELS))
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2,
                    help="2: disks; 3: spheres (scene.dimension 3)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="these candidates (and default)")
    ap.add_argument("--make", action="store_true", help="build missing snapshots")
    ap.add_argument("--redo", action="store_true", help="measure pairs already measured again")
    a = ap.parse_args(argv)
    specs = [(n, d, s, lv) for n in a.sizes for d in a.deltas for s in a.seeds
             for lv in a.levels]
    run(specs, a.only, redo=a.redo, make=a.make, log=lambda msg: print(msg, flush=True),
        dim=a.dim)


if __name__ == "__main__":
    main()
