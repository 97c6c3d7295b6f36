"""The recorder's coarse-grained fields (analysis.fields: cg): what it stores, and on a
real steady shock the stress jump, the w-scan and the analysis that reads them."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import api, storage
from granshock_cli.analysis.coarse import CG_FIELDS, cg_profiles
from granshock_cli.analysis.profiles import FIELDS
from granshock_cli.analysis.shock_analysis import state_profiles
from granshock_cli.errors import InputError
from granshock_cli.md.contact_table import contact_table
from tests.unit.experiment.test_recorder import grid_state, recorder


def test_recorder_stores_the_cg_fields_only_when_asked():
    """Without cg_width the profiles are the bins' (FIELDS); with it the CG fields too,
    equal to cg_profiles of the state averaged over the bins, and restored from a
    checkpoint's arrays. On the grid state (grains at rest and moving at U_P, no
    contacts) the CG momentum integrates to the grains' total (1e-14)."""
    vv = grid_state([10, 10, 10, 10])
    plain = recorder()
    plain.record(vv, n_active=80)
    assert set(plain.profiles) == set(FIELDS)
    rec = type(plain)(plain.edges, plain.ly, plain.u_p, plain.n_strips, cg_width=0.5)
    rec.record(vv, n_active=80)
    assert set(rec.profiles) == set(FIELDS) | set(CG_FIELDS)
    assert rec.profile_units == {**FIELDS, **CG_FIELDS}
    s = vv.sys
    direct = cg_profiles(rec.edges, s.pos, s.vel, s.mass, contact_table(s), rec.ly, s.box.x_lo,
                         s.box.x_hi, vv.piston.speed, 0.5, cells=True)
    for k in CG_FIELDS:
        np.testing.assert_array_equal(rec.profiles[k][0], direct[k], err_msg=k)
    dx = np.diff(rec.edges)
    total = np.sum(rec.profiles["cg_momentum_x"][0] * dx) * rec.ly
    assert total == pytest.approx(np.sum(s.mass * s.vel[:, 0]), rel=1e-14)
    back = type(plain)(plain.edges, plain.ly, plain.u_p, plain.n_strips, cg_width=0.5)
    back.restore(rec.state())
    for k in CG_FIELDS:
        np.testing.assert_array_equal(back.profiles[k][0], rec.profiles[k][0], err_msg=k)


# A steady shock in a compressed hexagonal crystal at its minimal height (3 rows, 200
# columns; delta0 = 1e-3, u_P = 10 u_P*, a dashpot above critical: a clean steady
# front, v_S steady), recorded with the CG fields at three kernel widths. The
# dynamics do not depend on the width: the runs differ only in their CG fields.
CRYSTAL = {"scene": {"kind": "hexagonal", "n_particles": 600, "aspect_ratio": 12.0},
           "target": {"delta0": 1e-3}, "piston": {"speed_ratio": 10.0},
           "dissipation": {"eta": 0.25}, "analysis": {"c0": "theory", "fields": "cg"},
           "checkpoint": {"every": 0}, "record": {"n_records": 80}}
WIDTHS = (0.25, 0.5, 1.0)


@pytest.fixture(scope="module")
def crystal_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cg_runs")
    out = {}
    for w in WIDTHS:
        cfg = {**CRYSTAL, "analysis": {**CRYSTAL["analysis"], "cg_width": w}}
        path = tmp / f"run_{w}.h5"
        out[w] = (path, api.shock(cfg, path, threads=1, cache_dir=tmp / "cache"))
    return out


def test_cg_stress_jump_across_a_steady_shock_is_rho0_vs_up(crystal_runs):
    """The CG normal-stress jump (contact + kinetic, shocked region against the same
    bins at record 0) equals rho0 v_S u_P within 2 % at every width (measured
    -0.2 to -0.5 %, each +-0.4 % from the records), and the run is steady."""
    for w, (_, s) in crystal_runs.items():
        assert s["fields"] == "cg" and s["cg_width"] == w
        assert s["steady"]
        assert s["sigma_jump"] == pytest.approx(s["sigma_jump_rh"], rel=0.02), w
        assert abs(s["momentum_residual"]) < 0.02


def test_cg_profiles_do_not_depend_on_the_kernel_width(crystal_runs):
    """The w-scan, 0.25 d to 1 d: the stress jump agrees to 1e-4 (measured 4e-5) and the
    shocked region's normal stress profile at the last record to 0.5 % of its jump
    (the plateau between piston exclusion and the front); V/V0 at w = 0.5 and 1 d
    agree with each other and with 1 - u_P/v_S to 5e-4 (measured 2e-4). At
    w = 0.25 d (cutoff 0.81 d, under the crystal's column spacing 0.87 d) the
    density resolves the columns and the region's mass aliases them: V/V0 is off by
    3e-3 (40 % of the compression), so the CG density needs w >= 0.5 d here."""
    jumps = {w: s["sigma_jump"] for w, (_, s) in crystal_runs.items()}
    assert max(jumps.values()) / min(jumps.values()) - 1 < 1e-4
    runs = {w: storage.read_run(p) for w, (p, _) in crystal_runs.items()}
    ref = runs[0.5]
    centres = 0.5 * (ref.edges[1:] + ref.edges[:-1])
    last = -1
    piston, front = ref.series["piston_position"][last], ref.series["front"][last]
    plateau = (centres > piston + 5.0) & (centres < front - 20.0)
    assert plateau.sum() >= 10
    base = ref.profiles["cg_sigma_xx"][0][plateau].mean()
    jump = ref.profiles["cg_sigma_xx"][last][plateau].mean() - base
    for w in (0.25, 1.0):
        diff = runs[w].profiles["cg_sigma_xx"][last][plateau] - ref.profiles["cg_sigma_xx"][
            last][plateau]
        assert np.abs(diff).max() < 5e-3 * jump, w
    s05, s1 = crystal_runs[0.5][1], crystal_runs[1.0][1]
    assert s05["V_over_V0"] == pytest.approx(s1["V_over_V0"], abs=5e-4)
    assert s1["V_over_V0"] == pytest.approx(s1["V_over_V0_jump"], abs=5e-4)


def test_the_analysis_reads_the_cg_fields_when_asked(crystal_runs):
    """analysis.fields: cg puts the CG stress and density into the shocked state, the
    Hugoniot point and so the sweep table the Dyakov test reads (sigma_jump,
    V_over_V0); fields: bins on the same file gives the bins' values, which differ;
    fields: cg on a run recorded without the CG fields is an error."""
    path, s_cg = crystal_runs[0.5]
    bins = api.analyze(path, ["analysis.fields=bins"])
    assert bins["fields"] == "bins"
    assert bins["v_S"] == pytest.approx(s_cg["v_S"], rel=1e-12)
    assert bins["sigma_jump"] != s_cg["sigma_jump"]
    assert bins["sigma_jump"] == pytest.approx(s_cg["sigma_jump"], rel=0.05)
    again = api.analyze(path, ["analysis.fields=cg"])
    assert again["sigma_jump"] == s_cg["sigma_jump"]
    run = storage.read_run(path)
    assert "cg_sigma_xx" in run.profiles
    with pytest.raises(InputError, match=r"analysis\.fields: cg"):
        state_profiles({k: v for k, v in run.profiles.items() if not k.startswith("cg_")},
                       "cg")
