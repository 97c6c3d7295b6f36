"""``granshock analyze``: the paper's numbers from a run file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.cli.common import (
    JsonOption,
    QuietOption,
    SetOption,
    ThreadsOption,
    emit_summary,
    err_console,
    handle_errors,
)
from granshock_cli.cli.shock import SHOCK_KEYS, analyze_file
from granshock_cli.errors import InputError
from granshock_cli.md.jit import set_threads


@handle_errors
def analyze(
    run: Annotated[Path, typer.Argument(help="A finished run file (granshock shock -o RUN.h5).")],
    overrides: SetOption = None,
    c0: Annotated[Optional[float], typer.Option(  # noqa: UP045
        "--c0", help="Use this sound speed [d/t] instead of analysis.c0 of the run's config.")]
    = None,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Front speed, c0 and Mach number, shocked state and jump residuals, profile
    fits, width, asymmetry and roughness of a run; stored in the run file
    (observables/analysis) and printed. --set analysis.KEY=VALUE changes how the
    run is read. Exit 2 if the file is not a finished run.
    """
    data = storage.read_run(run)  # InputError (exit 2) for anything but a finished run
    raw = cfgmod.apply_overrides(data.config, overrides)
    extra = [k for k in raw if k not in data.config]
    if extra or any(o.split("=", 1)[0].split(".")[0] != "analysis" for o in overrides or []):
        raise InputError("--set: analyze changes only analysis.* keys (the run is done)")
    if c0 is not None:
        raw["analysis"]["c0"] = c0
    cfg = cfgmod.validate(cfgmod.ShockConfig, raw, f"{run} (stored config)")
    set_threads(threads)
    log = (lambda msg: None) if quiet else (lambda msg: err_console.print(f"  {msg}"))
    packing = None
    src = None
    if cfg.analysis.c0 == "measure":
        src = str(data.config.get("packing") or "")
        with storage.h5_attrs(run, "parameters") as par:
            src = str(par.get("packing_source", src))
        if not Path(src).exists():
            raise InputError(
                f"{run}: analysis.c0 = measure needs the packing file {src}, which is not "
                "there; use --set analysis.c0=theory or --c0 VALUE"
            )
        packing = storage.read_packing(src)
    result = analyze_file(run, cfg, packing, src, log=log)
    ordered = {k: result.get(k) for k in SHOCK_KEYS}
    ordered.update({k: v for k, v in result.items()
                    if k not in ordered and not isinstance(v, (dict, list))})
    emit_summary(ordered, as_json, f"analysis of {run}")
