"""The cost of one FIRE iteration against one MD step on the same packing (issue 23, item 3).

The packing of benchmarks/bench_md.py (disordered, N = 10^4, delta0 = 1e-3,
aspect ratio 4, skin 0.1). In one fresh process per thread count, blocks of
``iters`` FIRE iterations (enthalpy at the packing's pressure, independent box
lengths, the kernel of the packing protocol; tolerance 0 and no stall
detection, so every block runs exactly ``iters`` iterations) alternate with
blocks of as many velocity-Verlet steps of md/integrate.py (dt 0.01, piston
at 1e-3, as bench_md). A FIRE iteration from a minimum moves the grains as
little as one from a snapshot near it, so neither block rebuilds the list
(``rebuilds`` records it).
Processes for one and two threads alternate over ``repeats``; every figure is
a median over all blocks, and the FIRE / MD ratios come from the same process.
Targets: FIRE / MD <= 1.2 on one thread, and two threads at least 1.6x faster
than one for a FIRE iteration (``scaling_2_threads`` = t1 / t2 >= 1.6).
``fire_fixed`` is the same FIRE at a fixed box: the difference is what the box
degrees of freedom cost.

    python -m benchmarks.bench_fire_step [--repeats R] [--iters K] [--baseline TREE]
"""

from __future__ import annotations

import argparse
import json
import time

from benchmarks.bench_md import PACK_SETS
from benchmarks.common import ensure_packing, in_tree, median, write

DT_MD = 0.01
U_PISTON = 1e-3
SKIN = 0.1


def worker(path: str, iters: int, blocks: int, fixed_box: bool) -> dict:
    import numpy as np

    from granshock_cli.md.fire import FireParams, minimize
    from granshock_cli.md.integrate import Piston, VelocityVerlet
    from granshock_cli.md.law_scales import time_unit
    from granshock_cli.md.system import System
    from granshock_cli.storage import read_packing

    p = read_packing(path)
    fs = System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box, p.law, skin=SKIN)
    ms = System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box, p.law, skin=SKIN)
    pressure = float(p.diagnostics["pressure"])
    dt_unit = time_unit(p.law, float(p.diagnostics["delta0"]))
    prm = FireParams(force_tol=0.0, pressure_tol=0.0, max_iter=iters, stall_window=0,
                     max_restarts=0)
    vv = VelocityVerlet(ms, DT_MD, piston=Piston(p.box.x_lo, U_PISTON))
    vv.prime()

    def fire_block():
        return minimize(fs, prm, dt_unit, None if fixed_box else pressure,
                        report_every=iters + 1)

    fire_block()  # compile (or load) and warm the caches
    vv.run(200)
    out = {"fire": [], "md": [], "fire_cpu": [], "md_cpu": []}
    b_fire = fs.nl.n_builds
    b_md = ms.nl.n_builds
    for _ in range(blocks):
        for name, fn in (("fire", fire_block), ("md", lambda: vv.run(iters))):
            t = time.perf_counter()
            c = time.thread_time()
            fn()
            out[name + "_cpu"].append((time.thread_time() - c) / iters)
            out[name].append((time.perf_counter() - t) / iters)
    out["rebuilds"] = {"fire": fs.nl.n_builds - b_fire, "md": ms.nl.n_builds - b_md}
    out["n"] = fs.n
    out["pairs"] = fs.nl.n_pairs
    return out


def _worker_run(pack, iters, blocks, th, fixed, tree=None) -> dict:
    args = ["--worker", str(pack), "--iters", str(iters), "--blocks", str(blocks),
            "--threads", str(th)]
    return in_tree(tree, "benchmarks.bench_fire_step", *args, *(["--fixed-box"] if fixed else []))


def run(repeats: int = 3, iters: int = 2000, blocks: int = 3, baseline: str | None = None,
        log=print) -> dict:
    """The measurement; with ``baseline`` (the path of another source tree, e.g. a
    ``git archive`` of the code before a change) its workers run interleaved with
    these, and ``baseline_over_this`` compares the two in the same run."""
    pack = ensure_packing("disordered_10k", PACK_SETS)
    trees = {"": None} if baseline is None else {"": None, "base_": baseline}
    seconds = {f"{t}{k}_{th}": [] for t in trees for k in ("fire", "md", "fire_fixed")
               for th in (1, 2)}
    cpu = {f"{t}{k}_1": [] for t in trees for k in ("fire", "md")}
    ratio = {f"{t}{th}": [] for t in trees for th in (1, 2)}
    meta = {}
    for rep in range(repeats):
        for th in (1, 2):
            for fixed in (False, True):
                for t, tree in trees.items():
                    r = _worker_run(pack, iters, blocks, th, fixed, tree)
                    key = "fire_fixed" if fixed else "fire"
                    seconds[f"{t}{key}_{th}"] += r["fire"]
                    if not fixed:
                        seconds[f"{t}md_{th}"] += r["md"]
                        ratio[f"{t}{th}"] += [f / m for f, m in zip(r["fire"], r["md"],
                                                                    strict=True)]
                        if th == 1:
                            cpu[f"{t}fire_1"] += r["fire_cpu"]
                            cpu[f"{t}md_1"] += r["md_cpu"]
                    if not t:
                        meta = {"n": r["n"], "pairs": r["pairs"], "rebuilds": r["rebuilds"]}
        log(f"  repeat {rep + 1}/{repeats}: " + ", ".join(
            f"{k} {1e3 * median(v):.3f} ms" for k, v in seconds.items()))
    med = {k: median(v) for k, v in seconds.items()}
    out = {
        "scene": "disordered N=1e4 delta0=1e-3 (bench_md's packing), skin 0.1; FIRE on the "
                 "enthalpy with independent box lengths (fire_fixed: fixed box); MD: velocity "
                 "Verlet dt 0.01, piston 1e-3",
        "iters_per_block": iters, "blocks_per_process": blocks, "repeats": repeats, **meta,
        "seconds_per_iteration": seconds, "median_ms": {k: 1e3 * v for k, v in med.items()},
        "cpu_median_ms": {k: 1e3 * median(v) for k, v in cpu.items()},
        "target_fire_over_md": 1.2, "target_scaling_2_threads": 1.6,
    }
    for t in trees:
        out[f"{t}fire_over_md_1"] = median(ratio[f"{t}1"])
        out[f"{t}fire_over_md_2"] = median(ratio[f"{t}2"])
        out[f"{t}fire_over_md_1_cpu"] = median(cpu[f"{t}fire_1"]) / median(cpu[f"{t}md_1"])
        out[f"{t}scaling_2_threads"] = med[f"{t}fire_1"] / med[f"{t}fire_2"]
        out[f"{t}md_scaling_2_threads"] = med[f"{t}md_1"] / med[f"{t}md_2"]
    if baseline is not None:
        out["baseline"] = str(baseline)
        out["baseline_over_this"] = {k: med["base_" + k] / med[k]
                                     for k in med if not k.startswith("base_")}
    write("fire_step", out)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--worker")
    ap.add_argument("--iters", type=int, default=2000)
    ap.add_argument("--blocks", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--fixed-box", action="store_true")
    ap.add_argument("--baseline", help="another source tree to measure interleaved with this")
    ns = ap.parse_args()
    if ns.worker:
        from granshock_cli.md.jit import set_threads

        set_threads(ns.threads)
        print(json.dumps(worker(ns.worker, ns.iters, ns.blocks, ns.fixed_box)))
        return
    out = run(ns.repeats, ns.iters, ns.blocks, ns.baseline)
    print(json.dumps({k: v for k, v in out.items() if k != "seconds_per_iteration"}, indent=1))


if __name__ == "__main__":
    main()
