"""The pieces of an import that are not the frames: the options in granshock's units,
a frame's time, when the moduli are measured, the 1D theory's numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import theory
from granshock_cli.errors import InputError
from granshock_cli.ingest import to_run
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.units import Units
from granshock_cli.md.contact import ContactLaw


def frame(time=None, step=400):
    return Frame(index=3, step=step, time=time, ids=np.arange(1, 3), types=np.ones(2, int),
                 pos=np.zeros((2, 2)), vel=np.zeros((2, 2)), radius=np.full(2, 0.5),
                 box_lo=np.zeros(2), box_hi=np.ones(2), periodic=np.array([False, True]))


def test_the_options_lengths_and_speed_go_to_granshock_units():
    units = Units("lj", length=2.0, time=4.0)  # a speed unit of 0.5
    got = to_run.scaled(to_run.Options(piston_speed=0.01, piston_layer=3.0, wall_layer=1.0,
                                       dt=0.005), units)
    assert (got.piston_speed, got.piston_layer, got.wall_layer) == (0.02, 1.5, 0.5)
    assert got.dt == 0.005  # the engine's, converted with the steps (frame_time)


def test_a_frame_time_is_its_own_else_its_step_times_dt():
    units = Units("lj", length=1.0, time=4.0)
    assert to_run.frame_time(frame(time=2.5), units, to_run.Options()) == 2.5
    assert to_run.frame_time(frame(), units, to_run.Options(dt=0.01)) == pytest.approx(1.0)
    with pytest.raises(InputError, match=r"frame 3 \(timestep 400\) has no time.*--dt"):
        to_run.frame_time(frame(), units, to_run.Options())


def test_auto_moduli_stop_at_their_memory_limit():
    """By dimension: a sphere's LU fills far more than a disk's (16 GB at 10^5)."""
    notes = []
    disks, spheres = to_run.MODULI_AUTO_ATOMS[2], to_run.MODULI_AUTO_ATOMS[3]
    assert to_run.wants_moduli("auto", disks, notes.append)
    assert not to_run.wants_moduli("auto", disks + 1, notes.append)
    assert len(notes) == 1 and "--moduli yes" in notes[0]
    assert spheres < disks and to_run.wants_moduli("auto", spheres, notes.append, 3)
    assert not to_run.wants_moduli("auto", spheres + 1, notes.append, 3)
    assert to_run.wants_moduli("auto", spheres + 1, notes.append, 2)
    assert len(notes) == 2 and "in 3D" in notes[1]
    assert to_run.wants_moduli("yes", 10**6, notes.append)
    assert not to_run.wants_moduli("no", 10, notes.append)
    with pytest.raises(InputError, match="--moduli sometimes: one of auto, yes, no"):
        to_run.wants_moduli("sometimes", 10, notes.append)


def test_the_theory_values_are_the_chains_of_mean_grains():
    law = ContactLaw(2.5, "hertz", 1.0)
    got = to_run.theory_values(law, "disk", 5e-3, 1e-3)
    r, m, eps = got["chain"]
    # hertz, disks of diameter 1: R = 1/2, m = pi/4, eps_ij = 4/3 sqrt(R/2)
    assert (r, m) == (0.5, pytest.approx(math.pi / 4)) and eps == pytest.approx(2.0 / 3.0)
    tk = {"alpha": 2.5, "R": r, "m": m, "eps": eps}
    assert got["c0_theory"] == pytest.approx(float(theory.sound_speed(1e-3, **tk)), rel=1e-15)
    assert got["u_star"] == pytest.approx(
        math.sqrt(1.5 * eps / m) * 1e-3**1.25, rel=1e-12)


def test_radii_from_the_data_file_reach_every_frame_with_each_frame_parsed_once(monkeypatch):
    """The committed LAMMPS fixture has no radius column: --data gives them. Each frame
    is read once (the first used to be parsed again after its radii were found), and
    every frame, the first included, carries the data file's radii."""
    from pathlib import Path

    from granshock_cli.ingest import lammps_dump

    data = Path(__file__).resolve().parents[2] / "data"
    calls = []
    body = lammps_dump._body
    monkeypatch.setattr(lammps_dump, "_body", lambda *a: calls.append(1) or body(*a))
    opts = to_run.Options(data=data / "lammps_piston_300.data")
    first, rest = to_run.frames_of(data / "lammps_piston_300.dump", opts, "lammps-dump")
    frames = [first, *rest]
    expected = to_run.data_radii(opts.data, first)
    assert len(calls) == len(frames) > 2
    assert all(np.array_equal(f.radius, expected) for f in frames)
    assert 0.4 < expected.min() < expected.max() < 0.75  # the packing's radius spread, in d
