"""The figure table: names, what each figure is drawn from, and why it is skipped.

The skip reasons and titles are those the report gave before the figures
became a table (the if/else ladder of commit de91c91), written out here.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from granshock_cli.report import figures
from granshock_cli.report.data import TIERS
from granshock_cli.report.figures import SPECS, Skip, resolve, spread

ORDER = ["fig2", "snapshot", "fig3", "fig5", "c0", "ustar", "fig6", "fig7", "fig8", "fig9",
         "fig10", "fig11", "fig12"]
NO_DATA = {
    "fig2": "no analysed disordered run",
    "snapshot": "no analysed disordered run",
    "fig3": "no hexagonal-crystal runs among the inputs (run configs/sweep_crystal.yaml)",
    "fig5": "needs a sweep over delta0 and u_P (collapse.json)",
    "c0": "needs c0 at two delta0 or more (collapse.json)",
    "ustar": "needs u_P* per delta0 from the estimators (collapse.json)",
    "fig6": "no analysed disordered run",
    "fig7": "needs several runs",
    "fig8": "needs several runs",
    "fig9": "needs a sweep over u_P (collapse.json)",
    "fig10": "no run with several y strips (y-z columns for spheres)",
}

# a figure skipped after its fallback skipped too is named by its main title
SKIPPED_TITLES = {
    "fig2": "Fig. 2: phenomenology of a shock",
    "snapshot": "Snapshot of the shocked packing",
    "fig3": "Fig. 3: shocks in a granular crystal",
    "fig5": "Fig. 5: shock speed and the master curve",
    "c0": "The sound speed c0 across delta0",
    "ustar": "The crossover u_P* across delta0",
    "fig6": "Fig. 6: weak and strong shock profiles",
    "fig7": "Fig. 7: width and asymmetry against Mach number",
    "fig8": "Fig. 8: the Hugoniot",
    "fig9": "Fig. 9: Dyakov stability",
    "fig10": "Fig. 10: front roughness",
}


def variants(spec):
    while spec is not None:
        yield spec
        spec = spec.fallback


def spec(name):
    return next(s for s in SPECS if s.name == name)


def test_every_figure_once_in_the_report_order():
    names = [s.name for s in SPECS]
    assert len(set(names)) == len(names)
    assert names == ORDER


def test_panel_letters_fit_the_columns_and_fallbacks_keep_the_name():
    # letters that depend on the data are checked on drawn figures (test_every_figure.py)
    for s in SPECS:
        for v in variants(s):
            assert v.name == s.name
            if not callable(v.letters):
                assert len(v.letters) in (0, v.ncols), v.title


def test_no_data_skips_every_data_figure_with_its_reason(make_data):
    data = make_data()
    for s in SPECS:
        drawn, chosen = resolve(s, data)
        assert drawn is s
        if s.name in NO_DATA:
            assert chosen == Skip(NO_DATA[s.name]), s.name
        else:
            assert not isinstance(chosen, Skip), s.name
    assert set(ORDER) - set(NO_DATA) == {"fig11", "fig12"}


def test_build_all_without_data_draws_only_the_theory(make_data, tmp_path):
    figs = figures.build_all(make_data(), tmp_path)
    assert [f.name for f in figs] == ORDER
    assert {f.name: f.skipped for f in figs if f.skipped} == NO_DATA
    for f in figs:
        if f.skipped:
            assert f.files == [] and f.caption == ""
            assert not list(tmp_path.glob(f"{f.name}.*"))
        else:
            assert sorted(f.files) == [str(tmp_path / f"{f.name}.{e}") for e in ("pdf", "png")]
            assert all((tmp_path / f"{f.name}.{e}").stat().st_size > 1000 for e in ("pdf", "png"))
            # drawn at a default, which the caption states
            assert "so the theory is drawn at a default: delta0 = 0.001" in f.caption
            assert "not compared with any run" in f.caption
    assert {f.name: f.title for f in figs if f.skipped} == SKIPPED_TITLES


def test_fig2_caption_names_the_chosen_run_and_how_it_was_chosen(make_run):
    run = make_run(mach=1.4996, delta0=1.2345e-3, piston_speed=0.0123456)
    text = figures.fig2_caption(figures.Pick((run,), "steady"))
    assert text.startswith("A run at M = 1.50 (delta0 = 0.00123, u_P = 0.0123): (a) contact "
                           "pressure")
    assert text.endswith("its linear fit.")
    text = figures.fig2_caption(figures.Pick((run,), "speed"))
    assert text.endswith("its linear fit. " + TIERS["speed"] + ".")


def test_runs_without_a_shock_speed_count_as_no_data(make_run, make_data):
    runs = [make_run(f"r{i}", delta0=1e-3, piston_speed=i, mach=1.5, steady=True, v_S=math.nan)
            for i in (1.0, 2.0)]
    data = make_data(runs)
    assert figures.analysed(data) == []
    for name in ("fig2", "fig6", "fig7"):
        assert resolve(spec(name), data)[1] == Skip(NO_DATA[name])


def drifting(make_run, name, d, m, u_p=1.0, steady=True, drift=0.0):
    """A run whose front speed drifts by ``drift`` x v_S between the window's halves."""
    return make_run(name, delta0=d, piston_speed=u_p, mach=m, v_S=m, steady=steady,
                    steady_drift=drift * m, steady_tol=0.05)


def test_fig6_weak_and_strong_steady_shocks_at_the_middle_delta0(make_run, make_data):
    def run(name, d, m, u_p=1.0, steady=True):
        return drifting(make_run, name, d, m, u_p, steady)

    # the Mach numbers run against u_P here, so picking the ends of the u_P
    # order instead of the extremes of M would swap weak and strong
    runs = [run("low", 1e-4, 0.5), run("low2", 1e-4, 9.0),
            run("weak", 1e-3, 1.2, u_p=3.0), run("mid", 1e-3, 2.0, u_p=2.0),
            run("strong", 1e-3, 3.0, u_p=1.0), run("unsteady", 1e-3, 5.0, steady=False),
            run("high", 1e-2, 9.5)]
    drawn, pick = resolve(spec("fig6"), make_data(runs))
    assert drawn is spec("fig6") and drawn.ncols == 2
    assert [r.path.stem for r in pick.runs] == ["weak", "strong"] and pick.tier == "steady"
    assert not figures.fig6_caption(pick).endswith(".)")


def test_fig6_without_two_steady_runs_takes_the_well_defined_speeds(make_run, make_data):
    # one steady run: the tier below holds the runs whose speed drifts < 5 % of v_S
    runs = [drifting(make_run, "only", 1e-3, 1.6, 1.0, True, 0.001),
            drifting(make_run, "ok", 1e-3, 2.0, 2.0, False, 0.03),
            drifting(make_run, "drifts", 1e-3, 3.0, 3.0, False, 0.2)]
    drawn, pick = resolve(spec("fig6"), make_data(runs))
    assert drawn is spec("fig6")
    assert [r.path.stem for r in pick.runs] == ["only", "ok"] and pick.tier == "speed"
    assert TIERS["speed"] in figures.fig6_caption(pick)
    # none constant even on v_S's scale: every analysed run
    runs = [drifting(make_run, n, 1e-3, m, m, False, 0.2) for n, m in (("a", 1.2), ("b", 2.5))]
    assert resolve(spec("fig6"), make_data(runs))[1].tier == "all"


def test_fig6_one_run_falls_back_to_one_profile(make_run, make_data):
    runs = [make_run("only", delta0=1e-3, piston_speed=1.0, mach=1.6, v_S=1.0, steady=True)]
    drawn, chosen = resolve(spec("fig6"), make_data(runs))
    assert drawn.title == "Fig. 6: a shock profile" and drawn.ncols == 1
    assert chosen.run.path.stem == "only"
    assert figures.fig6_caption(chosen).startswith("Co-moving mean profile of one run")


def test_fig3_draws_with_either_crystal_run(make_run, make_data):
    bare = make_run("bare", kind="hexagonal", eta=0.0)
    damped = [make_run(f"d{e}", kind="hexagonal", eta=e) for e in (0.02, 0.25)]
    assert resolve(spec("fig3"), make_data([bare, *damped]))[1] == (bare, damped)
    assert resolve(spec("fig3"), make_data(damped))[1] == (None, damped)
    assert resolve(spec("fig3"), make_data([bare]))[1] == (bare, [])


def test_fig5_and_fig9_need_a_collapse_and_its_dyakov_check(make_run, make_data):
    runs = [make_run("a", delta0=1e-3, piston_speed=1.0, mach=1.5, v_S=1.0)]
    no_dyakov = {"per_delta0": {"0.001": {"delta0": 1e-3}}}
    with_dyakov = {"per_delta0": {"0.001": {"delta0": 1e-3, "dyakov": {"stable": True}}}}
    assert resolve(spec("fig5"), make_data(runs, no_dyakov))[1] == (runs, no_dyakov)
    assert resolve(spec("fig5"), make_data([], no_dyakov))[1] == Skip(NO_DATA["fig5"])
    assert resolve(spec("fig9"), make_data(runs, no_dyakov))[1] == Skip(NO_DATA["fig9"])
    assert resolve(spec("fig9"), make_data([], with_dyakov))[1] is with_dyakov


@pytest.mark.parametrize(("n", "picked"), [
    (3, [0, 1, 2]), (5, [0, 1, 2, 3, 4]), (6, [0, 1, 2, 4, 5]), (9, [0, 2, 4, 6, 8]),
    (11, [0, 2, 5, 8, 10])])
def test_spread_keeps_both_ends_and_five_evenly_spaced(n, picked):
    assert spread(list(range(n))) == picked


def test_fig10_takes_runs_with_a_roughness_series_at_the_middle_delta0(make_run, make_data):
    runs = []
    for d in (1e-4, 1e-3, 1e-2):
        for m in (1.0, 2.0, 3.0):
            r = make_run(f"{d}-{m}", delta0=d, piston_speed=m, mach=m, v_S=m, steady=True)
            # a run file's analysis, without the file: only m = 2 lacks the series
            r.data = SimpleNamespace(analysis={"roughness_series": [] if m == 2.0 else [1.0]})
            runs.append(r)
    chosen = resolve(spec("fig10"), make_data(runs))[1]
    assert [r.path.stem for r in chosen] == ["0.001-1.0", "0.001-3.0"]
