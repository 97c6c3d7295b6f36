"""Whole shock experiments (issue 3): granshock with and without the activation
front, beside LAMMPS running the same packing, dt, piston and number of steps.

N = 10^4, delta0 = 1e-3; a weak (u_P = 0.5 u_P*) and a strong (50 u_P*) piston.
granshock's time is the whole ``granshock shock`` command (start-up, records,
analysis, file); LAMMPS's is its whole process and, separately, its loop.
"""

from __future__ import annotations

import sys
import time

from benchmarks.bench_md import PACK_SETS, lammps_data
from benchmarks.common import (
    CACHE,
    ensure_packing,
    lammps,
    median,
    reference_available,
    run_json,
    write,
)


def shock_once(pack, ratio, activation, threads, tmp):
    cfg = tmp / "shock.yaml"
    cfg.write_text(f"packing: {pack}\npiston: {{speed_ratio: {ratio}}}\n"
                   f"activation: {{enabled: {str(activation).lower()}}}\n"
                   "analysis: {c0: theory}\ncheckpoint: {every: 0}\n")
    t = time.perf_counter()
    r = run_json([sys.executable, "-m", "granshock_cli", "shock", str(cfg), "-o",
                  str(tmp / "r.h5"), "--json", "-q", "--threads", str(threads), "--force"])
    r["command_seconds"] = time.perf_counter() - t
    return r


def run(repeats: int = 2, log=print) -> dict:
    pack = ensure_packing("disordered_10k", PACK_SETS)
    tmp = CACHE / "shock_bench"
    tmp.mkdir(parents=True, exist_ok=True)
    out = {"scene": "disordered N=1e4 delta0=1e-3", "cases": {}}
    ref = reference_available()
    data = lammps_data(pack, "disordered_10k") if ref else None
    for label, ratio in (("weak", 0.5), ("strong", 50.0)):
        case = {}
        for th in (1, 2):
            for act in (True, False):
                rs = [shock_once(pack, ratio, act, th, tmp) for _ in range(repeats)]
                key = f"granshock threads={th} activation={act}"
                case[key] = {"command_seconds": median([r["command_seconds"] for r in rs]),
                             "run_seconds": median([r["wall_seconds"] for r in rs]),
                             "samples": [r["command_seconds"] for r in rs],
                             "n_steps": rs[0]["n_steps"], "dt": rs[0]["dt"],
                             "integrated_fraction": rs[0]["integrated_fraction"],
                             "energy_balance_error": rs[0]["energy_balance_error"],
                             "v_S": rs[0]["v_S"], "u_p": rs[0]["piston_speed"]}
                log(f"  shock {label} {key}: {case[key]['command_seconds']:.2f} s")
        g = case["granshock threads=1 activation=True"]
        if ref:
            for mode in ("serial", "mpi2"):
                rs = [lammps("run", str(data), "--mode", mode, "--nsteps", str(g["n_steps"]),
                             "--nwarm", "0", "--dt", repr(g["dt"]), "--skin", "0.1",
                             "--uP", repr(g["u_p"])) for _ in range(repeats)]
                case[f"lammps {mode}"] = {
                    "command_seconds": median([r["wall_seconds"] for r in rs]),
                    "loop_seconds": median([r["loop_time_s"] for r in rs]),
                    "samples": [r["wall_seconds"] for r in rs]}
                log(f"  shock {label} lammps {mode}: "
                    f"{case[f'lammps {mode}']['command_seconds']:.2f} s")
            case["speedup_1_core"] = (case["lammps serial"]["command_seconds"]
                                      / g["command_seconds"])
            g2 = case["granshock threads=2 activation=True"]
            case["speedup_2_cores"] = case["lammps mpi2"]["command_seconds"] / g2["command_seconds"]
        case["activation_saving"] = (case["granshock threads=1 activation=False"]["run_seconds"]
                                     / g["run_seconds"])
        out["cases"][label] = case
    out["target_speedup"] = 5.0
    write("shock", out)
    return out
