"""Analysing a written run file, and storing that analysis in it (``observables/analysis``)."""

from __future__ import annotations

from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.analysis.run import analyze


def analyze_file(path: Path, c0: float | None, c0_err: float | None, c0_source: str,
                 options: cfgmod.Analysis, save: bool = True) -> dict:
    """Analyse the run at ``path`` with a given c0 and return the result; with ``save``,
    store it in the file with the analysis config that produced it.
    ``options``: the config's analysis section."""
    run = storage.read_run(path)
    result = analyze(run, c0, options, c0_source=c0_source, c0_err=c0_err)
    if save:
        storage.write_analysis(path, result, options.model_dump(mode="json"))
    return result
