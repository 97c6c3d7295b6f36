"""The 2D kernels' speed after the MD layer went to any dimension, in one process.

    python -m benchmarks.studies.dimension_speed --baseline TREE [--packing PATH]
        [--repeats R] [--steps S] [--fire-n N] [--fire-repeats R]

TREE is a source tree of the code before the change (e.g. /work/main): its
``granshock_cli`` is copied to a temporary folder as ``granshock_baseline``
(imports renamed) so that both versions load into one process and are timed
in alternating blocks, the order swapped every repeat; the VM's speed drifts
more between processes than between two blocks of one. Measured, one thread:

* the velocity-Verlet step at N = 10^4 (the packing of ``bench_md``, or
  ``--packing``), piston at u_P = 1e-3, dt = 0.01, eta = 0 and 0.1: blocks of S
  steps of the two runs, which stay bit-identical (checked);
* one FIRE packing (2D random disks, the box relaxed to P = 2e-4, N = fire-n,
  500 by default: ~4e4 iterations, ~450 list builds), in fresh processes
  alternating between the trees (one warm-up and one timed run each): with both
  packages in one process, a kernel call of one of them went through Numba's
  slow dispatch (``_compile_for_args``, ~1 ms a call: its bundles' types
  collide with the other package's namesakes), which at ~1300 calls a packing
  made this tree look 1.66x slower. The Verlet blocks are long enough (one
  kernel call per block of S steps) for that to stay below 0.3 %.

Reported: the min over R repeats of each version (wall and thread CPU time)
and their ratio (this tree / baseline; < 1: this tree is faster), the median
and range of the per-repeat ratios, the load average. Results go to
benchmarks/results/dimension_speed.json, the decision to benchmarks/NOTES.md.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

BASE = "granshock_baseline"


def load_baseline(tree: Path, into: Path):
    """The baseline tree's package, imported as :data:`BASE` from a renamed copy."""
    dest = into / BASE
    shutil.copytree(tree / "granshock_cli", dest, ignore=shutil.ignore_patterns("__pycache__"))
    for path in dest.rglob("*.py"):
        path.write_text(path.read_text().replace("granshock_cli", BASE))
    sys.path.insert(0, str(into))
    import importlib

    return {name: importlib.import_module(f"{BASE}.md.{name}")
            for name in ("system", "integrate", "contact", "fire", "law_scales", "jit")}


def this_tree():
    import importlib

    return {name: importlib.import_module(f"granshock_cli.md.{name}")
            for name in ("system", "integrate", "contact", "fire", "law_scales", "jit")}


def summary(times: dict, cpu: dict) -> dict:
    ratios = [b / a for a, b in zip(times["baseline"], times["this"], strict=True)]
    return {"baseline_min": min(times["baseline"]), "this_min": min(times["this"]),
            "min_ratio": min(times["this"]) / min(times["baseline"]),
            "cpu_min_ratio": min(cpu["this"]) / min(cpu["baseline"]),
            "median_ratio": float(np.median(ratios)), "ratio_range": [min(ratios), max(ratios)],
            "repeats": len(ratios), "load_after": os.getloadavg()}


def alternate(runs: dict, repeats: int, steps: int) -> tuple[dict, dict, bool]:
    """Blocks of ``steps`` steps of the ("baseline", "this") runs ({key: (system,
    integrator)}), the order swapped every block: (wall, thread CPU) [us / step] by
    key, and whether the two ended bit-identical (positions, velocities, forces)."""
    times, cpu = {k: [] for k in runs}, {k: [] for k in runs}
    for r in range(repeats):
        for key in (("baseline", "this") if r % 2 == 0 else ("this", "baseline")):
            t0, c0 = time.perf_counter(), time.thread_time()
            runs[key][1].run(steps)
            times[key].append((time.perf_counter() - t0) / steps * 1e6)
            cpu[key].append((time.thread_time() - c0) / steps * 1e6)
    same = all(np.array_equal(getattr(runs["baseline"][0], a), getattr(runs["this"][0], a))
               for a in ("pos", "vel", "force"))
    return times, cpu, same


def verlet(trees: dict, packing, eta: float, repeats: int, steps: int) -> dict:
    """Blocks of ``steps`` Verlet steps of each tree's run, alternating [us / step]."""
    runs = {}
    for key, m in trees.items():
        law = m["contact"].ContactLaw(float(packing.law.alpha), packing.law.prefactor,
                                      float(packing.law.eps))
        box = m["system"].Box(packing.box.x_lo, packing.box.x_hi, packing.box.ly)
        s = m["system"].System(packing.pos.copy(), np.zeros_like(packing.pos),
                               packing.radius.copy(), packing.mass.copy(), box, law, skin=0.1)
        vv = m["integrate"].VelocityVerlet(s, 0.01, eta=eta,
                                           piston=m["integrate"].Piston(box.x_lo, 1e-3))
        vv.prime()
        vv.run(200)  # compile and warm
        runs[key] = (s, vv)
    times, cpu, same = alternate(runs, repeats, steps)
    return {"eta": eta, "steps_per_block": steps, "bit_identical": same, "unit": "us / step",
            **summary(times, cpu)}


def fire_once(n: int) -> dict:
    """A warm-up and a timed FIRE box relaxation of the same random disks, in this
    process (whichever tree is on the path) [s]."""
    from granshock_cli.md import contact, fire, law_scales, system
    from granshock_cli.md.jit import set_threads

    set_threads(1)
    rng = np.random.default_rng(4)
    lx, ly = np.sqrt(n * 0.9 / 1.1), np.sqrt(n * 0.9 * 1.1)
    radius = 0.55 * rng.uniform(0.8, 1.2, n)
    pos = np.column_stack([rng.uniform(0.2, lx - 0.2, n), rng.uniform(0.0, ly, n)])
    for _ in range(2):  # the first compiles or loads the kernels
        law = contact.ContactLaw()
        s = system.System(pos.copy(), np.zeros_like(pos), radius, np.pi * radius**2,
                          system.Box(0.0, lx, ly), law)
        t0, c0 = time.perf_counter(), time.thread_time()
        res = fire.minimize(s, fire.FireParams(force_tol=1e-9, pressure_tol=1e-5),
                            law_scales.time_unit(law, 5e-3), target_pressure=2e-4)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    return {"wall": wall, "cpu": cpu, "iterations": res.iterations,
            "pos_sum": float(np.sum(s.pos * np.arange(1, n + 1)[:, None]))}


def fire(baseline: Path, n: int, repeats: int) -> dict:
    """:func:`fire_once` in fresh processes, alternating between the trees."""
    import json
    import subprocess

    me = Path(__file__).resolve()
    trees = {"baseline": baseline.resolve(), "this": me.parents[2]}
    times, cpu, out = {k: [] for k in trees}, {k: [] for k in trees}, {}
    for r in range(repeats):
        for key in (("baseline", "this") if r % 2 == 0 else ("this", "baseline")):
            run = subprocess.run([sys.executable, str(me), "--fire-worker", str(n)],
                                 env={**os.environ, "PYTHONPATH": str(trees[key])},
                                 capture_output=True, text=True, check=True, cwd=trees[key])
            out[key] = json.loads(run.stdout.strip().splitlines()[-1])
            times[key].append(out[key]["wall"])
            cpu[key].append(out[key]["cpu"])
    return {"n": n, "iterations": out["this"]["iterations"], "unit": "s",
            "same_positions": out["baseline"]["pos_sum"] == out["this"]["pos_sum"],
            **summary(times, cpu)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, default=None)
    ap.add_argument("--packing", type=Path, default=None)
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--fire-n", type=int, default=500)
    ap.add_argument("--fire-repeats", type=int, default=15)
    ap.add_argument("--fire-worker", type=int, default=0, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.fire_worker:
        import json

        print(json.dumps(fire_once(a.fire_worker)))
        return 0
    if a.baseline is None:
        ap.error("--baseline TREE is required")
    from benchmarks.common import write
    from granshock_cli.storage import read_packing

    if a.packing is None:
        from benchmarks.bench_md import PACK_SETS
        from benchmarks.common import ensure_packing

        a.packing = ensure_packing("disordered_10k", PACK_SETS)
    packing = read_packing(a.packing)
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": load_baseline(a.baseline.resolve(), Path(tmp)), "this": this_tree()}
        for m in trees.values():
            m["jit"].set_threads(1)
        res = {"baseline": str(a.baseline), "packing": str(a.packing), "threads": 1,
               "load_before": os.getloadavg(),
               "verlet": [verlet(trees, packing, eta, a.repeats, a.steps) for eta in (0.0, 0.1)],
               "fire": fire(a.baseline, a.fire_n, a.fire_repeats)}
    path = write("dimension_speed", res)
    for v in res["verlet"]:
        print(f"verlet eta={v['eta']}: min ratio {v['min_ratio']:.3f} (cpu "
              f"{v['cpu_min_ratio']:.3f}), bits {v['bit_identical']}")
    f = res["fire"]
    print(f"fire N={f['n']}: min ratio {f['min_ratio']:.3f} (cpu {f['cpu_min_ratio']:.3f}), "
          f"same positions {f['same_positions']}; {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
