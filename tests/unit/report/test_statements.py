"""The paper section gathers its inputs from the runs (roughness errors from the series,
the crystal's co-moving profiles and chains) and states analysis.paper's verdicts."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from granshock_cli.analysis import verdicts
from granshock_cli.report import statements
from granshock_cli.report.document import Para, Table

CHAIN = np.array([0.5, math.pi / 4, 2.0 / 3.0])


def disordered(make_run, name, **kw):
    r = make_run(name, delta0=1e-3, piston_speed=1e-3, v_S=0.1, window_start_time=10.0,
                 window_end_time=99.0, roughness=0.5, **kw)
    t = np.arange(100.0)
    r.data = SimpleNamespace(analysis={"roughness_series": list(0.5 + 0.1 * np.sin(t))},
                             series={"time": t})
    return r


def crystal(make_run, eta):
    r = make_run(f"c{eta}", kind="hexagonal", eta=eta, delta0=0.0, piston_speed=1e-3,
                 u_behind=1e-3, v_S=0.24)
    x = np.linspace(-100.0, 40.0, 281)
    u = 1e-3 / (1.0 + np.exp(x / 3.0))
    r.data = SimpleNamespace(analysis={"profile": {"X": list(x), "u": [None, *u[1:]]}},
                             plan={"chain": CHAIN}, alpha=2.5)
    return r


def test_run_input_adds_the_roughness_plateau_error(make_run):
    s = statements.run_input(disordered(make_run, "a"))
    assert s["roughness"] == 0.5 and 0.0 < s["roughness_err"] < 0.1
    # without the window the error is not made up
    r = disordered(make_run, "b")
    r.summary.pop("window_start_time")
    assert "roughness_err" not in statements.run_input(r)


def test_crystal_input_carries_profile_chain_and_alpha(make_run):
    c = statements.crystal_input(crystal(make_run, 0.25))
    assert math.isnan(c["u"][0]) and len(c["X"]) == len(c["u"]) == 281
    assert list(c["chain"]) == list(CHAIN) and c["alpha"] == 2.5 and c["name"] == "c0.25.h5"


def test_section_counts_the_verdicts_and_lists_every_statement(make_run, make_data):
    runs = [disordered(make_run, "a"), crystal(make_run, 0.25), crystal(make_run, 0.0)]
    (sec,) = statements.section(make_data(runs))
    intro, tally, table = sec.blocks
    assert isinstance(intro, Para) and isinstance(table, Table)
    assert tuple(table.head) == verdicts.HEAD
    claims = statements.rows(make_data(runs))
    assert len(table.rows) == len(claims)
    # a monotonic front at eta = 0 contradicts Fig. 3b; at 3.3 eta_c it is Fig. 3c
    agrees = {c.key: c.verdict.agrees for c in claims}
    assert agrees["crystal_0"] is False and agrees["crystal_0.25"] is True
    n = {v: sum(1 for c in claims if c.verdict.agrees is v) for v in (True, False, None)}
    assert tally.text == [f"{len(claims)} statements: {n[True]} agree, {n[False]} differ, "
                          f"{n[None]} not measured."]


def test_no_runs_no_section(make_data):
    assert statements.section(make_data()) == []


def test_sphere_runs_say_which_statements_are_dimension_free(make_run):
    """A 3D run's summary carries its dimension into the claims (the thermal note's z/2)
    and the section says which of the paper's statements hold in any dimension; a 2D
    report does not."""
    from granshock_cli.md.system import Box

    run = disordered(make_run, "s")
    run.data.box = Box(x_lo=0.0, x_hi=40.0, ly=8.0, lz=8.0)
    assert statements.run_input(run)["dimension"] == 3
    flat = disordered(make_run, "d")
    assert statements.run_input(flat)["dimension"] == 2
    for runs, shown in (([run], True), ([flat], False)):
        data = SimpleNamespace(disordered=runs, crystal=[], collapse=None)
        (sec,) = statements.section(data)
        paras = [b.text[0] for b in sec.blocks if isinstance(b, Para)]
        assert (statements.DIMENSION_NOTE in paras) is shown
