"""Means of correlated series: errors against the scatter of the mean over trials."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.stats import ar1_tau, blocking_error, mean_error

from .synthetic import ar1


def test_degenerate_series():
    assert mean_error([]).n == 0 and math.isnan(mean_error([]).mean)
    one = mean_error([3.0])
    assert one.mean == 3.0 and math.isnan(one.err)  # one record: no spread to see
    const = mean_error(np.full(50, 2.5))
    assert const.mean == 2.5 and const.err == 0.0 and const.tau == 1.0
    with_nan = mean_error([1.0, np.nan, 3.0, np.inf])
    assert with_nan.n == 2 and with_nan.mean == 2.0


def test_correlation_time_of_a_long_ar1_series():
    """tau = (1 + r) / (1 - r) = 19 for r = 0.9; 20000 values estimate r to ~0.003,
    tau to ~3 %, so 10 %."""
    x = ar1(20000, 1.0, 0.9, np.random.default_rng(3))
    assert ar1_tau(x) == pytest.approx(19.0, rel=0.1)
    assert mean_error(x).tau == pytest.approx(19.0, rel=0.1)
    assert ar1_tau(ar1(20000, 1.0, 0.0, np.random.default_rng(4))) == pytest.approx(1.0,
                                                                                     abs=0.05)


def test_blocking_sees_correlation_in_blocks():
    """Values repeated in runs of 16: the block means of 16 are the independent values,
    so the blocking error is their sigma / sqrt(m), four times the naive error."""
    rng = np.random.default_rng(5)
    base = rng.normal(size=64)
    x = np.repeat(base, 16)
    naive = x.std(ddof=1) / math.sqrt(len(x))
    assert blocking_error(x) >= base.std(ddof=1) / math.sqrt(64) * 0.99
    assert blocking_error(x) > 3.5 * naive
    assert mean_error(x).err >= 0.99 * blocking_error(x)


@pytest.mark.parametrize(("rho", "n", "min_2sigma"), [(0.0, 200, 0.92), (0.6, 200, 0.9),
                                                       (0.9, 200, 0.88), (0.9, 50, 0.78)])
def test_error_covers_the_true_mean(rho, n, min_2sigma):
    """AR(1) series about 0: the fraction of 300 trials with |mean| <= 2 err. Measured
    over 2000 trials: 0.97, 0.95, 0.94, 0.86 (n = 50, r = 0.9: ten independent records
    and a t-distributed error). 300 trials have a binomial spread of 1.3-2 %: the
    bounds are ~3 of those below. Not inflated: a 1-sigma rate below 0.8 (measured
    0.72 for white noise; an error 2x too large would give 0.95)."""
    rng = np.random.default_rng(10 + n)
    hits, hits1 = 0, 0
    for _ in range(300):
        x = ar1(n, 1.0, rho, rng)
        m = mean_error(x)
        hits += abs(m.mean) <= 2 * m.err
        hits1 += abs(m.mean) <= m.err
    assert hits / 300 >= min_2sigma
    assert hits1 / 300 <= 0.8


def test_weighted_mean_and_equal_weights():
    x = np.array([1.0, 2.0, 4.0, 3.0, 5.0, 2.5])
    w = np.array([1.0, 3.0, 0.0, 2.0, 2.0, 1.0])
    m = mean_error(x, w)
    assert m.mean == pytest.approx(np.sum(w * x) / w.sum(), rel=1e-15)
    assert m.n == 5  # a zero weight drops the value
    equal = mean_error(x, np.full(6, 7.0))
    plain = mean_error(x)
    assert (equal.mean, equal.err, equal.tau) == pytest.approx((plain.mean, plain.err, plain.tau))


def test_weighted_error_covers_the_true_mean():
    """Records weighted as the shocked region grows (weights 1 .. 100 linearly) over
    AR(1) noise, r = 0.9, 200 records: the 2-sigma coverage over 300 trials (measured
    0.94 over 2000)."""
    rng = np.random.default_rng(12)
    w = np.linspace(1.0, 100.0, 200)
    hits = 0
    for _ in range(300):
        m = mean_error(ar1(200, 1.0, 0.9, rng), w)
        hits += abs(m.mean) <= 2 * m.err
    assert hits / 300 >= 0.88
