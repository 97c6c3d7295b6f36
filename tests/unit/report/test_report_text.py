"""report.md and report.html read as physics: units in every table heading, no
development history, plurals right, tables whose cells survive Markdown."""

from __future__ import annotations

import copy
import dataclasses
import re

import pytest

from granshock_cli.report import content, render
from granshock_cli.report.document import Table
from granshock_cli.report.figures import SPECS, Figure

# headings of columns of words, names or counts: no unit
WORDS = {"estimator", "steady (basis)", "width in time", "3-term fit",
         "Dyakov stable (min margin)", "exponent", "number of delta0",
         "what it is / why it has none", "statement", "where", "paper", "measured", "verdict",
         "how / why"}
# the units of content.UNITS: length, speed, stress, pure number, seconds of wall time,
# standard errors
UNIT = re.compile(r" \[(d|d/t|E\*|-|s|sigma)\]$")
# what a development log says and a physicist's report does not
HISTORY = ("first build", "Steady now", "now means", "needs the groups", "issue", "older run",
           "predate", "as before", "the new keys", "build's")


def stub_figures():
    return [Figure(s.name, s.title, "A caption.", [f"{s.name}.png", f"{s.name}.pdf"])
            for s in SPECS]


def tables(secs):
    return [b for s in secs for b in s.blocks if isinstance(b, Table)]


def test_every_table_heading_has_its_unit(realistic):
    heads = [h for t in tables(content.sections(realistic, stub_figures())) for h in t.head]
    assert len(heads) > 30
    missing = [h for h in heads if h not in WORDS and not UNIT.search(h)]
    assert missing == []
    # the runs table's last column was headed "s", its speeds had none
    run_heads = [h for h, _ in content.RUN_COLUMNS]
    assert run_heads[-1] == "wall time [s]"
    assert {"u_P [d/t]", "v_S [d/t]", "delta0 [d]", "width [d]"} <= set(run_heads)
    assert "Units: lengths in d, the mean grain diameter; times in t = d sqrt(rho/E*)" in \
        render.to_markdown(content.sections(realistic, stub_figures()))


def unescaped_bars(line: str) -> int:
    return len(re.findall(r"(?<!\\)\|", line))


@pytest.fixture
def one_run(realistic):
    """A report of one run, not steady: where "1 runs" used to be written."""
    # the synthetic fronts move at constant speed, so all are steady (issue 22: steady is
    # the front's constancy): one is made to drift by 10 % of v_S
    run = copy.copy(realistic.disordered[0])  # keeps its analysed file data
    v = run.summary["v_S"]
    run.summary = {**run.summary, "steady": False, "steady_drift": 0.1 * v, "steady_scale": v}
    return dataclasses.replace(realistic, runs=[run], collapse=None)


@pytest.mark.parametrize("which", ["realistic", "one_run"])
def test_the_report_is_physics_prose(which, request):
    data = request.getfixturevalue(which)
    secs = content.sections(data, stub_figures())
    md, page = render.to_markdown(secs), render.to_html(secs)
    for text in (md, page):
        for phrase in HISTORY:
            assert phrase not in text, phrase
        assert not re.search(r"\b1 (runs|shocks|points|grid points)\b", text)
        assert "/v_S - c0/" not in text
    # every table row has as many cells as its heading: "|" in a cell is escaped
    block = []
    for line in [*md.split("\n"), ""]:
        if line.startswith("|"):
            block.append(line)
            continue
        if block:
            assert {unescaped_bars(b) for b in block} == {unescaped_bars(block[0])}, block[0]
            block = []
    if which == "one_run":
        assert "abs(v_S - c0)" in md  # "|" written abs() in prose
