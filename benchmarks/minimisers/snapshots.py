"""Saved states of the default packing protocol, for measuring minimisers on.

A snapshot is the packing where the first overlap round (FIRE on the enthalpy
at the target pressure, after the loose pressure stages) first reaches a force
residual of 1e-3 (``level = "r1e-3"``) or of 1e-5 (``"r1e-5"``, ROUND_TOL, where
the protocol hands over to Newton), or where it starts (``"start"``: the last
loose stage's state, a decade above the target pressure, so a candidate from
there does all of round 1's decompression and rearrangement). It is taken by running the protocol of
:func:`granshock_cli.scenes.disordered.build` up to that round and stopping
FIRE at the level, so every candidate starts from the same positions and box
with zero velocities, at the snapshot's pressure. FIRE's velocities, time step
and mixing are not saved: going on from a snapshot is a fresh FIRE start
there, which the protocol itself does not make (its round 1 is one FIRE run
to ROUND_TOL), so the ``r1e-5`` state is the protocol's with one such restart
at 1e-3, and a candidate's count from ``r1e-3`` includes the cost of FIRE's
restart.

Snapshots are cached in ``benchmarks/results/cache/minimisers/`` (npz: pos,
radius, mass, box lengths, the contact law, pressure, skin and how it was
made); :func:`load` returns a fresh :class:`~granshock_cli.md.system.System`.
Sphere packings (``dim`` 3, ``scene.dimension: 3``) are saved as ``..._3d_LEVEL.npz``.

    python -m benchmarks.minimisers.snapshots N DELTA0 SEED [DIM]   # build (or reuse) one
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks.common import CACHE
from granshock_cli import config as cfgmod
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import disordered
from granshock_cli.scenes.law import pressure_guess

DIR = CACHE / "minimisers"
LEVELS = {"start": math.inf, "r1e-3": 1e-3, "r1e-5": disordered.ROUND_TOL}


@dataclass
class Snapshot:
    """One saved state: the system (fresh, zero velocities) and how it was made."""

    system: System
    pressure: float  # the round's target pressure [E*]
    box_mode: str  # minimize.box of the protocol
    force_tol: float  # the protocol's final (effective) force tolerance
    stress_tol: float  # minimize.stress_tol
    n: int
    delta0: float  # the target overlap of the protocol
    seed: int
    level: str
    build_seconds: float  # CPU seconds of the protocol up to this state
    build_iterations: int  # FIRE iterations of the protocol up to this state
    dim: int = 2  # D: 2 disks, 3 spheres


def pack_config(n: int, delta0: float, seed: int, dim: int = 2):
    raw = cfgmod.read_yaml(Path(__file__).resolve().parents[2] / "configs" /
                           "pack_disordered.yaml")
    raw["scene"].update(n_particles=int(n), seed=int(seed))
    if dim == 3:
        raw["scene"]["dimension"] = 3
    raw["target"] = {"delta0": float(delta0)}
    return cfgmod.validate(cfgmod.PackConfig, raw, "minimiser snapshot")


def path_of(n: int, delta0: float, seed: int, level: str, directory: Path | None = None,
            dim: int = 2) -> Path:
    tag = "_3d" if dim == 3 else ""
    return Path(directory or DIR) / f"N{n}_d{delta0:.0e}_s{seed}{tag}_{level}.npz"


def make(n: int, delta0: float, seed: int, log=print,
         directory: Path | None = None, dim: int = 2,
         need: tuple[str, ...] | None = None) -> dict[str, Path]:
    """Run the protocol to the end of round 1's FIRE, saving each level in
    ``directory`` (default :data:`DIR`); the paths. Nothing is run if the levels
    ``need`` (default all) exist already."""
    paths = {lv: path_of(n, delta0, seed, lv, directory, dim) for lv in LEVELS}
    if all(paths[lv].exists() for lv in (need or LEVELS)):
        return paths
    cfg = pack_config(n, delta0, seed, dim)
    cpu = time.process_time()
    system = disordered.initial_state(cfg)
    law = system.law
    p_target = pressure_guess(law, delta0, dim)
    force_tol = disordered.effective_force_tol(system, delta0, cfg.minimize.force_tol, log)
    relax = disordered.Relaxer(system, cfg, None, log,
                               first_skin=disordered.push_off_skin(cfg, system),
                               stall_tol=force_tol)
    for p in disordered.stage_pressures(p_target):
        relax(p, disordered.STAGE_TOL, f"P = {p:.3g}", stress_tol=disordered.STAGE_TOL)
    paths[next(iter(LEVELS))].parent.mkdir(parents=True, exist_ok=True)
    for level, tol in sorted(LEVELS.items(), key=lambda kv: -kv[1]):
        if math.isfinite(tol):
            relax(p_target, tol, "delta round 1")
        meta = {"pressure": p_target, "box_mode": cfg.minimize.box, "force_tol": force_tol,
                "stress_tol": cfg.minimize.stress_tol, "n": n, "delta0": delta0, "seed": seed,
                "level": level, "dim": dim, "build_seconds": time.process_time() - cpu,
                "build_iterations": relax.iterations}
        save(paths[level], system, meta)
        log(f"snapshot {paths[level].name}: {relax.iterations} FIRE iterations, "
            f"{meta['build_seconds']:.1f} CPU s")
    return paths


def save(path: Path, system: System, meta: dict) -> None:
    law = system.law
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, pos=system.pos, radius=system.radius, mass=system.mass,
             lx=system.box.x_hi, ly=system.box.ly,
             lz=np.nan if system.box.lz is None else system.box.lz, alpha=law.alpha,
             prefactor=np.array(law.prefactor), eps=law.eps, skin=system.skin,
             **{k: np.array(v) for k, v in meta.items()})
    tmp.replace(path)


def load(path: Path) -> Snapshot:
    z = np.load(path)
    law = ContactLaw(float(z["alpha"]), str(z["prefactor"]), float(z["eps"]))
    dim = int(z["dim"]) if "dim" in z else 2  # snapshots from before spheres: disks
    lz = float(z["lz"]) if dim == 3 else None
    system = System(z["pos"].copy(), np.zeros_like(z["pos"]), z["radius"].copy(),
                    z["mass"].copy(), Box(0.0, float(z["lx"]), float(z["ly"]), lz), law,
                    skin=float(z["skin"]))
    return Snapshot(system, float(z["pressure"]), str(z["box_mode"]), float(z["force_tol"]),
                    float(z["stress_tol"]), int(z["n"]), float(z["delta0"]), int(z["seed"]),
                    str(z["level"]), float(z["build_seconds"]), int(z["build_iterations"]), dim)


if __name__ == "__main__":
    n_, d_, s_ = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
    dim_ = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    for lv, p in make(n_, d_, s_, dim=dim_).items():
        print(lv, p)
