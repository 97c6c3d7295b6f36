"""Tests of granshock_cli.theory.shock: sound speed and the shock relation (Sec. IV).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, M, R


def _long_wave_speed(stiffness, mass, spacing, n=64):
    """Phase speed of the slowest mode of a periodic chain of n springs (eigenvalues).

    omega^2 are the eigenvalues of -(k/m) times the periodic Laplacian; the speed is
    omega/q with q = 2 pi/(n spacing), the longest wavelength.
    """
    lap = -2.0 * np.eye(n) + np.roll(np.eye(n), 1, axis=1) + np.roll(np.eye(n), -1, axis=1)
    omega2 = np.sort(np.linalg.eigvalsh(-stiffness / mass * lap))
    q = 2.0 * math.pi / (n * spacing)
    return math.sqrt(omega2[1]) / q, q * spacing


@pytest.mark.parametrize("alpha", [2.0, 2.5, 3.0])
@pytest.mark.parametrize("d0", [1e-4, 1e-2])
def test_sound_speed_is_the_long_wave_speed_of_the_discrete_chain(alpha, d0):
    # Linearise the chain about delta0: springs of stiffness k = dP/ddelta (a central
    # difference of contact_force, step 1e-5 delta0: error ~1e-10) between grains of mass
    # m.  The slowest mode of 64 grains travels at c0 (1 - (qa)^2/24 + ...), a the
    # spacing: 2R for the paper's Lagrangian c0, 2R - delta0 for the lab-frame one.  The
    # tolerance is 1.1 times that dispersion (4e-4) plus the difference error.
    step = 1e-5 * d0
    force = th.contact_force(np.array([d0 - step, d0 + step]), alpha=alpha)
    k = (force[1] - force[0]) / (2 * step)
    for exact, spacing in ((False, 2 * R), (True, 2 * R - d0)):
        speed, qa = _long_wave_speed(float(k), M, spacing)
        c0 = float(th.sound_speed(d0, alpha=alpha, exact_density=exact))
        assert abs(speed / c0 - 1) < 1.1 * qa**2 / 24 + 1e-9


def test_sound_speed_limits():
    # sonic vacuum: zero stiffness at zero overlap for alpha > 2
    assert th.sound_speed(0.0) == 0.0
    # harmonic contacts (k = eps): 2R sqrt(eps/m) at any overlap; closed form, round-off
    np.testing.assert_allclose(
        th.sound_speed([0.0, 1e-3, 0.05], alpha=2.0), 2 * R * math.sqrt(EPS / M), rtol=1e-15
    )
    with pytest.raises(ValueError):
        th.sound_speed(-1e-3)


def test_shock_relation_matches_paper_form():
    # Eq. shockspeedtheory: v_S/c0 = sqrt((x^(a-1) - 1)/((a-1)(x - 1))).  x >= 1.5 is far
    # from the 0/0 point, so the printed formula is accurate to round-off: 1e-13.
    d0 = 2e-3
    x = np.array([1.5, 3.0, 10.0, 1e3])
    for a in (2.5, 3.0, 3.7):
        v = th.shock_speed_from_overlap(x * d0, d0, alpha=a)
        printed = th.sound_speed(d0, alpha=a) * np.sqrt((x ** (a - 1) - 1) / ((a - 1) * (x - 1)))
        np.testing.assert_allclose(v, printed, rtol=1e-13)
    # finite at delta0 = 0: v_S = 2R sqrt(eps/m) delta_S^((a-2)/2), round-off
    np.testing.assert_allclose(
        th.shock_speed_from_overlap(x * d0, 0.0),
        2 * R * np.sqrt(EPS / M) * (x * d0) ** 0.25,
        rtol=1e-14,
    )
    # limit delta_S -> delta0 is c0, evaluated without cancellation: at relative distance
    # 1e-12 the exact value differs from c0 by (a-2)/4 * 1e-12 < 1e-12.
    assert th.shock_speed_from_overlap(d0, d0) == pytest.approx(th.sound_speed(d0), rel=1e-15)
    assert th.shock_speed_from_overlap(d0 * (1 + 1e-12), d0) == pytest.approx(
        th.sound_speed(d0), rel=1e-12
    )
    with pytest.raises(ValueError):
        th.shock_speed_from_overlap(1e-3, 2e-3)
    with pytest.raises(ValueError):
        th.piston_speed_from_overlap(1e-3, 2e-3)


@pytest.mark.parametrize("alpha", [2.5, 3.0])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_exact_convention_closes_mass_and_momentum_jumps(alpha, d0):
    # The jump conditions in the front's frame, with rho = m/(2R - delta) and
    # P = eps delta^(alpha-1) written out here: mass rho0 v = rho_S (v - u) and momentum
    # P_S + rho_S (v - u)^2 = P0 + rho0 v^2.  Each side is a sum of positive terms, so the
    # residual is round-off of the larger one: 1e-13.
    ds = (d0 if d0 > 0 else 1e-3) * np.array([1.01, 2.0, 10.0, 100.0])
    kw = {"alpha": alpha, "exact_density": True}
    v = th.shock_speed_from_overlap(ds, d0, **kw)
    u = th.piston_speed_from_overlap(ds, d0, **kw)
    rho0, rho_s = M / (2 * R - d0), M / (2 * R - ds)
    p0, p_s = EPS * d0 ** (alpha - 1), EPS * ds ** (alpha - 1)
    np.testing.assert_allclose(rho_s * (v - u), rho0 * v, rtol=1e-13)
    np.testing.assert_allclose(p_s + rho_s * (v - u) ** 2, p0 + rho0 * v**2, rtol=1e-13)
    # The paper's v_S is the Lagrangian speed: grains swept per unit time, v/(2R - delta0),
    # times their undeformed spacing 2R; its u_P inherits the same factor (the O(delta0)
    # error of the paper's mixed convention, docs/model.md).  Round-off: 1e-14.
    paper = {"alpha": alpha}
    factor = 2 * R / (2 * R - d0)
    np.testing.assert_allclose(th.shock_speed_from_overlap(ds, d0, **paper), v * factor, rtol=1e-14)
    np.testing.assert_allclose(
        th.piston_speed_from_overlap(ds, d0, **paper), u * factor, rtol=1e-14
    )


def test_weak_shock_limit_first_order():
    # v_S/c0 - 1 = k y + O(y^2), y = u_P/u_P*, k = (a-2)/4 (2R - delta0)/2R in the paper's
    # convention (the 2R/(2R - delta0) factor in u_P).  The O(y^2) coefficient is ~0.044
    # (measured), so |e/y - k| < 0.1 y; for y >= 1e-6 the round-off in e (~2e-16/y
    # relative) stays below that bound.
    d0 = 1e-3
    y = np.logspace(-6, -2, 5)
    for exact, k in ((False, 0.125 * (2 * R - d0) / (2 * R)), (True, 0.125)):
        kw = {"exact_density": exact}
        e = th.shock_speed(y * th.crossover_speed(d0), d0, **kw) / th.sound_speed(d0, **kw) - 1
        dev = np.abs(e / y - k)
        assert np.all(dev < 0.1 * y)
        # the deviation itself shrinks linearly: each decade in y divides it by ~10
        np.testing.assert_allclose(dev[1:] / dev[:-1], 10.0, rtol=0.05)


def test_strong_shocks_follow_the_papers_one_fifth_law():
    # v_S ~ u_P^(1/5) for u_P >> u_P* (Sec. III.C, Fig. 5b).  Local log-slope by a
    # central difference (factor 1.01: truncation ~1e-5, far below the 1e-2 tolerance).
    # The deviation from 1/5 is O(delta0/delta_S) ~ y^(-0.8): at y = 1e4 it is ~2.5e-4;
    # it must also shrink with y.  delta0 = 1e-6 keeps delta_S < 0.1 diameter at y = 1e6.
    d0 = 1e-6
    us = th.crossover_speed(d0)
    dev = []
    for y in (1e4, 1e5, 1e6):
        f = 1.01
        slope = math.log(th.shock_speed(y * f * us, d0) / th.shock_speed(y / f * us, d0)) / (
            2 * math.log(f)
        )
        dev.append(abs(slope - 0.2))
    assert dev[0] < 1e-2
    assert dev[2] < dev[1] < dev[0]


def test_alpha_two_has_no_nonlinearity():
    # Harmonic contacts: the secant slope of the force law is its tangent, so v_S = c0 for
    # every u_P (a linear chain has no amplitude-dependent speed).  The ratio is computed
    # along different paths (bisection for delta_S, then the secant), so 1e-12 is allowed.
    u = np.geomspace(1e-12, 1.0, 25)
    for d0 in (0.0, 1e-3, 0.05):
        for exact in (False, True):
            kw = {"alpha": 2.0, "exact_density": exact}
            np.testing.assert_allclose(
                th.shock_speed(u, d0, **kw), th.sound_speed(d0, **kw), rtol=1e-12
            )


@settings(max_examples=120, deadline=None)
@given(
    d0=st.one_of(st.just(0.0), st.floats(1e-7, 5e-2)),
    rel_jump=st.floats(1e-10, 1e3),
    alpha=st.sampled_from([2.0, 2.5, 3.0, 4.2]),
    exact=st.booleans(),
)
def test_inverse_consistency(d0, rel_jump, alpha, exact):
    # delta_S -> u_P -> delta_S: the inverses are bisections, independent of the closed
    # forward formulas.  d ln(jump)/d ln(u_P) lies in [2/alpha, 1], so the only errors are
    # round-off in u_P (~1e-16) and the bisection's final bracket (~1e-16): 1e-13
    # relative on the jump (and hence on delta_S) is a safe bound.
    scale = d0 if d0 > 0 else 1e-3
    ds = d0 + rel_jump * scale
    jump = ds - d0  # the jump actually represented by the float ds
    kw = {"alpha": alpha, "exact_density": exact}
    u = th.piston_speed_from_overlap(ds, d0, **kw)
    assert th.overlap_jump(u, d0, **kw) == pytest.approx(jump, rel=1e-13)
    assert th.shocked_overlap(u, d0, **kw) == pytest.approx(ds, rel=1e-13)
    v = th.shock_speed_from_overlap(ds, d0, **kw)
    assert th.shock_speed(u, d0, **kw) == pytest.approx(v, rel=1e-13)
    if alpha > 2:
        # v_S -> delta_S: d ln(jump)/d ln(v_S) can be large for weak shocks
        # (~ 2/((a-2) y)), so the tolerance scales with it: 1e-13 * (1 + 4/y).
        jump_v = th.overlap_from_shock_speed(v, d0, **kw) - d0
        cond = 1.0 + 4.0 / ((alpha - 2.0) * rel_jump) if d0 > 0 else 1.0
        assert jump_v == pytest.approx(jump, rel=1e-13 * cond, abs=1e-15 * d0)


def test_inverse_edge_cases():
    assert th.shocked_overlap(0.0, 1e-3) == 1e-3
    assert np.isnan(th.shocked_overlap(-1.0, 1e-3))  # no compression shock
    # tiny piston speed in the sonic vacuum: u = sqrt(eps/m) jump^(alpha/2) (the mass
    # balance with v_S of the delta0 = 0 form above), so jump = (u sqrt(m/eps))^(2/alpha);
    # 1e-13 as in test_inverse_consistency
    u = 1e-200
    expected = (u * math.sqrt(M / EPS)) ** (2 / 2.5)
    assert th.shocked_overlap(u, 0.0) == pytest.approx(expected, rel=1e-13)
    # no shock below the sound speed, and no v_S -> delta_S map for harmonic contacts
    assert np.isnan(th.overlap_from_shock_speed(0.5 * th.sound_speed(1e-3), 1e-3))
    assert np.isnan(th.overlap_from_shock_speed(1.0, 1e-3, alpha=2.0))
    # at v_S = c0 the shock is vanishingly weak: delta_S = delta0 up to the rounding e of
    # c0, amplified to a jump 4 e delta0/(alpha-2) ~ 1e-15 delta0 (weak-shock slope)
    assert th.overlap_from_shock_speed(th.sound_speed(1e-3), 1e-3) == pytest.approx(1e-3, rel=1e-14)
