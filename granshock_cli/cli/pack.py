"""``granshock pack``: build a packing and write it to HDF5."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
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
from granshock_cli.md.jit import set_threads
from granshock_cli.scenes import build

PACK_KEYS = (
    "n_particles", "delta0", "pressure", "packing_fraction", "contact_number",
    "contact_number_no_rattlers", "rattler_fraction", "force_residual", "stress_anisotropy",
    "wall_seconds",
)


@handle_errors
def pack(
    config: Annotated[
        Path,
        typer.Argument(
            help="Pack config (YAML): scene, target, contact, neighbors, minimize sections."
        ),
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Output packing file (HDF5, H5MD layout).")
    ] = Path("packing.h5"),
    overrides: SetOption = None,
    as_json: JsonOption = False,
    threads: ThreadsOption = None,
    quiet: QuietOption = False,
) -> None:
    """Build a jammed disordered packing, a hexagonal crystal or a chain.

    Disordered packings are force-balanced by FIRE 2.0 with the box as a degree of
    freedom, at the target mean overlap (target.delta0) or pressure (target.pressure).
    Exit codes: 0 success, 2 bad input, 1 the minimisation did not converge.
    """
    cfg = cfgmod.load(cfgmod.PackConfig, config, overrides)
    check_output(output)
    n_threads = set_threads(threads)
    resolved = cfgmod.resolved(cfg)
    chash = cfgmod.content_hash(resolved)
    log = (lambda msg: None) if quiet else (lambda msg: err_console.print(f"  {msg}"))
    status = None if quiet else err_console.status("packing ...")

    def progress(stage, it, res):
        if status is not None:
            status.update(
                f"FIRE [{stage}] iteration {it}: residual {res.force_residual:.2e}, "
                f"P = {res.pressure:.4e}"
            )

    if status is not None:
        status.start()
    try:
        packing = build(cfg, log=log, progress=progress)
    finally:
        if status is not None:
            status.stop()
    packing.config = resolved
    packing.config_hash = chash
    storage.write_packing(output, packing, cfgmod.to_yaml(resolved), chash,
                          provenance.record(n_threads))
    d = packing.diagnostics
    summary = {k: d.get(k) for k in PACK_KEYS}
    summary.update({k: v for k, v in d.items() if k not in summary})
    summary["output"] = str(output)
    summary["config_hash"] = chash
    emit_summary(summary, as_json, f"packing written to {output}")
