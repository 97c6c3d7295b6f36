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
