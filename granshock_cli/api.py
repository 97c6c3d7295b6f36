"""The Python API: the pipeline as functions, for notebooks and scripts.

Each function takes a config as a YAML path, a plain dict or the pydantic model
(``overrides`` are ``key.path=value`` strings, as ``--set`` on the command
line), and returns the summary dict the command's ``--json`` prints, as plain
JSON data (numbers, strings, booleans, None for a value that is not finite).
Errors are exceptions: :class:`~granshock_cli.errors.InputError` for bad input,
:class:`~granshock_cli.errors.RunFailure` for a run that failed.

``log(message)`` receives the progress notes the command prints on stderr,
``progress(event)`` structured reports (:class:`~granshock_cli.progress.Progress`)
for a bar of one's own. Example::

    from granshock_cli import api
    summary = api.shock({"scene": {"kind": "disordered", "n_particles": 1000},
                         "piston": {"speed_ratio": 10.0}}, "run.h5")
    print(summary["v_S"], summary["mach"])
"""

from __future__ import annotations

import os
from pathlib import Path

from granshock_cli.errors import InputError, RunFailure
from granshock_cli.summary import SWEEP_COLLAPSE_KEYS, plain

# The pipeline (numba, scipy, h5py) is imported by the functions that run it, so
# that `granshock config`, `info` and `--help` do not pay for it.

__all__ = ["InputError", "RunFailure", "analyze", "config_schema", "config_text", "export",
           "import_run", "info", "pack", "report", "shock", "sweep"]


def pack(config, output="packing.h5", *, overrides=None, threads=None, log=None,
         progress=None, force=False) -> dict:
    """Build a packing (disordered, hexagonal or chain) into ``output``; the pack summary.

    An existing ``output`` is an InputError unless ``force`` (then it is replaced).
    """
    from granshock_cli import atomic
    from granshock_cli import config as cfgmod
    from granshock_cli.experiment import pipeline

    cfg, _ = cfgmod.coerce(cfgmod.PackConfig, config, overrides)
    output = atomic.check_writable(Path(output), force)
    return plain(pipeline.pack(cfg, output, log=log, progress=progress, threads=threads))


def shock(config, output="run.h5", resume=False, *, overrides=None, cache_dir=None,
          threads=None, log=None, progress=None, dry_run=False, force=False) -> dict:
    """Run one piston experiment into ``output`` and analyse it; the shock summary.

    ``resume`` continues from the checkpoint ``OUTPUT.ckpt`` an interrupted run
    left (and starts afresh without one). An existing ``output``, or a checkpoint
    when ``resume`` is not given, is an InputError unless ``force``: then the run
    starts again and replaces them. A config without ``packing:`` builds its
    packing into ``cache_dir`` (default ``$GRANSHOCK_CACHE`` or
    ``~/.cache/granshock``) once, keyed by the pack config's hash.
    ``dry_run``: build, run and write nothing; return the plan (dt, steps,
    particle-steps, where the packing comes from) and its predicted wall time.
    """
    from granshock_cli import atomic
    from granshock_cli import config as cfgmod
    from granshock_cli.experiment import pipeline

    cfg, base_dir = cfgmod.coerce(cfgmod.ShockConfig, config, overrides)
    output = Path(output)
    if dry_run:
        import numba

        from granshock_cli.experiment import calibration, dryrun

        atomic.check_writable(output)
        cal = calibration.load(cache_dir, log=log, dim=dryrun.dimension_of(cfg, base_dir))
        n_threads = threads or numba.config.NUMBA_NUM_THREADS
        return plain(dryrun.shock_plan(cfg, cal, cache_dir=cache_dir, base_dir=base_dir,
                                       threads=n_threads))
    atomic.check_writable(output)
    pipeline.check_checkpoint(output, resume=resume, force=force)
    return plain(pipeline.shock(cfg, output, resume=resume, log=log, progress=progress,
                                cache_dir=cache_dir, base_dir=base_dir, threads=threads))


def analyze(run_path, overrides=None, *, c0=None, threads=None, log=None,
            save=False) -> dict:
    """Analyse a finished run file again; the shock summary.

    ``overrides`` may change only ``analysis.*`` keys; ``c0`` [d/t] replaces the
    run's analysis.c0 rule. The file is not touched unless ``save``: then this
    analysis replaces the stored one, with the analysis config it came from.
    """
    from granshock_cli.experiment import pipeline
    from granshock_cli.md.jit import set_threads

    set_threads(threads)
    return plain(pipeline.analyze(Path(run_path), overrides, c0, log=log, save=save))


def sweep(config, out_dir=None, workers=None, scheduler=None, *, retry_failed=False,
          overrides=None, log=None, progress=None, dry_run=False, threads=None) -> dict:
    """Run every point of a sweep into ``out_dir`` (default ``results/<name>``).

    ``workers`` local processes (default: the core count), or the Dask cluster at
    ``scheduler`` (``tcp://host:port``). ``threads``: Numba threads in each local
    worker (default 1; a Dask worker takes ``GRANSHOCK_WORKER_THREADS`` from its
    own environment). Runs that fail are counted in ``failed`` (the summary's
    ``first_error`` quotes one), not raised. A rerun into the same folder skips the
    finished runs and resumes the interrupted ones.
    ``dry_run``: run and write nothing; return every point's plan and status,
    the packings and c0 runs to do, and the predicted CPU and wall time.
    """
    if threads is not None:
        if threads < 1:
            raise InputError(f"threads {threads}: must be at least 1")
        if scheduler:
            raise InputError("--threads sets the threads of local workers; a Dask worker "
                             "takes GRANSHOCK_WORKER_THREADS from its own environment")
    from granshock_cli import interrupts
    from granshock_cli.config import sweep as sweep_config
    from granshock_cli.sweep import grid
    from granshock_cli.sweep.executor import DaskExecutor, LocalExecutor
    from granshock_cli.sweep.lock import SweepLock
    from granshock_cli.sweep.runner import run_sweep

    if isinstance(config, (str, Path)):
        sw, source = sweep_config.load(config, overrides), str(config)
        default_name = Path(config).stem
    else:
        is_model = isinstance(config, sweep_config.SweepConfig)
        data = config.model_dump(mode="json") if is_model else config
        if not isinstance(data, dict):
            raise InputError("config: expected a path, a mapping or a SweepConfig")
        sw = sweep_config.from_data(data, overrides, "sweep")
        source = default_name = "sweep"
    grid.expand(sw, source)  # every point validated before anything starts
    out = Path(out_dir) if out_dir is not None else Path("results") / (sw.name or default_name)
    if dry_run:
        return plain(_sweep_dry_run(sw, out, workers, scheduler, retry_failed, source, log))
    before = os.environ.get("GRANSHOCK_WORKER_THREADS")
    with SweepLock(out, log):  # before the pool starts: a refused sweep costs nothing
        if threads is not None:  # the local workers read it when they start
            os.environ["GRANSHOCK_WORKER_THREADS"] = str(int(threads))
        executor = DaskExecutor(scheduler) if scheduler else LocalExecutor(workers)
        try:
            result = run_sweep(sw, out, executor, retry_failed=retry_failed, log=log,
                               progress=progress, source=source)
        except interrupts.Interrupted as exc:
            executor.interrupt(exc.signum)  # the running runs checkpoint and stop
            raise
        finally:
            executor.shutdown()
            if threads is not None:  # a caller's process keeps its own setting
                if before is None:
                    os.environ.pop("GRANSHOCK_WORKER_THREADS", None)
                else:
                    os.environ["GRANSHOCK_WORKER_THREADS"] = before
    summary = {"output": str(out), "runs": len(result.points), **result.counts,
               "wall_seconds": result.wall_seconds}
    if result.collapse:
        summary.update({k: result.collapse.get(k) for k in SWEEP_COLLAPSE_KEYS})
    failed = [rid for rid, s in result.status.items() if s == "failed"]
    if failed:
        summary["first_error"] = result.errors.get(failed[0], "")
    return plain(summary)


def _sweep_dry_run(sw, out: Path, workers, scheduler, retry_failed, source, log) -> dict:
    from granshock_cli.experiment import calibration
    from granshock_cli.sweep.dryrun import sweep_dimensions, sweep_plan
    from granshock_cli.sweep.executor import DaskExecutor

    if scheduler:
        executor = DaskExecutor(scheduler)
        try:
            workers = executor.workers
        finally:
            executor.shutdown()
    cals = {dim: calibration.load(log=log, dim=dim) for dim in sweep_dimensions(sw, source)}
    return sweep_plan(sw, out, workers or os.cpu_count() or 1, cals, retry_failed=retry_failed,
                      source=source)


def report(inputs, out_dir=None, *, log=None, force=False) -> dict:
    """The paper's figures and report.html / report.md from sweep folders and run files.

    ``out_dir`` defaults to ``INPUT/report`` for a sweep folder and
    ``INPUT_report`` beside a run file. Figures without data are skipped (listed
    under ``skipped`` with the reason). A run with trajectory frames gets a movie
    (``movie``: MP4 with ffmpeg on the path, else GIF; ``movie_frames``,
    ``movie_bytes``); without one, ``movie_skipped`` says why. A folder that holds
    a report already is an InputError unless ``force`` (then it is rewritten).
    """
    from granshock_cli.report import data as rdata
    from granshock_cli.report import figures, html, movie

    inputs = [Path(p) for p in ([inputs] if isinstance(inputs, (str, Path)) else inputs)]
    if not inputs:
        raise InputError("report: no inputs (give sweep folders and/or run files)")
    first = inputs[0]
    out = Path(out_dir) if out_dir is not None else (
        first / "report" if first.is_dir() else first.with_name(first.stem + "_report"))
    if not force and (out / "report.html").exists():
        raise InputError(f"{out}: holds a report already; give another output (-o) or "
                         "--force to rewrite it")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: is a file, not a report folder")
    data = rdata.load(inputs, log=log)
    out.mkdir(parents=True, exist_ok=True)
    figs = figures.build_all(data, out)
    mov = movie.build(data, out, log=log)
    page, md = html.write(data, figs, out, mov)
    skipped = {f.name: f.skipped for f in figs if f.skipped}
    for name, why in {**skipped, "movie": mov.skipped}.items():
        if why:
            (log or (lambda msg: None))(f"skipped {name}: {why}")
    return plain({"report": page, "markdown": md, "figures": [f.name for f in figs
                                                               if not f.skipped],
                  "movie": str(out / mov.file) if mov.file else None,
                  "movie_frames": mov.frames, "movie_bytes": mov.bytes,
                  "movie_skipped": mov.skipped, "skipped": skipped})


def export(source, output, fmt=None, *, force=False) -> dict:
    """Write a packing or run file as ``fmt`` (gsd, xyz or lammps-data; default: from
    the output's suffix): every stored frame of a run, the packing's one frame.

    Returns what was written: output, format, source, kind (packing or run),
    frames, n_particles, bytes. InputError for a source that is not a packing or
    run file, an unknown format, a run asked for lammps-data, or an existing
    ``output`` without ``force``.
    """
    from granshock_cli import atomic
    from granshock_cli import export as exporting

    atomic.check_writable(Path(output), force)

    return plain(exporting.export(Path(source), Path(output), fmt))


def import_run(source, output="run.h5", options=None, *, log=None, progress=None,
               force=False) -> dict:
    """Import another engine's piston run (a LAMMPS text dump or a GSD file) as a
    granshock run file ``output``, analyse it there, and return the shock summary.

    ``options``: what the frames cannot say, as a mapping of the fields of
    :class:`granshock_cli.ingest.to_run.Options` (piston_speed, piston_layer or
    piston_type, wall_layer or wall_type, data, alpha, prefactor, eps, mass, units,
    modulus, density, length_unit, dt, bin_width, strips, moduli) or an Options.
    The file appears at ``output`` only complete and analysed; an existing
    ``output`` is an InputError unless ``force``.
    """
    from dataclasses import fields

    from granshock_cli import atomic
    from granshock_cli.experiment import pipeline
    from granshock_cli.ingest import to_run

    if not isinstance(options, to_run.Options):
        options = dict(options or {})
        known = {f.name for f in fields(to_run.Options)}
        unknown = sorted(set(options) - known)
        if unknown:
            raise InputError(f"import: unknown option {unknown[0]} (known: "
                             f"{', '.join(sorted(known))})")
        options = to_run.Options(**options)
    source = Path(source)
    if not source.is_file():
        raise InputError(f"{source}: file not found" if not source.exists() else
                         f"{source}: not a file (a LAMMPS dump or a GSD file)")
    output = atomic.check_writable(Path(output), force)
    tmp = atomic.temporary_sibling(output)
    try:
        run = to_run.convert(source, tmp, options, log=log, progress=progress)
        summary = pipeline.analyze(tmp, log=log, save=True)
        atomic.publish(tmp, output)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    summary.update({k: run[k] for k in ("n_particles", "n_records", "piston_speed_source",
                                        "c_longitudinal")})
    summary["output"] = str(output)
    summary["source"] = str(source)
    return plain(summary)


def info(path) -> dict:
    """What a granshock file or sweep folder is and holds, as one plain dict: kind
    (packing, run, checkpoint, sweep), format version, provenance, the resolved
    config, the summary, and for a run its frames and records (a sweep: its grid
    and the status of every point). InputError naming the path for anything else:
    a missing path, a directory that is not a sweep folder, a file that is not
    HDF5, an HDF5 file granshock did not write."""
    from granshock_cli import info as inspect

    return plain(inspect.describe(path))


CONFIG_KINDS = ("pack", "shock", "sweep")


def _config_model(kind: str):
    """(the model printed for a ``kind`` of config, its class)."""
    from granshock_cli import config as cfgmod
    from granshock_cli.config import printer
    from granshock_cli.config import sweep as sweep_config

    if kind == "sweep":
        return sweep_config.example(), sweep_config.SweepConfig
    if kind in ("pack", "shock"):
        cls = cfgmod.PackConfig if kind == "pack" else cfgmod.ShockConfig
        return printer.default_config(cls), cls
    raise InputError(f"config {kind!r}: unknown kind of config (pack, shock or sweep)")


def config_text(kind: str) -> str:
    """The complete default ``kind`` config (pack, shock or sweep) as YAML, every key
    after a comment with its meaning, unit and accepted values, generated from the
    config models; it loads back to the same config."""
    from granshock_cli.config import printer

    model, _ = _config_model(kind)
    return printer.commented_yaml(model, printer.header(kind))


def config_schema(kind: str) -> dict:
    """The JSON Schema (draft 2020-12) of a ``kind`` config, for editors and validators;
    a sweep's ``base`` is checked as a shock config."""
    from granshock_cli.config import printer
    from granshock_cli.config import sweep as sweep_config

    _, cls = _config_model(kind)
    if kind == "sweep":
        return sweep_config.json_schema()
    return printer.json_schema(cls, f"granshock {kind} config")
