"""Means of correlated series and their honest standard errors.

Successive records of one run are not independent: the shocked region at
record k holds mostly the grains it held at record k - 1, so per-record
averages have lag-1 correlations of 0.6-0.98 on real runs, and std / sqrt(n)
is several times too small. The error here divides by the effective number
of independent records n / tau, with the integrated autocorrelation time tau
taken as the larger of two estimates:

* AR(1): tau = (1 + r) / (1 - r) from the lag-1 correlation r, corrected for
  its small-sample bias (r is low by ~(1 + 3 r) / n for a series of n,
  Marriott and Pope 1954): the best-calibrated of the estimators tried on AR(1)
  series (docs/analysis.md);
* blocking (Flyvbjerg and Petersen): the largest standard error of block
  means over block sizes 1, 2, 4, ... with at least 4 blocks, which catches
  correlations that are not AR(1) (slow drifts, several time scales).

The variance of the mean is s^2 tau / (n - tau) (the sample variance s^2 of
a correlated series is low by the factor (1 - tau / n)); tau is capped at
n / 2, so at least two independent records are assumed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_R = 0.99  # lag-1 correlation cap: tau <= 199


@dataclass(frozen=True)
class MeanError:
    """A series' mean, its standard error and the correlation time behind it."""

    mean: float
    err: float  # NaN with fewer than 2 values
    tau: float  # integrated autocorrelation time [records]
    n: int

    @property
    def n_eff(self) -> float:
        return self.n / self.tau if self.tau > 0 else math.nan


def ar1_tau(x: np.ndarray) -> float:
    """tau = (1 + r) / (1 - r) from the bias-corrected lag-1 correlation (r >= 0)."""
    n = len(x)
    d = x - x.mean()
    ss = float(d @ d)
    if n < 3 or ss == 0.0:
        return 1.0
    r = float(d[:-1] @ d[1:]) / ss
    r = min(max(r + (1.0 + 3.0 * r) / n, 0.0), MAX_R)
    return (1.0 + r) / (1.0 - r)


def blocking_error(x: np.ndarray) -> float:
    """Largest standard error of block means over block sizes 1, 2, 4, ... (>= 4 blocks)."""
    n = len(x)
    best = 0.0
    b = 1
    while n // b >= 4:
        m = n // b
        y = x[: m * b].reshape(m, b).mean(axis=1)
        best = max(best, float(y.std(ddof=1)) / math.sqrt(m))
        b *= 2
    return best


def correlation_time(x: np.ndarray) -> float:
    """tau of a finite series of >= 2 values (module docstring), capped at n / 2."""
    n = len(x)
    s2 = float(np.mean((x - x.mean()) ** 2))
    if s2 == 0.0:
        return 1.0
    tau = min(ar1_tau(x), 0.5 * n)
    block = blocking_error(x)
    if block > 0.0:
        # the blocking error as a correlation time: err^2 = s2 tau / (n - tau)
        tau = max(tau, min(n * block**2 / (s2 + block**2), 0.5 * n))
    return tau


def mean_error(values, weights=None) -> MeanError:
    """Mean and standard error of a correlated series (module docstring). NaN values
    are dropped; the error is NaN for fewer than two values, 0 for a constant series.

    weights (optional, >= 0, same length): a weighted mean sum(w x) / sum(w), e.g.
    records weighted by the size of the region they average. Its error uses Kish's
    effective number n_w = (sum w)^2 / sum w^2 in place of n, the weighted variance,
    and the correlation time of the unweighted series (capped at n_w / 2); equal
    weights give the unweighted error.
    """
    x = np.asarray(values, float)
    w = np.ones_like(x) if weights is None else np.asarray(weights, float)
    keep = np.isfinite(x) & np.isfinite(w) & (w > 0)
    x, w = x[keep], w[keep]
    n = len(x)
    if n == 0:
        return MeanError(math.nan, math.nan, math.nan, 0)
    mean = float(np.sum(w * x) / np.sum(w))
    if n < 2:
        return MeanError(mean, math.nan, math.nan, n)
    s2 = float(np.sum(w * (x - mean) ** 2) / np.sum(w))
    if s2 == 0.0:
        return MeanError(mean, 0.0, 1.0, n)
    n_w = float(np.sum(w) ** 2 / np.sum(w * w))
    tau = min(correlation_time(x), 0.5 * n_w)
    return MeanError(mean, math.sqrt(s2 * tau / (n_w - tau)), tau, n)
