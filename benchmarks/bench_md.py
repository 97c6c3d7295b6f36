"""MD step throughput (issue 2): granshock 1 and 2 threads vs LAMMPS, and N scaling.

The scene: a jammed disordered packing, N = 10^4, delta0 = 1e-3, walls in x,
the left one a piston at u_P = 1e-3; dt 0.01, skin 0.1; 200 warm-up steps,
then the timed steps. LAMMPS (gran/hertz/history, Kn = 4/3, zero damping and
friction, flat granular walls: exactly granshock's default law) runs the same
data file, with the same dt, skin and steps, in the same benchmark run. So does
the project's reference deck (``in.frozen``: walls made of frozen grain layers,
LAMMPS's cheapest walls, 10-25 % faster than its flat walls here); the headline
ratios are against the faster of the two decks.

The bare loop (``benchmarks/bare.py``: a plain Numba velocity Verlet over a
static, cell-sorted half list of the same packing, no walls, no piston, no
bookkeeping) runs in the same repeats: ``ratio_to_bare`` is granshock's
one-thread throughput as a fraction of it, the distance to this machine's
limit (the CPU is in ``environment``). Target: >= 0.85. On a shared machine
the one-thread figures are also taken in the thread's CPU time
(``cpu_median``, ``ratio_to_bare_cpu``), which a neighbour's jobs slow less
than the wall clock; LAMMPS reports wall time only.

    python -m benchmarks.run md                 the whole benchmark (md.json)
    python -m benchmarks.bench_md --baseline TREE [--repeats R] [--nsteps S]

With ``--baseline`` (another source tree, e.g. /work/main or a ``git archive``
of the code before a change) only granshock's one-thread step is measured, in
fresh processes alternating between this tree and TREE on the same packing;
``baseline_over_this`` is the median of the per-repeat ratios of this tree's
throughput to the baseline's (> 1: this tree is faster), in wall and CPU time
(md_baseline.json).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from benchmarks.common import (
    CACHE,
    REF_DIR,
    ensure_packing,
    granshock_worker,
    in_tree,
    lammps,
    median,
    reference_available,
    write,
)

PACK_SETS = ["scene.n_particles=10000", "scene.aspect_ratio=4", "target.delta0=1e-3",
             "scene.seed=1"]


def lammps_data(packing_path, name):
    sys.path.insert(0, str(REF_DIR))
    from lammps_ref import write_lammps_data

    from granshock_cli.storage import read_packing

    p = read_packing(packing_path)
    path = CACHE / f"{name}.data"
    if not path.exists():
        write_lammps_data(path, p.pos, p.radius, p.mass, p.box.x_lo, p.box.x_hi, 0.0, p.box.ly)
    return path


def run(repeats: int = 3, nsteps: int = 4000, nwarm: int = 200, log=print) -> dict:
    pack = ensure_packing("disordered_10k", PACK_SETS)
    common = ["--nsteps", str(nsteps), "--nwarm", str(nwarm), "--dt", "0.01", "--skin", "0.1"]
    samples = {k: [] for k in ("granshock_1", "granshock_2", "bare_1", "lammps_serial",
                               "lammps_omp2", "lammps_mpi2", "lammps_frozen_serial",
                               "lammps_frozen_mpi2")}
    # particle-steps per CPU second, one thread (LAMMPS: from its "% CPU use")
    cpu = {"granshock_1": [], "bare_1": [], "lammps_serial": [], "lammps_frozen_serial": []}
    finals = {}
    ref = reference_available()
    data = lammps_data(pack, "disordered_10k") if ref else None
    for rep in range(repeats):  # interleaved, so a noisy minute hurts every engine alike
        for th in (1, 2):
            r = granshock_worker("md", str(pack), *common, "--up", "1e-3", threads=th)
            samples[f"granshock_{th}"].append(r["particle_steps_per_second"])
            finals[f"granshock_{th}"] = r
            if th == 1:
                cpu["granshock_1"].append(r["particle_steps_per_cpu_second"])
        r = granshock_worker("bare", str(pack), *common, threads=1)
        samples["bare_1"].append(r["particle_steps_per_second"])
        cpu["bare_1"].append(r["particle_steps_per_cpu_second"])
        finals["bare_1"] = r
        if ref:
            for mode in ("serial", "omp2", "mpi2"):
                r = lammps("run", str(data), "--mode", mode, *common, "--uP", "1e-3")
                samples[f"lammps_{mode}"].append(r["particle_steps_per_second"])
                finals[f"lammps_{mode}"] = r
                if mode == "serial":
                    cpu["lammps_serial"].append(r["particle_steps_per_cpu_second"])
            for mode in ("serial", "mpi2"):  # omp2 is the slowest two-core mode of both decks
                r = lammps("frozen", str(data), "--mode", mode, *common, "--uP", "1e-3")
                samples[f"lammps_frozen_{mode}"].append(r["particle_steps_per_second"])
                if mode == "serial":
                    cpu["lammps_frozen_serial"].append(r["particle_steps_per_cpu_second"])
        log(f"  md repeat {rep + 1}/{repeats}: " + ", ".join(
            f"{k} {v[-1]:.3g}" for k, v in samples.items() if v))
    med = {k: median(v) for k, v in samples.items()}
    out = {"scene": "disordered N=1e4 delta0=1e-3, dt 0.01, skin 0.1, u_P 1e-3",
           "nsteps": nsteps, "nwarm": nwarm, "samples": samples, "median": med,
           "ratio_to_bare": med["granshock_1"] / med["bare_1"], "target_to_bare": 0.85,
           "ratio_to_bare_samples": [g / b for g, b in zip(samples["granshock_1"],
                                                           samples["bare_1"], strict=True)],
           "cpu_samples": cpu, "cpu_median": {k: median(v) for k, v in cpu.items() if v},
           "ratio_to_bare_cpu": median(cpu["granshock_1"]) / median(cpu["bare_1"]),
           "bare_max_displacement": finals["bare_1"]["max_displacement"]}
    if ref:
        best1 = max(med["lammps_serial"], med["lammps_frozen_serial"])
        best2 = max(med["lammps_omp2"], med["lammps_mpi2"], med["lammps_frozen_mpi2"])
        out["ratio_1_thread"] = med["granshock_1"] / best1
        out["ratio_2_threads"] = med["granshock_2"] / best2
        out["ratio_1_thread_cpu"] = median(cpu["granshock_1"]) / max(
            median(cpu["lammps_serial"]), median(cpu["lammps_frozen_serial"]))
        out["ratio_1_thread_same_scene"] = med["granshock_1"] / med["lammps_serial"]
        out["ratio_2_threads_same_scene"] = med["granshock_2"] / max(med["lammps_omp2"],
                                                                     med["lammps_mpi2"])
        out["target_1_thread"] = 3.0
        out["target_2_threads"] = 2.0
        g, lam = finals["granshock_1"], finals["lammps_serial"]
        out["cross_check"] = {
            "kinetic_energy": [g["kinetic_energy"], lam["kinetic_energy"]],
            "piston_force": [g["piston_force"], -lam["piston_force"]],
            "kinetic_energy_rel_diff": abs(g["kinetic_energy"] / lam["kinetic_energy"] - 1),
            "piston_force_rel_diff": abs(g["piston_force"] / -lam["piston_force"] - 1),
        }
    out["scaling"] = scaling(log=log)
    write("md", out)
    return out


def scaling(log=print) -> dict:
    """Seconds per particle-step, one thread, N = 10^3 ... 10^6.

    10^3 is its own packing; 10^5 and 10^6 stack 10 and 100 copies of the
    10^4 packing along y (periodic, so still force-balanced)."""
    small = ensure_packing("disordered_1k", ["scene.n_particles=1000", "scene.aspect_ratio=4",
                                             "target.delta0=1e-3", "scene.seed=1"])
    base = ensure_packing("disordered_10k", PACK_SETS)
    files = {1000: small, 10000: base}
    for c in (10, 100):
        path = CACHE / f"disordered_10k_x{c}.h5"
        if not path.exists():
            granshock_worker("tile", str(base), "--copies", str(c), "-o", str(path))
        files[10000 * c] = path
    out = {}
    for n, path in files.items():
        steps = max(20, int(4e7 / n))
        rates = [granshock_worker("md", str(path), "--nsteps", str(steps), "--nwarm", "20",
                                  threads=1)["particle_steps_per_second"]
                 for _ in range(3 if n <= 1e5 else 1)]
        out[str(n)] = {"steps": steps, "particle_steps_per_second": median(rates),
                       "ns_per_particle_step": 1e9 / median(rates), "samples": rates}
        log(f"  scaling N = {n}: {1e9 / median(rates):.1f} ns per particle-step")
    return out


def compare(baseline: str, repeats: int = 7, nsteps: int = 2000, nwarm: int = 200,
            log=print) -> dict:
    """This tree's one-thread MD step against ``baseline``'s, interleaved (the
    order alternates each repeat, so a drift in the machine's load favours
    neither), on bench_md's packing and parameters."""
    pack = ensure_packing("disordered_10k", PACK_SETS)
    args = ["md", str(pack), "--nsteps", str(nsteps), "--nwarm", str(nwarm), "--dt", "0.01",
            "--skin", "0.1", "--up", "1e-3"]
    wall = {"this": [], "base": []}
    cpu = {"this": [], "base": []}
    finals = {}
    for rep in range(repeats):
        order = ("this", "base") if rep % 2 == 0 else ("base", "this")
        for name in order:
            r = in_tree(None if name == "this" else baseline, "benchmarks.worker", *args,
                        "--threads", "1")
            wall[name].append(r["particle_steps_per_second"])
            cpu[name].append(r["particle_steps_per_cpu_second"])
            finals[name] = r
        log(f"  repeat {rep + 1}/{repeats}: this/base {wall['this'][-1] / wall['base'][-1]:.4f} "
            f"(cpu {cpu['this'][-1] / cpu['base'][-1]:.4f}), load {os.getloadavg()[0]:.2f}")
    ratio = [t / b for t, b in zip(wall["this"], wall["base"], strict=True)]
    ratio_cpu = [t / b for t, b in zip(cpu["this"], cpu["base"], strict=True)]
    same = {k: finals["this"][k] == finals["base"][k]
            for k in ("kinetic_energy", "piston_force", "far_wall_force", "rebuilds", "pairs")}
    out = {"scene": "disordered N=1e4 delta0=1e-3, dt 0.01, skin 0.1, u_P 1e-3, one thread",
           "baseline": str(baseline), "nsteps": nsteps, "nwarm": nwarm, "repeats": repeats,
           "samples": wall, "cpu_samples": cpu, "ratio_samples": ratio,
           "ratio_cpu_samples": ratio_cpu, "baseline_over_this": median(ratio),
           "baseline_over_this_cpu": median(ratio_cpu), "same_final_state": same,
           "rebuilds": finals["this"]["rebuilds"]}
    write("md_baseline", out)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--baseline", required=True,
                    help="another source tree to measure interleaved with this one")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--nsteps", type=int, default=2000)
    ns = ap.parse_args()
    out = compare(ns.baseline, ns.repeats, ns.nsteps)
    print(json.dumps({k: v for k, v in out.items() if "samples" not in k}, indent=1))


if __name__ == "__main__":
    main()
