"""A shock run in a sphere packing (the fcc crystal, fcc3d.py) end to end: written by
``shock.simulate`` from a packing file, analysed by ``shock.analyze_file``, judged
against the crystal's closed-form elastic constants and the conservation laws.

The crystal along [100] is a chain of (100) layers, so a weak shock runs at its
long-wave speed c = sqrt(C11 / rho); behind it the strain is uniaxial, so the
normal-stress jump is C11 e and the mean-stress jump (C11 + 2 C12) e / 3 (the
trace over three axes: a pressure read as the disks' (sigma_xx + sigma_yy) / 2
would give (C11 + C12) / 2 C11 = 0.75 and one missing sigma_zz 0.5, against 0.668).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.analysis.profiles import FIELDS, FIELDS_3D
from granshock_cli.errors import InputError
from granshock_cli.experiment import shock
from granshock_cli.experiment.loop import PistonLoop
from granshock_cli.experiment.plan import make_plan
from tests.unit.experiment.fcc3d import fcc_constants, fcc_packing, fcc_speed, total_mass, write_fcc

DELTA0 = 1e-3
RATIO = 0.2  # u_P / u_P* of the 1D theory: weak (the crystal's own u_P* is ~2x the chain's)


def shock_cfg(path, **sets):
    data = {"packing": str(path), "piston": {"speed_ratio": RATIO},
            "analysis": {"c0": "moduli"}, "checkpoint": {"every": 0}}
    data = cfgmod.apply_overrides(data, [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def shot(tmp, name, mass_model="sphere", shift=0.0, **sets):
    """One run on a fresh crystal of 480 spheres (60 layers, 42.7 d): (packing, summary
    of the run, analysis, run file)."""
    packing, path = write_fcc(tmp / f"{name}.h5", mass_model=mass_model, delta0=DELTA0,
                              shift=shift)
    cfg = shock_cfg(path, **sets)
    out = tmp / f"{name}_run.h5"
    res = shock.simulate(cfg, out)
    return packing, res.summary, shock.analyze_file(out, None, None, "none", cfg.analysis), out


@pytest.fixture(scope="module")
def weak(tmp_path_factory):
    return shot(tmp_path_factory.mktemp("fcc"), "weak")


def test_a_weak_shock_runs_at_the_crystal_sound_speed(weak):
    """v_S against sqrt(C11 / rho) in closed form (measured +0.05 %). Tolerance 3 %:
    three quoted fit errors (0.55 % each) and the weak-shock Mach excess of a Hertz
    chain, (alpha - 2) / 4 u_P / u_P* <= 1.25 % at the crystal's u_P* (the test
    leaves the sign of the front's lattice lag free)."""
    packing, _, a, _ = weak
    c = fcc_speed(packing.law, DELTA0, float(packing.mass[0]))
    assert a["v_S_err"] < 0.01 * c
    assert a["v_S"] == pytest.approx(c, rel=0.03)


def test_disk_masses_make_the_speed_check_fail(tmp_path):
    """The same crystal with disk masses pi R^2 (1.5 x the sphere's): its front runs
    sqrt(2/3) = 0.816 as fast, outside the 3 % of the sphere's c and inside its own."""
    packing, _, a, _ = shot(tmp_path, "disk", mass_model="disk")
    sphere_mass = 4.0 / 3.0 * math.pi * 0.5**3
    c_sphere = fcc_speed(packing.law, DELTA0, sphere_mass)
    assert abs(a["v_S"] / c_sphere - 1.0) > 0.15
    assert a["v_S"] == pytest.approx(fcc_speed(packing.law, DELTA0, float(packing.mass[0])),
                                     rel=0.03)


def test_the_hugoniot_of_the_crystal(weak):
    """Momentum: the normal-stress jump equals rho0 u v_S within three of its errors
    (measured 0.09 %, error 0.9 %). Mean stress: P_jump / sigma_jump = (C11 + 2 C12) /
    3 C11 = 0.668 within 3 % (measured 0.04 %; P_jump and sigma_jump to 0.7 % each),
    which the disks' 0.75 or a missing sigma_zz's 0.5 miss by 12 % and 25 %."""
    packing, _, a, _ = weak
    assert abs(a["momentum_residual"]) < 3.0 * a["momentum_residual_err"] < 0.05
    c11, c12, rho = fcc_constants(packing.law, DELTA0, float(packing.mass[0]))
    want = (c11 + 2.0 * c12) / (3.0 * c11)
    assert a["P_jump"] / a["sigma_jump"] == pytest.approx(want, rel=0.03)
    for wrong in ((c11 + c12) / (2.0 * c11), (c11 + c12) / (3.0 * c11)):
        assert abs(wrong / want - 1.0) > 0.1
    # the density is per volume: the fcc packing fraction pi / sqrt(18) at touching
    assert a["rho0"] == pytest.approx(rho, rel=0.01)


def test_the_energy_balance_holds_at_the_default_step(weak, tmp_path):
    """|W - dE| / W below 1e-4 at the default step (measured 3e-8); a step 60 x as long
    (still stable) breaks it (measured 3e-4), the guard's bound raised to let it run."""
    _, summary, _, _ = weak
    assert summary["energy_balance_error"] < 1e-4
    long = 60.0 * summary["dt"]
    _, bad, _, _ = shot(tmp_path, "long", **{"integration.dt": long,
                                               "integration.max_energy_error": 1.0})
    assert bad["energy_balance_error"] > 1e-4


def test_a_strong_shock_keeps_the_energy_and_momentum_balance(tmp_path):
    """u_P = 100 u_P*: the energy balance at the default step below 1e-4 (measured
    1.7e-6; 6e-7 at 5 u_P*, 1.7e-6 at 30) and the momentum jump rho0 u v_S within
    three of its errors (measured -1.3 %, error 1.9 %)."""
    _, summary, a, _ = shot(tmp_path, "strong", **{"piston.speed_ratio": 100.0})
    assert summary["energy_balance_error"] < 1e-4
    assert abs(a["momentum_residual"]) < 3.0 * a["momentum_residual_err"] < 0.1


def test_the_run_file_holds_the_3d_records(weak):
    """Profiles FIELDS_3D (the 2D fields and the new z ones); the density split by
    spherical caps holds the crystal's mass in every record (to round-off); the
    pressure is the trace over three; the fronts on a 1 x 1 y-z grid (a section of
    2.8 d: record.strips auto gives one column)."""
    packing, _, _, path = weak
    run = storage.read_run(path)
    assert set(run.profiles) == set(FIELDS_3D)
    assert set(FIELDS) <= set(FIELDS_3D)
    assert run.box.lz == packing.box.lz
    mass = total_mass(np.asarray(run.profiles["density"]), run.edges, run.box)
    np.testing.assert_allclose(mass, packing.mass.sum(), rtol=1e-12)
    p = np.asarray(run.profiles["pressure"])
    trace = sum(np.asarray(run.profiles[f"sigma_{a}{a}"]) for a in "xyz") / 3.0
    np.testing.assert_allclose(p, trace, rtol=1e-14, atol=1e-14 * np.abs(p).max())
    assert np.asarray(run.strips).shape == (len(run.series["step"]), 1, 1)


def test_a_grid_of_columns_sees_a_planar_front(tmp_path):
    """record.strips = 2 on the crystal: a 2 x 2 grid of y-z columns per record, each
    column's front that of the whole section (a planar shock in a crystal): their
    spread is below a hundredth of the bin width. The crystal is shifted by a/8 in y
    and z, off the columns' borders (a sphere on one moves between two columns by
    rounding, measured fronts 1.5 d apart: the check's failing input)."""
    a8 = (1.0 - DELTA0) * math.sqrt(2.0) / 8.0
    _, _, a, path = shot(tmp_path, "grid", shift=a8, **{"record.strips": 2})
    run = storage.read_run(path)
    strips = np.asarray(run.strips)
    assert strips.shape == (len(run.series["step"]), 2, 2)
    front = np.asarray(run.series["front"])
    assert np.abs(strips - front[:, None, None]).max() < 0.01
    assert a["roughness"] < 0.01
    _, _, on_borders, _ = shot(tmp_path, "borders", **{"record.strips": 2})
    assert on_borders["roughness"] > 0.01


class Stop(Exception):
    pass


def test_a_resumed_sphere_run_is_bit_identical(tmp_path):
    """Stop at a checkpoint after 60 records, resume in a new loop: every record and the
    final state equal an uninterrupted run's, bit for bit."""
    packing, path = write_fcc(tmp_path / "p.h5", nx=40, delta0=DELTA0, with_moduli=False)
    cfg = shock_cfg(path)
    full = PistonLoop(cfg, packing, make_plan(cfg, packing))
    full.start()
    full.run()
    ckpt = tmp_path / "run.ckpt"

    def stop_after(r, values):
        if r.recorder.n_records == 61:
            r.save_checkpoint(ckpt)
            raise Stop

    first = PistonLoop(cfg, packing, make_plan(cfg, packing))
    first.start()
    with pytest.raises(Stop):
        first.run(stop_after)
    resumed = PistonLoop(cfg, packing, make_plan(cfg, packing))
    resumed.restore_checkpoint(ckpt)
    resumed.run()
    a, b = full.recorder.arrays(), resumed.recorder.arrays()
    assert a.keys() == b.keys() and len(a["series/step"]) > 61
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    for name in ("pos", "vel", "force"):
        assert np.array_equal(getattr(full.vv.sys, name), getattr(resumed.vv.sys, name))


def test_cg_fields_and_a_short_z_period_are_refused(tmp_path):
    """analysis.fields: cg is computed for disks only; a z period below twice the
    neighbour cutoff (n = 1: 1.41 d against 2.2 d) would meet a pair through two
    images. The same crystal with bins' fields and n = 2 is planned and built."""
    packing = fcc_packing(nx=40, delta0=DELTA0, with_moduli=False)
    cfg = shock_cfg("p.h5", **{"analysis.fields": "cg"})
    with pytest.raises(InputError, match=r"analysis\.fields = cg"):
        make_plan(cfg, packing)
    make_plan(shock_cfg("p.h5"), packing)
    thin = fcc_packing(nx=40, n=1, delta0=DELTA0, with_moduli=False)
    thin.box = type(thin.box)(thin.box.x_lo, thin.box.x_hi, 2.0 * thin.box.ly, thin.box.lz)
    with pytest.raises(InputError, match="period Lz"):
        PistonLoop(shock_cfg("p.h5"), thin, make_plan(shock_cfg("p.h5"), thin))


def test_granshock_shock_and_analyze_on_a_sphere_packing_file(tmp_path):
    """The commands end to end: a config naming the packing file (``packing: PATH``),
    ``granshock shock`` writes the run, ``granshock analyze`` reads it again and
    finds what the shock's own analysis stored (the same v_S to the bit), with c0
    from the crystal's moduli: its [100] speed in closed form (1e-5, the moduli's
    central differences)."""
    from typer.testing import CliRunner

    from granshock_cli.cli import app

    packing, path = write_fcc(tmp_path / "fcc.h5", delta0=DELTA0)
    config = tmp_path / "shock_3d.yaml"
    config.write_text(f"packing: {path}\npiston:\n  speed_ratio: {RATIO}\n"
                      "analysis:\n  c0: moduli\ncheckpoint:\n  every: 0\n")
    run = tmp_path / "run.h5"
    runner = CliRunner()
    res = runner.invoke(app, ["shock", str(config), "-o", str(run), "--json", "--quiet"])
    assert res.exit_code == 0, res.output
    shot_summary = json.loads(res.stdout)
    res = runner.invoke(app, ["analyze", str(run), "--json", "--quiet"])
    assert res.exit_code == 0, res.output
    again = json.loads(res.stdout)
    assert again["v_S"] == shot_summary["v_S"]
    c = fcc_speed(packing.law, DELTA0, float(packing.mass[0]))
    assert again["c0"] == pytest.approx(c, rel=1e-5)
    assert again["mach"] == pytest.approx(1.0, abs=0.03)
    assert storage.read_run(run).box.lz == packing.box.lz
