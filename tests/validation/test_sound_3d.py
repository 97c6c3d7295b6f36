"""Slow physics validation (make validate): in a sphere packing, the c0 a weak-piston
run measures (experiment.sound.measure_c0: u_P = 0.05 u_P*, divided by the 1D
theory's Mach number there) against c_L = sqrt((B + 4G/3) / rho) from the
packing's exact-Hessian moduli (scenes.moduli), the issue's 3 % target.

First the fcc crystal of scenes.crystal.fcc_lattice along [100]
(tests/unit/experiment/fcc3d.py), 160 (100) layers of 8 spheres (N = 1280, 113 d long). Its
B + 4G/3 is C11 (a cube's nearest isotropic medium), so c_L is the [100] wave
speed the front runs at, and c_L itself is checked against the lattice sums. A
weak front in a lattice lags its sound speed by a spreading that grows as
t^(1/3) (the Airy front of a discrete chain), so the fitted speed's deficit falls
as L^(-2/3): measured -1.4 % on 60 layers, -0.75 % on 160 (delta0 = 1e-3 and 1e-4;
(60/160)^(2/3) x 1.4 % = 0.73 %).

Then a jammed disordered sphere packing (4000 spheres, 70 d x 7 d x 7 d, delta0
= 1e-2), where c_L has the disordered packing's small shear modulus (G/B = 0.12
to 0.14 at 1e-2 over three seeds, 0.04-0.05 at 1e-3). The sweep_3d grid at this
size measured c_L / c0 = 1.0043 +- 0.0081, 1.0000 +- 0.0038 and 1.0128 +- 0.0041
at delta0 = 1e-4, 1e-3 and 1e-2 (three seeds each; benchmarks/NOTES.md). At
1e-2 a c_L without the shear term, sqrt(B / rho), is 8 % slow and fails.
"""

from __future__ import annotations

import math

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
from granshock_cli.experiment.sound import measure_c0
from granshock_cli.scenes import build
from tests.unit.experiment.fcc3d import fcc_constants, write_fcc

pytestmark = pytest.mark.slow

LAYERS = 160


@pytest.mark.parametrize("delta0", [1e-3, 1e-4])
def test_weak_piston_c0_of_the_fcc_crystal_equals_c_longitudinal(tmp_path, delta0):
    packing, path = write_fcc(tmp_path / "fcc.h5", nx=LAYERS, n=2, delta0=delta0)
    d = packing.diagnostics
    assert d["moduli_measured"]
    c11, _, rho = fcc_constants(packing.law, delta0, float(packing.mass[0]))
    c_l = math.sqrt((d["bulk_modulus"] + 4.0 * d["shear_modulus"] / 3.0) / rho)
    # the moduli are the lattice's (central differences, 1e-6 in test_moduli3d)
    assert c_l == pytest.approx(math.sqrt(c11 / rho), rel=1e-5)
    assert d["c_longitudinal"] == pytest.approx(c_l, rel=1e-5)
    data = {"packing": str(path), "piston": {"speed_ratio": 1.0},
            "analysis": {"c0": "measure"}, "checkpoint": {"every": 0}}
    res = measure_c0(packing, str(path), cfgmod.validate(cfgmod.ShockConfig, data, "weak"))
    c0 = res["c0"]
    print(f"delta0 = {delta0:g}, N = {packing.n}: c0 = {c0:.6g} +- {res['c0_err']:.2g}, "
          f"c_L = {c_l:.6g}, c0 / c_L - 1 = {c0 / c_l - 1:+.2%}")
    assert c0 == pytest.approx(c_l, rel=0.03)
    # the 2D c_L, sqrt((B + G) / rho), is 4.2 % slower at G/B = 0.37: the measured c0
    # is 3.6 % above it (at both delta0), outside the 3 %
    c_2d = math.sqrt((d["bulk_modulus"] + d["shear_modulus"]) / rho)
    assert abs(c0 / c_2d - 1.0) > 0.03


def test_weak_piston_c0_of_a_disordered_sphere_packing_equals_c_longitudinal(tmp_path):
    cfg = cfgmod.validate(cfgmod.PackConfig, {
        "scene": {"kind": "disordered", "dimension": 3, "n_particles": 4000,
                  "aspect_ratio": 10.0, "seed": 1},
        "target": {"delta0": 1e-2}}, "pack")
    packing = build(cfg)
    path = tmp_path / "spheres.h5"
    storage.write_packing(path, packing, provenance.record(None))
    d = packing.diagnostics
    assert d["moduli_measured"]
    b, g = d["bulk_modulus"], d["shear_modulus"]
    assert 0.08 < g / b < 0.2  # a jammed packing's shear modulus, well below a crystal's
    data = {"packing": str(path), "piston": {"speed_ratio": 1.0},
            "analysis": {"c0": "measure"}, "checkpoint": {"every": 0}}
    res = measure_c0(packing, str(path), cfgmod.validate(cfgmod.ShockConfig, data, "weak"))
    c0, c_l = res["c0"], d["c_longitudinal"]
    print(f"N = {packing.n}: c0 = {c0:.6g} +- {res['c0_err']:.2g}, c_L = {c_l:.6g}, "
          f"c_L / c0 - 1 = {c_l / c0 - 1:+.2%}, G/B = {g / b:.3f}")
    assert c0 == pytest.approx(c_l, rel=0.03)
    # c_L without the shear term is sqrt(1 + 4G/3B) = 8 % slower: outside the 3 %
    c_bulk = c_l / math.sqrt(1.0 + 4.0 * g / (3.0 * b))
    assert abs(c0 / c_bulk - 1.0) > 0.03
