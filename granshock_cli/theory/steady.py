"""Steady travelling-wave profiles of App. B and their classification.

The ODE of App. B, d^2 delta/dt~^2 = -dW/ddelta(delta, v_S) - 12 eta d delta/dt~
(W of :mod:`granshock_cli.theory.potential`, t~ = t - x/v_S), integrated from the
undisturbed state: with eta = 0 the solution is a solitary wave, with eta > 0 a shock
that settles at the minimum delta_S of W, oscillating about it iff eta < eta_c.

:func:`steady_profile` is assembled from pieces that can be checked one by one:

1. ``_wave_inputs``: validate, and take v_S from u_P through the shock relation;
2. ``_ScaledOde``: the right-hand side for z = (delta - delta0)/(delta_S - delta0);
3. ``_start_off_maximum``: the growth rate and the start on the unstable manifold;
4. ``_default_atol``, ``_solitary_span``, ``_shock_span``: tolerances and time span;
5. ``_peak_event``: the event that finds the first maximum of delta;
6. ``_assemble_profile``: the solver's result as a :class:`SteadyProfile`.

:func:`count_overshoots` and :func:`classify_profile` turn a profile into a verdict
("oscillatory" or "monotonic") and compare it with the linearised criterion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli.theory._numerics import check_alpha, dd1_scalar, lagrangian_v2
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R
from granshock_cli.theory.potential import (
    critical_viscosity,
    effective_potential,
    effective_potential_curvature,
    shock_curvature,
)
from granshock_cli.theory.shock import overlap_from_shock_speed, shock_speed
from granshock_cli.theory.solitary import solitary_overlap

__all__ = [
    "ProfileClassification",
    "SteadyProfile",
    "classify_profile",
    "count_overshoots",
    "steady_profile",
]


@dataclass(frozen=True)
class SteadyProfile:
    """A steady travelling wave of App. B (see :func:`steady_profile`).

    t : t~ = t - x/v_S [time], uniform grid; t~ = 0 is where the integration starts, in
        the undisturbed region.  At a fixed time, x = -v_S t~ + const: large t~ is behind
        the front (towards the piston).
    delta : overlap delta(t~) [d].
    ddelta : d delta/dt~ [d/time].
    u : particle velocity v_S (delta - delta0)/(2R - delta0) [d/time] (local mass
        balance, same convention as
        :func:`~granshock_cli.theory.shock.piston_speed_from_overlap`), -> u_P behind a
        shock.
    energy : 1/2 ddelta^2 + W(delta) [d^2/time^2], conserved for eta = 0 and
        decreasing as -12 eta ddelta^2 otherwise.
    v_s, delta0, eta : the inputs; delta_s : the minimum of W (the shocked state);
    delta_sol : the solitary-wave peak (W = 0) for this v_S;
    t_peak, delta_peak : the first maximum of delta(t~), located by a solve_ivp event
        (the solitary-wave peak for eta = 0, the first overshoot for an oscillatory
        shock); nan if delta rises monotonically;
    success, message : from scipy.integrate.solve_ivp.
    All arrays have shape (n_points,).
    """

    t: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray
    u: np.ndarray
    energy: np.ndarray
    v_s: float
    delta0: float
    eta: float
    delta_s: float
    delta_sol: float
    t_peak: float
    delta_peak: float
    success: bool
    message: str


@dataclass(frozen=True)
class _ScaledOde:
    """The App. B ODE for z = (delta - delta0)/(delta_S - delta0), y = (z, dz/dt~).

    z'' = -c_force xi_c D(xi_c) + c_lin z - 12 eta z', xi = jump z, xi_c = max(xi, -delta0)
    (no tension below delta = 0), D the divided difference of delta^(alpha-1): this is
    -dW/ddelta / jump - 12 eta z'.  Scaling by the jump makes atol meaningful at any
    amplitude.  Python floats and ``math`` only: the solver calls ``rhs`` at every stage.

    delta0, jump [d]; p = alpha - 1 [-]; c_force = 12 eps/(m jump) [d^(1-alpha)/time^2];
    c_lin = 3 v^2/R^2 with v the model speed [1/time^2]; eta [1/time].
    """

    delta0: float
    jump: float
    p: float
    c_force: float
    c_lin: float
    eta: float

    def rhs(self, _t, y):
        """(z', z'') at state y = (z, z'), a list of two floats."""
        xi = self.jump * y[0]
        xi_c = max(xi, -self.delta0)
        force = -self.c_force * xi_c * dd1_scalar(xi_c, self.delta0, self.p)
        return [y[1], force + self.c_lin * y[0] - 12.0 * self.eta * y[1]]


def _scaled_ode(v_s, d0, eta, delta_s, *, alpha, R, m, eps, exact_density):
    """The :class:`_ScaledOde` of speed v_s [d/time] between delta0 and delta_S [d]."""
    v2 = float(lagrangian_v2(v_s, d0, R, exact_density))
    h = delta_s - d0
    return _ScaledOde(d0, h, alpha - 1.0, 12.0 * eps / m / h, 3.0 * v2 / R**2, eta)


def _wave_inputs(v_s, u_p, delta0, eta, kw):
    """Validated (v_s, delta0, eta, delta_S) as floats; ValueError for no steady wave.

    Exactly one of v_s [d/time] and u_p [d/time] is given; v_S = shock_speed(u_p).
    delta_S is the minimum of W, which exists only for v_S > c0 and alpha > 2.
    """
    if kw["alpha"] == 2.0:
        raise ValueError("alpha = 2: W is quadratic, no solitary wave or shocked state")
    if (v_s is None) == (u_p is None):
        raise ValueError("give exactly one of v_s and u_p")
    d0 = float(delta0)
    eta = float(eta)
    if d0 < 0 or eta < 0:
        raise ValueError("delta0 and eta must be >= 0")
    if v_s is None:
        v_s = float(shock_speed(u_p, d0, **kw))
    v_s = float(v_s)
    ds = float(overlap_from_shock_speed(v_s, d0, **kw))
    if not np.isfinite(ds) or ds <= d0:
        raise ValueError("v_s must exceed the sound speed c0 for a travelling wave")
    return v_s, d0, eta, ds


def _start_off_maximum(w2_0, eta, perturbation):
    """Growth rate and initial state on the unstable manifold of the maximum delta0 of W.

    Linearised about delta0, z'' = -W''(delta0) z - 12 eta z' has the growing mode
    exp(lam t~), lam = -6 eta + sqrt(36 eta^2 - W''(delta0)) > 0 for W''(delta0) < 0
    (v_S > c0); at delta0 = 0 this is the leading-order growth delta ~ e
    exp(sqrt(3) v_S t~/R) for alpha > 2.  The start is z = perturbation on that mode.

    w2_0 [1/time^2], eta [1/time] -> (lam [1/time], [z, z'] [-, 1/time]).
    """
    lam = -6.0 * eta + math.sqrt(36.0 * eta**2 - w2_0)
    return lam, [perturbation, lam * perturbation]


def _default_atol(rtol, lam, w2_s):
    """Absolute tolerances [z, z'] of the scaled state: 1e-3 rtol times (1, fastest rate).

    Absolute tolerances far below the round-off of the right-hand side (which cancels to
    O(1e-16) near delta_S) make the step size collapse; errors in the tiny initial state
    only shift the profile in t~ or decay.  lam, w2_s: growth rate [1/time] and W''
    at delta_S [1/time^2].
    """
    rate = max(lam, math.sqrt(w2_s))
    return [1e-3 * rtol, 1e-3 * rtol * rate]


def _peak_event(terminal):
    """solve_ivp event: dz/dt~ crosses zero from above, i.e. a maximum of delta(t~)."""

    def peak(_t, y):
        return y[1]

    peak.direction = -1.0
    peak.terminal = terminal
    return peak


def _solitary_span(ode, y0, t_grow, period, opts):
    """(0, 2 t_peak) for eta = 0: one whole solitary wave, symmetric about its peak.

    t_peak comes from a preliminary integration stopped at the first maximum; its
    horizon 10 (t_grow + 10 period) is far beyond the growth time t_grow [time] plus a
    few periods [time] of W at delta_S.  RuntimeError if no peak is found.
    """
    from scipy.integrate import solve_ivp  # lazily: see theory.master

    pre = solve_ivp(
        ode.rhs, (0.0, 10.0 * (t_grow + 10.0 * period)), y0, events=_peak_event(True), **opts
    )
    if pre.t_events[0].size == 0:
        raise RuntimeError(f"no solitary-wave peak found: {pre.message}")
    return (0.0, 2.0 * float(pre.t_events[0][0]))


def _shock_span(eta, w2_s, t_grow, period):
    """(0, t_grow + 2 period + 25/kappa) for eta > 0: the tail has relaxed by ~e^-25.

    kappa is the slowest decay rate of the linearised oscillator about delta_S,
    z'' = -w2_s z - 12 eta z': 6 eta - sqrt(36 eta^2 - w2_s) when overdamped, 6 eta
    otherwise.  eta [1/time], w2_s [1/time^2], t_grow and period [time].
    """
    disc = 36.0 * eta**2 - w2_s
    kappa = 6.0 * eta - (math.sqrt(disc) if disc > 0 else 0.0)
    return (0.0, t_grow + 2.0 * period + 25.0 / kappa)


def _assemble_profile(sol, t, ode, v_s, delta_s, kw):
    """The :class:`SteadyProfile` on the grid t [time] from a solve_ivp result ``sol``.

    ``sol`` needs ``t_events``, ``y_events`` (of :func:`_peak_event`), ``success``,
    ``message`` and, if successful, the dense output ``sol.sol``; a failed solution
    gives nan profiles.  kw: the model parameters (alpha, R, m, eps, exact_density).
    """
    d0, h = ode.delta0, ode.jump
    if sol.t_events[0].size:
        t_peak = float(sol.t_events[0][0])
        delta_peak = d0 + h * float(sol.y_events[0][0][0])
    else:
        t_peak = delta_peak = math.nan
    z, zp = sol.sol(t) if sol.success else (np.full_like(t, np.nan), np.full_like(t, np.nan))
    delta = d0 + h * z
    ddelta = h * zp
    energy = 0.5 * ddelta**2 + effective_potential(delta, v_s, d0, **kw)
    u = v_s * (delta - d0) / (2.0 * kw["R"] - d0)
    return SteadyProfile(
        t,
        delta,
        ddelta,
        u,
        energy,
        v_s,
        d0,
        ode.eta,
        delta_s,
        float(solitary_overlap(v_s, d0, **kw)),
        t_peak,
        delta_peak,
        bool(sol.success),
        str(sol.message),
    )


def steady_profile(
    v_s=None,
    delta0=0.0,
    eta=0.0,
    *,
    u_p=None,
    t_span=None,
    n_points=4001,
    perturbation=1e-8,
    rtol=1e-10,
    atol=None,
    method="DOP853",
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
):
    """Integrate the steady-wave ODE of App. B from the undisturbed state.

    d^2 delta/dt~^2 = -dW/ddelta(delta, v_S) - 12 eta d delta/dt~    (App. B, Eq. field),

    with scipy.integrate.solve_ivp, starting on the unstable manifold of the maximum
    delta0 of W at delta = delta0 + perturbation (delta_S - delta0).  With eta = 0 the
    solution is the solitary wave: it peaks at delta_sol, W(delta_sol) = 0, and returns
    to delta0 (a homoclinic orbit: the closest approach to delta0 after the peak is
    ~ sqrt(rtol) (delta_S - delta0), after which integration errors, amplified by the
    saddle, carry it away again).  With eta > 0 it decays to the minimum delta_S of W,
    the shocked state of Sec. IV, oscillating about it iff eta < eta_c
    (:func:`critical_viscosity`); eta = eta_dashpot/m for the simulation's dashpot
    (:func:`~granshock_cli.theory.chain.damping_from_dashpot`).

    Parameters
    ----------
    v_s, u_p : float, optional
        Front speed (> c0) or piston speed [d/time]; give exactly one (v_S from
        :func:`~granshock_cli.theory.shock.shock_speed` for u_p).
    delta0 : float
        Precompression overlap [d], >= 0.
    eta : float
        Paper's damping coefficient [1/time], >= 0.
    t_span : (float, float), optional
        Range of t~ [time].  Default: 0 to t_grow + 2 T_S + 25/kappa for eta > 0 (kappa
        the slowest decay rate at delta_S, T_S = 2 pi/sqrt(W''(delta_S)),
        t_grow = ln(1/perturbation)/lam), so the tail has relaxed by ~e^-25; for eta = 0,
        twice the time of the peak, found by a preliminary integration.
    n_points : int
        Number of points of the returned uniform grid (dense output).
    perturbation : float
        Initial offset from delta0 relative to delta_S - delta0 [-].
    rtol, atol, method : float, float, str
        solve_ivp's method and tolerances on the scaled state (delta - delta0)/(delta_S -
        delta0) and its derivative; atol defaults to 1e-3 rtol (1, the fastest rate).
    alpha, R, m, eps, exact_density :
        Model parameters (docs/model.md); with ``exact_density`` v_s is a lab speed.

    Returns a :class:`SteadyProfile`.
    """
    a = check_alpha(alpha)
    kw = {"alpha": a, "R": R, "m": m, "eps": eps, "exact_density": exact_density}
    v_s, d0, eta, ds = _wave_inputs(v_s, u_p, delta0, eta, kw)
    ode = _scaled_ode(v_s, d0, eta, ds, **kw)
    w2_0 = float(effective_potential_curvature(d0, v_s, d0, **kw))
    lam, y0 = _start_off_maximum(w2_0, eta, perturbation)
    w2_s = float(shock_curvature(ds, d0, alpha=a, m=m, eps=eps))
    if atol is None:
        atol = _default_atol(rtol, lam, w2_s)
    opts = {"method": method, "rtol": rtol, "atol": atol}
    if t_span is None:
        period = 2.0 * math.pi / math.sqrt(w2_s)
        t_grow = math.log(1.0 / perturbation) / lam
        if eta == 0.0:
            t_span = _solitary_span(ode, y0, t_grow, period, opts)
        else:
            t_span = _shock_span(eta, w2_s, t_grow, period)
    from scipy.integrate import solve_ivp  # lazily: see theory.master

    sol = solve_ivp(ode.rhs, t_span, y0, events=_peak_event(False), dense_output=True, **opts)
    t = np.linspace(t_span[0], t_span[1], n_points)
    return _assemble_profile(sol, t, ode, v_s, ds, kw)


def count_overshoots(delta, delta_s, delta0, *, tol=1e-7):
    """Number of crossings of delta_S by a profile delta(t~) (App. B shock profiles).

    Samples within tol (delta_S - delta0) of delta_S are ignored, so numerical noise in
    the tail is not counted (the default suits the default rtol = 1e-10 of
    :func:`steady_profile`; successive overshoots shrink by exp(-pi z/sqrt(1 - z^2)),
    z = eta/eta_c, so close to eta_c only a small tol sees two of them).  A monotonic
    (overdamped) profile gives 0 (an overdamped linear oscillator crosses at most once);
    an oscillatory one gives >= 2.

    delta : 1D array [d]; delta_s, delta0 : float [d] -> int.
    """
    d = np.asarray(delta, float) - delta_s
    big = np.abs(d) > tol * (delta_s - delta0)
    signs = np.sign(d[big])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


@dataclass(frozen=True)
class ProfileClassification:
    """Result of :func:`classify_profile`.

    linear : "oscillatory" or "monotonic" from the linearised criterion eta vs eta_c.
    numerical : the same from the ODE solution (>= 2 crossings of delta_S is
        oscillatory), or None if not computed.
    eta_c : critical viscosity [1/time]; n_crossings : crossings found (or None).
    """

    linear: str
    numerical: str | None
    eta_c: float
    n_crossings: int | None

    @property
    def agree(self) -> bool:
        return self.numerical is None or self.numerical == self.linear


def classify_profile(
    v_s,
    delta0,
    eta,
    *,
    numerical=True,
    tol=1e-7,
    alpha=2.5,
    R=DEFAULT_R,
    m=DEFAULT_MASS,
    eps=DEFAULT_EPS,
    exact_density=False,
    **ode_kwargs,
):
    """Oscillatory or monotonic shock profile at damping eta (App. B, Shock waves).

    Linearised criterion: "oscillatory" iff eta < eta_c = sqrt(W''(delta_S))/6.  With
    ``numerical=True`` the ODE is integrated by :func:`steady_profile` (extra keyword
    arguments are passed on) and the crossings of delta_S are counted by
    :func:`count_overshoots` with tolerance ``tol``.  Scalars only.

    v_s [d/time], delta0 [d], eta [1/time] -> :class:`ProfileClassification`.
    """
    kw = {"alpha": alpha, "R": R, "m": m, "eps": eps, "exact_density": exact_density}
    eta_c = float(critical_viscosity(v_s, delta0, **kw))
    linear = "oscillatory" if eta < eta_c else "monotonic"
    if not numerical:
        return ProfileClassification(linear, None, eta_c, None)
    prof = steady_profile(v_s, delta0, eta, **kw, **ode_kwargs)
    n = count_overshoots(prof.delta, prof.delta_s, prof.delta0, tol=tol)
    return ProfileClassification(linear, "oscillatory" if n >= 2 else "monotonic", eta_c, n)
