"""One piston experiment on file: :func:`simulate` finds the packing, plans, runs,
checkpoints and writes the run file; :func:`analyze_file` analyses a written run
file and stores the analysis in it (``observables/analysis``).

They are separate steps (:func:`granshock_cli.experiment.pipeline.shock` does
both) because the weak-piston run that measures c0 must be analysed without a
measured c0.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
from granshock_cli.analysis.shock_analysis import analyze_shock
from granshock_cli.errors import InputError
from granshock_cli.experiment import source
from granshock_cli.experiment.limits import config_refusal
from granshock_cli.experiment.loop import Outcome, PistonLoop
from granshock_cli.experiment.plan import Plan, make_plan
from granshock_cli.experiment.recorder import SERIES
from granshock_cli.md.jit import set_threads
from granshock_cli.progress import Progress, emitter
from granshock_cli.scenes import Packing


@dataclass
class ShockResult:
    """A finished, written run: its summary (before analysis) and its packing."""

    summary: dict
    packing: Packing
    packing_source: str


def checkpoint_path(output: Path) -> Path:
    return output.with_name(output.name + ".ckpt")


def simulate(cfg: cfgmod.ShockConfig, output: Path, *, resume: bool = False, log=None,
             progress=None, cache_dir: Path | None = None, base_dir: Path | None = None,
             threads: int | None = None, checkpoint: Path | None = None) -> ShockResult:
    """Run one shock config and write ``output`` (atomically).

    ``checkpoint`` (default ``OUTPUT.ckpt``) is written every checkpoint.every
    seconds and continued with ``resume``; it is left in place: the caller
    removes it once the run's final file is where it belongs.
    """
    output = Path(output)
    log = log or (lambda msg: None)
    n_threads = set_threads(threads) if threads is not None else None
    resolved = cfgmod.resolved(cfg)
    chash = cfgmod.config_hash(resolved)
    if cfg.packing is None:
        # before a packing is built for nothing (near jamming that is most of the cost);
        # the plan judges the built packing's own numbers again
        why = config_refusal(cfg)
        if why is not None:
            raise InputError(why)
    packing, packing_src = source.resolve(cfg, cache_dir, log=log, base_dir=base_dir)
    plan = make_plan(cfg, packing)
    ratio = plan.u_p / plan.u_star if plan.u_star else float("inf")
    log(f"u_P = {plan.u_p:.4g} (u_P/u_P* = {ratio:.3g}), dt = {plan.dt:.4g}, 1D theory: "
        f"v_S = {plan.v_s_theory:.4g}, delta_S = {plan.delta_s_theory:.3g}")
    loop = PistonLoop(cfg, packing, plan, chash)
    ckpt = Path(checkpoint) if checkpoint is not None else checkpoint_path(output)
    if resume and ckpt.exists():
        loop.restore_checkpoint(ckpt)
        log(f"resumed from {ckpt} at step {loop.vv.step}")
        if loop.resume_warning:
            log(f"warning: {loop.resume_warning}")
    else:
        loop.start()
    report = emitter(progress)

    def on_record(r, values):
        rate = r.particle_steps / r.wall_seconds if r.wall_seconds > 0 else 0.0
        report(Progress("shock", min(r.vv.step, plan.expected_steps), plan.expected_steps,
                        values={"front": values["front"], "rate": rate}))

    out = loop.run(on_record, checkpoint=ckpt, checkpoint_every=cfg.checkpoint.every)
    summary = run_summary(plan, packing, packing_src, out, chash)
    rec = out.recorder
    storage.write_run(
        output, packing=packing, records=rec.arrays(), series_units=SERIES,
        profile_units=rec.profile_units,
        edges=plan.edges, frames=rec.arrays() if rec.frames else None, config=resolved,
        config_yaml=cfgmod.to_yaml(resolved), config_hash=chash,
        provenance=provenance.record(n_threads), plan_attrs=plan.as_attrs(), summary=summary,
        packing_source=packing_src, final_pos=out.vv.sys.pos, final_vel=out.vv.sys.vel,
    )
    return ShockResult(summary, packing, packing_src)


def run_summary(plan: Plan, packing: Packing, packing_src: str, out: Outcome,
                config_hash: str) -> dict:
    """What a run file's summary holds before the analysis adds to it."""
    rec = out.recorder
    steps = out.vv.step
    return {
        "piston_speed": plan.u_p,
        "delta0": plan.delta0,
        "energy_balance_error": rec.energy_balance_error(),
        "dt": plan.dt,
        "n_steps": steps,
        "wall_seconds": out.wall_seconds,
        "duration": steps * plan.dt,
        "stop_reason": out.stop_reason,
        "n_particles": packing.n,
        "n_records": rec.n_records,
        "particle_steps": out.particle_steps,
        "particle_steps_per_second": out.particle_steps / out.wall_seconds if out.wall_seconds
        else None,
        "integrated_fraction": out.particle_steps / (packing.n * max(steps, 1)),
        "front_final": rec.series["front"][-1],
        "speed_ratio": plan.u_p / plan.u_star if plan.u_star > 0 else None,
        "v_s_theory": plan.v_s_theory,
        "c0_theory": plan.c0_theory,
        "delta_s_theory": plan.delta_s_theory,
        "u_star": plan.u_star,
        "eta": plan.eta,
        "scene_kind": packing.kind,
        "packing": packing_src,
        "config_hash": config_hash,
    }


def analyze_file(path: Path, c0: float | None, c0_err: float | None, c0_source: str,
                 options: cfgmod.Analysis, save: bool = True) -> dict:
    """Analyse the run at ``path`` with a given c0 and return the result; with ``save``,
    store it in the file with the analysis config that produced it.
    ``options``: the config's analysis section."""
    run = storage.read_run(path)
    result = analyze_shock(run, c0, options, c0_source=c0_source, c0_err=c0_err)
    if save:
        storage.write_analysis(path, result, options.model_dump(mode="json"))
    return result
