"""The least-squares error rule: recovered parameters and honest errors on known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.fitting import linear_fit, nonlinear_fit, scale_factor


def fractions_within(z):
    z = np.abs(np.asarray(z))
    return [float(np.mean(z <= k)) for k in (1, 2)]


def test_scale_factor_rule():
    assert scale_factor(20.0, 10, weighted=True) == 2.0
    assert scale_factor(5.0, 10, weighted=True) == 1.0  # given errors are never shrunk
    assert scale_factor(5.0, 10, weighted=False) == 0.5
    assert scale_factor(0.0, 0, weighted=True) == 1.0  # exact fit: errors propagated
    assert math.isnan(scale_factor(0.0, 0, weighted=False))


def test_weighted_line_with_true_errors_covers_like_a_normal():
    """y = 1 + 2 x with sigma = 0.1 on 10 points, 400 seeds: with the true errors given,
    max(1, chi2/dof) leaves the errors at least as large as the truth, so the 1 / 2 sigma
    coverage of the slope is >= 68 / 95 % within the binomial spread (2.3 / 1.1 %),
    and not far above (the inflation only acts when chi2/dof > 1, about half the time)."""
    x = np.linspace(0.0, 1.0, 10)
    design = np.column_stack([np.ones_like(x), x])
    z = []
    for seed in range(400):
        y = 1.0 + 2.0 * x + 0.1 * np.random.default_rng(seed).normal(size=10)
        fit = linear_fit(design, y, np.full(10, 0.1))
        z.append((fit.params[1] - 2.0) / fit.err(1))
    w1, w2 = fractions_within(z)
    assert 0.66 <= w1 <= 0.85
    assert 0.94 <= w2 <= 0.995


def test_unweighted_line_errors_from_the_scatter():
    """Without errors the scale is chi2/dof: Student t with 8 dof, 1 sigma holds 65 %."""
    x = np.linspace(0.0, 1.0, 10)
    design = np.column_stack([np.ones_like(x), x])
    z = []
    for seed in range(400):
        y = 1.0 + 2.0 * x + 0.3 * np.random.default_rng(seed).normal(size=10)
        fit = linear_fit(design, y)
        z.append((fit.params[1] - 2.0) / fit.err(1))
    w1, w2 = fractions_within(z)
    assert 0.60 <= w1 <= 0.72
    assert 0.88 <= w2 <= 0.96


def test_exact_fit_propagates_the_given_errors():
    """Two points, two parameters: the intercept's error is the propagated one,
    sigma sqrt(x1^2 + x2^2)/|x2 - x1| for a line through (x1, y1), (x2, y2)."""
    fit = linear_fit([[1.0, 1.0], [1.0, 3.0]], [2.0, 4.0], [0.1, 0.1])
    assert fit.params == pytest.approx([1.0, 1.0])
    assert fit.err(0) == pytest.approx(0.1 * math.sqrt(10.0) / 2.0)
    assert math.isnan(linear_fit([[1.0, 1.0], [1.0, 3.0]], [2.0, 4.0]).err(0))


def test_nonlinear_fit_recovers_an_exponential_decay():
    """y = 3 exp(-0.7 t) with 2 % noise, 200 seeds: parameters within 2 sigma in >= 90 %."""
    t = np.linspace(0.0, 4.0, 15)
    z = []
    for seed in range(200):
        y = 3.0 * np.exp(-0.7 * t) * (1 + 0.02 * np.random.default_rng(seed).normal(size=15))
        fit = nonlinear_fit(lambda p, y=y: (y - p[0] * np.exp(-p[1] * t)) / (0.02 * y),
                            [1.0, 1.0], weighted=True)
        z.append((fit.params[1] - 0.7) / fit.err(1))
    _, w2 = fractions_within(z)
    assert w2 >= 0.9
    assert abs(np.median(z)) < 0.3
