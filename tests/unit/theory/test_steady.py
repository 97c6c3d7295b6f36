"""Tests of granshock_cli.theory.steady: the App. B steady profiles and their verdicts.

The first half tests the public functions against conservation laws, the shock
relation and the linear theory of a damped oscillator; the second half tests each
private piece of steady_profile on its own.  Every tolerance is justified next to its
assertion.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granshock_cli import theory as th
from granshock_cli.theory import steady
from tests.unit.theory.hand import EPS, M, R


def _case(d0, exact=False):
    """A supersonic speed: 1.3 c0, or 0.3 in the sonic vacuum (c0 = 0)."""
    return 1.3 * float(th.sound_speed(d0, exact_density=exact)) if d0 > 0 else 0.3


def _fd_curvature(delta, v, d0, **kw):
    """W''(delta) by a centred difference of the code's W' (step 1e-6 delta, error ~1e-8)."""
    step = 1e-6 * delta
    dw = th.effective_potential_derivative
    return float((dw(delta + step, v, d0, **kw) - dw(delta - step, v, d0, **kw)) / (2 * step))


# ---------------------------------------------------------------------------------------
# public: profiles, overshoots, classification
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("d0", [1e-3, 0.0])
def test_ode_solitary_wave_conserves_effective_energy(d0):
    v = _case(d0)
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
def test_damped_profile_relaxes_to_the_shocked_state(d0, exact):
    kw = {"exact_density": exact}
    v = _case(d0, exact)
    ds = float(th.overlap_from_shock_speed(v, d0, **kw))
    eta_c = float(th.critical_viscosity(v, d0, **kw))
    u_p = th.piston_speed_from_overlap(ds, d0, **kw)
    for eta in (0.5 * eta_c, 2.0 * eta_c):
        p = th.steady_profile(v, d0, eta, **kw)
        # the shocked state of Sec. IV, reached to 25 e-folds of the slowest decay rate by
        # default (-> 1e-9 of the jump), with the grains moving at the piston speed
        assert abs(p.delta[-1] - ds) < 1e-9 * (ds - d0)
        assert p.u[-1] == pytest.approx(u_p, rel=1e-8)
        # friction only removes effective energy, dE/dt~ = -12 eta delta'^2 (up to the
        # integrator's noise, 1e-9 of the energy scale)
        assert np.all(np.diff(p.energy) < 1e-9 * np.max(np.abs(p.energy)))


@pytest.mark.parametrize("d0", [0.0, 1e-3])
@pytest.mark.parametrize("z", [0.3, 0.5, 0.9, 0.97])
def test_overshoots_follow_the_damped_oscillator_decrement(d0, z):
    # Below eta_c the profile rings about delta_S; a linear oscillator at damping ratio
    # z = eta/eta_c shrinks each half-swing by r = exp(-pi z/sqrt(1 - z^2)).  Starting from
    # a deviation of one jump, swings larger than tol of the jump number k_max =
    # ln(tol)/ln(r).  The first swing is nonlinear; its amplitude factor lies between r
    # and 1 (measured), so the crossings are floor(k_max) or one fewer.
    tol = 1e-7
    v = _case(d0)
    eta_c = float(th.critical_viscosity(v, d0))
    r = math.exp(-math.pi * z / math.sqrt(1 - z**2))
    k_max = math.floor(math.log(tol) / math.log(r))
    verdict = th.classify_profile(v, d0, z * eta_c, tol=tol)
    assert k_max - 1 <= verdict.n_crossings <= k_max
    assert verdict.linear == "oscillatory"


@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_classification_verdicts_both_ways(d0):
    v = _case(d0)
    eta_c = float(th.critical_viscosity(v, d0))
    low = th.classify_profile(v, d0, 0.5 * eta_c)
    high = th.classify_profile(v, d0, 2.0 * eta_c)
    assert (low.linear, low.numerical, low.agree) == ("oscillatory", "oscillatory", True)
    # overdamped: the linear criterion and the ODE both say "monotonic", no crossing
    assert (high.linear, high.numerical, high.agree) == ("monotonic", "monotonic", True)
    assert high.n_crossings == 0
    # Disagreement must be reported: at 0.99 eta_c the first overshoot is r ~ 3e-10 of
    # the jump (decrement above), invisible at tol = 1e-7, so the ODE reads "monotonic"
    # while the linear criterion says "oscillatory"; with tol = 1e-12 it is seen again.
    near = th.classify_profile(v, d0, 0.99 * eta_c)
    assert (near.linear, near.numerical, near.agree) == ("oscillatory", "monotonic", False)
    # numerical=False skips the ODE and cannot disagree
    lin = th.classify_profile(v, d0, 0.5 * eta_c, numerical=False)
    assert (lin.numerical, lin.n_crossings, lin.agree) == (None, None, True)


def test_count_overshoots_on_known_profiles():
    # delta = 1 - exp(-t/5) cos t about delta_S = 1 (delta0 = 0).  Its extrema are at
    # t_k = k pi - atan(1/5) with |delta - 1| = exp(-t_k/5) cos(atan(1/5)) and alternate
    # in sign, so the sign changes among samples beyond tol are the extrema k >= 1 above
    # tol.  The grid (dt = 1e-3) resolves each extremum to ~1e-6 relative, far inside the
    # >= 1% margin between these amplitudes and tol.
    t = np.linspace(0.0, 80.0, 80001)
    ringing = 1.0 - np.exp(-t / 5.0) * np.cos(t)
    k = np.arange(1, 30)
    t_k = k * math.pi - math.atan(0.2)
    amplitude = np.exp(-t_k / 5.0) * math.cos(math.atan(0.2))
    for tol in (1e-1, 1e-3, 1e-6):
        expected = int(np.count_nonzero(amplitude > tol))
        assert th.count_overshoots(ringing, 1.0, 0.0, tol=tol) == expected
    # "no": a monotonic rise crosses nothing, and noise within tol of delta_S is ignored
    rise = 1.0 - np.exp(-t)
    assert th.count_overshoots(rise, 1.0, 0.0) == 0
    noise = 1e-9 * np.random.default_rng(0).standard_normal(t.size)
    assert th.count_overshoots(np.minimum(rise, 1.0) + noise, 1.0, 0.0, tol=1e-7) == 0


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
    with pytest.raises(ValueError):
        th.steady_profile(None, 0.0, 0.1)  # neither given
    with pytest.raises(ValueError):
        th.steady_profile(0.3, 0.0, -0.1)  # negative damping


# ---------------------------------------------------------------------------------------
# private pieces of steady_profile
# ---------------------------------------------------------------------------------------


def test_wave_inputs_take_the_speed_from_the_shock_relation():
    kw = {"alpha": 2.5, "R": R, "m": M, "eps": EPS, "exact_density": False}
    d0 = 1e-3
    u = 5 * float(th.crossover_speed(d0))
    v_s, d0_out, eta, ds = steady._wave_inputs(None, u, d0, 0.1, kw)
    # the piston speed of the shocked state is the one given (inverse of a bisection,
    # 1e-13 as in the shock-relation tests)
    assert th.piston_speed_from_overlap(ds, d0) == pytest.approx(u, rel=1e-13)
    assert th.shock_speed_from_overlap(ds, d0) == pytest.approx(v_s, rel=1e-13)
    assert (d0_out, eta) == (d0, 0.1)
    with pytest.raises(ValueError):
        steady._wave_inputs(0.5 * float(th.sound_speed(d0)), None, d0, 0.1, kw)


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("d0", [0.0, 1e-3])
def test_scaled_ode_is_minus_w_prime_minus_friction(d0, exact):
    # z'' = -W'(delta)/jump - 12 eta z' with W' a centred difference of the code's W (not
    # of the divided difference the right-hand side uses): step 1e-7 of the jump,
    # truncation ~1e-14 and round-off ~1e-16/1e-7 = 1e-9 of W's scale, hence 1e-6.
    kw = {"alpha": 2.5, "R": R, "m": M, "eps": EPS, "exact_density": exact}
    v, eta = _case(d0, exact), 0.07
    ds = float(th.overlap_from_shock_speed(v, d0, exact_density=exact))
    ode = steady._scaled_ode(v, d0, eta, ds, **kw)
    jump = ds - d0
    step = 1e-7 * jump
    for z, zp in ((1e-3, 0.2), (0.4, -1.0), (1.0, 0.0), (1.7, 0.5), (-0.8, 0.1)):
        delta = d0 + jump * z
        w = th.effective_potential(np.array([delta - step, delta + step]), v, d0, **kw)
        w_prime = (w[1] - w[0]) / (2 * step)
        expected = -w_prime / jump - 12 * eta * zp
        got = ode.rhs(0.0, [z, zp])
        assert got[0] == zp
        scale = 12 * EPS / M * ds**1.5 / jump + 12 * eta * abs(zp)
        assert abs(got[1] - expected) < 1e-6 * scale
    # the shocked state z = 1 is an equilibrium (round-off of the two cancelling terms)
    assert abs(ode.rhs(0.0, [1.0, 0.0])[1]) < 1e-12 * ode.c_lin


@pytest.mark.parametrize("eta", [0.0, 0.05, 0.5])
def test_start_off_maximum_is_the_growing_mode(eta):
    # About delta0, z'' = -W''(delta0) z - 12 eta z'; the start must be the eigenvector of
    # the positive eigenvalue of [[0, 1], [-W'', -12 eta]] (numpy, round-off 1e-12).
    d0 = 1e-3
    v = _case(d0)
    w2_0 = float(th.effective_potential_curvature(d0, v, d0))
    lam, y0 = steady._start_off_maximum(w2_0, eta, 1e-8)
    eig = np.linalg.eigvals(np.array([[0.0, 1.0], [-w2_0, -12 * eta]]))
    assert lam == pytest.approx(eig.real.max(), rel=1e-12) and lam > 0
    assert y0[0] == 1e-8 and y0[1] / y0[0] == pytest.approx(lam, rel=1e-15)
    # sonic vacuum, no damping: W''(0) = -3 v^2/R^2, growth sqrt(3) v/R (by hand)
    lam0, _ = steady._start_off_maximum(float(th.effective_potential_curvature(0, 0.3, 0)), 0, 1)
    assert lam0 == pytest.approx(math.sqrt(3) * 0.3 / R, rel=1e-15)


@pytest.mark.parametrize("alpha, mach", [(2.5, 1.3), (4.2, 5.0)])
def test_default_atol_scales_with_the_fastest_linear_rate(alpha, mach):
    # The second tolerance is for z' and carries the fastest rate of the problem: the
    # larger of the growth rate at delta0 and the ringing rate sqrt(W''(delta_S)), here
    # from eigenvalues of the linearisations with a finite-difference W'' (error 1e-8).
    # Growth is the faster for the Hertz case, ringing for the stiffer alpha = 4.2 one.
    d0 = 1e-3
    kw = {"alpha": alpha}
    v = mach * float(th.sound_speed(d0, **kw))
    ds = float(th.overlap_from_shock_speed(v, d0, **kw))
    w2_0 = _fd_curvature(d0, v, d0, **kw)
    w2_s = _fd_curvature(ds, v, d0, **kw)
    grow = np.linalg.eigvals(np.array([[0.0, 1.0], [-w2_0, 0.0]])).real.max()
    ring = np.abs(np.linalg.eigvals(np.array([[0.0, 1.0], [-w2_s, 0.0]])).imag).max()
    assert (grow > ring) == (alpha == 2.5)
    w2_0_code = float(th.effective_potential_curvature(d0, v, d0, **kw))
    lam, _ = steady._start_off_maximum(w2_0_code, 0, 1)
    atol = steady._default_atol(1e-10, lam, float(th.shock_curvature(ds, d0, **kw)))
    assert atol[0] == pytest.approx(1e-13, rel=1e-15)
    assert atol[1] / atol[0] == pytest.approx(max(grow, ring), rel=1e-7)


def test_peak_event_finds_maxima_only():
    # y'' = -y from (0, 1): y = sin t, maxima at pi/2 + 2 pi k, minima in between.
    def harmonic(_t, y):
        return [y[1], -y[0]]

    opts = {"rtol": 1e-10, "atol": 1e-12}
    every = solve_ivp(harmonic, (0, 13.0), [0.0, 1.0], events=steady._peak_event(False), **opts)
    np.testing.assert_allclose(every.t_events[0], [np.pi / 2, 5 * np.pi / 2], rtol=1e-8)
    np.testing.assert_allclose(every.y_events[0][:, 0], 1.0, rtol=1e-8)
    first = solve_ivp(harmonic, (0, 13.0), [0.0, 1.0], events=steady._peak_event(True), **opts)
    assert first.status == 1 and first.t[-1] == pytest.approx(np.pi / 2, rel=1e-8)


def test_solitary_span_is_twice_the_time_to_the_peak():
    # One solitary wave is symmetric about its peak, where delta = delta_sol (the W = 0
    # turning point of solitary_overlap): the ODE at half the span sits there, to the
    # integrator's 100 rtol.
    d0 = 1e-3
    v = _case(d0)
    kw = {"alpha": 2.5, "R": R, "m": M, "eps": EPS, "exact_density": False}
    ds = float(th.overlap_from_shock_speed(v, d0))
    ode = steady._scaled_ode(v, d0, 0.0, ds, **kw)
    lam, y0 = steady._start_off_maximum(float(th.effective_potential_curvature(d0, v, d0)), 0, 1e-8)
    w2_s = float(th.shock_curvature(ds, d0))
    opts = {"method": "DOP853", "rtol": 1e-10, "atol": steady._default_atol(1e-10, lam, w2_s)}
    t_grow, period = math.log(1e8) / lam, 2 * math.pi / math.sqrt(w2_s)
    span = steady._solitary_span(ode, y0, t_grow, period, opts)
    half = solve_ivp(ode.rhs, (0.0, span[1] / 2), y0, **opts)
    z_half = half.y[0, -1]
    assert d0 + (ds - d0) * z_half == pytest.approx(float(th.solitary_overlap(v, d0)), rel=1e-8)
    # "no": without the elastic force the state grows for ever and never peaks
    runaway = steady._ScaledOde(d0, ds - d0, 1.5, 0.0, 1.0, 0.0)
    with pytest.raises(RuntimeError):
        steady._solitary_span(runaway, [1e-8, 1e-8], 1.0, 1.0, {"rtol": 1e-6})


@pytest.mark.parametrize("eta", [0.02, 0.5])
def test_shock_span_relaxes_the_slowest_mode(eta):
    # kappa is the slowest decay rate of z'' = -W'' z - 12 eta z' at delta_S: the smallest
    # -Re(eigenvalue) of [[0, 1], [-W'', -12 eta]] (numpy, round-off 1e-12); the span
    # adds 25/kappa to the growth time and two periods.
    w2_s, t_grow, period = 0.3, 7.0, 3.0
    span = steady._shock_span(eta, w2_s, t_grow, period)
    eig = np.linalg.eigvals(np.array([[0.0, 1.0], [-w2_s, -12 * eta]]))
    kappa = (-eig.real).min()
    assert span[0] == 0.0
    assert span[1] == pytest.approx(t_grow + 2 * period + 25 / kappa, rel=1e-12)


def test_assemble_profile_from_a_known_solution():
    # A stand-in solve_ivp result with z = 1 - exp(-t) (so delta rises from delta0 to
    # delta_S) checks the bookkeeping against closed forms: delta, its derivative, the
    # energy 1/2 delta'^2 + W with W printed out here (App. B, Eq. field), and the
    # mass-balance velocity, which reaches the shock relation's piston speed at delta_S.
    d0, v = 1e-3, 0.25
    kw = {"alpha": 2.5, "R": R, "m": M, "eps": EPS, "exact_density": False}
    ds = float(th.overlap_from_shock_speed(v, d0))
    ode = steady._scaled_ode(v, d0, 0.1, ds, **kw)
    t = np.linspace(0.0, 40.0, 101)
    sol = SimpleNamespace(
        success=True,
        message="ok",
        t_events=[np.array([])],
        y_events=[np.empty((0, 2))],
        sol=lambda tt: np.array([1 - np.exp(-tt), np.exp(-tt)]),
    )
    p = steady._assemble_profile(sol, t, ode, v, ds, kw)
    jump = ds - d0
    np.testing.assert_allclose(p.delta, d0 + jump * (1 - np.exp(-t)), rtol=1e-15)
    np.testing.assert_allclose(p.ddelta, jump * np.exp(-t), rtol=1e-15)
    a = 2.5
    w = (
        12 * EPS / (M * a) * (p.delta**a - d0**a)
        - 1.5 * v**2 / R**2 * (p.delta - d0) ** 2
        - 12 * EPS / M * d0 ** (a - 1) * (p.delta - d0)
    )
    # the printed W cancels near delta0: compare on the scale of its terms
    scale = 12 * EPS / (M * a) * ds**a
    assert np.all(np.abs(p.energy - (0.5 * p.ddelta**2 + w)) < 1e-12 * scale)
    assert p.u[-1] == pytest.approx(float(th.piston_speed_from_overlap(ds, d0)), rel=1e-12)
    assert (p.delta_s, p.v_s, p.eta, p.success, p.message) == (ds, v, 0.1, True, "ok")
    assert math.isnan(p.t_peak) and math.isnan(p.delta_peak)  # no event: no peak
    # a failed integration keeps its message and returns nan profiles, not garbage
    failed = SimpleNamespace(
        success=False, message="step size too small", t_events=[np.array([])], y_events=[]
    )
    q = steady._assemble_profile(failed, t, ode, v, ds, kw)
    assert not q.success and q.message == "step size too small"
    assert np.all(np.isnan(q.delta)) and np.all(np.isnan(q.energy))
