"""Unit tests of granshock_cli.theory (the 1D theory of Gomez, Turner & Vitelli 2012).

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

R = th.DEFAULT_R
M = th.DEFAULT_MASS
EPS = th.DEFAULT_EPS


# ---------------------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------------------


def test_chain_parameters_match_design():
    # DESIGN.md sec. 1 with R = 1/2, R_ij = 1/4, density 1, E* = 1; exact arithmetic up
    # to one rounding, hence 1e-15.
    r, m, eps = th.chain_parameters()
    assert (r, m, eps) == pytest.approx((0.5, math.pi / 4, 2.0 / 3.0), rel=1e-15)
    _, m_s, eps_p = th.chain_parameters(prefactor="paper", mass="sphere")
    assert m_s == pytest.approx(math.pi / 6, rel=1e-15)
    assert eps_p == pytest.approx(1.0 / 3.0, rel=1e-15)
    assert th.chain_parameters(prefactor="constant", eps=2.5, mass=3.0)[1:] == (3.0, 2.5)
    assert pytest.approx((m, eps), rel=1e-15) == (M, EPS)
    with pytest.raises(ValueError):
        th.chain_parameters(prefactor="nope")
    with pytest.raises(ValueError):
        th.chain_parameters(alpha=1.5)


def test_dashpot_damping_matches_discrete_chain():
    # A periodic harmonic chain with the simulation's dashpot c: the long-wavelength
    # decay rate must equal the continuum one 2 R^2 eta q^2 of the paper's damped
    # equation (App. B) with eta = damping_from_dashpot(c, m) = c/m.  The discrete rate is
    # 2 (c/m) sin^2(qR), so the relative difference is sin^2(qR)/(qR)^2 - 1 ~ (qR)^2/3:
    # the tolerance is 1.1 times that.
    n, k, m, c = 32, 1.0, 0.7, 0.05
    lap = -2.0 * np.eye(n) + np.roll(np.eye(n), 1, axis=1) + np.roll(np.eye(n), -1, axis=1)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [k / m * lap, c / m * lap]])
    lam = np.linalg.eigvals(a)
    q = 2.0 * math.pi / (n * 2.0 * R)
    omega = 2.0 * R * q * math.sqrt(k / m)
    lowest = lam[np.argmin(np.abs(np.abs(lam.imag) - omega) + 1e9 * (np.abs(lam.imag) < 1e-9))]
    eta = th.damping_from_dashpot(c, m)
    expected = -2.0 * R**2 * eta * q**2
    assert abs(lowest.real / expected - 1.0) < 1.1 * (q * R) ** 2 / 3.0


# ---------------------------------------------------------------------------------------
# sound speed and shock relation
# ---------------------------------------------------------------------------------------


def test_sound_speed_formula_and_exponents():
    d0 = np.array([1e-4, 1e-3, 1e-2])
    for a in (2.0, 2.5, 3.0):
        c = th.sound_speed(d0, alpha=a)
        expected = 2 * R * np.sqrt((a - 1) * EPS / M) * d0 ** ((a - 2) / 2)
        # closed form, round-off only
        np.testing.assert_allclose(c, expected, rtol=1e-14)
        # log-slopes of c0 and u_P* reproduce the exponents exactly (pure power laws)
        slope_c = np.diff(np.log(c)) / np.diff(np.log(d0))
        slope_u = np.diff(np.log(th.crossover_speed(d0, alpha=a))) / np.diff(np.log(d0))
        np.testing.assert_allclose(slope_c, th.sound_speed_exponent(a), atol=1e-12)
        np.testing.assert_allclose(slope_u, th.crossover_exponent(a), atol=1e-12)
    assert th.sound_speed_exponent(2.5) == 0.25  # the paper's c0 ~ delta0^(1/4)
    assert th.sound_speed_exponent(2.5, "pressure") == pytest.approx(1.0 / 6.0)  # P^(1/6)
    assert th.crossover_exponent(2.5) == 1.25  # u_P* ~ delta0^(5/4)
    assert th.strong_shock_exponent(2.5) == pytest.approx(0.2)  # v_S ~ u_P^(1/5)
    # sonic vacuum
    assert th.sound_speed(0.0) == 0.0
    # exact-density sound speed: (2R - delta0) instead of 2R, exactly
    assert th.sound_speed(1e-2, exact_density=True) == pytest.approx(
        th.sound_speed(1e-2) * (2 * R - 1e-2) / (2 * R), rel=1e-14
    )
    # u_P* = c0 delta0/2R (paper c0) = c0 delta0/(2R - delta0) (exact c0), round-off
    assert th.crossover_speed(1e-2) == pytest.approx(
        th.sound_speed(1e-2) * 1e-2 / (2 * R), rel=1e-14
    )
    assert th.crossover_speed(1e-2) == pytest.approx(
        th.sound_speed(1e-2, exact_density=True) * 1e-2 / (2 * R - 1e-2), rel=1e-14
    )


def test_shock_relation_matches_paper_form():
    # Eq. shockspeedtheory: v_S/c0 = sqrt((x^(a-1) - 1)/((a-1)(x - 1))).  x >= 1.5 is far
    # from the 0/0 point, so the naive formula is accurate to round-off: 1e-13.
    d0 = 2e-3
    x = np.array([1.5, 3.0, 10.0, 1e3])
    for a in (2.5, 3.0, 3.7):
        v = th.shock_speed_from_overlap(x * d0, d0, alpha=a)
        naive = th.sound_speed(d0, alpha=a) * np.sqrt((x ** (a - 1) - 1) / ((a - 1) * (x - 1)))
        np.testing.assert_allclose(v, naive, rtol=1e-13)
        # exact-density form differs by exactly (2R - delta0)/2R
        v_ex = th.shock_speed_from_overlap(x * d0, d0, alpha=a, exact_density=True)
        np.testing.assert_allclose(v_ex / v, (2 * R - d0) / (2 * R), rtol=1e-14)
    # finite at delta0 = 0: v_S = 2R sqrt(eps/m) delta_S^((a-2)/2)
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
    # and the dimensionless master curve has the same limit (exact convention)
    np.testing.assert_allclose(
        th.master_curve(y, exact_density=True), th.master_curve_weak_limit(y), rtol=0.1 * 1e-2**2
    )


def test_strong_shock_exponent_one_fifth():
    # Local log-slope d ln v_S/d ln u_P by a central difference (factor 1.01: truncation
    # ~1e-5, far below the 1e-2 tolerance).  The deviation from 1/5 is O(delta0/delta_S)
    # ~ y^(-0.8): at y = 1e4 it is ~2.5e-4; it must also shrink with y.  delta0 = 1e-6
    # keeps delta_S < 0.1 diameter even at y = 1e6.
    d0 = 1e-6
    us = th.crossover_speed(d0)
    dev = []
    for y in (1e4, 1e5, 1e6):
        f = 1.01
        slope = math.log(th.shock_speed(y * f * us, d0) / th.shock_speed(y / f * us, d0)) / (
            2 * math.log(f)
        )
        dev.append(abs(slope - th.strong_shock_exponent(2.5)))
    assert dev[0] < 1e-2
    assert dev[2] < dev[1] < dev[0]
    # the master curve approaches its strong-shock asymptote at the same rate
    y = np.array([1e4, 1e6, 1e8])
    rel = np.abs(th.master_curve(y, exact_density=True) / th.master_curve_strong_limit(y) - 1)
    assert rel[0] < 1e-2 and np.all(np.diff(rel) < 0)


def test_alpha_two_has_no_nonlinearity():
    # Harmonic contacts: D = 1 identically, so v_S = c0 for every u_P; the implementation
    # computes the same ratio twice, so the error is pure round-off (1e-12 allowed).
    u = np.geomspace(1e-12, 1.0, 25)
    for d0 in (0.0, 1e-3, 0.05):
        for exact in (False, True):
            kw = {"alpha": 2.0, "exact_density": exact}
            np.testing.assert_allclose(
                th.shock_speed(u, d0, **kw), th.sound_speed(d0, **kw), rtol=1e-12
            )
    assert th.strong_shock_exponent(2.0) == 0.0


@settings(max_examples=120, deadline=None)
@given(
    d0=st.one_of(st.just(0.0), st.floats(1e-7, 5e-2)),
    rel_jump=st.floats(1e-10, 1e3),
    alpha=st.sampled_from([2.0, 2.5, 3.0, 4.2]),
    exact=st.booleans(),
)
def test_inverse_consistency(d0, rel_jump, alpha, exact):
    # delta_S -> u_P -> delta_S.  d ln(jump)/d ln(u_P) lies in [2/alpha, 1], so the only
    # errors are round-off in u_P (~1e-16) and the bisection's final bracket (~1e-16):
    # 1e-13 relative on the jump (and hence on delta_S) is a safe bound.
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
    assert np.isnan(th.shocked_overlap(-1.0, 1e-3))
    # tiny piston speed in the sonic vacuum: jump = (u 2R sqrt(m/eps)/2R)^(2/alpha)
    u = 1e-200
    expected = (u * math.sqrt(M / EPS)) ** (2 / 2.5)
    assert th.shocked_overlap(u, 0.0) == pytest.approx(expected, rel=1e-13)
    assert np.isnan(th.overlap_from_shock_speed(0.5 * th.sound_speed(1e-3), 1e-3))
    assert np.isnan(th.overlap_from_shock_speed(1.0, 1e-3, alpha=2.0))


def test_vectorisation_broadcasts():
    u = np.geomspace(1e-6, 1e-1, 5)[:, None]
    d0 = np.array([0.0, 1e-4, 1e-3])[None, :]
    assert th.shocked_overlap(u, d0).shape == (5, 3)
    assert th.shock_speed(u, d0).shape == (5, 3)
    ds = th.shocked_overlap(u, d0)
    for f in (
        th.shock_speed_from_overlap,
        th.piston_speed_from_overlap,
        th.thermal_energy,
        th.thermal_energy_ratio,
        th.shock_curvature,
        th.dyakov_parameter_theory,
    ):
        assert np.shape(f(ds, d0)) == (5, 3)
    v = th.shock_speed(u, d0)
    assert th.overlap_from_shock_speed(v, d0).shape == (5, 3)
    assert th.critical_viscosity(v, d0).shape == (5, 3)
    assert th.solitary_overlap(v, d0).shape == (5, 3)
    assert th.effective_potential(ds, v, d0).shape == (5, 3)
    assert th.sound_speed(d0).shape == (1, 3)
    assert th.master_curve(np.ones((2, 4))).shape == (2, 4)
    assert th.energy_budget_per_grain(ds, d0).residual.shape == (5, 3)
    assert th.hugoniot(u, v, 1.0, d0).pressure.shape == (5, 3)
    # element-wise equality with scalar calls: same algorithm, same result to round-off
    assert th.shock_speed(u, d0)[2, 1] == pytest.approx(
        float(th.shock_speed(float(u[2, 0]), float(d0[0, 1]))), rel=1e-14
    )


def test_master_curve_parametric_and_interpolator():
    x = np.geomspace(1 + 1e-6, 1e4, 50)
    y, mach = th.master_curve_parametric(x, exact_density=True)
    # solving for x at the parametric y returns the parametric M (bisection to ~1e-15)
    np.testing.assert_allclose(th.master_curve(y, exact_density=True), mach, rtol=1e-13)
    # the dimensionless curve equals the dimensional theory in the exact convention
    d0 = 3e-3
    u = y * th.crossover_speed(d0)
    np.testing.assert_allclose(
        th.shock_speed(u, d0, exact_density=True) / th.sound_speed(d0, exact_density=True),
        mach,
        rtol=1e-13,
    )
    # and, with delta0 given, also in the paper's convention
    y_p, _ = th.master_curve_parametric(x, delta0=d0)
    np.testing.assert_allclose(
        th.shock_speed(y_p * th.crossover_speed(d0), d0) / th.sound_speed(d0), mach, rtol=1e-13
    )
    # PCHIP on 400 log-spaced points: documented accuracy 1e-6
    f = th.master_curve_interpolator()
    yy = np.geomspace(1e-6, 1e8, 2001)
    np.testing.assert_allclose(f(yy), th.master_curve(yy), rtol=1e-6)
    assert np.isnan(f(1e9))


# ---------------------------------------------------------------------------------------
# thermal energy and energy budget (Sec. IV)
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("alpha", [2.5, 3.0])
def test_thermal_fraction_at_sonic_vacuum(alpha):
    # At delta0 = 0 the printed U_thermal is eps delta_S^a (1/2 - 1/a)/(2R - delta_S):
    # (a-2)/2 of the Hertzian energy per contact, (a-2)/4 of the per-grain sum over both
    # contacts (the paper's statement).  Closed forms: round-off only.
    ds = np.array([1e-4, 1e-2, 0.1])
    u_th = th.thermal_energy(ds, 0.0, alpha=alpha)
    hertz = EPS * ds**alpha / alpha / (2 * R - ds)
    np.testing.assert_allclose(u_th / hertz, (alpha - 2) / 2, rtol=1e-13)
    np.testing.assert_allclose(
        th.thermal_energy_ratio(ds, 0.0, alpha=alpha), (alpha - 2) / 2, rtol=1e-13
    )
    np.testing.assert_allclose(
        th.thermal_energy_ratio(ds, 0.0, alpha=alpha, normalisation="grain"),
        (alpha - 2) / 4,
        rtol=1e-13,
    )


def test_thermal_energy_printed_formula_and_weak_limit():
    d0 = 1e-3
    a = 2.5
    ds = d0 * np.array([1.6, 3.0, 50.0])
    printed = (
        EPS / 2 * (d0 ** (a - 1) + ds ** (a - 1)) * (ds - d0) - EPS / a * (ds**a - d0**a)
    ) / (2 * R - ds)
    # far from the cancellation region (jump >= 0.6 delta0): the printed formula itself
    # is accurate to ~1e-13 relative
    np.testing.assert_allclose(th.thermal_energy(ds, d0, alpha=a), printed, rtol=1e-12)
    # weak shocks: trapezoid error eps (a-1)(a-2)/12 d0^(a-3) h^3 (1 + O(h/d0)); at
    # h = 1e-6 d0 the O(h/d0) correction is < 1e-5.  The printed formula would return
    # pure round-off here (~1e-16 d0^a vs the true 1e-19 d0^a).
    h = 1e-6 * d0
    lead = EPS * (a - 1) * (a - 2) / 12 * d0 ** (a - 3) * h**3 / (2 * R - d0 - h)
    assert th.thermal_energy(d0 + h, d0, alpha=a) == pytest.approx(lead, rel=1e-5)
    assert np.all(th.thermal_energy(ds, d0, alpha=2.0) == 0.0)


def test_energy_conservation_per_grain():
    # Piston work per grain eps delta_S^a = m u_P^2/2 + eps delta_S^a/a + thermal.  Each
    # term is a closed form, so the residual is round-off: 1e-13 of the work.
    ds = np.geomspace(1e-5, 0.1, 7)
    for a in (2.5, 3.0):
        for exact in (False, True):
            b = th.energy_budget_per_grain(ds, 0.0, alpha=a, exact_density=exact)
            np.testing.assert_allclose(b.work, EPS * ds**a, rtol=1e-14)
            np.testing.assert_allclose(b.kinetic, 0.5 * EPS * ds**a, rtol=1e-13)
            assert np.all(np.abs(b.residual) < 1e-13 * b.work)
    # delta0 > 0: exact only with exact_density (the same round-off bound); the paper's
    # convention overestimates the kinetic energy (about half the work) by
    # (2R/(2R - delta0))^2 - 1, hence a residual below half of that (1% slack).
    d0 = 1e-3
    ds = d0 * np.array([1.01, 2.0, 10.0, 100.0])
    b = th.energy_budget_per_grain(ds, d0, exact_density=True)
    assert np.all(np.abs(b.residual) < 1e-12 * b.work)
    b = th.energy_budget_per_grain(ds, d0)
    bound = 0.5 * ((2 * R / (2 * R - d0)) ** 2 - 1) * 1.01
    assert np.all(b.residual < 0) and np.all(-b.residual < bound * b.work)


# ---------------------------------------------------------------------------------------
# Appendix B: effective potential, solitary waves, profiles
# ---------------------------------------------------------------------------------------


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
    # the derivative and curvature agree with centred finite differences of W
    # (step 1e-6 relative: truncation ~1e-12, round-off ~1e-16/1e-12 -> 1e-6 bound)
    hstep = 1e-6 * delta
    w = th.effective_potential
    fd1 = (w(delta + hstep, v, d0) - w(delta - hstep, v, d0)) / (2 * hstep)
    np.testing.assert_allclose(th.effective_potential_derivative(delta, v, d0), fd1, rtol=1e-6)
    dw = th.effective_potential_derivative
    fd2 = (dw(delta + hstep, v, d0) - dw(delta - hstep, v, d0)) / (2 * hstep)
    np.testing.assert_allclose(th.effective_potential_curvature(delta, v, d0), fd2, rtol=1e-6)
    # W(delta0) = W'(delta0) = 0; W''(delta0) = 3 (c0^2 - v^2)/R^2 (round-off)
    assert th.effective_potential(d0, v, d0) == 0.0
    assert th.effective_potential_derivative(d0, v, d0) == 0.0
    c0 = th.sound_speed(d0)
    assert th.effective_potential_curvature(d0, v, d0) == pytest.approx(
        3 * (c0**2 - v**2) / R**2, rel=1e-13
    )


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_minimum_of_potential_is_the_shock_relation(d0, exact):
    ds = np.array([1.5e-3, 4e-3, 3e-2, 0.2])
    ds = ds[ds > d0]
    kw = {"exact_density": exact}
    v = th.shock_speed_from_overlap(ds, d0, **kw)
    # dW/ddelta vanishes at delta_S relative to its two (equal) terms, 12 eps/m h D:
    # round-off, 1e-13
    scale = 12 * EPS / M * (ds - d0) * (ds**1.5 - d0**1.5) / (ds - d0)
    assert np.all(np.abs(th.effective_potential_derivative(ds, v, d0, **kw)) < 1e-13 * scale)
    # and it is a minimum, with the curvature given by shock_curvature (1e-10: the
    # printed curvature cancels to ~1e-14 relative for the weakest case here)
    curv = th.effective_potential_curvature(ds, v, d0, **kw)
    assert np.all(curv > 0)
    np.testing.assert_allclose(curv, th.shock_curvature(ds, d0), rtol=1e-10)
    # the Sec. IV inverse recovers delta_S (well conditioned here: jumps >= 0.5 delta0)
    np.testing.assert_allclose(th.overlap_from_shock_speed(v, d0, **kw), ds, rtol=1e-12)


@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_solitary_wave_peak_has_zero_potential(d0):
    dsol = np.array([1.2e-3, 5e-3, 0.05])
    dsol = dsol[dsol > d0]
    v = th.solitary_wave_speed(dsol, d0)
    # W(delta_sol, v) = 0 relative to the size of its terms 12 eps/(m a) delta_sol^a:
    # round-off, 1e-13
    w = th.effective_potential(dsol, v, d0)
    assert np.all(np.abs(w) < 1e-13 * 12 * EPS / (M * 2.5) * dsol**2.5)
    np.testing.assert_allclose(th.solitary_overlap(v, d0), dsol, rtol=1e-12)
    # the paper's printed v_S/c0 (App. B, Solitary waves) where it is well defined
    if d0 > 0:
        x = dsol / d0
        printed = np.sqrt(2 / (2.5 * 1.5) * ((x**2.5 - 1) / (x - 1) ** 2 - 2.5 / (x - 1)))
        np.testing.assert_allclose(v / th.sound_speed(d0), printed, rtol=1e-12)
        # the limit of a vanishing wave is c0 (series branch, round-off)
        assert th.solitary_wave_speed(d0 * (1 + 1e-9), d0) == pytest.approx(
            th.sound_speed(d0), rel=1e-9
        )
    else:
        np.testing.assert_allclose(v, np.sqrt(8 * R**2 * EPS / (2.5 * M)) * dsol**0.25, rtol=1e-14)
    # a solitary wave of the same speed is taller than the shock: delta_sol > delta_S
    assert np.all(th.overlap_from_shock_speed(v, d0) < dsol)


@pytest.mark.parametrize("d0, v_over_c0, v_vacuum", [(1e-3, 1.3, None), (0.0, None, 0.3)])
def test_ode_solitary_wave_conserves_effective_energy(d0, v_over_c0, v_vacuum):
    v = v_vacuum if v_vacuum is not None else v_over_c0 * float(th.sound_speed(d0))
    scale = 12 * EPS / (M * 2.5) * float(th.solitary_overlap(v, d0)) ** 2.5
    drift = {}
    for rtol in (1e-8, 1e-10):
        p = th.steady_profile(v, d0, 0.0, rtol=rtol)
        assert p.success
        # energy 1/2 delta'^2 + W is an invariant for eta = 0: its drift is the
        # integrator's global error, bounded by 100 rtol over the ~1e3 steps
        drift[rtol] = np.ptp(p.energy) / scale
        assert drift[rtol] < 100 * rtol
        # the peak (located by an event) satisfies W = 0 and matches solitary_overlap,
        # to the same 100 rtol
        assert abs(th.effective_potential(p.delta_peak, v, d0)) < 100 * rtol * scale
        assert p.delta_peak == pytest.approx(p.delta_sol, rel=100 * rtol)
        # the wave returns towards delta0.  The return to the saddle is ill-conditioned
        # (an error e along the unstable direction grows back to O(1)), but the closest
        # approach is ~ sqrt(e) ~ sqrt(rtol) of the jump (measured: 0.4 sqrt(rtol)).
        after = p.t > p.t_peak
        assert np.min(p.delta[after]) - d0 < 10 * math.sqrt(rtol) * (p.delta_s - d0)
    # and the drift follows rtol (tighter rtol, smaller drift)
    assert drift[1e-10] < drift[1e-8]


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_ode_classification_agrees_with_linear_criterion(d0, exact):
    kw = {"exact_density": exact}
    v = 1.3 * float(th.sound_speed(d0, **kw)) if d0 > 0 else 0.3
    eta_c = float(th.critical_viscosity(v, d0, **kw))
    # eta_c = sqrt(W''(delta_S))/6 (closed form, round-off)
    ds = float(th.overlap_from_shock_speed(v, d0, **kw))
    assert eta_c == pytest.approx(
        math.sqrt(th.effective_potential_curvature(ds, v, d0, **kw)) / 6, rel=1e-9
    )
    low = th.classify_profile(v, d0, 0.5 * eta_c, **kw)
    high = th.classify_profile(v, d0, 2.0 * eta_c, **kw)
    assert (low.linear, low.numerical) == ("oscillatory", "oscillatory")
    assert (high.linear, high.numerical) == ("monotonic", "monotonic")
    assert low.agree and high.agree
    # overshoots shrink by exp(-pi/sqrt(3)) ~ 0.16 per half period at eta = eta_c/2, so
    # several are resolved above tol = 1e-7; none at 2 eta_c
    assert low.n_crossings >= 3 and high.n_crossings == 0
    # the damped profile relaxes to the shocked state of Sec. IV (25 e-folds of the
    # slowest decay rate by default -> 1e-9 of the jump), with u -> u_P
    for eta in (0.5 * eta_c, 2.0 * eta_c):
        p = th.steady_profile(v, d0, eta, **kw)
        assert abs(p.delta[-1] - ds) < 1e-9 * (ds - d0)
        u_p = th.piston_speed_from_overlap(ds, d0, **kw)
        assert p.u[-1] == pytest.approx(u_p, rel=1e-8)
        # friction only removes effective energy (up to the integrator's noise)
        assert np.all(np.diff(p.energy) < 1e-9 * np.max(np.abs(p.energy)))


def test_steady_profile_from_piston_speed_and_errors():
    d0 = 1e-3
    u = 10 * float(th.crossover_speed(d0))
    p = th.steady_profile(delta0=d0, eta=0.2, u_p=u)
    # v_S from the shock relation, delta -> delta_S (shocked state, see above)
    assert p.v_s == pytest.approx(float(th.shock_speed(u, d0)), rel=1e-14)
    assert p.u[-1] == pytest.approx(u, rel=1e-8)
    with pytest.raises(ValueError):
        th.steady_profile(0.5 * float(th.sound_speed(d0)), d0, 0.1)  # subsonic
    with pytest.raises(ValueError):
        th.steady_profile(0.3, 0.0, 0.1, alpha=2.0)  # no shocked state
    with pytest.raises(ValueError):
        th.steady_profile(0.3, 0.0, 0.1, u_p=0.1)  # both given


# ---------------------------------------------------------------------------------------
# Hugoniot and Dyakov (Sec. III.D-E)
# ---------------------------------------------------------------------------------------


def test_hugoniot_and_dyakov_linear_us_up():
    # Linear Us-up, v_S = c + s u_P.  By hand: V/V0 = 1 - u/(c + s u), P - P0 = rho0 u v,
    # dV/du = -V0 c/v^2, dP/du = rho0 (c + 2 s u), j^2 = rho0^2 v^2, hence
    # j^2 dV/dP = -c/(c + 2 s u): in (-1, 0), -> -1 as u -> 0.
    c, s, rho0, p0 = 1.3, 1.6, 2.0, 0.4
    u = np.linspace(1e-3, 2.0, 2001)
    v = c + s * u
    hs = th.hugoniot(u, v, rho0, p0)
    np.testing.assert_allclose(hs.volume_ratio, 1 - u / v, rtol=1e-15)
    np.testing.assert_allclose(hs.volume, (1 - u / v) / rho0, rtol=1e-15)
    np.testing.assert_allclose(hs.pressure, p0 + rho0 * u * v, rtol=1e-15)
    # Rayleigh slope from its definition (cancellation ~1e-16/u_min -> 1e-12 bound)
    j2 = (hs.pressure - p0) / (1 / rho0 - hs.volume)
    np.testing.assert_allclose(th.rayleigh_slope(u, v, rho0), j2, rtol=1e-12)
    exact = -c / (c + 2 * s * u)
    # chain rule: np.gradient is exact for linear v_S(u_P), up to its round-off
    # eps |v_S|/du ~ 1e-16 * 4.5/1e-3 ~ 5e-13 on the slope s -> 1e-10 relative on L
    np.testing.assert_allclose(th.dyakov_parameter(u, v, rho0, p0), exact, rtol=1e-10)
    # direct differentiation of the sampled Hugoniot: second-order in du = 1e-3, V(P)
    # curvature O(1) -> ~1e-6 relative, 2e-5 allowed (one-sided end points)
    np.testing.assert_allclose(
        th.dyakov_parameter(u, v, rho0, p0, method="direct"), exact, rtol=2e-5
    )
    # stability: with any positive c_S the upper bound 1 + 2 M_S > 1 > L, and L > -1
    res = th.dyakov_stability(u, v, rho0, p0, c_behind=0.9 * v)
    assert np.all(res.stable)
    np.testing.assert_allclose(res.mach_behind, (v - u) / (0.9 * v), rtol=1e-15)
    np.testing.assert_allclose(res.upper, 1 + 2 * res.mach_behind, rtol=1e-15)
    assert np.all(res.lower == -1.0)
    # a Hugoniot that bends the wrong way (v_S decreasing fast) violates the lower bound:
    # v = c - s u gives L = -c/(c - 2 s u) < -1 for 0 < 2 s u < c
    u2 = np.linspace(1e-3, 0.3, 301)
    bad = th.dyakov_stability(u2, c - s * u2, rho0, p0, c_behind=np.ones_like(u2))
    assert not np.any(bad.stable)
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
    if d0 == 0.0:
        # -1/(alpha - 1) at the sonic vacuum
        np.testing.assert_allclose(theory, -1 / 1.5, rtol=1e-14)
