"""Front roughness on strips whose spread is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.roughness import plateau, roughness_series


def test_roughness_of_strips_with_a_known_spread():
    """Fronts at c - d, c, c + d have a population standard deviation d sqrt(2/3)."""
    c = np.linspace(10.0, 60.0, 5)[:, None]
    d = np.array([0.0, 0.5, 1.0, 2.0, 4.0])[:, None]
    strips = c + d * np.array([-1.0, 0.0, 1.0])
    np.testing.assert_allclose(roughness_series(strips), d[:, 0] * math.sqrt(2 / 3),
                               atol=1e-12)


def test_roughness_of_gaussian_fronts():
    """400 strips scattered by s = 2.5 about a common front: each record's std has a
    relative error 1/sqrt(800) = 3.5 %, the plateau averages 100 records, 0.35 %;
    2 % is more than five standard errors."""
    rng = np.random.default_rng(2)
    strips = 50 + rng.normal(scale=2.5, size=(300, 400))
    assert plateau(roughness_series(strips), list(range(100, 300))) == pytest.approx(2.5,
                                                                                    rel=0.02)


def test_one_strip_has_no_roughness():
    assert np.all(roughness_series(np.full((7, 1), 30.0)) == 0)
    assert len(roughness_series(np.full((7, 1), 30.0))) == 7


def test_plateau_is_the_late_half_of_the_window():
    """Roughness grows then saturates: the second half of the window is what counts."""
    series = np.array([0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0])
    assert plateau(series, [2, 3, 4, 5, 6]) == pytest.approx(3.0)  # mean of records 4, 5, 6
    assert math.isnan(plateau(series, []))
