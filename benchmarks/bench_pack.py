"""Time to a packing (issue 2): granshock vs jax-md's FIRE, same targets.

Both start from random positions with contact.prefactor: constant, eps = 1
(U = delta^2.5 / 2.5 for every pair, so pressures mean the same). jax-md runs
its protocol through P0 = 1e-2, 1e-3, 1e-4 (FIRE + affine box rescaling in a
periodic box, max |F| < 1e-10 and P within 1 % at the end of each stage; see
benchmarks/reference/jaxmd_ref.py); granshock packs to each P0 from scratch at
its default tolerance (max |F| <= 1e-9 x the mean contact force, sigma_aa
within 1e-4 of P0), which is tighter: its max |F| is reported beside. Every
figure is a median over independent random starts (seeds).
"""

from __future__ import annotations

from benchmarks.common import granshock_worker, jaxmd, median, reference_available, write


def run(sizes=(4096, 16384), pressures=(1e-3, 1e-4), seeds=(0, 1, 2), log=print) -> dict:
    """Medians over ``seeds`` (independent random starts): the FIRE iteration count
    of one realisation scatters by up to 2x at N = 16384, far more than timing noise,
    so a single seed would compare luck, not codes."""
    out = {"seeds": list(seeds), "granshock": {}, "jaxmd": {}}
    for n in sizes:
        for p in pressures:
            for th in (1, 2):
                rs = [granshock_worker("pack", "--n", str(n), "--pressure", str(p),
                                       "--seed", str(seed), threads=th) for seed in seeds]
                key = f"N={n} P={p:g} threads={th}"
                out["granshock"][key] = {
                    "seconds": median([r["seconds"] for r in rs]),
                    "samples": [r["seconds"] for r in rs],
                    "fire_iterations": [r["fire_iterations"] for r in rs],
                    "max_net_force": max(r["max_net_force"] for r in rs),
                    "force_residual": max(r["force_residual"] for r in rs),
                    "pressure": [r["pressure"] for r in rs],
                }
                g = out["granshock"][key]
                log(f"  pack {key}: median {g['seconds']:.2f} s over seeds {list(seeds)}, "
                    f"iterations {g['fire_iterations']}, max|F| {g['max_net_force']:.1e}")
        if reference_available():
            per_seed = []
            for seed in seeds:
                r = jaxmd("-n", str(n), "--seed", str(seed),
                          "--pressures", *(str(x) for x in (1e-2, *pressures)))
                cum = 0.0
                stages = {}
                for st in r["stages"]:
                    cum += st["wall_seconds"]
                    stages[f"{st['target_pressure']:g}"] = {
                        "stage_seconds": st["wall_seconds"], "cumulative_seconds": cum,
                        "max_force": st["max_force"], "fire_iterations": st["fire_iterations"],
                        "pressure": st["pressure"]}
                per_seed.append({"seed": seed, "stages": stages,
                                 "compile_seconds": r["compile_seconds"],
                                 "versions": r.get("versions")})
            medians = {k: median([ps["stages"][k]["cumulative_seconds"] for ps in per_seed])
                       for k in per_seed[0]["stages"]}
            out["jaxmd"][f"N={n}"] = {"median_cumulative_seconds": medians, "runs": per_seed}
            log(f"  jax-md N={n}: median over seeds " + ", ".join(
                f"to P={k}: {v:.1f} s" for k, v in medians.items()))
    ratios = {}
    for key, g in out["granshock"].items():
        n = key.split()[0]
        p = key.split()[1].split("=")[1]
        j = out["jaxmd"].get(n, {}).get("median_cumulative_seconds", {}).get(p)
        if j:
            ratios[key] = j / g["seconds"]
    out["speedup_vs_jaxmd"] = ratios
    out["target_speedup"] = 10.0
    write("pack", out)
    return out
