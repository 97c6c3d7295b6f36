"""The report's content, computed once from hand-built data: which sections,
in which order, and the numbers and warnings written out by hand."""

from __future__ import annotations

import pytest

from granshock_cli.report import content
from granshock_cli.report.content import HTML, MD, Image, Note, Pre, Table, sections, shown
from granshock_cli.report.figures import Figure


def titles(secs):
    return [s.title for s in secs]


def test_sections_of_a_report_without_a_sweep(make_data):
    secs = sections(make_data(), [])
    assert titles(secs) == ["granshock report", "Provenance", "Warnings", "Figures", "Runs"]
    assert secs[0].level == 1 and {s.level for s in secs[1:]} == {2}
    warn = secs[2]
    assert [b.text for b in shown(warn, MD)] == [["None."]]
    assert [b.text for b in shown(warn, HTML)] == [["None: every run finished, steady."]]
    (runs,) = secs[4].blocks
    assert isinstance(runs, Table) and len(runs.head) == 15 and list(runs.rows) == []


def test_a_collapse_adds_exponents_and_per_overlap_after_provenance(make_data):
    collapse = {"c0_exponent": 0.30, "c0_exponent_err": 0.02,
                "per_delta0": {"b": {"delta0": 2e-3, "c0": 0.2, "u_star": 3e-3},
                               "a": {"delta0": 1e-4, "c0": 0.1, "u_star": 1e-4,
                                     "dyakov": {"stable": True}}}}
    secs = sections(make_data(collapse=collapse), [])
    assert titles(secs)[1:4] == ["Provenance", "Exponents", "Per overlap"]
    # Hertz: c0 ~ delta0^(1/4); (0.30 - 0.25) / 0.02 = +2.5
    assert secs[2].blocks[0].rows == [["c0 ~ delta0^a", "0.300 +- 0.02", "0.250", "+2.5"]]
    assert secs[3].blocks[0].rows == [["0.0001", "0.1", "", "0.0001", "", "", "yes"],
                                      ["0.002", "0.2", "", "0.003", "", "", ""]]


def test_sweep_configs_close_the_page_and_stay_out_of_markdown(make_data):
    secs = sections(make_data(sweep_configs={"/s/one": "a: 1\n", "/s/two": "b: 2\n"}), [])
    assert titles(secs)[-2:] == ["Sweep config: /s/one", "Sweep config: /s/two"]
    assert shown(secs[-1], HTML) == [Pre("b: 2\n", only=HTML)]
    assert shown(secs[-1], MD) == []


def test_figures_are_images_by_file_name_or_notes_of_the_reason():
    drawn = Figure("fig2", "Fig. 2", "cap", ["/out/dir/fig2.pdf", "/out/dir/fig2.png"])
    skipped = Figure("fig3", "Fig. 3", "", skipped="no crystal")
    assert content.figure_block(drawn) == Image("fig2", "Fig. 2", "cap", "fig2.png", "fig2.pdf")
    assert content.figure_block(skipped) == Note("Fig. 3: skipped (no crystal).")


def test_warnings_name_each_problem_and_group_the_refused_points(make_run, make_data):
    runs = [make_run("calm", delta0=1e-3, piston_speed=0.01, steady=True,
                     energy_balance_error=1e-3),
            make_run("wobbly", delta0=1e-3, piston_speed=0.02, steady=False,
                     energy_balance_error=2.5e-3)]
    failed = [{"run_id": "x", "status": "refused", "target.delta0": 1e-3, "error": ""},
              {"run_id": "y", "status": "failed", "target.delta0": 2e-3, "error": "boom"},
              {"run_id": "z", "status": "refused", "target.delta0": 4e-3, "error": ""}]
    assert content.warnings(make_data(runs, failed=failed)) == [
        "not steady: wobbly.h5 (delta0 = 0.001, u_P = 0.02): the two halves of the fit window "
        "disagree; its v_S is less reliable",
        "energy balance error 0.0025 in wobbly.h5",
        "failed: target.delta0 = 0.002: boom",
        "2 grid points refused before running: the 1D theory predicts a shocked overlap above "
        "integration.max_overlap (Hertz contacts need overlaps small against the radius): "
        "target.delta0 = 0.001; target.delta0 = 0.004"]


@pytest.mark.parametrize(("value", "text"), [
    (None, ""), (True, "yes"), (False, "no"), (float("nan"), ""), (float("inf"), ""),
    (0.000123456, "0.0001235"), (3, "3"), ("s", "s")])
def test_numbers_as_table_text(value, text):
    assert content._f(value) == text
