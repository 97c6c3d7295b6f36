"""Time to a packing (issue 2): granshock vs jax-md's FIRE, same targets.

Both start from random positions with contact.prefactor: constant, eps = 1
(U = delta^2.5 / 2.5 for every pair, so pressures mean the same). jax-md runs
its protocol through P0 = 1e-2, 1e-3, 1e-4 (FIRE + affine box rescaling in a
periodic box, max |F| < 1e-10 and P within 1 % at the end of each stage; see
benchmarks/reference/jaxmd_ref.py); granshock packs to each P0 from scratch at
its default tolerance (max |F| <= 1e-9 x the mean contact force, sigma_aa
within 1e-4 of P0), which is tighter: its max |F| is reported beside.
"""

from __future__ import annotations

from benchmarks.common import granshock_worker, jaxmd, median, reference_available, write


def run(sizes=(4096, 16384), pressures=(1e-3, 1e-4), repeats: int = 2, log=print) -> dict:
    out = {"granshock": {}, "jaxmd": {}}
    for n in sizes:
        for p in pressures:
            for th in (1, 2):
                rs = [granshock_worker("pack", "--n", str(n), "--pressure", str(p), threads=th)
                      for _ in range(repeats)]
                key = f"N={n} P={p:g} threads={th}"
                out["granshock"][key] = {
                    "seconds": median([r["seconds"] for r in rs]),
                    "samples": [r["seconds"] for r in rs],
                    "fire_iterations": rs[0]["fire_iterations"],
                    "max_net_force": rs[0]["max_net_force"],
                    "force_residual": rs[0]["force_residual"], "pressure": rs[0]["pressure"],
                }
                log(f"  pack {key}: {out['granshock'][key]['seconds']:.2f} s, "
                    f"{rs[0]['fire_iterations']} iterations, max|F| {rs[0]['max_net_force']:.1e}")
        if reference_available():
            r = jaxmd("-n", str(n), "--pressures", *(str(x) for x in (1e-2, *pressures)))
            cum = 0.0
            stages = {}
            for s in r["stages"]:
                cum += s["wall_seconds"]
                stages[f"{s['target_pressure']:g}"] = {
                    "stage_seconds": s["wall_seconds"], "cumulative_seconds": cum,
                    "max_force": s["max_force"], "fire_iterations": s["fire_iterations"],
                    "pressure": s["pressure"]}
            out["jaxmd"][f"N={n}"] = {"stages": stages, "compile_seconds": r["compile_seconds"],
                                      "versions": r.get("versions")}
            log(f"  jax-md N={n}: " + ", ".join(
                f"to P={k}: {v['cumulative_seconds']:.1f} s" for k, v in stages.items()))
    ratios = {}
    for key, g in out["granshock"].items():
        n = key.split()[0]
        p = key.split()[1].split("=")[1]
        j = out["jaxmd"].get(n, {}).get("stages", {}).get(p)
        if j:
            ratios[key] = j["cumulative_seconds"] / g["seconds"]
    out["speedup_vs_jaxmd"] = ratios
    out["target_speedup"] = 10.0
    write("pack", out)
    return out
