"""Analysing a written run file in place (``observables/analysis``)."""

from __future__ import annotations

from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.analysis.run import analyze


def analyze_file(path: Path, c0: float | None, c0_err: float | None, c0_source: str,
                 options: cfgmod.Analysis) -> dict:
    """Analyse the run at ``path`` with a given c0, store the result in the file and
    return it. ``options``: the config's analysis section."""
    run = storage.read_run(path)
    result = analyze(run, c0, options, c0_source=c0_source, c0_err=c0_err)
    storage.write_analysis(path, result)
    return result
