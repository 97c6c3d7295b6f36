"""The plan of a shock run and its predicted cost, with nothing built or written.

A packing that exists (a ``packing:`` file, or the cache) is read; a crystal
or a chain is built in memory (closed form, instant); a disordered packing
that does not exist yet is estimated from its config
(:func:`granshock_cli.experiment.cost.estimate_packing`) and priced as a
packing to build. The plan is the one the run would make
(:func:`granshock_cli.experiment.plan.make_plan`), so a refused piston is
refused here too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.experiment import cost, sound, source
from granshock_cli.experiment.calibration import Calibration
from granshock_cli.experiment.plan import make_plan, sound_ratio
from granshock_cli.md.jit import PARALLEL_MIN
from granshock_cli.scenes import build


@dataclass
class Source:
    """Where a dry run's packing comes from and what making it costs."""

    packing: object  # a Packing, or a PackingEstimate
    path: str | None  # the file, when there is one
    status: str  # "file" | "cached" | "to build"
    pack_seconds: float = 0.0
    c0_cached: dict | None = None


def dimension_of(cfg: cfgmod.ShockConfig, base_dir: Path | None = None) -> int:
    """D of the grains a shock config's run moves (which calibration prices it): its
    packing file's box, or its scene's ``dimension``. A file that cannot be read
    counts as 2D: the dry run then names what is wrong with it."""
    if cfg.packing is None:
        return cfg.pack_config().scene.dimension
    try:
        with storage.h5_attrs(source.packing_file(cfg, base_dir), "parameters") as par:
            return 3 if "lz" in par else 2
    except (InputError, OSError, KeyError):
        return 2


def find_packing(cfg: cfgmod.ShockConfig, cache_dir: Path | None, base_dir: Path | None,
                 cal: Calibration) -> Source:
    if cfg.packing is not None:
        path = source.packing_file(cfg, base_dir)
        return Source(storage.read_packing(path), str(path), "file")
    pack_cfg = cfg.pack_config()
    cached = source.packing_cache_path(cache_dir or source.default_cache_dir(),
                                       cfgmod.config_hash(pack_cfg))
    if cached.exists():
        try:
            return Source(storage.read_packing(cached), str(cached), "cached")
        except InputError:
            pass  # unreadable: the run would rebuild it
    return estimate_source(pack_cfg, cal)


def estimate_source(pack_cfg: cfgmod.PackConfig, cal: Calibration) -> Source:
    """A packing to build: the real one for the closed-form scenes, an estimate else."""
    if pack_cfg.scene.kind != "disordered":
        return Source(build(pack_cfg), None, "to build")
    est = cost.estimate_packing(pack_cfg)
    iterations = cost.fire_iterations(est.n, est.diagnostics["delta0"], pack_cfg.scene.dimension)
    seconds = 1e-9 * iterations * est.n * cal.fire_ns
    return Source(est, None, "to build", pack_seconds=seconds)


def step_ns(n: int, cal: Calibration, threads: int) -> float:
    """The cost of a particle-step for a run of n grains on ``threads`` threads."""
    return cal.step_ns_parallel if threads > 1 and n >= PARALLEL_MIN else cal.step_ns


def packing_c0(src: Source, cfg: cfgmod.ShockConfig, c0_theory: float) -> tuple[float, bool]:
    """(the c0 the prediction uses, whether a weak-piston run must measure it)."""
    if src.path is not None and cfg.analysis.c0 == "measure":
        got = storage.read_c0(src.path, sound.c0_key(cfg.analysis, cfg))
        if got is not None and got.get("c0"):
            return float(got["c0"]), False
    return c0_theory * sound_ratio(src.packing, c0_theory), cfg.analysis.c0 == "measure"


def shock_plan(cfg: cfgmod.ShockConfig, cal: Calibration, *, cache_dir: Path | None = None,
               base_dir: Path | None = None, threads: int = 1, src: Source | None = None) -> dict:
    """The plan of one run, its cost and where its packing comes from (plain data)."""
    src = src or find_packing(cfg, cache_dir, base_dir, cal)
    packing = src.packing
    plan = make_plan(cfg, packing)  # InputError for a refused piston, as the run
    c0, measure_c0 = packing_c0(src, cfg, plan.c0_theory)
    ns = step_ns(packing.n, cal, threads)
    run = cost.run_cost(cfg, plan, packing, c0, ns, cal.record_ns)
    c0_seconds = 0.0
    if measure_c0 and plan.delta0 > 0:
        weak = sound.weak_config(cfg, src.path or "to-build.h5")
        weak_plan = make_plan(weak, packing)
        c0_seconds = cost.run_cost(weak, weak_plan, packing, c0, ns, cal.record_ns).seconds
    total = run.seconds + c0_seconds + src.pack_seconds + cal.startup_s
    return {
        "scene_kind": packing.kind, "n_particles": packing.n, "delta0": plan.delta0,
        "piston_speed": plan.u_p, "speed_ratio": plan.u_p / plan.u_star if plan.u_star else None,
        "dt": plan.dt, "expected_steps": plan.expected_steps, "record_every": plan.record_every,
        **run.as_dict(),
        "packing": src.path, "packing_status": src.status, "pack_seconds": src.pack_seconds,
        "c0_run": measure_c0 and plan.delta0 > 0, "c0_seconds": c0_seconds,
        "startup_seconds": cal.startup_s, "predicted_seconds": total,
        "prediction": cal.describe(),
    }
