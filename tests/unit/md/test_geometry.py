"""md/geometry.py: the minimum image in y."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.geometry import period, separation

LY = 10.0


@pytest.mark.parametrize(("yi", "yj", "want"), [(1.0, 2.5, -1.5), (0.5, 9.5, 1.0), (9.5, 0.5, -1.0),
                                                (3.0, 8.0, -5.0), (3.0, 8.1, 4.9)])
def test_minimum_image(yi, yj, want):
    """|dy| <= ly / 2 after the image; the x separation is never wrapped."""
    pos = np.array([[0.0, 0.0], [7.0, yj]])
    dx, dy = separation(period(LY), (2.0, yi), pos, 1)
    assert dx == -5.0
    assert dy == pytest.approx(want, abs=1e-14)


def test_drift_beyond_the_period():
    """Valid up to 1.5 ly: y that drifted past the period (between list builds)."""
    pos = np.array([[0.0, 0.0], [0.0, -0.3]])
    _, dy = separation(period(LY), (0.0, 10.4), pos, 1)
    assert dy == pytest.approx(0.7, abs=1e-14)
