"""A shock's dry run: where its packing comes from, which c0 it assumes, which step
cost it uses, and its counts against a run that really happens."""

from __future__ import annotations

import shutil

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.experiment import cost, dryrun, pipeline, sound
from granshock_cli.experiment.calibration import Calibration
from granshock_cli.experiment.source import build_and_write, packing_cache_path
from granshock_cli.md.jit import PARALLEL_MIN

CAL = Calibration("test cpu", "0", 2, "now", step_ns=30.0, step_ns_parallel=16.0,
                  record_ns=300.0, fire_ns=50.0, startup_s=1.5)
CHAIN = {"scene": {"kind": "chain", "n_particles": 100}, "analysis": {"c0": "theory"},
         "checkpoint": {"every": 0}}


def shock_cfg(data):
    return cfgmod.validate(cfgmod.ShockConfig, data, "t")


def test_the_parallel_step_cost_is_used_only_where_the_parallel_kernels_run():
    assert dryrun.step_ns(PARALLEL_MIN, CAL, 2) == 16.0
    assert dryrun.step_ns(PARALLEL_MIN - 1, CAL, 2) == 30.0  # the serial build below it
    assert dryrun.step_ns(10 * PARALLEL_MIN, CAL, 1) == 30.0


def test_a_closed_form_scene_is_built_and_a_disordered_one_estimated():
    """A chain costs nothing to build; a disordered packing costs its expected FIRE
    iterations at the calibrated ns per grain-iteration, so twice the grains cost
    2^1.55 as much (the iterations grow as N^0.55)."""
    chain = dryrun.estimate_source(shock_cfg(CHAIN).pack_config(), CAL)
    assert chain.status == "to build" and chain.pack_seconds == 0.0 and chain.packing.n == 100
    def disordered(n):
        return shock_cfg({"scene": {"kind": "disordered", "n_particles": n}}).pack_config()
    small, big = (dryrun.estimate_source(disordered(n), CAL) for n in (1000, 2000))
    assert isinstance(small.packing, cost.PackingEstimate)
    assert small.pack_seconds == pytest.approx(1e-9 * 2.0e4 * 1000 * 50.0, rel=1e-9)
    assert big.pack_seconds / small.pack_seconds == pytest.approx(2.0 ** 1.55, rel=1e-9)


def test_the_packing_is_the_file_the_cached_copy_or_an_estimate(tmp_path, jammed_path):
    from_file = dryrun.find_packing(shock_cfg({"packing": str(jammed_path)}), None, None, CAL)
    assert (from_file.status, from_file.path) == ("file", str(jammed_path))
    cfg = shock_cfg(CHAIN)
    assert dryrun.find_packing(cfg, tmp_path, None, CAL).status == "to build"
    cached = packing_cache_path(tmp_path, cfgmod.config_hash(cfg.pack_config()))
    cached.parent.mkdir()
    build_and_write(cfg.pack_config(), cached)
    assert dryrun.find_packing(cfg, tmp_path, None, CAL).status == "cached"
    cached.write_bytes(b"broken")  # the run would rebuild it: so is it priced
    assert dryrun.find_packing(cfg, tmp_path, None, CAL).status == "to build"


def test_a_c0_stored_in_the_packing_is_used_and_not_measured_again(tmp_path, jammed_path):
    """The stored packing holds the c0 of the default settings: a weak ratio of 0.07 is
    another measurement, to be priced until its c0 is stored too."""
    packing = tmp_path / "p.h5"
    shutil.copyfile(jammed_path, packing)
    cfg = shock_cfg({"packing": str(packing), "piston": {"speed_ratio": 2.0},
                     "analysis": {"weak_ratio": 0.07}})
    before = dryrun.shock_plan(cfg, CAL)
    assert before["c0_run"] and before["c0_seconds"] > 0
    storage.write_c0(packing, sound.c0_key(cfg.analysis, cfg), {"c0": 0.123})
    src = dryrun.find_packing(cfg, None, None, CAL)
    assert dryrun.packing_c0(src, cfg, 1.0) == (0.123, False)
    after = dryrun.shock_plan(cfg, CAL)
    assert not after["c0_run"] and after["c0_seconds"] == 0.0
    assert after["predicted_seconds"] < before["predicted_seconds"]


def test_the_plan_counts_what_the_run_then_does(tmp_path):
    """Chain of 100: the prediction assumes the 1D theory's front speed (the chain's own
    theory) and the activation boundary. Measured: steps 8184 predicted against 8118
    run (0.8 %), records 200 against 199, particle-steps 9 % below the run's; within
    5 %, 5 % and 20 %."""
    cfg = shock_cfg(CHAIN)
    plan = dryrun.shock_plan(cfg, CAL, cache_dir=tmp_path)
    assert list(tmp_path.iterdir()) == []  # the plan built nothing into the cache
    ran = pipeline.shock(cfg, tmp_path / "run.h5", cache_dir=tmp_path, threads=1)
    assert plan["steps"] == pytest.approx(ran["n_steps"], rel=0.05)
    assert plan["records"] == pytest.approx(ran["n_records"], rel=0.05)
    assert plan["particle_steps"] == pytest.approx(ran["particle_steps"], rel=0.2)


def test_the_dimension_of_a_run_is_its_scenes_or_its_packing_files(tmp_path, jammed_path):
    """Which calibration prices a run: a sphere scene or a sphere packing file is 3D, a
    disk scene or a disk file 2D; a file that cannot be read counts as 2D (the dry run
    then refuses it by name)."""
    from tests.unit.experiment.fcc3d import write_fcc

    def dim(data):
        return dryrun.dimension_of(shock_cfg(data))
    assert dim({"scene": {"kind": "disordered", "dimension": 3}}) == 3
    assert dim({"scene": {"kind": "fcc"}}) == 3
    assert dim({"scene": {"kind": "disordered"}}) == 2
    assert dim({"packing": str(jammed_path)}) == 2
    _, fcc = write_fcc(tmp_path / "fcc.h5", nx=8)
    assert dim({"packing": str(fcc)}) == 3
    assert dim({"packing": str(tmp_path / "missing.h5")}) == 2


def test_a_sphere_packing_to_build_is_priced_by_the_spheres_iteration_model():
    """FIRE on spheres: iterations from cost.FIRE_3D (measured), so twice the spheres
    cost 2^(1 + its N exponent) as much at the same ns per grain-iteration, and the
    price is not the disks' model's."""
    def spheres(n):
        return shock_cfg({"scene": {"kind": "disordered", "dimension": 3,
                                    "n_particles": n}}).pack_config()
    small, big = (dryrun.estimate_source(spheres(n), CAL) for n in (1000, 2000))
    want = 1e-9 * cost.FIRE_3D["iterations"] * 1000 * 50.0
    assert small.pack_seconds == pytest.approx(want, rel=1e-9)
    ratio = big.pack_seconds / small.pack_seconds
    assert ratio == pytest.approx(2.0 ** (1.0 + cost.FIRE_3D["n_exponent"]), rel=1e-9)
    disks = 1e-9 * cost.fire_iterations(1000, 1e-3, 2) * 1000 * 50.0
    assert small.pack_seconds != pytest.approx(disks, rel=0.05)
