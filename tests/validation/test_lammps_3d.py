"""Slow validation (make validate): LAMMPS runs the piston experiment on a granshock
sphere packing, ``granshock import`` reads its 3D dump, and the shock it measures is
the one granshock's own run of the same packing measures (issue 25, item b).

The 3D form of tests/validation/test_import_lammps.py, with the same independent
engine and piston (tests/data/make_lammps_dump.py ``run_piston``, whose deck is
``DECK3D`` for spheres): the packing's own spheres within 1 d of each end frozen,
the left layer moved at u_P (``fix move``), ``gran/hertz/history`` with Kn = 4/3
(F = Kn sqrt(R_eff) delta^1.5, granshock's hertz law in 3D as in 2D), velocity
Verlet at granshock's dt, a frame every granshock record; granshock's run has flat
walls. Compared as in 2D, each within three standard errors of the difference (the
errors the analysis quotes, added in quadrature; the runs are independent):

* v_S, the front speed (issue 25 asks for 1 %; the assertion is the 2D test's: the
  combined standard error is 1.0 % at u_P* and 0.8 % at 20 u_P* on this packing,
  and hardly smaller on one twice as long, so 1 % is not resolved; measured +0.28 %
  and +0.10 %);
* u_behind, the material speed behind the front;
* the width of the steady front (its error the 2D test's ``width_err``);
* c0, the packing's c_longitudinal from the moduli: the imported first frame is the
  packing LAMMPS read (positions to 17 digits), so to 1e-6.

The input that must fail: LAMMPS with Kn 10 % above the hertz law. Every force
scales by 1.1, so the packing stays balanced and the run is the true one with time
faster by sqrt(1.1) at the same u_P, i.e. at u_P / u_P* lower by 1 / sqrt(1.1): the
front must run faster, by more than 1 % and by more than three standard errors.
And LAMMPS's piston 5 % fast must move u_behind out of its three standard errors
(about 3 % at u_P*).

One packing (configs/shock_3d.yaml's): N = 4000 spheres, aspect 10 (69 d long,
7 d across: the y and z periods over 5 x the pair cutoff), delta0 = 1e-3; a weak
(u_P = u_P*) and a strong (20 u_P*) piston.
"""

from __future__ import annotations

import json
import math
import time

import pytest

from granshock_cli import api, storage
from granshock_cli import config as cfgmod
from granshock_cli.experiment.source import build_and_write
from tests.data import make_lammps_dump as lmp
from tests.validation.test_import_lammps import width_err, within

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not lmp.LMP.exists(), reason=f"LAMMPS is not installed ({lmp.LMP}: "
                       "the reference environment, benchmarks/reference/README.md)"),
]

N = 4000
ASPECT = 10.0
RATIOS = (1.0, 20.0)  # u_P / u_P*
WALL = 1.0  # [d] the frozen layers
KN_OFF = 1.1  # the wrong Kn / the hertz law's
FAST = 1.05  # the wrong piston speed / granshock's


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    root = tmp_path_factory.mktemp("lammps_3d")
    data = {"scene": {"kind": "disordered", "dimension": 3, "n_particles": N, "seed": 1,
                      "aspect_ratio": ASPECT},
            "target": {"delta0": 1e-3}}
    path = root / "packing.h5"
    pk = build_and_write(cfgmod.validate(cfgmod.PackConfig, data, "validation"), path,
                         threads=1)
    assert pk.box.dim == 3 and pk.pos.shape == (N, 3)
    # a period at least twice the pair cutoff (largest diameter + LAMMPS's skin), so
    # that neither engine sees a sphere's own image
    assert min(pk.box.ly, pk.box.lz) > 2.0 * (2.0 * pk.radius.max() + 0.1)
    return pk, path, root


@pytest.fixture(scope="module")
def runs(packing):
    """ratio -> (granshock's own run, its plan, its wall time)."""
    return {}


def native_run(packing, runs, ratio: float) -> tuple[dict, dict]:
    """granshock's run at u_P = ratio u_P* (once per module) and its plan."""
    if ratio not in runs:
        _, path, root = packing
        work = root / f"r{ratio:g}"
        work.mkdir()
        t0 = time.perf_counter()
        native = api.shock({"packing": str(path), "piston": {"speed_ratio": ratio},
                            "analysis": {"c0": "moduli"}, "checkpoint": {"every": 0}},
                           work / "native.h5", threads=1)
        native["wall_time"] = time.perf_counter() - t0
        native["width_err"] = width_err(storage.read_run(work / "native.h5").analysis)
        runs[ratio] = native, api.info(work / "native.h5")["plan"]
    return runs[ratio]


def lammps_run(packing, runs, ratio: float, kn: float = lmp.KN_HERTZ,
               fast: float = 1.0) -> dict:
    """The LAMMPS run of the same packing, piston and steps, imported and analysed
    (``kn``, ``fast``: a wrong Kn, a piston ``fast`` times granshock's u_P)."""
    pk, _, root = packing
    native, plan = native_run(packing, runs, ratio)
    work = root / f"r{ratio:g}_kn{kn:.6g}_u{fast:g}"
    work.mkdir()
    t0 = time.perf_counter()
    out = lmp.run_piston(pk, work, u_p=fast * native["piston_speed"], dt=native["dt"],
                         nsteps=native["n_steps"], every=int(plan["record_every"]), wall=WALL,
                         kn=kn)
    lammps_time = time.perf_counter() - t0
    imported = api.import_run(out["dump"], work / "lammps.h5",
                              {"piston_type": 2, "wall_type": 3, "data": str(out["data"])})
    imported["wall_time"] = lammps_time
    imported["width_err"] = width_err(storage.read_run(work / "lammps.h5").analysis)
    keys = ("v_S", "v_S_err", "c0", "u_behind", "u_behind_err", "width", "width_err",
            "n_records", "wall_time")
    print(json.dumps({"u_P/u_P*": ratio, "kn": kn, "fast": fast, "n_steps": native["n_steps"],
                      **{k: (native.get(k), imported.get(k)) for k in keys}}))
    return imported


@pytest.mark.parametrize("ratio", RATIOS)
def test_lammps_and_granshock_measure_the_same_3d_shock(packing, runs, ratio):
    imported = lammps_run(packing, runs, ratio)
    native, _ = native_run(packing, runs, ratio)
    assert imported["c0_source"] == "moduli (exact Hessian)"
    assert imported["c0"] == pytest.approx(native["c0"], rel=1e-6)
    assert native["steady"] and imported["steady"]
    diff = imported["v_S"] / native["v_S"] - 1.0
    sigma = math.hypot(imported["v_S_err"], native["v_S_err"]) / native["v_S"]
    print(f"u_P = {ratio:g} u_P*: v_S LAMMPS / granshock - 1 = {diff:+.3%}, "
          f"combined standard error {sigma:.3%}")
    assert within(imported["v_S"], native["v_S"], imported["v_S_err"], native["v_S_err"])
    assert within(imported["u_behind"], native["u_behind"], imported["u_behind_err"],
                  native["u_behind_err"])
    assert within(imported["width"], native["width"], imported["width_err"],
                  native["width_err"])


def test_a_tenth_stiffer_lammps_runs_a_faster_front(packing, runs):
    """The negative of the check above: Kn x 1.1 must move v_S out of its tolerance."""
    native, _ = native_run(packing, runs, RATIOS[0])
    stiff = lammps_run(packing, runs, RATIOS[0], kn=KN_OFF * lmp.KN_HERTZ)
    shift = stiff["v_S"] / native["v_S"] - 1.0
    print(f"Kn x {KN_OFF:g}: v_S LAMMPS / granshock - 1 = {shift:+.3%}")
    assert not within(stiff["v_S"], native["v_S"], stiff["v_S_err"], native["v_S_err"])
    assert shift > 0.01
    # no faster than the whole time scaling, sqrt(1.1) at a fixed u_P / u_P*: the lower
    # u_P / u_P* can only slow the front
    assert shift < math.sqrt(KN_OFF) - 1.0 + 3.0 * math.hypot(stiff["v_S_err"],
                                                               native["v_S_err"]) / native["v_S"]


def test_a_faster_lammps_piston_moves_u_behind(packing, runs):
    """The negative of the u_behind check: a piston 5 % fast in LAMMPS."""
    native, _ = native_run(packing, runs, RATIOS[0])
    fast = lammps_run(packing, runs, RATIOS[0], fast=FAST)
    shift = fast["u_behind"] / native["u_behind"] - 1.0
    print(f"piston x {FAST:g}: u_behind LAMMPS / granshock - 1 = {shift:+.3%}")
    assert fast["piston_speed"] == pytest.approx(FAST * native["piston_speed"], rel=1e-9)
    assert not within(fast["u_behind"], native["u_behind"], fast["u_behind_err"],
                      native["u_behind_err"])
