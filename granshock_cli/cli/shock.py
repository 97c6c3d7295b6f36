"""``granshock shock``: drive a piston into a packing and record the shock."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
from granshock_cli.analysis.profiles import FIELDS
from granshock_cli.analysis.run import analyze
from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    SetOption,
    ThreadsOption,
    check_output,
    emit_summary,
    err_console,
    handle_errors,
)
from granshock_cli.experiment import sound, source
from granshock_cli.experiment.plan import make_plan
from granshock_cli.experiment.recorder import SERIES
from granshock_cli.experiment.run import ShockRun
from granshock_cli.md.jit import set_threads

SHOCK_KEYS = (
    "piston_speed", "delta0", "v_S", "v_S_err", "c0", "mach", "u_behind", "rho_S", "P_S",
    "delta_S", "width", "asymmetry", "roughness", "energy_balance_error", "steady", "dt",
    "n_steps", "wall_seconds",
)


def checkpoint_path(output: Path) -> Path:
    return output.with_name(output.name + ".ckpt")


def execute(cfg: cfgmod.ShockConfig, output: Path, *, resume: bool = False, log=None,
            progress: bool = False, cache_dir: Path | None = None, base_dir: Path | None = None,
            threads: int | None = None, analyze_at_end: bool = True) -> dict:
    """Run one shock config to ``output`` and analyse it; returns the summary.

    The same path serves the command line, the weak-piston c0 runs and sweeps.
    """
    output = Path(output)
    log = log or (lambda msg: None)
    n_threads = set_threads(threads) if threads is not None else None
    resolved = cfgmod.resolved(cfg)
    chash = cfgmod.content_hash(resolved)
    packing, packing_src = source.resolve(cfg, cache_dir, log=log, base_dir=base_dir)
    plan = make_plan(cfg, packing)
    ratio = plan.u_p / plan.u_star if plan.u_star else float("inf")
    log(f"u_P = {plan.u_p:.4g} (u_P/u_P* = {ratio:.3g}), dt = {plan.dt:.4g}, 1D theory: "
        f"v_S = {plan.v_s_theory:.4g}, delta_S = {plan.delta_s_theory:.3g}")
    run = ShockRun(cfg, packing, plan, chash)
    ckpt = checkpoint_path(output)
    if resume and ckpt.exists():
        run.restore_checkpoint(ckpt)
        log(f"resumed from {ckpt} at step {run.vv.step}")
    else:
        run.start()
    bar = None
    if progress:
        bar = Progress(
            TextColumn("shock"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
            TimeRemainingColumn(), TextColumn("front {task.fields[front]:8.2f} d"),
            TextColumn("{task.fields[rate]:.2e} particle-steps/s"),
            console=err_console, transient=True,
        )
        task = bar.add_task("shock", total=max(plan.expected_steps, 1), front=0.0, rate=0.0)
        bar.start()

    def on_record(r, values):
        if bar is not None:
            rate = r.particle_steps / r.wall_seconds if r.wall_seconds > 0 else 0.0
            bar.update(task, completed=min(r.vv.step, plan.expected_steps),
                       front=values["front"], rate=rate)

    try:
        out = run.run(on_record, checkpoint=ckpt, checkpoint_every=cfg.checkpoint.every)
    finally:
        if bar is not None:
            bar.stop()
    rec = out.recorder
    s = out.vv.sys
    summary = {
        "piston_speed": plan.u_p,
        "delta0": plan.delta0,
        "energy_balance_error": rec.energy_balance_error(),
        "dt": plan.dt,
        "n_steps": out.vv.step,
        "wall_seconds": out.wall_seconds,
        "duration": out.vv.step * plan.dt,
        "stop_reason": out.stop_reason,
        "n_particles": packing.n,
        "n_records": rec.n_records,
        "particle_steps": out.particle_steps,
        "particle_steps_per_second": out.particle_steps / out.wall_seconds if out.wall_seconds
        else None,
        "integrated_fraction": out.particle_steps / (packing.n * max(out.vv.step, 1)),
        "front_final": rec.series["front"][-1],
        "speed_ratio": plan.u_p / plan.u_star if plan.u_star > 0 else None,
        "v_s_theory": plan.v_s_theory,
        "c0_theory": plan.c0_theory,
        "delta_s_theory": plan.delta_s_theory,
        "u_star": plan.u_star,
        "eta": plan.eta,
        "scene_kind": packing.kind,
        "packing": packing_src,
        "config_hash": chash,
    }
    storage.write_run(
        output, packing=packing, records=rec.arrays(), series_units=SERIES, profile_units=FIELDS,
        edges=plan.edges, frames=rec.arrays() if rec.frames else None, config=resolved,
        config_yaml=cfgmod.to_yaml(resolved), config_hash=chash,
        provenance=provenance.record(n_threads), plan_attrs=plan.as_attrs(), summary=summary,
        packing_source=packing_src, final_pos=s.pos, final_vel=s.vel,
    )
    if ckpt.exists():
        ckpt.unlink()
    if analyze_at_end:
        summary.update(analyze_file(output, cfg, packing, packing_src, log=log))
    return summary


def analyze_file(path: Path, cfg: cfgmod.ShockConfig, packing, packing_src: str | None,
                 log=None) -> dict:
    """Analyse a run file in place (``observables/analysis``) and return the analysis."""
    run = storage.read_run(path)
    c0, c0_err, c0_src = sound.resolve_c0(cfg.analysis, packing, packing_src, cfg, run.summary,
                                          log=log)
    result = analyze(run, c0, cfg.analysis, c0_source=c0_src, c0_err=c0_err)
    storage.write_analysis(path, result)
    return result


@handle_errors
def shock(
    config: Annotated[Path, typer.Argument(help="Shock config (YAML): packing or scene/target/"
                                                "contact, and piston, integration, record ...")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output run file (HDF5).")]
    = Path("run.h5"),
    overrides: SetOption = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue from the checkpoint "
                                         "OUTPUT.ckpt if there is one.")] = False,
    cache: Annotated[Optional[Path], typer.Option(  # noqa: UP045
        "--cache", help="Packing cache directory (default $GRANSHOCK_CACHE or "
        "~/.cache/granshock).")] = None,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Drive the left wall into the packing at piston.speed and record the shock.

    Records profiles, fronts and energies every record.every steps into OUTPUT
    (H5MD particles + observables). Exit codes: 0 success, 2 bad input, 1 the
    run failed (diverged).
    """
    cfg = cfgmod.load(cfgmod.ShockConfig, config, overrides)
    check_output(output)
    log = (lambda msg: None) if quiet else (lambda msg: err_console.print(f"  {msg}"))
    summary = execute(cfg, output, resume=resume, log=log, progress=not quiet, cache_dir=cache,
                      base_dir=config.parent, threads=threads if threads else None)
    if threads is None:
        set_threads(None)
    summary["output"] = str(output)
    ordered = {k: summary[k] for k in SHOCK_KEYS if k in summary}
    ordered.update({k: v for k, v in summary.items() if k not in ordered})
    emit_summary(ordered, as_json, f"run written to {output}")
