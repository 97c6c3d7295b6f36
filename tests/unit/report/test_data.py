"""by_delta0 and pick_typical on hand-built runs whose answers are written out."""

from __future__ import annotations

from granshock_cli.report.data import by_delta0, pick_typical, reliable, speed_defined


def names(runs):
    return [r.path.stem for r in runs]


def test_by_delta0_groups_at_three_digits_sorted_by_delta0_then_piston_speed(make_run):
    runs = [make_run("a", delta0=2.0004e-3, piston_speed=3.0),
            make_run("b", delta0=1.0e-4, piston_speed=2.0),
            make_run("c", delta0=2.0e-3, piston_speed=1.0),
            make_run("d", delta0=2.01e-3, piston_speed=5.0),  # third digit differs: own group
            make_run("e", delta0=1.0e-4, piston_speed=0.5),
            make_run("f", piston_speed=1.0)]  # no delta0: the crystal's 0
    groups = by_delta0(runs)
    assert list(groups) == [0.0, 1.0e-4, 2.0e-3, 2.01e-3]
    assert {d: names(g) for d, g in groups.items()} == {
        0.0: ["f"], 1.0e-4: ["e", "b"], 2.0e-3: ["c", "a"], 2.01e-3: ["d"]}


def test_by_delta0_of_nothing_is_empty():
    assert by_delta0([]) == {}


def test_pick_typical_is_nearest_in_log_mach_at_the_middle_delta0(make_run):
    # at the middle delta0 (2e-3 of three), M = 1.0 is nearer 1.5 on a linear
    # scale (0.5 < 0.6) and M = 2.1 on a log one (ln 1.4 < ln 1.5)
    runs = [make_run(f"{d}-{m}", delta0=d, piston_speed=m, mach=m, steady=True)
            for d in (1e-4, 2e-3, 5e-3) for m in (1.0, 2.1)]
    assert pick_typical(runs).path.stem == "0.002-2.1"


def test_pick_typical_takes_the_middle_among_steady_runs_only(make_run):
    # steady runs at three delta0 and unsteady ones at a fourth: counted with
    # them, the middle delta0 would be 5e-3 instead of 2e-3
    steady = [make_run(f"s{d}", delta0=d, piston_speed=1.0, mach=1.5, steady=True)
              for d in (1e-4, 2e-3, 5e-3)]
    unsteady = [make_run(f"u{i}", delta0=8e-3, piston_speed=i, mach=1.5, steady=False)
                for i in (1.0, 2.0)]
    assert pick_typical(unsteady + steady).path.stem == "s0.002"


def test_pick_typical_of_unsteady_runs_uses_them_all(make_run):
    runs = [make_run(f"u{m}", delta0=1e-3, piston_speed=m, mach=m, steady=False)
            for m in (1.2, 4.0)]
    assert pick_typical(runs).path.stem == "u1.2"
    assert pick_typical(runs, mach=3.5).path.stem == "u4.0"
    assert pick_typical([]) is None


def test_speed_defined_is_the_drift_against_v_s_itself(make_run):
    # steady_tol of v_S = 0.005: a drift of 0.004 passes, 0.006 does not
    base = {"v_S": 0.1, "steady_tol": 0.05}
    assert speed_defined(make_run(steady_drift=-0.004, **base))
    assert not speed_defined(make_run(steady_drift=0.006, **base))
    assert not speed_defined(make_run(v_S=0.1))  # an older run file has no drift


def test_reliable_prefers_steady_then_well_defined_speeds_then_all(make_run):
    def run(name, steady, drift):
        return make_run(name, steady=steady, v_S=0.1, steady_tol=0.05, steady_drift=drift)

    runs = [run("s", True, 0.0), run("d", False, 0.001), run("x", False, 0.1)]
    assert (names(reliable(runs)[0]), reliable(runs)[1]) == (["s"], "steady")
    # two needed: the steady one alone is not enough, the well-defined speeds are
    assert (names(reliable(runs, 2)[0]), reliable(runs, 2)[1]) == (["s", "d"], "speed")
    assert reliable(runs, 3) == (runs, "all")
