"""The pipeline of one experiment: make a packing, run a shock and analyse it,
re-analyse a run. The command line, the Python API and the sweep workers all
call these; each returns the summary the command prints.
"""

from __future__ import annotations

from pathlib import Path

from granshock_cli import atomic, interrupts, storage
from granshock_cli import config as cfgmod
from granshock_cli import provenance as prov
from granshock_cli.errors import InputError
from granshock_cli.experiment import shock as shock_mod
from granshock_cli.experiment import sound, source
from granshock_cli.md.jit import set_threads
from granshock_cli.progress import Progress, emitter
from granshock_cli.summary import PACK_KEYS, SHOCK_KEYS, ordered


def pack(cfg: cfgmod.PackConfig, output: Path, *, log=None, progress=None,
         threads: int | None = None) -> dict:
    """Build the packing of ``cfg`` into ``output``; the pack summary."""
    n_threads = set_threads(threads)
    report = emitter(progress)

    def on_fire(stage, it, res):
        report(Progress("pack", it, None, f"FIRE [{stage}] iteration {it}: residual "
                        f"{res.force_residual:.2e}, P = {res.pressure:.4e}",
                        {"stage": stage, "force_residual": res.force_residual,
                         "pressure": res.pressure}))

    packing = source.build_and_write(cfg, output, log=log, progress=on_fire,
                                     threads=n_threads)
    summary = ordered({k: packing.diagnostics.get(k) for k in PACK_KEYS} | packing.diagnostics,
                      PACK_KEYS)
    summary["output"] = str(output)
    summary["config_hash"] = packing.config_hash
    return summary


def check_checkpoint(output: Path, *, resume: bool, force: bool) -> None:
    """Refuse (InputError) to replace work without being told: a finished ``output``
    unless ``force``; a checkpoint ``OUTPUT.ckpt`` of an interrupted run unless
    ``resume`` (continue it) or ``force`` (discard it: it is removed here)."""
    output = Path(output)
    ckpt = shock_mod.checkpoint_path(output)
    if force:
        ckpt.unlink(missing_ok=True)
        return
    if ckpt.exists():
        if resume:
            return
        raise InputError(f"{ckpt}: an interrupted run of {output} left this checkpoint; "
                         "--resume continues it, --force starts again and discards it")
    if output.exists():
        finished = "the run finished; nothing to resume. " if resume else ""
        raise InputError(f"{output}: exists already; {finished}give another output (-o) "
                         "or --force to replace it")


def shock(cfg: cfgmod.ShockConfig, output: Path, *, resume: bool = False, log=None,
          progress=None, cache_dir: Path | None = None, base_dir: Path | None = None,
          threads: int | None = None) -> dict:
    """Run one shock to ``output`` and analyse it; the shock summary.

    The run file appears at ``output`` only once it holds its analysis: it is
    written and analysed under a temporary name and renamed, and the checkpoint
    is removed after that, so a run killed at any moment either has no file (and
    resumes from its checkpoint) or a complete one.
    ``threads``: the Numba thread count for this run (None: leave it as it is).
    """
    output = Path(output)
    tmp = atomic.temporary_sibling(output)
    ckpt = shock_mod.checkpoint_path(output)
    try:
        res = shock_mod.simulate(cfg, tmp, resume=resume, log=log, progress=progress,
                                 cache_dir=cache_dir, base_dir=base_dir, threads=threads,
                                 checkpoint=ckpt)
        c0, c0_err, c0_src = sound.resolve_c0(cfg.analysis, res.packing, res.packing_source,
                                              cfg, res.summary, log=log)
        summary = dict(res.summary)
        summary.update(shock_mod.analyze_file(tmp, c0, c0_err, c0_src, cfg.analysis))
        atomic.publish(tmp, output)
    except interrupts.Interrupted as exc:
        tmp.unlink(missing_ok=True)
        # a signal outside the run loop (while the last checkpoint is written, or in
        # the analysis at the end) still leaves that checkpoint: say so, as the loop does
        if ckpt.exists() and "--resume" not in str(exc):
            raise interrupts.Interrupted(exc.signum, f"{exc}; its last checkpoint {ckpt} is "
                                         "kept: continue with --resume") from None
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    ckpt.unlink(missing_ok=True)
    summary["output"] = str(output)
    return ordered(summary, SHOCK_KEYS)


def analyze(run_path: Path, overrides: list[str] | None = None, c0: float | None = None,
            log=None, save: bool = False) -> dict:
    """Analyse a finished run again, with ``analysis.*`` overrides or a given c0.

    The run's own stored config is the base: only the analysis section can change
    (the run is done). ``analysis.c0 = measure`` needs the run's packing file.
    ``save``: store this analysis in the run file (replacing the one there, and
    recording its analysis config); otherwise the file is not touched.
    """
    run_path = Path(run_path)
    data = storage.read_run(run_path)  # InputError (exit 2) for anything but a finished run
    for item in overrides or []:
        key = item.split("=", 1)[0].strip()
        if key.split(".")[0] != "analysis":
            raise InputError(f"--set {key}: analyze changes only analysis.* keys (the run "
                             "is done; rerun granshock shock to change it)")
    raw = cfgmod.apply_overrides(data.config, overrides)
    if c0 is not None:
        raw["analysis"]["c0"] = c0
    cfg = cfgmod.validate(cfgmod.ShockConfig, raw, f"{run_path} (stored config)")
    _warn_versions(run_path, "the analysis stored in it comes from another build than "
                   "its numbers", log)
    packing = src = None
    if cfg.analysis.c0 == "measure":
        src = _packing_source(run_path, data.config)
        packing = storage.read_packing(src)
        _warn_versions(Path(src), "a c0 measured on it now comes from another build than "
                       "the packing", log)
    c0v, c0_err, c0_src = sound.resolve_c0(cfg.analysis, packing, src, cfg, data.summary,
                                           log=log, diagnostics=data.packing_diagnostics)
    result = shock_mod.analyze_file(run_path, c0v, c0_err, c0_src, cfg.analysis, save=save)
    result["saved"] = save
    for key in ("scene_kind", "n_particles", "speed_ratio", "u_star", "n_records"):
        if key not in result and key in data.summary:  # the run's own, for the headline
            result[key] = data.summary[key]
    result["output"] = str(run_path)
    return ordered({k: result.get(k) for k in SHOCK_KEYS} | result, SHOCK_KEYS,
                   scalars_only=True)


def _warn_versions(path: Path, what: str, log) -> None:
    """Tell ``log`` when the file at ``path`` was written by another granshock,
    git revision, numba or numpy than this process runs (checked on load)."""
    with storage.h5_attrs(path, "parameters") as par:
        note = prov.against_this(str(path), prov.recorded_versions(par), what)
    if note and log is not None:
        log(f"warning: {note}")


def _packing_source(run_path: Path, config: dict) -> str:
    """The packing file a run was shocked from (recorded in the run file)."""
    src = str(config.get("packing") or "")
    with storage.h5_attrs(run_path, "parameters") as par:
        src = str(par.get("packing_source", src))
        imported = "import_source" in par
    if imported:
        raise InputError(f"{run_path}: analysis.c0 = measure: an imported run has no packing "
                         "file to run a weak piston on; use --set analysis.c0=moduli (its "
                         "first frame's), theory, or --c0 VALUE")
    if not Path(src).exists():
        raise InputError(
            f"{run_path}: analysis.c0 = measure needs the packing file {src}, which is not "
            "there; use --set analysis.c0=theory or --c0 VALUE"
        )
    return src
