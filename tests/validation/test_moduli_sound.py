"""Slow physics validation (make validate): the sound speed from the packing's
elastic moduli against the one its weak-piston run measures, and the jamming
scaling of the contact excess and of G/B.

References:
* c0, the front speed of a weak-piston run (u_P = 0.05 u_P*, divided by the
  1D theory's Mach number there, experiment.sound.measure_c0): a measurement
  that shares nothing with scenes.moduli but the packing. The issue's target
  is agreement with c_longitudinal = sqrt((B + G) / rho) within 3 %.
* Z - Z_iso ~ delta0^(1/2) and G/B ~ delta0^(1/2) near jamming (O'Hern et al.,
  PRE 68, 011306, 2003; for Hertz contacts delta0 ~ phi - phi_c).

One weak run at N = 2000 locates its front to +-1-2 d (the front of a
disordered packing is rough and the transverse average has ~20 grains), so a
single seed's c0 scatters by 2-3 % around the mean (measured: seed to seed
std 1.1 % at delta0 = 1e-3, 2.2 % at 1e-4, against a quoted v_S_err of 0.5-3 %);
the 3 % target is checked on the mean over seeds, and every seed is printed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.experiment.sound import measure_c0
from granshock_cli.experiment.source import build_and_write

pytestmark = pytest.mark.slow

N = 2000
ASPECT = 4.0
SEEDS = (1, 2, 3, 4)


@pytest.fixture(scope="module")
def packings(tmp_path_factory):
    """Packings built once per (delta0, seed): (Packing, path)."""
    root = tmp_path_factory.mktemp("moduli")
    cache = {}

    def get(delta0, seed):
        if (delta0, seed) not in cache:
            data = {"scene": {"kind": "disordered", "n_particles": N, "seed": seed,
                              "aspect_ratio": ASPECT}, "target": {"delta0": delta0}}
            cfg = cfgmod.validate(cfgmod.PackConfig, data, "validation")
            path = root / f"p_{delta0:g}_{seed}.h5"
            cache[delta0, seed] = (build_and_write(cfg, path, threads=1), path)
        return cache[delta0, seed]

    return get


def weak_c0(packing, path) -> dict:
    data = {"packing": str(path), "piston": {"speed_ratio": 1.0},
            "analysis": {"c0": "measure"}, "checkpoint": {"every": 0}}
    return measure_c0(packing, str(path), cfgmod.validate(cfgmod.ShockConfig, data, "weak"))


@pytest.mark.parametrize("delta0", [1e-4, 1e-3])
def test_weak_piston_c0_equals_c_longitudinal(packings, delta0):
    rows = []
    for seed in SEEDS:
        p, path = packings(delta0, seed)
        d = p.diagnostics
        assert d["moduli_measured"] and d["moduli_solve_residual"] < 1e-8
        c = weak_c0(p, path)
        rows.append((seed, c["c0"], c["c0_err"], d["c_longitudinal"], d["c_longitudinal_xx"],
                     d["c_longitudinal_all_mass"], d["isotropy_error"]))
    table = "\n".join(
        f"  seed {s}: c0 = {c0:.5f} +- {err:.5f}, c_long = {cl:.5f} (c0/c_long - 1 = "
        f"{c0 / cl - 1:+.2%}), c_xx = {cx:.5f} ({c0 / cx - 1:+.2%}), all-mass "
        f"{ca:.5f} ({c0 / ca - 1:+.2%}), isotropy {iso:+.2%}"
        for s, c0, err, cl, cx, ca, iso in rows)
    ratio = np.array([r[1] / r[3] for r in rows])
    mean = float(ratio.mean())
    sem = float(ratio.std(ddof=1) / math.sqrt(len(ratio)))
    report = (f"delta0 = {delta0:g}, N = {N}: mean c0/c_longitudinal - 1 = {mean - 1:+.2%} "
              f"+- {sem:.2%} (standard error over {len(ratio)} seeds)\n{table}")
    print(report)
    assert abs(mean - 1.0) <= 0.03, report
    # the affine moduli would overestimate c by far: the check can fail
    p, _ = packings(delta0, SEEDS[0])
    d = p.diagnostics
    c_affine = math.sqrt((d["bulk_modulus_affine"] + d["shear_modulus_affine"])
                         / d["density_bulk"])
    assert c_affine / d["c_longitudinal"] > 1.05


def test_excess_contacts_and_shear_ratio_grow_with_the_overlap(packings):
    """Z - Z_iso from the isostatic count (2 N_nr - 1 + 2 contacts): the count
    that is off by even a few contacts bends the small-delta0 end of the power
    law. The expected exponent is 1/2; N = 2000 and three seeds resolve it to
    about +-0.1 (measured 0.56). G/B is reported, and must grow with delta0."""
    overlaps = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2)
    rows = []
    for delta0 in overlaps:
        for seed in SEEDS[:3]:
            d = packings(delta0, seed)[0].diagnostics
            assert d["excess_contacts"] > 0
            rows.append((delta0, d["excess_contact_number"],
                         d["shear_modulus"] / d["bulk_modulus"],
                         d["shear_modulus_box"] / d["bulk_modulus_box"]))
    x = np.log([r[0] for r in rows])
    dz_slope = float(np.polyfit(x, np.log([r[1] for r in rows]), 1)[0])
    gb_slope = float(np.polyfit(x, np.log([r[2] for r in rows]), 1)[0])
    gb_box_slope = float(np.polyfit(x, np.log([max(r[3], 1e-12) for r in rows]), 1)[0])
    means = {d0: np.mean([r[1:] for r in rows if r[0] == d0], axis=0) for d0 in overlaps}
    table = "\n".join(f"  delta0 = {d0:g}: Z - Z_iso = {m[0]:.4f}, G/B = {m[1]:.4f} "
                      f"(whole box {m[2]:.4f})" for d0, m in means.items())
    report = (f"exponents vs delta0: Z - Z_iso {dz_slope:.3f}, G/B {gb_slope:.3f} "
              f"(whole box {gb_box_slope:.3f}); expected 1/2\n{table}")
    print(report)
    assert 0.4 <= dz_slope <= 0.6, report
    g_over_b = [means[d0][1] for d0 in overlaps]
    assert g_over_b[-1] > 2.0 * g_over_b[0] and max(g_over_b) < 0.2, report
