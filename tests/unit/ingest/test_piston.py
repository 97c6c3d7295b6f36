"""The piston and far-wall groups of an imported run, and the piston's speed from its
track: layers and types against the grains picked by hand, the errors naming the
option or the frame."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.piston import PistonTrack, group


def frame():
    # centres at x = 0.5 ... 9.5, radii 0.5 but the first (0.4): the low-x end is min(x - R)
    x = np.arange(10) + 0.5
    radius = np.full(10, 0.5)
    radius[0] = 0.4
    types = np.array([2, 2, 1, 1, 1, 1, 1, 1, 3, 3])
    return Frame(index=0, step=0, time=0.0, ids=np.arange(1, 11), types=types,
                 pos=np.c_[x, np.zeros(10)], vel=np.zeros((10, 2)), radius=radius,
                 box_lo=np.array([0.0, 0.0]), box_hi=np.array([10.0, 4.0]),
                 periodic=np.array([False, True]))


def test_a_layer_is_the_centres_within_w_of_each_end():
    f = frame()
    low = group(f, layer=1.5, type_id=None, side="low", option="--piston")
    # low end min(x - R) = 0.1: centres below 1.6 are 0.5 and 1.5
    assert np.flatnonzero(low).tolist() == [0, 1]
    high = group(f, layer=1.2, type_id=None, side="high", option="--wall")
    # high end max(x + R) = 10: centres above 8.8 are 9.5 only
    assert np.flatnonzero(high).tolist() == [9]


def test_a_type_is_its_atoms_and_neither_option_is_nobody():
    f = frame()
    assert np.flatnonzero(group(f, layer=None, type_id=3, side="high",
                                option="--wall")).tolist() == [8, 9]
    assert not group(f, layer=None, type_id=None, side="high", option="--wall").any()


@pytest.mark.parametrize(("kw", "named"), [
    ({"layer": 1.0, "type_id": 2}, "--piston-layer and --piston-type: give one"),
    ({"layer": None, "type_id": 7}, r"--piston-type 7: no atom of that type .*types: 1, 2, 3"),
    ({"layer": 0.05, "type_id": None}, "--piston-layer 0.05: no grain centre"),
    ({"layer": -1.0, "type_id": None}, "--piston-layer -1: must be a positive width"),
    ({"layer": 100.0, "type_id": None}, "every atom is in it"),
])
def test_groups_that_cannot_be(kw, named):
    with pytest.raises(InputError, match=named):
        group(frame(), side="low", option="--piston", **kw)


def test_the_speed_is_the_track_of_the_mean_x():
    track = PistonTrack(x0=1.0, t0=2.0)
    track.update(1, 100, 4.0, 1.0 + 2.0 * 3e-3)
    assert track.speed == pytest.approx(3e-3, rel=1e-12) and track.measured == track.speed
    track.update(2, 200, 10.0, 1.0 + 8.0 * 3e-3)  # on the line: accepted
    assert track.position(10.0) == pytest.approx(1.024, rel=1e-15)
    with pytest.raises(InputError, match=r"frame 3 \(timestep 300\).*constant speed"):
        track.update(3, 300, 12.0, 1.0 + 10.0 * 3e-3 * 1.01)


def test_a_piston_that_does_not_move_is_named_at_its_frame():
    track = PistonTrack(x0=1.0, t0=0.0)
    with pytest.raises(InputError, match=r"frame 1 \(timestep 50\).*has not moved"):
        track.update(1, 50, 1.0, 1.0)
    with pytest.raises(InputError, match="towards -x"):
        PistonTrack(x0=1.0, t0=0.0).update(1, 50, 1.0, 0.9)


def test_a_stated_speed_must_be_the_frames_own():
    track = PistonTrack(x0=0.0, t0=0.0, stated=2.01e-3)  # within 1 %: the stated one is used
    track.update(1, 10, 1.0, 2e-3)
    assert track.speed == 2.01e-3 and track.measured == pytest.approx(2e-3, rel=1e-15)
    with pytest.raises(InputError, match=r"--piston-speed: 0\.003 d/t stated"):
        PistonTrack(x0=0.0, t0=0.0, stated=3e-3).update(1, 10, 1.0, 2e-3)
