"""Least squares with one error convention, shared by every fit across runs.

The covariance of the parameters is (J^T W J)^-1 times a scale factor:

* with an error for every point (weights 1/sigma^2): the scale is
  max(1, chi2/dof), the Particle Data Group's rule. The given errors are
  trusted, and inflated when the scatter says they are too small (a model
  that does not fit, or errors that miss a source); with dof = 0 (as many
  parameters as points) they are propagated as they are;
* without errors (unit weights): the scale is chi2/dof, the errors come from
  the scatter alone, and with dof = 0 there is no error (nan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Fit:
    """A least-squares fit: parameters, covariance (scaled as above), chi2, dof."""

    params: np.ndarray
    cov: np.ndarray
    chi2: float
    dof: int
    weighted: bool

    def err(self, i: int) -> float:
        v = float(self.cov[i, i])
        return math.sqrt(v) if v >= 0 else math.nan

    @property
    def chi2_dof(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else math.nan


def usable_sigma(sigma, n: int) -> np.ndarray | None:
    """sigma as an array if every point has a finite positive error, else None."""
    if sigma is None:
        return None
    s = np.broadcast_to(np.asarray(sigma, float), (n,))
    return s.copy() if np.all(np.isfinite(s) & (s > 0)) else None


def scale_factor(chi2: float, dof: int, weighted: bool) -> float:
    if dof <= 0:
        return 1.0 if weighted else math.nan
    return max(1.0, chi2 / dof) if weighted else chi2 / dof


def linear_fit(design, y, sigma=None) -> Fit:
    """y = design @ p by (weighted) least squares. design (n, k); y, sigma (n,)."""
    a = np.asarray(design, float)
    y = np.asarray(y, float)
    n, k = a.shape
    if n < k:
        raise ValueError(f"{n} points for {k} parameters")
    s = usable_sigma(sigma, n)
    w = 1.0 / s if s is not None else np.ones(n)
    aw, yw = a * w[:, None], y * w
    coef, *_ = np.linalg.lstsq(aw, yw, rcond=None)
    res = yw - aw @ coef
    chi2 = float(res @ res)
    cov = np.linalg.pinv(aw.T @ aw) * scale_factor(chi2, n - k, s is not None)
    return Fit(coef, cov, chi2, n - k, s is not None)


def nonlinear_fit(residuals, p0, *, weighted: bool, bounds=(-np.inf, np.inf)) -> Fit:
    """Minimise sum(residuals(p)^2); residuals already divided by sigma if ``weighted``.

    The covariance is the Gauss-Newton one at the minimum, (J^T J)^-1, scaled
    by the module's rule.
    """
    from scipy.optimize import least_squares  # lazily: ~0.3 s a command need not pay

    sol = least_squares(residuals, np.asarray(p0, float), bounds=bounds, jac="3-point",
                        x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    jac = np.atleast_2d(sol.jac)
    chi2 = float(sol.fun @ sol.fun)
    dof = len(sol.fun) - len(sol.x)
    cov = np.linalg.pinv(jac.T @ jac) * scale_factor(chi2, dof, weighted)
    return Fit(np.asarray(sol.x, float), cov, chi2, dof, weighted)
