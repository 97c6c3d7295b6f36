"""Measurements of granshock run in a fresh process each (see benchmarks/common.py).

    python -m benchmarks.worker md PACKING --nsteps S --nwarm W --dt DT --skin K --up U
    python -m benchmarks.worker md3d [--layers L --cells C --delta0 D --nsteps S ...]
    python -m benchmarks.worker bare PACKING --nsteps S --nwarm W --dt DT --skin K
    python -m benchmarks.worker tile PACKING --copies C -o OUT
    python -m benchmarks.worker pack --n N --pressure P [--force-tol T]
    python -m benchmarks.worker fire PACKING --iters I

Each prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def timed_verlet(s, x_piston: float, ns) -> dict:
    """``ns.nwarm`` then ``ns.nsteps`` timed velocity-Verlet steps of system ``s``, the
    piston from ``x_piston`` at ``ns.up``: the throughput and the final state."""
    from granshock_cli.md.integrate import Piston, VelocityVerlet

    vv = VelocityVerlet(s, ns.dt, piston=Piston(x_piston, ns.up))
    vv.prime()
    vv.run(ns.nwarm)
    builds0 = s.nl.n_builds
    t = time.perf_counter()
    c = time.thread_time()
    vv.run(ns.nsteps)
    cpu = time.thread_time() - c
    el = time.perf_counter() - t
    _, totals = s.grain_observables()
    return {
        "n": s.n, "nsteps": ns.nsteps, "nwarm": ns.nwarm, "seconds": el,
        "particle_steps_per_second": s.n * ns.nsteps / el, "rebuilds": s.nl.n_builds - builds0,
        "cpu_seconds": cpu, "particle_steps_per_cpu_second": s.n * ns.nsteps / cpu,
        "kinetic_energy": float(0.5 * np.sum(s.mass[:, None] * s.vel**2)),
        "piston_force": float(totals[0]), "far_wall_force": float(-totals[1]),
        "piston_position": vv.piston_position(), "pairs": s.nl.n_pairs,
    }


def md(ns) -> dict:
    from granshock_cli.md.system import System
    from granshock_cli.storage import read_packing

    p = read_packing(ns.packing)
    s = System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box, p.law, skin=ns.skin)
    return timed_verlet(s, p.box.x_lo, ns)


def md3d(ns) -> dict:
    """The 3D velocity-Verlet step on the compressed fcc crystal of in.flatwall3d's
    timing (benchmarks/reference/time_lammps3d.py: 50 (100) layers of 10 x 10 cells,
    delta0 = 1e-3), the piston at ``up``."""
    from granshock_cli.md.contact import ContactLaw
    from granshock_cli.md.material import MASS_MODELS
    from granshock_cli.md.system import Box, System
    from granshock_cli.scenes.crystal import fcc_lattice

    law = ContactLaw()
    pos, radius, x_hi, period = fcc_lattice(law, ns.layers, ns.cells, ns.delta0)
    mass = MASS_MODELS["sphere"].mass(radius)
    s = System(pos, np.zeros_like(pos), radius, mass, Box(0.0, x_hi, period, lz=period), law,
               skin=ns.skin)
    return timed_verlet(s, 0.0, ns)


def bare(ns) -> dict:
    """The bare loop of benchmarks/bare.py on the same packing, same dt, skin, steps."""
    from benchmarks import bare as b
    from granshock_cli.storage import read_packing

    p = read_packing(ns.packing)
    ly = p.box.ly
    order = b.cell_order(p.pos, p.radius, ns.skin, ly)
    pos = np.ascontiguousarray(p.pos[order])
    pos[:, 1] = np.mod(pos[:, 1], ly)
    radius = np.ascontiguousarray(p.radius[order])
    inv_mass = 1.0 / p.mass[order]
    start, index, eps = b.half_list(pos, radius, ns.skin, ly, p.law.pair_eps)
    vel = np.zeros_like(pos)
    force = np.zeros_like(pos)
    pos0 = pos.copy()
    b.prime(pos, radius, force, start, index, eps, ly)
    b.run_steps(pos, vel, force, radius, inv_mass, start, index, eps, ly, ns.dt, ns.nwarm)
    t = time.perf_counter()
    c = time.thread_time()
    b.run_steps(pos, vel, force, radius, inv_mass, start, index, eps, ly, ns.dt, ns.nsteps)
    cpu = time.thread_time() - c
    el = time.perf_counter() - t
    moved = float(np.sqrt(np.max(np.sum((pos - pos0) ** 2, axis=1))))
    return {
        "n": len(radius), "nsteps": ns.nsteps, "nwarm": ns.nwarm, "seconds": el,
        "particle_steps_per_second": len(radius) * ns.nsteps / el, "pairs": int(start[-1]),
        "cpu_seconds": cpu, "particle_steps_per_cpu_second": len(radius) * ns.nsteps / cpu,
        "max_displacement": moved, "skin": ns.skin,
        "kinetic_energy": float(0.5 * np.sum(p.mass[order][:, None] * vel**2)),
    }


def tile(ns) -> dict:
    """Stack ``copies`` of a packing along y: periodic in y, so still force-balanced."""
    from granshock_cli import provenance, storage
    from granshock_cli.md.system import Box
    from granshock_cli.scenes.packing import Packing, diagnose

    p = storage.read_packing(ns.packing)
    c = ns.copies
    pos = np.concatenate([p.pos + np.array([0.0, k * p.box.ly]) for k in range(c)])
    order = np.argsort(pos[:, 0], kind="stable")
    box = Box(p.box.x_lo, p.box.x_hi, p.box.ly * c)
    radius = np.tile(p.radius, c)[order]
    mass = np.tile(p.mass, c)[order]
    q = Packing(p.kind, pos[order], radius, mass, box, p.law, p.skin, {}, p.config, p.config_hash,
                p.mass_model)
    q.diagnostics = diagnose(q.system())
    storage.write_packing(ns.output, q, provenance.record(1))
    return {"n": q.n, "force_residual": q.diagnostics["force_residual"]}


def pack(ns) -> dict:
    from granshock_cli import config as cfgmod
    from granshock_cli.scenes import build

    data = {"scene": {"kind": "disordered", "n_particles": ns.n, "aspect_ratio": 1.0,
                      "seed": ns.seed},
            "target": {"pressure": ns.pressure},
            "contact": {"prefactor": "constant", "eps": 1.0},
            "minimize": {"force_tol": ns.force_tol}}
    cfg = cfgmod.validate(cfgmod.PackConfig, data, "bench")
    t = time.perf_counter()
    p = build(cfg)
    el = time.perf_counter() - t
    d = p.diagnostics
    return {"n": ns.n, "pressure_target": ns.pressure, "seconds": el,
            "fire_iterations": d["fire_iterations"], "pressure": d["pressure"],
            "force_residual": d["force_residual"], "max_net_force": d["max_net_force"],
            "force_tol": ns.force_tol, "stress_anisotropy": d["stress_anisotropy"]}


def main() -> None:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    runs = [sub.add_parser(name) for name in ("md", "bare")]  # the same run, two codes
    for a in runs:
        a.add_argument("packing")
        a.add_argument("--nsteps", type=int, default=2000)
        a.add_argument("--nwarm", type=int, default=200)
        a.add_argument("--dt", type=float, default=0.01)
        a.add_argument("--skin", type=float, default=0.1)
    runs[0].add_argument("--up", type=float, default=1e-3)
    d3 = sub.add_parser("md3d")
    d3.add_argument("--layers", type=int, default=50)
    d3.add_argument("--cells", type=int, default=10)
    d3.add_argument("--delta0", type=float, default=1e-3)
    for name, default in (("--dt", 0.01), ("--skin", 0.1), ("--up", 1e-3)):
        d3.add_argument(name, type=float, default=default)
    for name, default in (("--nsteps", 2000), ("--nwarm", 200)):
        d3.add_argument(name, type=int, default=default)
    runs.append(d3)
    b = sub.add_parser("tile")
    b.add_argument("packing")
    b.add_argument("--copies", type=int, required=True)
    b.add_argument("-o", "--output", required=True)
    c = sub.add_parser("pack")
    c.add_argument("--n", type=int, required=True)
    c.add_argument("--pressure", type=float, required=True)
    c.add_argument("--force-tol", type=float, default=1e-9)
    c.add_argument("--seed", type=int, default=0)
    for p in (*runs, b, c):
        p.add_argument("--threads", type=int, default=1)
    ns = ap.parse_args()
    from granshock_cli.md.jit import set_threads

    set_threads(ns.threads)
    out = {"md": md, "md3d": md3d, "bare": bare, "tile": tile, "pack": pack}[ns.cmd](ns)
    out["threads"] = ns.threads
    print(json.dumps(out))


if __name__ == "__main__":
    main()
