"""Tests of granshock_cli.theory.hugoniot: Hugoniot, Rayleigh line, Dyakov (Sec. III.D-E).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import M, R

# A linear Us-up Hugoniot v_S = C + S u_P, the reference case worked out by hand below.
C, S, RHO0, P0 = 1.3, 1.6, 2.0, 0.4


def test_hugoniot_points_close_the_jump_conditions():
    # In the front's frame mass and momentum fluxes are continuous:
    # rho0 v = rho (v - u) and P0 + rho0 v^2 = P + rho (v - u)^2, rho = 1/V.  Each side
    # is a sum of positive terms: round-off, 1e-14.
    u = np.linspace(1e-3, 2.0, 201)
    v = C + S * u
    hs = th.hugoniot(u, v, RHO0, P0)
    rho = 1 / hs.volume
    np.testing.assert_allclose(rho * (v - u), RHO0 * v, rtol=1e-14)
    np.testing.assert_allclose(hs.pressure + rho * (v - u) ** 2, P0 + RHO0 * v**2, rtol=1e-14)
    np.testing.assert_allclose(hs.volume_ratio, hs.volume * RHO0, rtol=1e-15)
    # Rayleigh slope from its definition (cancellation ~1e-16/u_min -> 1e-12 bound)
    j2 = (hs.pressure - P0) / (1 / RHO0 - hs.volume)
    np.testing.assert_allclose(th.rayleigh_slope(u, v, RHO0), j2, rtol=1e-12)
    # broadcasting over a column of states and a row of initial pressures
    assert th.hugoniot(u[:, None], v[:, None], 1.0, np.array([0.0, 1e-3])).pressure.shape == (
        201,
        2,
    )


def test_dyakov_parameter_of_a_linear_us_up_by_hand():
    # By hand: dV/du = -V0 C/v^2, dP/du = rho0 (C + 2 S u), j^2 = rho0^2 v^2, hence
    # j^2 dV/dP = -C/(C + 2 S u): in (-1, 0), -> -1 as u -> 0.
    u = np.linspace(1e-3, 2.0, 2001)
    v = C + S * u
    exact = -C / (C + 2 * S * u)
    # chain rule: np.gradient is exact for linear v_S(u_P), up to its round-off
    # eps |v_S|/du ~ 1e-16 * 4.5/1e-3 ~ 5e-13 on the slope s -> 1e-10 relative on L
    np.testing.assert_allclose(th.dyakov_parameter(u, v, RHO0, P0), exact, rtol=1e-10)
    # direct differentiation of the sampled Hugoniot: second-order in du = 1e-3, V(P)
    # curvature O(1) -> ~1e-6 relative, 2e-5 allowed (one-sided end points)
    np.testing.assert_allclose(
        th.dyakov_parameter(u, v, RHO0, P0, method="direct"), exact, rtol=2e-5
    )
    for bad in ((u[:2], v[:2]), (u[::-1], v)):
        with pytest.raises(ValueError):
            th.dyakov_parameter(*bad)
    with pytest.raises(ValueError):
        th.dyakov_parameter(u, v, method="spline")


def test_dyakov_stability_says_yes_and_no():
    u = np.linspace(1e-3, 2.0, 2001)
    v = C + S * u
    # stable: L in (-1, 0) by hand (above) and 1 + 2 M_S > 1 for any positive c_S
    res = th.dyakov_stability(u, v, RHO0, P0, c_behind=0.9 * v)
    assert np.all(res.stable)
    assert np.all(res.lower == -1.0) and np.all(res.upper > 1.0)
    # splitting: v = C - S u gives L = -C/(C - 2 S u) < -1 for 0 < 2 S u < C
    u2 = np.linspace(1e-3, 0.3, 301)
    split = th.dyakov_stability(u2, C - S * u2, RHO0, P0, c_behind=np.ones_like(u2))
    assert not np.any(split.stable) and np.all(split.parameter < split.lower)
    # corrugation: the same Hugoniot past 2 S u = C has L = C/(2 S u - C) > 5, while
    # M_S = (v - u)/c_S = C - (1 + S) u < 0.3 keeps 1 + 2 M_S < 1.6 (v > u needs
    # u < C/(1 + S) = 0.5)
    u3 = np.linspace(0.42, 0.48, 61)
    corr = th.dyakov_stability(u3, C - S * u3, RHO0, P0, c_behind=np.ones_like(u3))
    assert np.all(corr.parameter > corr.lower) and np.all(corr.parameter > corr.upper)
    assert not np.any(corr.stable)
    with pytest.raises(ValueError):
        th.dyakov_stability(u, v)  # neither c_behind nor delta0


@pytest.mark.parametrize("d0", [0.0, 2e-3])
def test_dyakov_on_theory_hugoniot(d0):
    # The 1D theory (exact density) has L = -(secant/tangent slope of the force law) and,
    # with no thermal pressure, L = -M_S^2.  Sample v_S(u_P) finely on a log grid
    # (ratio 1.002: second-order gradient error ~1e-6), compare the numerical L.
    kw = {"exact_density": True}
    u = np.geomspace(1e-5, 1e-2, 3001)
    v = th.shock_speed(u, d0, **kw)
    ds = th.shocked_overlap(u, d0, **kw)
    theory = th.dyakov_parameter_theory(ds, d0)
    rho0 = M / (2 * R - d0)
    res = th.dyakov_stability(u, v, rho0, 0.0, delta0=d0)
    np.testing.assert_allclose(res.parameter, theory, rtol=1e-5)
    # M_S from the lab-frame sound speed at delta_S: M_S^2 = -L (round-off plus the
    # delta_S reconstruction from u_P, v_S: 1e-10)
    np.testing.assert_allclose(res.mach_behind**2, -theory, rtol=1e-10)
    assert np.all(res.stable)
    # the closed form lies in (-1, 0] and tends to -1 for weak shocks
    assert np.all((theory > -1) & (theory <= 0))
    if d0 == 0.0:
        # -1/(alpha - 1) at the sonic vacuum, by hand
        np.testing.assert_allclose(theory, -1 / 1.5, rtol=1e-14)
    else:
        assert th.dyakov_parameter_theory(d0 * (1 + 1e-8), d0) == pytest.approx(-1, rel=1e-7)
