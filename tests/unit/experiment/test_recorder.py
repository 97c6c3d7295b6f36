"""The recorder against states whose profiles, fronts and energies are known by hand."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.analysis.profiles import bin_edges
from granshock_cli.experiment.recorder import SERIES, Recorder
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.system import Box, System

U_P = 2e-3


def grid_state(moving_until):
    """Small grains (radius 0.3, no contacts) on a unit grid, x = 0.5 .. 19.5, 4 rows
    (one per y strip): rows moving at U_P up to ``moving_until[row]``, at rest beyond."""
    xs = np.arange(20) + 0.5
    pos = np.array([(x, row + 0.5) for row in range(4) for x in xs])
    vel = np.zeros_like(pos)
    for row, until in enumerate(moving_until):
        sel = (pos[:, 1] == row + 0.5) & (pos[:, 0] < until)
        vel[sel, 0] = U_P
    radius = np.full(len(pos), 0.3)
    system = System(pos, vel, radius, np.full(len(pos), 2.0), Box(0.0, 20.0, 4.0),
                    ContactLaw(), skin=0.1)
    vv = VelocityVerlet(system, 0.01, piston=Piston(0.0, U_P), step=123)
    return vv


def recorder():
    return Recorder(bin_edges(0.0, 20.0, 1.0), 4.0, U_P, n_strips=4)


def test_front_energies_and_profile_of_a_known_state():
    vv = grid_state([10, 10, 10, 10])
    rec = recorder()
    values = rec.record(vv, n_active=80)
    # u_x = U_P on bins centred 0.5 .. 9.5 and 0 from 10.5: half height midway
    assert values["front"] == pytest.approx(10.0, abs=1e-12)
    moving = 4 * 10
    assert values["kinetic_energy"] == pytest.approx(0.5 * 2.0 * U_P**2 * moving, rel=1e-14)
    assert values["elastic_energy"] == 0.0 and values["piston_force"] == 0.0
    assert values["time"] == pytest.approx(1.23)
    ux = rec.profiles["u_x"][0]
    assert np.allclose(ux[:10], U_P) and np.allclose(ux[10:], 0.0)
    assert np.allclose(rec.profiles["count"][0], 4.0)
    # every strip's front is at 10: no roughness
    assert np.allclose(rec.strips[0], 10.0)


def test_strip_fronts_see_a_rough_front():
    vv = grid_state([8, 10, 12, 14])
    rec = recorder()
    rec.record(vv, n_active=80)
    assert rec.strips[0] == pytest.approx([8.0, 10.0, 12.0, 14.0], abs=1e-12)
    # the strip-averaged profile: u/U_P = 1 (x < 8), then 3/4, 1/2, 1/4 on successive
    # pairs of bins; the last bin at half height (centre 11.5) is the front
    assert rec.series["front"][0] == pytest.approx(11.5, abs=1e-12)


def test_energy_balance_error_of_given_series():
    rec = recorder()
    rec.series.update({"work": [0.0, 10.0], "kinetic_energy": [0.0, 4.0],
                       "elastic_energy": [1.0, 5.0], "dissipated": [0.0, 1.5]})
    assert rec.energy_balance_error() == pytest.approx(abs(10.0 - 9.5) / 10.0)


def test_state_restores_every_series():
    vv = grid_state([10, 10, 10, 10])
    rec = recorder()
    rec.record(vv, 80)
    vv.step += 50
    rec.record(vv, 80)
    back = recorder()
    back.restore(rec.state())
    for k in SERIES:
        assert back.series[k] == rec.series[k], k
    assert np.array_equal(np.asarray(back.strips), np.asarray(rec.strips))
    assert back.n_records == 2
