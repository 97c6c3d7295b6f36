"""Where the memory of a 3D shock run goes, in bytes a grain (issue 25's 200 B target).

    python -m benchmarks.studies.memory_3d [--n N] [--records R] [--cache DIR]

The run is built as ``granshock shock`` builds it from configs/shock_3d.yaml
with the fcc crystal as its scene (``scene.kind: fcc``, N about ``--n``, the
packing built once into the packing cache ``--cache``, default
$GRANSHOCK_CACHE or /tmp/granshock_memory_3d): ``experiment.source.resolve``,
``make_plan``, ``PistonLoop``, its start and R records. Each thread count (1
and 2) runs in a fresh process, which reports:

* the bytes a grain of every ndarray the run holds, by owner and attribute:
  the System, its neighbour list, the static list activation keeps for the
  untouched packing, the integrator, the recorder's records, the packing and
  the loop's x_initial (arrays shared between owners counted once, by the
  first), and the per-record grain table (transient: allocated by each record).
  Held is not resident: the pages of a list's spare capacity that no build
  has reached are never touched;
* the peak RSS of the run minus the process's RSS before the packing is read:
  a warm-up run of a smaller crystal (N ~ 5000, above the parallel threshold,
  so that both kernel builds are loaded) comes first, then the peak is reset
  (``/proc/self/clear_refs``) so that loading the kernels is not counted.

Results go to benchmarks/results/memory_3d.json (with the CPU model and load),
the decision to benchmarks/NOTES.md.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "shock_3d.yaml"
WARM_N = 5000


def _rss_kib() -> tuple[int, int]:
    """(current RSS, peak RSS since the last reset) of this process [KiB]."""
    fields = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, value = line.partition(":")
        fields[key] = value
    return int(fields["VmRSS"].split()[0]), int(fields["VmHWM"].split()[0])


def _reset_peak() -> None:
    """Set the peak RSS to the current RSS (Linux >= 4.0)."""
    Path("/proc/self/clear_refs").write_text("5")


def shock_config(n: int):
    from granshock_cli import config as cfgmod

    overrides = ["scene.kind=fcc", f"scene.n_particles={n}", "checkpoint.every=0"]
    return cfgmod.load(cfgmod.ShockConfig, CONFIG, overrides)


def _arrays(obj) -> dict[str, np.ndarray]:
    """The ndarray attributes of ``obj`` (lists of arrays, as the recorder's, summed
    under their name)."""
    out = {}
    for name, value in vars(obj).items():
        if isinstance(value, np.ndarray):
            out[name] = [value]
        elif isinstance(value, dict | list):
            items = value.values() if isinstance(value, dict) else value
            arrs = []
            for item in items:
                seq = item if isinstance(item, list | tuple) else [item]
                arrs += [a for a in seq if isinstance(a, np.ndarray)]
            if arrs:
                out[name] = arrs
    return out


def accounting(loop) -> dict[str, dict[str, float]]:
    """Bytes a grain of the run's arrays, by owner and attribute; an array (or a view
    of one) already counted under an earlier owner is not counted again."""
    n = loop.packing.n
    vv = loop.vv
    owners = {"system": vv.sys, "neighbour_list": vv.sys.nl, "static_list": loop.static_nl,
              "integrator": vv, "recorder": loop.recorder, "packing": loop.packing,
              "loop": loop}
    seen: set[int] = set()
    table: dict[str, dict[str, float]] = {}
    for owner, obj in owners.items():
        if obj is None:
            continue
        rows = {}
        for name, arrs in _arrays(obj).items():
            total = 0
            for a in arrs:
                base = a if a.base is None else a.base
                if id(base) in seen or not isinstance(base, np.ndarray):
                    continue
                seen.add(id(base))
                total += base.nbytes
            if total:
                rows[name] = total / n
        rows["total"] = sum(rows.values())
        table[owner] = rows
    table["total"] = {"total": sum(t["total"] for t in table.values())}
    return table


def run(cfg, cache: Path, records: int):
    """A PistonLoop as ``shock.simulate`` makes it, started and advanced ``records``
    records."""
    from granshock_cli.experiment import source
    from granshock_cli.experiment.loop import PistonLoop
    from granshock_cli.experiment.plan import make_plan

    packing, _ = source.resolve(cfg, cache)
    plan = make_plan(cfg, packing)
    loop = PistonLoop(cfg, packing, plan)
    loop.start()
    for _ in range(records):
        loop._advance()
    return loop, plan


def worker(threads: int, n: int, records: int, cache: Path) -> dict:
    from granshock_cli.md.jit import set_threads
    from granshock_cli.md.system import System

    set_threads(threads)
    run(shock_config(WARM_N), cache, 2)  # loads (or compiles) every kernel the run uses
    rss0, _ = _rss_kib()
    _reset_peak()
    cfg = shock_config(n)
    loop, plan = run(cfg, cache, records)
    rss1, peak = _rss_kib()
    s = loop.vv.sys
    grain_table = s.grain_observables(loop.static_nl)[0].nbytes / s.n
    return {
        "threads": threads, "n": s.n, "records": records, "record_every": plan.record_every,
        "n_active": loop.vv.n_active, "list_rows": s.nl.n_rows,
        "pairs_per_grain": s.nl.n_pairs / s.n, "capacity_per_grain": len(s.nl.index) / s.n,
        "pair_force_slots": len(vars(s).get("pair_force", ())),
        "bytes_per_grain": accounting(loop), "grain_table_transient": grain_table,
        "rss_before_kib": rss0, "rss_after_kib": rss1, "peak_rss_kib": peak,
        "ru_maxrss_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "peak_minus_before_per_grain": (peak - rss0) * 1024.0 / s.n,
        "system_class": f"{System.__module__}.{System.__qualname__}",
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--records", type=int, default=3)
    ap.add_argument("--cache", type=Path, default=None)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--worker", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--name", default="memory_3d", help="the results file's name")
    a = ap.parse_args(argv)
    cache = a.cache or Path(os.environ.get("GRANSHOCK_CACHE", "/tmp/granshock_memory_3d"))
    if a.worker:
        print(json.dumps(worker(a.worker, a.n, a.records, cache), default=float))
        return 0
    from benchmarks.common import write
    from granshock_cli.experiment import source

    for n in (WARM_N, a.n):  # built into the cache here, not in a measured process
        source.resolve(shock_config(n), cache)
    out = {"config": str(CONFIG), "scene": "fcc", "load_before": os.getloadavg(), "runs": []}
    for t in a.threads:
        res = subprocess.run([sys.executable, "-m", "benchmarks.studies.memory_3d",
                              "--worker", str(t), "--n", str(a.n), "--records", str(a.records),
                              "--cache", str(cache)], capture_output=True, text=True, cwd=ROOT)
        if res.returncode != 0:
            raise RuntimeError(res.stderr[-3000:])
        r = json.loads(res.stdout.strip().splitlines()[-1])
        out["runs"].append(r)
        b = r["bytes_per_grain"]
        print(f"threads {t}: N = {r['n']}, {r['pairs_per_grain']:.2f} pairs a grain "
              f"(capacity {r['capacity_per_grain']:.2f}); held {b['total']['total']:.0f} B a "
              f"grain; peak RSS - before {r['peak_minus_before_per_grain']:.0f} B a grain")
        for owner, rows in b.items():
            if owner != "total":
                items = ", ".join(f"{k} {v:.0f}" for k, v in rows.items() if k != "total")
                print(f"  {owner} {rows['total']:.0f}: {items}")
        print(f"  grain table (transient, per record) {r['grain_table_transient']:.0f}")
    out["load_after"] = os.getloadavg()
    print(write(a.name, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
