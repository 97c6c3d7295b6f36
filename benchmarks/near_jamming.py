"""How close to jamming the defaults go (issue 12, item 4): packing cost against delta0.

For N = 300 and 1000 disordered grains (aspect ratio 4, the default protocol and
tolerances, one thread) and delta0 = 1e-3 down to 1e-8, three seeds each: the CPU
time of ``granshock pack`` (FIRE and the moduli together; the machine is shared,
so CPU time, not wall time, is the cost; wall times are recorded beside it), the
FIRE iterations, the force residual reached (and whether the tolerance had to be
raised to the float64 floor) or its RunFailure, then one default shock of each
packing at 3 u_P* with the default c0 (a weak-piston run at 0.05 u_P*): whether
it converges (energy balance, a finite v_S against the 1D theory) or is refused.

``python -m benchmarks.near_jamming`` writes benchmarks/results/near_jamming.json
(about 25 minutes on one core, most of it at delta0 = 1e-8).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from benchmarks.common import CACHE, median, write
from granshock_cli import api
from granshock_cli.errors import InputError, RunFailure

DIR = CACHE / "near_jamming"
SIZES = (300, 1000)
OVERLAPS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
SEEDS = (1, 2, 3)
RATIO = 3.0


def pack_config(n: int, delta0: float, seed: int) -> dict:
    return {"scene": {"kind": "disordered", "n_particles": n, "aspect_ratio": 4.0, "seed": seed},
            "target": {"delta0": delta0}}


def pack(n: int, delta0: float, seed: int, log) -> tuple[Path | None, dict]:
    """The packing and its row; (None, row with the failure) if the protocol fails."""
    path = DIR / f"pack_N{n}_d{delta0:g}_s{seed}.h5"
    t, c = time.perf_counter(), time.process_time()
    try:
        s = api.pack(pack_config(n, delta0, seed), path, threads=1, force=True)
    except RunFailure as exc:
        log(f"  N={n} delta0={delta0:g} seed {seed}: RunFailure after "
            f"{time.perf_counter() - t:.0f} s: {exc}")
        return None, {"n_particles": n, "seed": seed, "delta0_target": delta0,
                      "command_seconds": time.perf_counter() - t,
                      "cpu_seconds": time.process_time() - c, "status": "RunFailure",
                      "reason": str(exc), "shock": {"status": "no packing"}}
    row = {"n_particles": n, "seed": seed, "delta0_target": delta0, "status": "packed",
           "delta0": s["delta0"],
           "command_seconds": time.perf_counter() - t, "cpu_seconds": time.process_time() - c,
           "wall_seconds": s["wall_seconds"],
           "fire_iterations": s["fire_iterations"], "force_residual": s["force_residual"],
           "force_tol_effective": s.get("force_tol_effective"),
           "packing_fraction": s["packing_fraction"],
           "contact_number_no_rattlers": s["contact_number_no_rattlers"],
           "c_longitudinal": s["c_longitudinal"]}
    log(f"  N={n} delta0={delta0:g} seed {seed}: {row['cpu_seconds']:.1f} s CPU, "
        f"{row['fire_iterations']} FIRE iterations, residual {row['force_residual']:.2g}")
    return path, row


def shock(path: Path, tag: str, log) -> dict:
    cfg = {"packing": str(path), "piston": {"speed_ratio": RATIO}, "checkpoint": {"every": 0}}
    t = time.perf_counter()
    try:
        s = api.shock(cfg, DIR / f"{tag}.h5", threads=1, force=True)
    except (InputError, RunFailure) as exc:
        log(f"    shock {tag}: {type(exc).__name__}: {exc}")
        return {"status": type(exc).__name__, "reason": str(exc)}
    out = {"status": "ran", "command_seconds": time.perf_counter() - t,
           **{k: s.get(k) for k in ("v_S", "v_S_err", "v_s_theory", "c0", "c0_theory",
                                    "mach", "energy_balance_error", "n_steps", "dt")}}
    log(f"    shock {tag}: v_S {out['v_S']:.4g} (1D theory {out['v_s_theory']:.4g}), "
        f"energy error {out['energy_balance_error']:.2g}, {out['command_seconds']:.1f} s")
    return out


def summarise(rows: list[dict]) -> list[dict]:
    """Per (N, delta0): the median pack time and FIRE iterations over the seeds, the
    largest force residual, and how many seeds' shocks ran."""
    out = []
    for n in SIZES:
        for delta0 in OVERLAPS:
            every = [r for r in rows if r["n_particles"] == n and r["delta0_target"] == delta0]
            rs = [r for r in every if r["status"] == "packed"]
            if not every:
                continue
            out.append({
                "n_particles": n, "delta0": delta0,
                "packed": len(rs), "pack_failures": len(every) - len(rs),
                "pack_cpu_seconds": median([r["cpu_seconds"] for r in rs]),
                "pack_cpu_seconds_max": max((r["cpu_seconds"] for r in every), default=None),
                "pack_wall_seconds": median([r["command_seconds"] for r in rs]),
                "fire_iterations": median([r["fire_iterations"] for r in rs]),
                "force_residual_max": max((r["force_residual"] for r in rs), default=None),
                "shocks_ran": sum(r["shock"]["status"] == "ran" for r in rs),
                "energy_balance_error_max": max(
                    (r["shock"]["energy_balance_error"] for r in rs
                     if r["shock"]["status"] == "ran"), default=None),
                "seeds": len(every)})
    return out


def main(argv=None) -> int:
    del argv
    DIR.mkdir(parents=True, exist_ok=True)
    rows = []
    for n in SIZES:
        for delta0 in OVERLAPS:
            for seed in SEEDS:
                path, row = pack(n, delta0, seed, print)
                if path is not None:
                    row["shock"] = shock(path, f"run_N{n}_d{delta0:g}_s{seed}", print)
                    row["shock"]["v_S_over_c_longitudinal"] = (
                        row["shock"]["v_S"] / row["c_longitudinal"] if row["shock"].get("v_S")
                        else None)
                rows.append(row)
    write("near_jamming", {"sizes": SIZES, "overlaps": OVERLAPS, "seeds": SEEDS,
                           "speed_ratio": RATIO, "rows": rows, "summary": summarise(rows)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
