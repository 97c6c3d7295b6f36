"""Tests of granshock_cli.theory.potential: W(delta, v_S), its derivatives, eta_c (App. B).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, M, R


def test_potential_matches_printed_field():
    d0, v = 2e-3, 0.3
    delta = np.array([3e-3, 1e-2, 5e-2])
    a = 2.5
    printed = (
        12 * EPS / (M * a) * (delta**a - d0**a)
        - 1.5 * v**2 / R**2 * (delta - d0) ** 2
        - 12 * EPS / M * d0 ** (a - 1) * (delta - d0)
    )
    # moderate cancellation in the printed form: a few 1e-14 relative
    np.testing.assert_allclose(th.effective_potential(delta, v, d0), printed, rtol=1e-12)
    # W(delta0) = W'(delta0) = 0 exactly (both are written as multiples of delta - delta0)
    assert th.effective_potential(d0, v, d0) == 0.0
    assert th.effective_potential_derivative(d0, v, d0) == 0.0
    # W''(delta0) = 3 (c0^2 - v^2)/R^2 with the paper's condition
    # c0^2 = 4R^2 (a-1) eps/m delta0^(a-2) (App. B), written out here: round-off
    c0_sq = 4 * R**2 * (a - 1) * EPS / M * d0 ** (a - 2)
    assert th.effective_potential_curvature(d0, v, d0) == pytest.approx(
        3 * (c0_sq - v**2) / R**2, rel=1e-13
    )


@pytest.mark.parametrize("exact", [False, True])
def test_derivatives_are_finite_differences_of_w(exact):
    # Centred differences of the code's own W, including delta < 0 where the contacts
    # open (no tension: W is then a parabola).  Step 1e-6 of the scale: truncation
    # ~1e-12, round-off ~1e-16/1e-6 = 1e-10 relative to W's terms; 1e-6 allowed.
    d0, v = 2e-3, 0.3
    kw = {"exact_density": exact}
    delta = np.array([-1e-3, 1e-3, 3e-3, 1e-2, 5e-2])
    step = 1e-6 * np.maximum(np.abs(delta), d0)
    w, dw = th.effective_potential, th.effective_potential_derivative
    fd1 = (w(delta + step, v, d0, **kw) - w(delta - step, v, d0, **kw)) / (2 * step)
    np.testing.assert_allclose(dw(delta, v, d0, **kw), fd1, rtol=1e-6)
    fd2 = (dw(delta + step, v, d0, **kw) - dw(delta - step, v, d0, **kw)) / (2 * step)
    np.testing.assert_allclose(th.effective_potential_curvature(delta, v, d0, **kw), fd2, rtol=1e-6)


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_minimum_of_potential_is_the_shock_relation(d0, exact):
    # App. B: dW/ddelta = 0 at delta_S reproduces Sec. IV's jump-condition result.
    ds = np.array([1.5e-3, 4e-3, 3e-2, 0.2])
    ds = ds[ds > d0]
    kw = {"exact_density": exact}
    v = th.shock_speed_from_overlap(ds, d0, **kw)
    # dW/ddelta vanishes at delta_S relative to its two (equal) terms, 12 eps/m h D:
    # round-off, 1e-13
    scale = 12 * EPS / M * (ds - d0) * (ds**1.5 - d0**1.5) / (ds - d0)
    assert np.all(np.abs(th.effective_potential_derivative(ds, v, d0, **kw)) < 1e-13 * scale)
    # and it is a minimum, with the curvature given by shock_curvature's tangent-minus-
    # secant form (1e-10: the general curvature cancels to ~1e-14 for the weakest case)
    curv = th.effective_potential_curvature(ds, v, d0, **kw)
    assert np.all(curv > 0)
    np.testing.assert_allclose(curv, th.shock_curvature(ds, d0), rtol=1e-10)
    # the Sec. IV inverse recovers delta_S (well conditioned here: jumps >= 0.5 delta0)
    np.testing.assert_allclose(th.overlap_from_shock_speed(v, d0, **kw), ds, rtol=1e-12)


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_critical_viscosity_is_where_the_linearised_profile_stops_ringing(d0, exact):
    # About delta_S the profile obeys z'' = -W'' z - 12 eta z'.  W'' here is a centred
    # difference of W' at delta_S (step 1e-6 of the jump: relative error ~1e-8); the
    # eigenvalues of [[0, 1], [-W'', -12 eta]] must be complex just below eta_c and real
    # just above (1e-4 away: far beyond the 1e-8 error in W'').
    kw = {"exact_density": exact}
    v = 1.3 * float(th.sound_speed(d0, **kw)) if d0 > 0 else 0.3
    ds = float(th.overlap_from_shock_speed(v, d0, **kw))
    step = 1e-6 * (ds - d0)
    dw = th.effective_potential_derivative
    w2 = (dw(ds + step, v, d0, **kw) - dw(ds - step, v, d0, **kw)) / (2 * step)
    eta_c = float(th.critical_viscosity(v, d0, **kw))
    for factor, ringing in ((1 - 1e-4, True), (1 + 1e-4, False)):
        eta = factor * eta_c
        lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-w2, -12 * eta]]))
        assert (abs(lam[0].imag) > 0) == ringing


@pytest.mark.parametrize("alpha", [2.0, 2.5, 3.0])
def test_curvature_of_open_contacts_is_the_kinetic_term_alone(alpha):
    # delta < 0: no contact force, so W'' = -3 v^2/R^2 exactly (the harmonic case was
    # once 12 eps/m - 3 v^2/R^2, from 0.0**0.0 = 1); it is also the finite difference
    # of W' there.  At delta = 0 W'' is the compression side: 3 (c0^2 - v^2)/R^2 with
    # the code's c0 at delta0 = 0 (2R sqrt(eps/m) for alpha = 2, 0 above).  Exact
    # arithmetic on both sides but the square root of c0: round-off, 1e-14.
    v, d0 = 0.3, 0.0
    kinetic = -3 * v**2 / R**2
    delta = np.array([-1e-2, -1e-6])
    curv = th.effective_potential_curvature(delta, v, d0, alpha=alpha)
    np.testing.assert_array_equal(curv, kinetic)
    step = 1e-9
    dw = th.effective_potential_derivative
    fd2 = (dw(delta + step, v, d0, alpha=alpha) - dw(delta - step, v, d0, alpha=alpha)) / (2 * step)
    np.testing.assert_allclose(curv, fd2, rtol=1e-6)
    c0 = float(th.sound_speed(d0, alpha=alpha))
    at_zero = float(th.effective_potential_curvature(0.0, v, d0, alpha=alpha))
    assert at_zero == pytest.approx(3 * (c0**2 - v**2) / R**2, rel=1e-14)


def test_no_critical_viscosity_without_a_shock():
    # v_S <= c0: W has no minimum beyond delta0; harmonic contacts: no minimum at all
    d0 = 1e-3
    c0 = float(th.sound_speed(d0))
    assert np.all(np.isnan(th.critical_viscosity([0.5 * c0, 0.9 * c0], d0)))
    assert np.isnan(th.critical_viscosity(2 * c0, d0, alpha=2.0))
