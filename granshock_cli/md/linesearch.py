"""A line search on the enthalpy that accepts on the directional derivative near convergence.

Close to the minimum of a jammed packing the enthalpy changes of a step fall
below its round-off (~1e-16 of U per step near the tolerance, measured), so a
sufficient-decrease test on the values alone rejects good steps. Hager and
Zhang's approximate Wolfe conditions (SIAM J. Optim. 16, 170 (2005)) accept a
step whose slope has fallen to sigma x the initial one when the value has not
risen by more than its round-off eps_k:

    Wolfe:        phi(t) <= phi(0) + delta t phi'(0)   and   phi'(t) >= sigma phi'(0)
    approximate:  (2 delta - 1) phi'(0) >= phi'(t) >= sigma phi'(0)  and  phi(t) <= phi(0) + eps_k

A trial that fails is bracketed (phi' >= 0, or the value above phi(0) + eps_k)
and the bracket shrunk by the secant of the slopes, which are exact to
round-off where the values are not; a trial that is still going downhill
steeply extrapolates (x4). The evaluations are the callers' (one pass of
:func:`granshock_cli.md.enthalpy.evaluate` each); this control flow is a few
scalar operations per trial.
"""

from __future__ import annotations

from dataclasses import dataclass

DELTA = 1e-4  # sufficient decrease
EPS_REL = 1e-10  # eps_k / |U|: the round-off allowed in the value (U's sum of ~N terms)
MAX_TRIALS = 20
EXPAND = 4.0
SAFE = 1e-3  # a bracket trial keeps this fraction of the bracket from its ends


@dataclass
class Trial:
    t: float
    phi: float
    dphi: float


def accepts(tr: Trial, phi0: float, dphi0: float, sigma: float, eps_k: float) -> bool:
    """Wolfe or approximate Wolfe (the module doc) at ``tr``."""
    if tr.dphi < sigma * dphi0:
        return False
    if tr.phi <= phi0 + DELTA * tr.t * dphi0:
        return True
    return tr.dphi <= (2.0 * DELTA - 1.0) * dphi0 and tr.phi <= phi0 + eps_k


def search(probe, phi0: float, dphi0: float, t0: float, sigma: float, eps_k: float,
           t_max: float = float("inf")):
    """Search along a descent direction (dphi0 < 0) from step t0.

    probe(t) evaluates the enthalpy at step t and returns a :class:`Trial`; the
    caller keeps what it computed for the last probe. Returns (accepted Trial
    or None, number of probes). After MAX_TRIALS probes without a Wolfe step,
    the longest step that lowered phi (within eps_k) is probed again and
    returned (a rearranging packing's slope can jump at contacts, where the
    curvature condition is never met: pcg stopped on it at N = 2000); None:
    not even that (the direction is no use: the caller resets its memory)."""
    lo = Trial(0.0, phi0, dphi0)
    hi = None
    t = min(t0, t_max)
    for n in range(1, MAX_TRIALS + 1):
        tr = probe(t)
        if accepts(tr, phi0, dphi0, sigma, eps_k):
            return tr, n
        if tr.dphi >= 0.0 or tr.phi > phi0 + eps_k:
            hi = tr
        else:
            lo = tr
        if hi is None:
            if t >= t_max:
                return None, n
            t = min(EXPAND * t, t_max)
            continue
        w = hi.t - lo.t
        den = hi.dphi - lo.dphi
        t = (lo.t * hi.dphi - hi.t * lo.dphi) / den if den > 0.0 else lo.t + 0.5 * w
        t = min(max(t, lo.t + SAFE * w), hi.t - SAFE * w)
    if lo.t > 0.0:
        return probe(lo.t), MAX_TRIALS + 1
    return None, MAX_TRIALS
