"""The 3D MD step against LAMMPS's best serial 3D deck, on the same crystal (issue 25).

The scene of benchmarks/reference/time_lammps3d.py's throughput study: the
compressed fcc crystal, 50 (100) layers of 10 x 10 conventional cells (N =
10^4), delta0 = 1e-3, dt 0.01, skin 0.1, the piston at 1e-3, 200 warm-up steps.
granshock builds it with ``scenes.crystal.fcc_lattice``; LAMMPS reads the
harness's own data file of it (``lammps_ref3d.py fcc``, the same positions to
1e-14, exact sphere masses) and runs in.flatwall3d with gran/hertz/history,
the fastest of its three pair styles for this law (lammps3d.json), serial and
on 2 MPI ranks. Fresh processes, the engines interleaved over ``repeats``;
medians and the per-repeat ratios. The two runs are the same physics: their
kinetic energies and piston forces after the timed steps are recorded side
by side. Targets (issue 25): one thread >= 3x LAMMPS serial, two threads >= 2x
LAMMPS on 2 ranks.

    python -m benchmarks.bench_md3d [--repeats R] [--nsteps S]
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

from benchmarks.common import (
    REF_DIR,
    REF_PYTHON,
    granshock_worker,
    median,
    reference_available,
    run_json,
    write,
)

SCENE = {"layers": 50, "cells": 10, "delta0": 1e-3}
COMMON = {"dt": 0.01, "skin": 0.1, "nwarm": 200}
U_PISTON = 1e-3
TARGETS = {"serial": 3.0, "mpi2": 2.0}


def lammps3d(*args) -> dict:
    return run_json([REF_PYTHON, REF_DIR / "lammps_ref3d.py", *args, "--json"])


def lammps_fcc(work: Path) -> Path:
    """The harness's data file of the crystal."""
    out = work / "fcc_50x10x10.data"
    cells = str(SCENE["cells"])
    subprocess.run([str(REF_PYTHON), str(REF_DIR / "lammps_ref3d.py"), "fcc", "--nx",
                    str(SCENE["layers"]), "--ny", cells, "--nz", cells, "--delta0",
                    str(SCENE["delta0"]), "-o", str(out)], check=True, capture_output=True)
    return out


def run(repeats: int = 3, nsteps: int = 2000, log=print) -> dict:
    args = [f"--{k}={v}" for k, v in {**SCENE, **COMMON, "up": U_PISTON}.items()]
    args.append(f"--nsteps={nsteps}")
    lmp_args = ["--nsteps", str(nsteps), "--nwarm", str(COMMON["nwarm"]), "--dt",
                str(COMMON["dt"]), "--skin", str(COMMON["skin"]), "--uP", str(U_PISTON)]
    ref = reference_available()
    samples = {k: [] for k in ("granshock_1", "granshock_2", "lammps_serial", "lammps_mpi2")}
    finals = {}
    with tempfile.TemporaryDirectory(prefix="bench_md3d_") as tmp:
        data = lammps_fcc(Path(tmp)) if ref else None
        for rep in range(repeats):
            for th in (1, 2):
                r = granshock_worker("md3d", *args, threads=th)
                samples[f"granshock_{th}"].append(r["particle_steps_per_second"])
                finals[f"granshock_{th}"] = r
            for mode in ("serial", "mpi2") if ref else ():
                r = lammps3d("run", str(data), "--mode", mode, *lmp_args)
                samples[f"lammps_{mode}"].append(r["particle_steps_per_second"])
                finals[f"lammps_{mode}"] = r
            log(f"  md3d repeat {rep + 1}/{repeats}: " + ", ".join(
                f"{k} {v[-1]:.3g}" for k, v in samples.items() if v))
    med = {k: median(v) for k, v in samples.items()}
    out = {"scene": "fcc crystal 50 x 10 x 10 cells (N = 10^4), delta0 = 1e-3, dt 0.01, "
                    "skin 0.1, u_P 1e-3; LAMMPS in.flatwall3d gran/hertz/history",
           "nsteps": nsteps, "samples": samples, "median": med, "targets": TARGETS,
           "finals": {k: {q: v.get(q) for q in ("n_atoms", "n", "kinetic_energy",
                                                "piston_force", "rebuilds", "pairs")}
                      for k, v in finals.items()}}
    if ref:
        out["speedup"] = {"serial": med["granshock_1"] / med["lammps_serial"],
                          "mpi2": med["granshock_2"] / med["lammps_mpi2"]}
        out["speedup_per_repeat"] = {
            "serial": [g / c for g, c in zip(samples["granshock_1"], samples["lammps_serial"],
                                             strict=True)],
            "mpi2": [g / c for g, c in zip(samples["granshock_2"], samples["lammps_mpi2"],
                                           strict=True)]}
        log(f"  md3d: {out['speedup']['serial']:.2f}x LAMMPS serial (target 3), "
            f"{out['speedup']['mpi2']:.2f}x LAMMPS mpi2 with 2 threads (target 2)")
    write("md3d", out)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--nsteps", type=int, default=2000)
    ns = ap.parse_args(argv)
    run(ns.repeats, ns.nsteps)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
