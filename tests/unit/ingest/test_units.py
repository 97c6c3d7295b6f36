"""Engine units to granshock's: LJ lengths in d, times in d sqrt(rho/E*), against the
conversion written out by hand; the options each system refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.units import units_of


def frame(radius, time=None):
    n = len(radius)
    return Frame(index=0, step=10, time=time, ids=np.arange(1, n + 1),
                 types=np.ones(n, dtype=np.int64), pos=np.c_[np.arange(n) * 3.0, np.ones(n)],
                 vel=np.c_[np.full(n, 0.6), np.zeros(n)], radius=np.asarray(radius, float),
                 box_lo=np.array([-3.0, 0.0]), box_hi=np.array([30.0, 6.0]),
                 periodic=np.array([False, True]))


def test_lj_lengths_are_in_mean_diameters_and_times_in_d_sqrt_rho_over_e():
    radius = [1.0, 1.5, 2.0, 1.5]  # mean diameter 3 sigma
    units = units_of("lj", np.array(radius), modulus=8.0, density=2.0)
    t_unit = 3.0 * math.sqrt(2.0 / 8.0)  # d sqrt(rho/E*) = 1.5 tau
    assert (units.length, units.time) == (3.0, pytest.approx(t_unit, rel=1e-15))
    got = units.frame(frame(radius, time=4.5))
    np.testing.assert_allclose(got.pos[:, 0], np.arange(4) * 1.0, rtol=1e-15)
    np.testing.assert_allclose(got.radius, np.array(radius) / 3.0, rtol=1e-15)
    # 0.6 sigma/tau = 0.6 / (3 / 1.5) d/t
    np.testing.assert_allclose(got.vel[:, 0], 0.3, rtol=1e-15)
    assert got.time == pytest.approx(4.5 / 1.5, rel=1e-15)
    np.testing.assert_allclose(got.box_hi, [10.0, 2.0], rtol=1e-15)


def test_a_stated_length_unit_wins_over_the_mean_diameter():
    units = units_of("lj", np.array([1.0, 2.0]), modulus=1.0, density=1.0, length=2.0)
    assert units.length == 2.0 and units.time == 2.0


def test_granshock_units_convert_nothing():
    units = units_of("granshock", np.array([0.4, 0.6]))
    f = frame([0.4, 0.6], time=2.0)
    assert units.frame(f) is f and units.velocity == 1.0


@pytest.mark.parametrize(("system", "kw", "named"), [
    ("lj", {"density": 1.0}, "--modulus"),
    ("lj", {"modulus": 1.0}, "--density"),
    ("lj", {"modulus": -1.0, "density": 1.0}, "--modulus -1"),
    ("granshock", {"modulus": 1.0}, "--modulus 1: only with --units lj"),
    ("granshock", {"length": 2.0}, "--length-unit 2"),
    ("real", {}, "--units real"),
])
def test_what_each_system_refuses(system, kw, named):
    with pytest.raises(InputError, match=named):
        units_of(system, np.array([0.5]), **kw)
