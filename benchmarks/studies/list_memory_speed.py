"""The MD speed after the neighbour list's memory cuts (the pair-force slots and the
transposed index made on first use, int32 indices), against a baseline tree.

    python -m benchmarks.studies.list_memory_speed --baseline TREE --packing PATH
        [--threads T] [--repeats R] [--steps S] [--calls K] [--processes P]

Measured at T Numba threads on the packing at PATH (2D or 3D):

* the velocity-Verlet step (piston at u_P = 1e-3, dt = 0.01, eta = 0): blocks of
  S steps of both trees' runs in one process, alternating, the order swapped
  every repeat (as benchmarks/studies/dimension_speed.py, whose loader it uses);
  the two runs must stay bit-identical (checked);
* one force evaluation (``System.compute_forces``, statistics on) and one list
  build (``System.rebuild``, then the transposed index where a gather needs
  it, as the two-thread Verlet step does), min of K calls each, in P fresh
  processes a tree, alternating: with both packages in one process a kernel
  call may go through Numba's slow dispatch (~1 ms, dimension_speed.py), which
  one call of a few ms cannot hide.

Reported: min over repeats of each tree, their ratio (this / baseline; < 1:
this tree faster), the load average. Results go to
benchmarks/results/<--name>.json, the decision to benchmarks/NOTES.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.studies.dimension_speed import alternate, load_baseline, summary, this_tree

ME = Path(__file__).resolve()
ROOT = ME.parents[2]


def _system(m, packing):
    law = m["contact"].ContactLaw(float(packing.law.alpha), packing.law.prefactor,
                                  float(packing.law.eps))
    box = m["system"].Box(packing.box.x_lo, packing.box.x_hi, packing.box.ly, packing.box.lz)
    return m["system"].System(packing.pos.copy(), np.zeros_like(packing.pos),
                              packing.radius.copy(), packing.mass.copy(), box, law, skin=0.1)


def verlet(trees: dict, packing, repeats: int, steps: int) -> dict:
    """Blocks of ``steps`` Verlet steps of each tree's run, alternating [us / step]."""
    runs = {}
    for key, m in trees.items():
        s = _system(m, packing)
        vv = m["integrate"].VelocityVerlet(s, 0.01,
                                           piston=m["integrate"].Piston(s.box.x_lo, 1e-3))
        vv.prime()
        vv.run(200)  # compile and warm
        runs[key] = (s, vv)
    times, cpu, same = alternate(runs, repeats, steps)
    return {"steps_per_block": steps, "bit_identical": same, "unit": "us / step",
            **summary(times, cpu)}


def calls_once(packing_path: str, threads: int, calls: int) -> dict:
    """Min over ``calls`` of one force evaluation and of one list build, in this
    process (whichever tree is on the path) [ms]."""
    from granshock_cli.md import neighbors
    from granshock_cli.md.jit import set_threads
    from granshock_cli.md.system import System
    from granshock_cli.storage import read_packing

    set_threads(threads)
    p = read_packing(Path(packing_path))
    s = System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box, p.law, skin=0.1)
    s.compute_forces()  # compile or load, build the list
    gather = hasattr(neighbors, "transpose") and threads > 1 and s.n >= _parallel_min()
    out = {"forces": [], "build": []}
    for _ in range(calls):
        t0 = time.perf_counter()
        s.compute_forces()
        out["forces"].append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        s.rebuild()
        if gather:
            neighbors.transpose(s.nl)
        out["build"].append((time.perf_counter() - t0) * 1e3)
    return {"forces": min(out["forces"]), "build": min(out["build"]),
            "force_sum": float(np.sum(s.force * np.arange(1, s.n + 1)[:, None]))}


def _parallel_min() -> int:
    from granshock_cli.md import jit

    return jit.PARALLEL_MIN


def calls(baseline: Path, packing: str, threads: int, n_calls: int, processes: int) -> dict:
    """:func:`calls_once` in fresh processes, alternating between the trees."""
    trees = {"baseline": baseline.resolve(), "this": ROOT}
    res = {k: {"forces": [], "build": []} for k in trees}
    sums = {}
    for r in range(processes):
        for key in (("baseline", "this") if r % 2 == 0 else ("this", "baseline")):
            run = subprocess.run([sys.executable, str(ME), "--calls-worker", packing,
                                  "--threads", str(threads), "--calls", str(n_calls)],
                                 env={**os.environ, "PYTHONPATH": str(trees[key])},
                                 capture_output=True, text=True, check=True, cwd=trees[key])
            out = json.loads(run.stdout.strip().splitlines()[-1])
            for k in ("forces", "build"):
                res[key][k].append(out[k])
            sums[key] = out["force_sum"]
    return {k: {"unit": "ms", **summary({t: res[t][k] for t in trees},
                                       {t: res[t][k] for t in trees})}
            for k in ("forces", "build")} | {"same_forces": sums["this"] == sums["baseline"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, default=None)
    ap.add_argument("--packing", type=str, default="")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--calls", type=int, default=30)
    ap.add_argument("--processes", type=int, default=6, help="0: the Verlet step only")
    ap.add_argument("--name", default="list_memory_speed")
    ap.add_argument("--calls-worker", type=str, default="", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.calls_worker:
        print(json.dumps(calls_once(a.calls_worker, a.threads, a.calls)))
        return 0
    if a.baseline is None or not a.packing:
        ap.error("--baseline TREE and --packing PATH are required")
    from benchmarks.common import write
    from granshock_cli.storage import read_packing

    packing = read_packing(Path(a.packing))
    res = {"baseline": str(a.baseline), "packing": a.packing, "n": packing.n,
           "dimension": packing.box.dim, "threads": a.threads, "load_before": os.getloadavg()}
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": load_baseline(a.baseline.resolve(), Path(tmp)), "this": this_tree()}
        for m in trees.values():
            m["jit"].set_threads(a.threads)
        res["verlet"] = verlet(trees, packing, a.repeats, a.steps)
    if a.processes:
        res["calls"] = calls(a.baseline, a.packing, a.threads, a.calls, a.processes)
    path = write(a.name, res)
    v = res["verlet"]
    if not a.processes:
        print(f"{a.name}: N = {packing.n} ({packing.box.dim}D), {a.threads} thread(s): verlet "
              f"{v['this_min']:.1f} us against {v['baseline_min']:.1f} (min ratio "
              f"{v['min_ratio']:.3f}, median {v['median_ratio']:.3f}, bits "
              f"{v['bit_identical']}); load {res['load_before']} -> {v['load_after']}; {path}")
        return 0
    c = res["calls"]
    print(f"{a.name}: N = {packing.n} ({packing.box.dim}D), {a.threads} thread(s): verlet "
          f"{v['this_min']:.1f} us against {v['baseline_min']:.1f} (min ratio "
          f"{v['min_ratio']:.3f}, bits {v['bit_identical']}); forces min ratio "
          f"{c['forces']['min_ratio']:.3f} ({c['forces']['this_min']:.2f} ms against "
          f"{c['forces']['baseline_min']:.2f}), build {c['build']['min_ratio']:.3f} "
          f"({c['build']['this_min']:.2f} ms against {c['build']['baseline_min']:.2f}), "
          f"same forces {c['same_forces']}; load {res['load_before']} -> "
          f"{v['load_after']}; {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
