"""The minimiser benchmark of issue 23 measures what it says: snapshots come back
bit for bit, force evaluations are counted, the default candidate is measured,
and a candidate that stops short is reported as not reaching the minimum."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from benchmarks.minimisers import cand_fire, minimum, report, run, snapshots
from granshock_cli.md import fire
from granshock_cli.md.system import System
from granshock_cli.scenes import disordered

N, DELTA0, SEED = 300, 1e-3, 1


@pytest.fixture(scope="module")
def snapdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("minimisers")
    snapshots.make(N, DELTA0, SEED, log=lambda msg: None, directory=d)
    return d


def snap_path(d, level="r1e-3"):
    return snapshots.path_of(N, DELTA0, SEED, level, d)


def test_snapshot_round_trips_bit_for_bit(snapdir, tmp_path):
    first = snapshots.load(snap_path(snapdir))
    meta = {k: getattr(first, k) for k in ("pressure", "box_mode", "force_tol", "stress_tol",
                                            "n", "delta0", "seed", "level", "build_seconds",
                                            "build_iterations")}
    again = tmp_path / "again.npz"
    snapshots.save(again, first.system, meta)
    second = snapshots.load(again)
    for a, b in ((first.system, second.system),):
        assert np.array_equal(a.pos, b.pos) and np.array_equal(a.radius, b.radius)
        assert np.array_equal(a.mass, b.mass)
        assert a.box == b.box and a.skin == b.skin and a.law == b.law
    assert {k: getattr(second, k) for k in meta} == meta
    assert not second.system.vel.any()


def test_counter_counts_forces_and_fire_iterations(snapdir):
    snap = snapshots.load(snap_path(snapdir))
    system = snap.system
    plain = System.compute_forces, fire.minimize, disordered.minimize
    with run.counting() as count:
        system.compute_forces()
        system.compute_forces(stats=False)
        res = disordered.minimize(system, fire.FireParams(max_iter=10), 1.0, snap.pressure)
    assert (System.compute_forces, fire.minimize, disordered.minimize) == plain
    assert res.iterations == 10
    assert (count.compute_forces, count.fire_calls, count.fire_iterations) == (2, 1, 10)
    # one evaluation per FIRE iteration and one of the starting state
    assert count.force_evals == 2 + 10 + 1
    system.compute_forces()
    assert count.compute_forces == 2  # not counted outside the block


def early(snap):
    """Stops after 10 FIRE iterations and says so."""
    res = fire.minimize(snap.system, fire.FireParams(max_iter=10), 1.0, snap.pressure)
    return {"iterations": res.iterations, "force_evals": res.iterations + 1,
            "converged": res.converged, "status": res.status, "path": "fire x10"}


def test_harness_measures_default_and_says_no_to_a_short_run(snapdir, tmp_path, monkeypatch):
    calls = []

    def default(snap):
        calls.append(snap.level)
        return cand_fire.default(snap)

    monkeypatch.setattr(run, "candidates", lambda: {"default": default, "early": early})
    spec = [(N, DELTA0, SEED, "r1e-3")]
    doc = run.run(spec, snapshot_dir=snapdir, results_dir=tmp_path, warmup=False,
                  log=lambda msg: None)
    recs = {r["candidate"]: r for r in doc["records"]}
    ref = recs["default"]
    assert ref["converged"] and ref["minimum"]["tolerances_met"]
    assert ref["path"] in ("fire+newton", "fire+newton+fire fallback")
    rep = ref["reported"]
    assert ref["iterations"] == rep["fire_iterations"] + rep["newton_steps"]
    # Newton evaluates forces at every line-search try: at least once a step
    counted = ref["counted"]
    assert counted["compute_forces"] >= ref["reported"]["newton_steps"]
    assert ref["force_evals"] >= ref["reported"]["force_evals"]
    assert ref["vs_default"]["median_position_diff"] == 0.0
    m = ref["minimum"]
    # round 1's pressure is the protocol's first guess: delta0 within ~10 % of the target
    assert math.isclose(m["delta0"], DELTA0, rel_tol=0.2)
    assert math.isclose(m["enthalpy"], m["energy"] + snapshots.load(snap_path(snapdir)).pressure
                        * m["lx"] * m["ly"])

    bad = recs["early"]
    assert bad["iterations"] == 10 and bad["force_evals"] == 11
    assert not bad["converged"] and not bad["minimum"]["tolerances_met"]
    assert bad["same_minimum"] is False
    assert bad["vs_default"]["median_position_diff"] > 0.0
    row = next(s for s in doc["summary"] if s["candidate"] == "early")
    assert (row["converged"], row["same_minimum"]) == (0, 0)

    on_disk = json.loads((tmp_path / "minimisers.json").read_text())
    assert on_disk["environment"]["cpu"] is not None
    assert len(on_disk["records"]) == 2
    assert "| early |" in (tmp_path / "minimisers.md").read_text()

    # a rerun skips what is measured, unless asked again
    run.run(spec, snapshot_dir=snapdir, results_dir=tmp_path, warmup=False, log=lambda m: None)
    assert calls == ["r1e-3"]
    run.run(spec, snapshot_dir=snapdir, results_dir=tmp_path, warmup=False, redo=True,
            log=lambda m: None)
    assert calls == ["r1e-3", "r1e-3"]


def record(seed, contacts, rattlers, delta0=1e-3, cand="default", converged=True):
    return {"snapshot": f"s{seed}", "n": 100, "delta0": 1e-5, "level": "r1e-3", "seed": seed,
            "candidate": cand, "converged": converged, "cpu_seconds": 1.0, "iterations": 1,
            "force_evals": 1, "path": "x",
            "minimum": {"n_contacts": contacts, "n_rattlers": rattlers, "delta0": delta0,
                        "tolerances_met": converged}}


def test_verdict_uses_delta0_and_the_seed_scatter():
    rows = [record(1, 200, 10), record(2, 210, 14)]  # std 7.07 contacts, 2.83 rattlers
    scatter = report.seed_scatter(rows)

    def cand(d_contacts, d_rattlers, rel, converged=True):
        r = record(1, 200 + d_contacts, 10 + d_rattlers, cand="c", converged=converged)
        r["vs_default"] = {"delta0_rel": rel, "d_contacts": d_contacts, "d_rattlers": d_rattlers}
        return report.verdict(r, scatter)

    assert cand(5, 2, 5e-5) is True
    assert cand(8, 2, 5e-5) is False
    assert cand(5, -3, 5e-5) is False
    assert cand(0, 0, 2e-4) is False
    assert cand(0, 0, 0.0, converged=False) is False
    one_seed = report.seed_scatter(rows[:1])
    r = record(1, 200, 10, cand="c")
    r["vs_default"] = {"delta0_rel": 0.0, "d_contacts": 0, "d_rattlers": 0}
    assert report.verdict(r, one_seed) is None


def test_a_candidate_missing_its_library_is_skipped_with_the_reason(snapdir, tmp_path,
                                                                     monkeypatch):
    monkeypatch.setattr(run, "candidates", lambda: {"default": early})
    monkeypatch.setattr(run, "unavailable", lambda: {"absent": "libfoo is not installed"})
    said = []
    doc = run.run([(N, DELTA0, SEED, "r1e-3")], ["absent"], snapshot_dir=snapdir,
                  results_dir=tmp_path, warmup=False, log=said.append)
    assert [r["candidate"] for r in doc["records"]] == ["default"]
    assert doc["runs"][-1]["skipped"] == ["absent: libfoo is not installed"]
    assert "skip candidate absent: libfoo is not installed" in said
    with pytest.raises(SystemExit, match="unknown candidates"):
        run.run([], ["nowhere"], snapshot_dir=snapdir, results_dir=tmp_path, warmup=False)


def test_the_amg_candidate_without_pyamg_is_skipped(monkeypatch):
    import importlib

    from benchmarks.minimisers import cand_amg
    plain = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyamg" else plain(name, *a))
    try:
        importlib.reload(cand_amg)
        assert cand_amg.CANDIDATES == {}
        assert set(cand_amg.SKIPPED) == {"amg-precon", "amg-precon-rs"}
        assert "pyamg" in cand_amg.SKIPPED["amg-precon"]
        assert "amg-precon" in run.unavailable()
    finally:
        monkeypatch.undo()
        importlib.reload(cand_amg)


@pytest.fixture(scope="module")
def spheredir(tmp_path_factory):
    d = tmp_path_factory.mktemp("minimisers3d")
    snapshots.make(200, DELTA0, SEED, log=lambda msg: None, directory=d, dim=3)
    return d


def test_sphere_snapshots_keep_their_dimension_and_round_one_starts_unbalanced(spheredir):
    paths = {lv: snapshots.path_of(200, DELTA0, SEED, lv, spheredir, 3)
             for lv in snapshots.LEVELS}
    assert all(p.exists() and "_3d_" in p.name for p in paths.values())
    snaps = {lv: snapshots.load(p) for lv, p in paths.items()}
    for s in snaps.values():
        assert s.dim == 3 and s.system.pos.shape == (200, 3) and s.system.box.lz > 0.0
    # "start" is the last loose stage's state, a decade above the target pressure: far
    # from balance there; r1e-3 and r1e-5 are FIRE's at the target, further on
    start, mid = snaps["start"], snaps["r1e-3"]
    assert start.build_iterations < mid.build_iterations < snaps["r1e-5"].build_iterations
    m_start = minimum.measure(start.system, start.pressure, start.box_mode, 1e-9, 1e-9)
    m_mid = minimum.measure(mid.system, mid.pressure, mid.box_mode, 1e-9, 1e-9)
    assert m_start["stress_error"] > 1.0  # sigma ~ 10 P_t
    assert m_mid["force_residual"] <= 1e-3 * (1 + 1e-6) < m_start["force_residual"]
    assert {"sigma_zz", "lz"} <= set(m_mid)


def test_the_default_from_a_sphere_snapshot_is_the_protocols_minimum(spheredir, tmp_path):
    doc = run.run([(200, DELTA0, SEED, "start")], snapshot_dir=spheredir, results_dir=tmp_path,
                  warmup=False, log=lambda msg: None, dim=3)
    ref = doc["records"][0]
    assert ref["dim"] == 3 and ref["converged"] and ref["minimum"]["tolerances_met"]
    assert ref["path"] == "fire+fire"  # spheres polish with FIRE: minimize.newton is off
    m = ref["minimum"]
    assert m["enthalpy"] == pytest.approx(
        m["energy"] + snapshots.load(snapshots.path_of(200, DELTA0, SEED, "start", spheredir, 3))
        .pressure * m["lx"] * m["ly"] * m["lz"], rel=1e-12)
    assert "200 spheres" in (tmp_path / "minimisers.md").read_text()


def test_position_difference_removes_the_periodic_shifts_in_z_too():
    rng = np.random.default_rng(1)
    ref = {"pos": rng.uniform(0, 5, (50, 3)), "radius": rng.uniform(0.4, 0.6, 50),
           "lx": 5.0, "ly": 5.0, "lz": 5.0}
    moved = dict(ref, pos=ref["pos"] + [0.0, 0.3, 0.2])
    moved["pos"][::3, 2] += 5.0  # some grains across the z period
    assert minimum.position_difference(moved, ref) < 1e-12
    bent = dict(ref, pos=ref["pos"].copy())
    bent["pos"][:, 2] += 0.01 * ref["pos"][:, 0]  # a shear, not a translation
    assert minimum.position_difference(bent, ref) > 1e-3
