"""Jamming scalings of the 3D protocol's sphere packings (O'Hern, Silbert, Liu & Nagel,
PRE 68, 011306 (2003)): P ~ delta0^(3/2) and Z - Z_iso ~ delta0^(1/2), with Z_iso the
isostatic count of the walled, periodic box (6 less the walls' share and O(1/N) terms,
theory/jamming.py), over two decades of delta0.

The contacts, rattlers and Z are recounted here from the positions by an O(N^2) numpy
pass, apart from the package's neighbour list and its moduli's count; the exponents are
fitted in log-log with errors from the scatter over seeds. Runs about a minute
(49 s at load 1 on 2 cores, with Newton's finish; ``make validate``).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.analysis.powerlaw import local_slopes, power_law
from granshock_cli.scenes import build
from granshock_cli.theory.jamming import isostatic_contact_number, jamming_exponents

pytestmark = pytest.mark.slow

N = 1000  # Z - Z_iso >= 0.05, N (Z - Z_iso) >= 50 at the smallest delta0: bulk scaling
DELTA0 = (1e-4, 1e-3, 1e-2)  # two decades; 1e-5 took 250k FIRE iterations (5 min) a seed
SEEDS = (1, 2, 3)
# Systematic allowances on the exponents, on top of 3 standard errors:
# P = Z phi <f r> / (6 <v>), so P / (Z phi) ~ <delta^(3/2)> carries the Hertz exponent
# alone, up to the drift of the overlaps' distribution (<delta^(3/2)> / <delta>^(3/2)),
# 0.03 allowed. P itself has in addition the slope of Z phi, d ln(Z phi) / d ln delta0,
# measured 0.05 over 1e-4-1e-2 (Z 6.03 -> 7.27, phi 0.641 -> 0.669 at N = 1000, seed 1):
# 0.08 allowed. Z - Z_iso has corrections to scaling of its own, ~delta0^(1/2)
# (1 + c delta0^(1/2)): measured 0.56 +- 0.01 over 1e-4-1e-2 (three seeds), as the 2D
# protocol's 0.56 at N = 2000 (tests/validation/test_moduli_sound.py allows +-0.1
# there); 0.1 allowed.
TOL_HERTZ = 0.03
TOL_PRESSURE = 0.08
TOL_EXCESS = 0.10


def naive_network(pos, radius, box):
    """(Z, Z_iso) of the network: contacts of every pair (minimum images in y and z) and
    of the walls, rattlers (< 4 contacts among non-rattlers) removed until none is left;
    Z_iso of theory.jamming for the non-rattlers and their wall contacts, the box
    balanced against its three lengths."""
    n = len(radius)
    d = pos[:, None, :] - pos[None, :, :]
    for axis, length in ((1, box.ly), (2, box.lz)):
        d[..., axis] -= length * np.round(d[..., axis] / length)
    r = np.sqrt((d**2).sum(-1))
    iu = np.triu_indices(n, 1)
    touch = (radius[:, None] + radius[None, :] - r)[iu] > 0.0
    i, j = iu[0][touch], iu[1][touch]
    walls = ((radius > pos[:, 0] - box.x_lo).astype(int)
             + (radius > box.x_hi - pos[:, 0]).astype(int))
    rattler = np.zeros(n, dtype=bool)
    while True:
        keep = ~rattler[i] & ~rattler[j]
        z = np.bincount(i[keep], minlength=n) + np.bincount(j[keep], minlength=n) + walls
        new = (z < 4) & ~rattler
        if not new.any():
            break
        rattler |= new
    keep = ~rattler[i] & ~rattler[j]
    n_nr = int((~rattler).sum())
    n_wall = int(walls[~rattler].sum())
    z_nr = (2.0 * keep.sum() + n_wall) / n_nr
    return z_nr, isostatic_contact_number(n_nr, n_wall, 3, n_box=3)


@pytest.fixture(scope="module")
def measured():
    """Per delta0: the packings' pressures and Z - Z_iso, mean and standard error."""
    out = {"delta0": [], "p": [], "p_err": [], "hertz": [], "hertz_err": [], "dz": [],
           "dz_err": [], "dz6": []}
    for delta0 in DELTA0:
        ps, hertz, dzs, dz6 = [], [], [], []
        for seed in SEEDS:
            cfg = cfgmod.validate(cfgmod.PackConfig, {
                "scene": {"kind": "disordered", "dimension": 3, "n_particles": N,
                          "aspect_ratio": 4.0, "seed": seed},
                "target": {"delta0": delta0},
                # Newton's finish: 49 s for the nine packings at load 1, against 132 s
                # with FIRE alone (the 3D default, ahead from N ~ 10^4 on) at load 5
                "minimize": {"newton": True}}, "jamming3d")
            p = build(cfg)
            d = p.diagnostics
            assert d["force_residual"] <= 1.01 * d["force_tol_effective"]
            assert d["delta0"] == pytest.approx(delta0, rel=5e-3)
            z, z_iso = naive_network(p.pos, p.radius, p.box)
            ps.append(d["pressure"])
            hertz.append(d["pressure"] / (d["contact_number"] * d["packing_fraction"]))
            dzs.append(z - z_iso)
            dz6.append(z - 6.0)
        out["delta0"].append(delta0)
        for key, vals in (("p", ps), ("hertz", hertz), ("dz", dzs)):
            out[key].append(float(np.mean(vals)))
            out[key + "_err"].append(float(np.std(vals, ddof=1) / math.sqrt(len(vals))))
        out["dz6"].append(float(np.mean(dz6)))
    return {k: np.array(v) for k, v in out.items()}


def agrees(fit: dict, expected: float, tol: float) -> bool:
    """The fitted exponent within 3 standard errors plus the systematic allowance."""
    return abs(fit["exponent"] - expected) <= 3.0 * fit["exponent_err"] + tol


def test_pressure_grows_as_delta0_to_the_three_halves(measured):
    m = measured
    expected = jamming_exponents(2.5)["pressure"]
    assert expected == 1.5
    fit = power_law(m["delta0"], m["p"], m["p_err"])
    hertz = power_law(m["delta0"], m["hertz"], m["hertz_err"])
    print(f"P ~ delta0^({fit['exponent']:.4f} +- {fit['exponent_err']:.4f}); P / (Z phi) ~ "
          f"delta0^({hertz['exponent']:.4f} +- {hertz['exponent_err']:.4f})")
    assert agrees(fit, expected, TOL_PRESSURE), fit
    assert agrees(hertz, expected, TOL_HERTZ), hertz
    # the fit says no to a law the data are not: a harmonic contact's P ~ delta0 ...
    assert not agrees(fit, jamming_exponents(2.0)["pressure"], TOL_PRESSURE)
    # ... and to the Hertz exponent once the pressure is made wrong by a factor that
    # grows a decade over the range (a delta0^(1/2) error)
    bent = power_law(m["delta0"], m["hertz"] * np.sqrt(m["delta0"] / m["delta0"][0]),
                     m["hertz_err"])
    assert not agrees(bent, expected, TOL_HERTZ), bent


def test_excess_contacts_grow_as_the_square_root_of_delta0(measured):
    m = measured
    assert np.all(m["dz"] > 0.0)  # above isostaticity at every delta0
    fit = power_law(m["delta0"], m["dz"], m["dz_err"])
    table = ", ".join(f"{d0:g}: {dz:.4f} +- {e:.4f} (Z - 6: {dz6:.4f})"
                      for d0, dz, e, dz6 in zip(m["delta0"], m["dz"], m["dz_err"], m["dz6"],
                                                strict=True))
    print(f"Z - Z_iso ~ delta0^({fit['exponent']:.4f} +- {fit['exponent_err']:.4f}); {table}")
    assert agrees(fit, jamming_exponents(2.5)["excess_contact_number"], TOL_EXCESS), fit
    # with the right count Z - Z_iso is one power law: its local slopes agree
    assert straight(m["delta0"], m["dz"], m["dz_err"]), local_slopes(m["delta0"], m["dz"],
                                                                      m["dz_err"])
    # ... and the fit says no to the wrong counts: 6 without the walls' share (a wall
    # contact is a constraint only one grain counts) bends the log-log line (measured
    # local slopes 0.84 and 0.62), and the disks' 4 leaves a near constant
    assert np.all(m["dz6"] > 0.0), m["dz6"]  # so the wrong count is a fit, not a sign
    assert not straight(m["delta0"], m["dz6"], m["dz_err"]), local_slopes(
        m["delta0"], m["dz6"], m["dz_err"])
    disks = power_law(m["delta0"], m["dz"] + 2.0, m["dz_err"])
    assert not agrees(disks, 0.5, TOL_EXCESS), disks


def straight(x, y, yerr) -> bool:
    """Whether neighbouring local slopes of log y against log x agree within 3 standard
    errors (a pure power law), the errors of y from the seeds."""
    slopes = local_slopes(x, y, yerr)
    return all(abs(a["slope"] - b["slope"]) <= 3.0 * math.hypot(a["slope_err"], b["slope_err"])
               for a, b in itertools.pairwise(slopes))
