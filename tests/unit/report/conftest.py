"""Hand-built runs and report data: summaries only, no files behind them."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from granshock_cli.report.data import ReportData, Run


def hand_run(name="r", kind="disordered", **summary) -> Run:
    """A Run whose summary is ``summary``; reading its file would fail (there is none)."""
    return Run(Path(f"/nonexistent/{name}.h5"), {"scene_kind": kind, **summary})


def hand_data(runs=(), collapse=None, sweep_configs=None, failed=()) -> ReportData:
    return ReportData([], list(runs), pd.DataFrame(), None, collapse, dict(sweep_configs or {}),
                      list(failed))


@pytest.fixture
def make_run():
    return hand_run


@pytest.fixture
def make_data():
    return hand_data


@pytest.fixture(scope="session")
def realistic():
    """Report data like a small sweep's (tests/unit/report/realistic.py): two delta0 x
    five u_P, analysed and collapsed by the real code, and three crystal runs."""
    from tests.unit.report.realistic import realistic_data

    return realistic_data()


@pytest.fixture
def grain_velocities(monkeypatch):
    """The snapshot reads the grains' velocities from the run file; hand-built runs have
    none, so they get u_x = u_P behind the front and 0 ahead."""
    import numpy as np

    from granshock_cli.report import run_figures

    def velocity(run):
        f = run.frames
        return np.where(f.positions[-1][:, 0] < f.series["front"][-1], run.get("piston_speed"),
                        0.0)

    monkeypatch.setattr(run_figures, "_frame_velocity", velocity)
