"""Exponent fits and the master-curve collapse on synthetic data with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from granshock_cli import theory
from granshock_cli.analysis.collapse import collapse, fit_ustar, power_law, strong_exponent


def test_power_law_recovers_exponent():
    rng = np.random.default_rng(0)
    x = np.geomspace(1e-5, 1e-2, 8)
    y = 3.0 * x**0.31 * (1 + 0.01 * rng.normal(size=8))
    fit = power_law(x, y)
    assert fit["exponent"] == pytest.approx(0.31, abs=3 * fit["exponent_err"] + 1e-3)
    assert fit["exponent_err"] < 0.01


def test_ustar_fit_recovers_the_scale():
    u_star = 3.3e-4
    u = u_star * np.geomspace(0.1, 300, 12)
    mach = theory.master_curve(u / u_star, delta0=1e-3)
    fit = fit_ustar(u, mach * (1 + 0.005 * np.random.default_rng(1).normal(size=12)), 2.5, 1e-3)
    assert fit["u_star"] == pytest.approx(u_star, rel=0.03)
    assert fit["residual"] < 0.01


def test_strong_exponent_with_separate_intercepts():
    groups = []
    for a, us in ((1.0, 1e-4), (2.0, 1e-3)):
        u = us * np.geomspace(10, 1000, 6)
        groups.append((u, a * u**0.2, us))
    assert strong_exponent(groups)["exponent"] == pytest.approx(0.2, abs=1e-9)


def test_collapse_of_synthetic_sweep_with_unusual_exponents():
    """Data made from the master curve with c0 ~ delta0^0.3 and u* ~ delta0^1.1
    (not the paper's values, so the fit cannot just return its priors)."""
    rng = np.random.default_rng(2)
    rows = []
    for d0 in (1e-5, 1e-4, 1e-3, 1e-2):
        c0 = 2.0 * d0**0.3
        us = 0.5 * d0**1.1
        for ratio in np.geomspace(0.2, 200, 10):
            m = theory.master_curve(ratio, delta0=d0) * (1 + 0.01 * rng.normal())
            rows.append({"delta0_group": d0, "delta0": d0, "piston_speed": ratio * us,
                         "v_S": m * c0, "v_S_err": 0.01 * m * c0, "c0": c0, "c0_err": 0.01 * c0,
                         "rho0": 0.84, "P0": d0**1.5, "rho_S": 0.86, "P_S": 2 * d0**1.5})
    out = collapse(pd.DataFrame(rows), 2.5)
    assert out["c0_exponent"] == pytest.approx(0.3, abs=0.01)
    assert out["ustar_exponent"] == pytest.approx(1.1, abs=0.03)
    # the theory curve's local slope at u/u* in [10, 200] is 0.17-0.19, tending to 1/5
    assert 0.15 < out["strong_exponent"] < 0.2
    assert out["collapse_residual"] < 0.02
    assert out["dyakov_stable"]
    assert set(out["per_delta0"]) == {"1e-05", "0.0001", "0.001", "0.01"}
