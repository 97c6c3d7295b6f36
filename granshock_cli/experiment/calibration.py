"""This machine's throughput, for the cost model: measured once, cached, reused.

A calibration times, on 4096 disordered grains at a jammed packing's density
(disks, or spheres for 3D scenes: a calibration per dimension, each measured the
first time a plan of its dimension asks for it):
a FIRE iteration per particle, the MD step per particle (one thread and all
threads; best of three, so the prediction is for a machine not busy with
other work), a record per particle, and the start-up of a fresh process
(imports and loading the compiled kernels, through a tiny run of the
``shock`` command). It is cached in the granshock
cache folder (``calibration.json``, spheres ``calibration_3d.json``), keyed by
the CPU (its name, family, model and stepping: :func:`cpu_model`), the granshock
version and the thread count, and measured again when any of them changes.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numba

from granshock_cli import __version__
from granshock_cli import config as cfgmod
from granshock_cli.analysis.profiles import auto_strips, bin_edges
from granshock_cli.experiment.recorder import Recorder
from granshock_cli.experiment.source import default_cache_dir
from granshock_cli.md.fire import FireParams, minimize
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.jit import set_threads
from granshock_cli.provenance import cpu_model
from granshock_cli.scenes.disordered import initial_state

N_CALIBRATION = 4096
PHI = {2: 0.85, 3: 0.64}  # about the packing fraction of jammed disks and spheres
STEPS = 1000
FIRE_ITERATIONS = 300
TINY_RUN = {"scene": {"kind": "chain", "n_particles": 20}, "analysis": {"c0": "theory"},
            "checkpoint": {"every": 0}}


@dataclass(frozen=True)
class Calibration:
    """Costs on this machine: ns per particle per step / record / FIRE iteration."""

    cpu: str
    granshock_version: str
    threads: int
    measured_utc: str
    step_ns: float  # one thread
    step_ns_parallel: float  # all threads, N >= the parallel threshold
    record_ns: float
    fire_ns: float
    startup_s: float  # a fresh process: imports, kernels loaded, a tiny run
    dim: int = 2  # the grains timed: disks (2) or spheres (3)

    def describe(self) -> str:
        grains = "spheres, " if self.dim == 3 else ""
        return (f"throughput calibrated on {self.cpu} ({grains}{self.threads} threads) at "
                f"{self.measured_utc}: {1e9 / self.step_ns:.3g} particle-steps/s on one "
                f"thread, start-up {self.startup_s:.1f} s")


def _grains(dim: int = 2):
    """A disordered polydisperse system at the density of a jammed packing: the
    protocol's random start (4096 disks or spheres) relaxed by FIRE at fixed box
    (the second 300 iterations are timed); its pairs per grain are those of the
    real packings."""
    cfg = cfgmod.validate(cfgmod.PackConfig, {
        "scene": {"kind": "disordered", "n_particles": N_CALIBRATION, "aspect_ratio": 4.0,
                  "dimension": dim},
        "minimize": {"phi_initial": PHI[dim]}}, "calibration")
    system = initial_state(cfg)
    params = FireParams(force_tol=1e-300, max_iter=FIRE_ITERATIONS)  # all iterations run
    # the push-off from the random start moves grains by the skin at every iteration
    # (a list build each time); time the iterations after it, as most of a packing's are
    minimize(system, params, 1.0, None)
    t = time.perf_counter()
    res = minimize(system, params, 1.0, None)
    fire_ns = 1e9 * (time.perf_counter() - t) / (max(res.iterations, 1) * system.n)
    return system, fire_ns


def _time_steps(system, threads: int):
    """ns per particle-step (best of three), and the integrator for the records."""
    set_threads(threads)
    vv = VelocityVerlet(system.copy(), 0.01, piston=Piston(system.box.x_lo, 1e-4))
    vv.prime()
    vv.run(100)  # warm: caches, list
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        vv.run(STEPS)
        best = min(best, time.perf_counter() - t)
    return 1e9 * best / (system.n * STEPS), vv


def _time_records(vv) -> float:
    box = vv.sys.box
    rec = Recorder(bin_edges(box.x_lo, box.x_hi, 1.0), box.ly, 1e-4, auto_strips(box.ly, box.lz),
                   lz=box.lz)
    rec.record(vv, vv.n_active)
    t = time.perf_counter()
    for _ in range(5):
        rec.record(vv, vv.n_active)
    return 1e9 * (time.perf_counter() - t) / (5 * vv.sys.n)


def _time_startup() -> float:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "tiny.yaml"
        cfg.write_text(json.dumps(TINY_RUN))
        cmd = [sys.executable, "-m", "granshock_cli", "shock", str(cfg), "-o",
               str(Path(tmp) / "run.h5"), "-q", "--threads", "1", "--cache", tmp]
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        return time.perf_counter() - t


def measure(dim: int = 2) -> Calibration:
    """Time the four costs now, on disks or spheres (about 10 s; longer while kernels
    compile)."""
    threads = numba.config.NUMBA_NUM_THREADS
    set_threads(1)
    system, fire = _grains(dim)
    step_1, vv = _time_steps(system, 1)
    record = _time_records(vv)
    step_n = _time_steps(system, threads)[0] if threads > 1 else step_1
    set_threads(1)
    return Calibration(cpu_model(), __version__, threads,
                       _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
                       step_1, step_n, record, fire, _time_startup(), dim)


def cache_path(cache_dir: Path | None = None, dim: int = 2) -> Path:
    name = "calibration.json" if dim == 2 else f"calibration_{dim}d.json"
    return Path(cache_dir or default_cache_dir()) / name


def load(cache_dir: Path | None = None, log=None, dim: int = 2) -> Calibration:
    """The cached calibration of this machine for grains of dimension ``dim``,
    measured (and cached) if there is none."""
    path = cache_path(cache_dir, dim)
    threads = numba.config.NUMBA_NUM_THREADS
    try:
        data = json.loads(path.read_text())
        cal = Calibration(**data)
        if (cal.cpu, cal.granshock_version, cal.threads, cal.dim) == (
                cpu_model(), __version__, threads, dim):
            return cal
    except (OSError, ValueError, TypeError):
        pass
    grains = " on spheres" if dim == 3 else ""
    (log or (lambda msg: None))(f"calibrating this machine's throughput{grains} (once; cached "
                                f"in {path})")
    cal = measure(dim)
    if not all(math.isfinite(v) and v > 0 for v in (cal.step_ns, cal.record_ns, cal.fire_ns)):
        return cal
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(asdict(cal), indent=1))
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache: measure again next time
    return cal
