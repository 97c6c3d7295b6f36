"""Slow validation (make validate): LAMMPS runs the piston experiment on a granshock
packing, ``granshock import`` reads its dump, and the shock it measures is the one
granshock's own run of the same packing measures.

The LAMMPS side (tests/data/make_lammps_dump.py ``run_piston``) is an independent
engine and an independent piston: the packing's own grains within 1 d of each end
frozen, the left layer moved at u_P (``fix move``), ``gran/hertz/history`` with
Kn = 4/3 (granshock's hertz law), velocity Verlet at granshock's dt, a frame every
granshock record. granshock's run has flat walls. Compared, each within three
standard errors of the difference (the errors the analysis quotes, added in
quadrature; the two runs are independent):

* v_S, the front speed (the issue measured the two engines 0.37-0.50 % apart);
* u_behind, the material speed behind the front (u_P, to the errors);
* the width of the steady front;
* c0, the packing's c_longitudinal from the moduli: the imported first frame is the
  packing LAMMPS read (positions to 17 digits), so to 1e-6.

The two pistons differ (a rough layer against a flat wall) and so do the far walls;
only the steady front between them is compared. One packing, N = 2000, delta0 = 1e-3,
a weak (u_P = u_P*) and a strong (20 u_P*) piston.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granshock_cli import api, storage
from granshock_cli import config as cfgmod
from granshock_cli.experiment.source import build_and_write
from tests.data import make_lammps_dump as lmp

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not lmp.LMP.exists(), reason=f"LAMMPS is not installed ({lmp.LMP}: "
                       "the reference environment, benchmarks/reference/README.md)"),
]

N = 2000
RATIOS = (1.0, 20.0)  # u_P / u_P*
WALL = 1.0  # [d] the frozen layers


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    root = tmp_path_factory.mktemp("import_lammps")
    data = {"scene": {"kind": "disordered", "n_particles": N, "seed": 1, "aspect_ratio": 4.0},
            "target": {"delta0": 1e-3}}
    path = root / "packing.h5"
    return build_and_write(cfgmod.validate(cfgmod.PackConfig, data, "validation"), path,
                           threads=1), path, root


def both(packing, ratio: float) -> tuple[dict, dict]:
    """(granshock's own run, the LAMMPS run imported) at u_P = ratio u_P*."""
    pk, path, root = packing
    work = root / f"r{ratio:g}"
    work.mkdir()
    native = api.shock({"packing": str(path), "piston": {"speed_ratio": ratio},
                        "analysis": {"c0": "moduli"}, "checkpoint": {"every": 0}},
                       work / "native.h5", threads=1)
    plan = api.info(work / "native.h5")["plan"]
    out = lmp.run_piston(pk, work, u_p=native["piston_speed"], dt=native["dt"],
                         nsteps=native["n_steps"], every=int(plan["record_every"]), wall=WALL)
    imported = api.import_run(out["dump"], work / "lammps.h5",
                              {"piston_type": 2, "wall_type": 3, "data": str(out["data"])})
    for summary, run in ((native, "native.h5"), (imported, "lammps.h5")):
        summary["width_err"] = width_err(storage.read_run(work / run).analysis)
    print(json.dumps({"u_P/u_P*": ratio, **{k: (native.get(k), imported.get(k)) for k in
                      ("v_S", "v_S_err", "c0", "u_behind", "u_behind_err", "width",
                       "width_err", "n_records")}}))
    return native, imported


def within(a: float, b: float, err_a: float, err_b: float, sigmas: float = 3.0) -> bool:
    return abs(a - b) <= sigmas * math.hypot(err_a, err_b)


@pytest.mark.parametrize("ratio", RATIOS)
def test_lammps_and_granshock_measure_the_same_shock(packing, ratio):
    native, imported = both(packing, ratio)
    assert imported["c0_source"] == "moduli (exact Hessian)"
    assert imported["c0"] == pytest.approx(native["c0"], rel=1e-6)
    assert native["steady"] and imported["steady"]
    assert within(imported["v_S"], native["v_S"], imported["v_S_err"], native["v_S_err"])
    assert within(imported["u_behind"], native["u_behind"], imported["u_behind_err"],
                  native["u_behind_err"])
    assert within(imported["width"], native["width"], imported["width_err"],
                  native["width_err"])


def width_err(analysis: dict) -> float:
    """The width's standard error: the scatter of the widths of the steady window's
    sub-windows (analysis.width) over the root of their number (the width of the whole
    window has no error of its own)."""
    w = np.asarray(analysis["width_series"]["width"], float)
    w = w[np.isfinite(w)]
    return float(w.std(ddof=1) / math.sqrt(len(w))) if len(w) > 1 else math.inf
