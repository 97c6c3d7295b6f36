"""Preconditioned L-BFGS and nonlinear CG on the enthalpy of a packing, box included.

The function is H = U + P_t V (V = Lx Ly, or Lx Ly Lz for spheres) in the absolute
coordinates of :mod:`granshock_cli.scenes.newton` (grains, then the box:
independent Lx, Ly[, Lz]; isotropic one log-scale u, L_a = L_a0 e^u; fixed none); its minimum is a
force-balanced packing with sigma_aa = P_t, the state FIRE and Newton reach
(converged: max |F_i| <= force_tol x the mean contact force and |sigma_aa -
P_t| <= stress_tol x P_t, judged as :func:`newton.measure` does).

Why: FIRE's iterations near jamming follow the conditioning (omega_max /
omega_min ~ Lx delta^(-1/4)), and the slow modes of a marginal
packing are in the contact stiffness matrix K, so P = K + mu I
(:mod:`granshock_cli.scenes.precon`) as the initial inverse Hessian of L-BFGS
(Packwood et al., J. Chem. Phys. 144, 164109 (2016)) removes most of it.
P is refreshed every ``refresh`` iterations; contacts that open or close in
between only make it a little less exact.

One iteration: the direction (the two-loop recursion around one solve with
P's factors; or PR+ conjugate gradient), then a line search
(:mod:`granshock_cli.md.linesearch`) whose every trial is one pass of
:func:`granshock_cli.md.enthalpy.evaluate` (energy, gradient, virial and the
convergence statistics together). All O(N) work is in Numba; the control flow
is Python, a few microseconds a trial. The iterate is kept unwrapped in y
(see :mod:`granshock_cli.md.enthalpy`), wrapped only at refreshes (where the
memory's differences are already formed); a trial whose grains have moved
half the skin from the list build rebuilds the list, as FIRE does.

Near the tolerance the run may hand over to :func:`newton.relax` (from a force
residual of ``newton_at``: 3-8 Newton steps from 1e-5); a Newton that does not
converge leaves a state no worse than it found, and the minimiser goes on from
there with a fresh memory.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from granshock_cli.md import enthalpy, linesearch
from granshock_cli.md.bundles import law_terms
from granshock_cli.md.jit import serial
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import newton
from granshock_cli.scenes import precon as pmod

BOX_DOFS = {"independent": 2, "isotropic": 1, "fixed": 0}


@dataclass(frozen=True)
class Params:
    """method: "lbfgs" or "cg" (Polak-Ribiere+). precon: a method of
    :data:`granshock_cli.scenes.precon.METHODS` ("identity": none). memory: L-BFGS
    pairs kept. refresh: iterations between rebuilds of P. sigma: the slope
    reduction the line search asks for (0.9 L-BFGS, 0.1 CG: CG needs nearly
    exact searches). The default refresh costs the least CPU (fewer refreshes,
    more iterations; benchmarks/NOTES.md). max_step:
    cap on a grain's displacement at the first trial of a step without memory
    [d]. max_move: cap on a grain's displacement in any one iteration [d].
    t_grow: the first trial step is min(1, t_grow x the last accepted one)
    (None: 1): while the packing rearranges the accepted steps are ~0.1 (a
    unit step closes the gaps of contacts K does not hold yet), so a unit
    first trial wastes evaluations. newton_at: force residual from which Newton
    is tried (None: never). max_iter: iterations before giving up."""

    method: str = "lbfgs"
    precon: str = "splu-mmd"
    memory: int = 8
    refresh: int = 300
    mu_rel: float = pmod.MU_REL
    sigma: float | None = None
    max_step: float = 0.05
    max_move: float = math.inf
    t_grow: float | None = 2.0
    newton_at: float | None = None
    newton_tries: int = 3
    max_iter: int = 200_000


@dataclass
class Result:
    converged: bool
    status: str
    iterations: int
    force_evals: int
    force_residual: float
    stress_error: float
    path: str
    refreshes: int = 0
    rebuilds: int = 0
    newton_steps: int = 0
    resets: int = 0  # memory resets after a failed line search or an uphill direction
    seconds: dict = field(default_factory=dict)  # CPU seconds by part of the iteration
    trials: dict = field(default_factory=dict)  # line searches by their number of probes


class Enthalpy:
    """H(z) and its gradient for ``system`` at pressure P_t, z the reduced vector
    (the D coordinates of each grain, then the box's DOFs)."""

    def __init__(self, system: System, pressure: float, box_mode: str):
        if system.box.x_lo != 0.0:
            raise ValueError("the enthalpy minimisers need the left wall at x = 0")
        self.system = system
        self.p = float(pressure) if box_mode != "fixed" else 0.0
        self.mode = box_mode
        self.n = system.n
        self.dim = system.box.dim
        self.nb = self.dim if box_mode == "independent" else BOX_DOFS[box_mode]
        self.l0 = system.box.lengths  # (Lx, Ly[, Lz]) at the start [d]
        self.power = law_terms(system.law).normal
        self.evals = 0
        self.rebuilds = 0
        system.ensure_list()

    def size(self) -> int:
        return self.dim * self.n + self.nb

    def pack(self) -> np.ndarray:
        """z of the system's current state."""
        z = np.empty(self.size())
        z[: self.dim * self.n] = self.system.pos.ravel()
        box = self.system.box
        if self.mode == "independent":
            z[-self.dim:] = box.lengths
        elif self.mode == "isotropic":
            z[-1] = math.log(box.x_hi / self.l0[0])
        return z

    def box_of(self, z) -> tuple[float, ...]:
        """The D box lengths (Lx, Ly[, Lz]) [d] of z."""
        if self.mode == "independent":
            return tuple(float(v) for v in z[-self.dim:])
        if self.mode == "isotropic":
            s = math.exp(z[-1])
            return tuple(length * s for length in self.l0)
        return self.l0

    def _box(self, lengths) -> Box:
        return Box(0.0, *lengths)

    def unpack(self, z) -> None:
        """Put z into the system (positions wrapped) and evaluate its forces."""
        s = self.system
        s.pos[:] = z[: self.dim * self.n].reshape(self.n, self.dim)
        s.box = self._box(self.box_of(z))
        s.wrap()
        s.compute_forces(stats=False)

    def _ensure_list(self, zpos, lengths):
        nl = self.system.nl
        periods = lengths[1:]
        room = nl.skin - abs(periods[0] - nl.ref_ly)
        if self.dim == 3:
            room -= abs(periods[1] - nl.ref_lz)
        ref = (nl.ref_ly, nl.ref_lz if self.dim == 3 else 1.0)
        if room > 0.0 and not enthalpy.moved_beyond(zpos, nl.ref_pos, ref, 0.25 * room * room):
            return
        s = self.system
        s.pos[:] = zpos
        s.box = Box(0.0, s.box.x_hi, *periods)
        s.rebuild()
        self.rebuilds += 1

    def __call__(self, z, g):
        """phi = H - H(start) (differences keep P_t V's round-off out of it) and
        g = dH/dz into ``g``; returns (phi, U, (residual, stress error))."""
        n, dim = self.n, self.dim
        zpos = z[: dim * n].reshape(n, dim)
        lengths = self.box_of(z)
        self._ensure_list(zpos, lengths)
        nl, s = self.system.nl, self.system
        box3 = (*lengths, 1.0) if dim == 2 else lengths
        u, w, dl, ncont, fsum, fmax2 = enthalpy.evaluate(
            zpos, s.radius, s.wall_eps, (nl.start, nl.index, nl.eps), box3, self.power,
            g[: dim * n].reshape(n, dim))
        self.evals += 1
        p = self.p
        vol = math.prod(lengths)
        # dH/dL_a = dU/dL_a + P_t V / L_a, V / L_a as the product of the others
        glen = [dl[a] + p * math.prod(lengths[b] for b in range(dim) if b != a)
                for a in range(dim)]
        if self.mode == "independent":
            g[-dim:] = glen
        elif self.mode == "isotropic":
            g[-1] = sum(lengths[a] * glen[a] for a in range(dim))
        phi = u + p * self._volume_change(lengths)
        fmean = fsum / ncont if ncont > 0 else 0.0
        residual = math.sqrt(fmax2) / fmean if fmean > 0.0 else math.inf
        err = newton.stress_error([w[a] / vol for a in range(dim)], p, self.mode)
        return phi, u, (residual, err)

    def _volume_change(self, lengths) -> float:
        """V - V0 as a telescoping sum of one-length changes, sum_a L0_<a (L_a - L0_a)
        L_>a (each term small, so the difference keeps its digits where V - V0 formed
        directly would not)."""
        l0 = self.l0
        total = 0.0
        for a in range(len(lengths)):
            term = lengths[a] - l0[a]
            for b in range(len(lengths)):
                if b < a:
                    term *= l0[b]
                elif b > a:
                    term *= lengths[b]
            total += term
        return total

    def wrap(self, z) -> None:
        """Wrap z's y (and z) into [0, L) (at a refresh: the memory holds differences only)."""
        lengths = self.box_of(z)
        for axis in range(1, self.dim):
            c = z[axis: self.dim * self.n: self.dim]
            c -= lengths[axis] * np.floor(c / lengths[axis])


@serial
def _first_loop(q, s_mem, y_mem, rho, alpha, order):
    """The two-loop recursion's first half, newest pair first: q <- q - a_k y_k."""
    for idx in range(order.shape[0]):
        k = order[idx]
        a = rho[k] * enthalpy.dot(s_mem[k], q)
        alpha[k] = a
        enthalpy.axpy(q, -a, y_mem[k])


@serial
def _second_loop(r, s_mem, y_mem, rho, alpha, order):
    """The second half, oldest pair first: r <- r + (a_k - b_k) s_k."""
    for idx in range(order.shape[0] - 1, -1, -1):
        k = order[idx]
        b = rho[k] * enthalpy.dot(y_mem[k], r)
        enthalpy.axpy(r, alpha[k] - b, s_mem[k])


class Memory:
    """The L-BFGS pairs (s_k, y_k) in a ring, newest last."""

    def __init__(self, m: int, size: int):
        self.s = np.zeros((m, size))
        self.y = np.zeros((m, size))
        self.rho = np.zeros(m)
        self.alpha = np.zeros(m)
        self.count = 0
        self.head = 0  # next slot
        self.gamma = 1.0

    def push(self, s, y) -> bool:
        sy = enthalpy.dot(s, y)
        yy = enthalpy.dot(y, y)
        if not sy > 1e-12 * math.sqrt(enthalpy.dot(s, s) * yy):
            return False  # no positive curvature along s: the pair would spoil H's inverse
        m = len(self.rho)
        self.s[self.head] = s
        self.y[self.head] = y
        self.rho[self.head] = 1.0 / sy
        self.gamma = sy / yy
        self.head = (self.head + 1) % m
        self.count = min(self.count + 1, m)
        return True

    def order(self) -> np.ndarray:
        m = len(self.rho)
        return np.array([(self.head - 1 - a) % m for a in range(self.count)], dtype=np.int64)

    def clear(self) -> None:
        self.count = 0
        self.head = 0


class _Clock:
    def __init__(self):
        self.sec: dict[str, float] = {}

    def add(self, key, t0):
        t = time.process_time()
        self.sec[key] = self.sec.get(key, 0.0) + t - t0
        return t


def minimize(system: System, pressure: float, box_mode: str, force_tol: float,
             stress_tol: float, params: Params = Params(), progress=None,
             report_every: int = 1000) -> Result:
    """Minimise the enthalpy of ``system`` in place to force_tol and stress_tol.

    Velocities are zeroed; at the end ``system.force`` holds the final forces.
    ``progress(it, force residual, stress error)`` every ``report_every`` iterations.
    Raises nothing on failure: see :attr:`Result.converged` and ``status``.
    """
    box_mode = box_mode if box_mode in BOX_DOFS else "fixed"
    system.vel[:] = 0.0
    problem = Packing(system, pressure, box_mode, force_tol, stress_tol, params)
    z, res = descend(problem, problem.fn.pack(), params, progress, report_every)
    problem.fn.unpack(z)
    system.vel[:] = 0.0
    res.force_evals = problem.fn.evals
    res.rebuilds = problem.fn.rebuilds
    return res


class Packing:
    """The enthalpy minimisation of a packing as :func:`descend` takes it:
    evaluate, converged, refresh (P at the current state), handover (Newton)."""

    def __init__(self, system, pressure, box_mode, force_tol, stress_tol, params):
        self.system, self.pressure, self.box_mode = system, pressure, box_mode
        self.tols = (force_tol, stress_tol)
        self.params = params
        self.fn = Enthalpy(system, pressure, box_mode)
        self.n = system.n
        self.dim = system.box.dim
        self.clock = _Clock()

    def evaluate(self, z, g):
        return self.fn(z, g)

    def converged(self, conv) -> bool:
        return conv[0] <= self.tols[0] and conv[1] <= self.tols[1]

    def refresh(self, z) -> pmod.Factor:
        """P's factors at z (z wrapped in y first, and the list rebuilt there)."""
        clock = self.clock
        t0 = time.process_time()
        self.fn.wrap(z)
        self.fn.unpack(z)
        self.system.rebuild()
        t0 = clock.add("list", t0)
        p, _, _ = pmod.assemble(self.system, self.box_mode, self.params.mu_rel)
        t0 = clock.add("assemble", t0)
        factor = pmod.factorise(p, self.params.precon, self.dim * self.n, self.dim)
        clock.add("factorise", t0)
        return factor

    def handover(self, z):
        """Newton from z; z takes the state it left (never worse). (converged, steps)."""
        t0 = time.process_time()
        self.fn.unpack(z)
        res = newton.relax(self.system, self.pressure, self.box_mode, *self.tols)
        z[:] = self.fn.pack()
        self.clock.add("newton", t0)
        return res.converged, res.steps


def descend(problem, z, params: Params, progress=None, report_every: int = 1000):
    """L-BFGS or PR+ CG (``params.method``) from z on ``problem``; (z, Result).

    problem: evaluate(z, g) -> (phi, |phi| scale, conv) writing the gradient
    into g; converged(conv); refresh(z) -> a :class:`~granshock_cli.scenes.precon.
    Factor` (may change z to an equivalent state); handover(z) -> (converged,
    steps), changing z; n, dim: grains and D (the first D n entries of z), for the
    step caps;
    clock: a _Clock the CPU seconds go to.
    """
    return _Descent(problem, z, params).run(progress, report_every)


class _Descent:
    """One :func:`descend`: the iterate and its gradient, the trial point the line
    search evaluates, the curvature history, and the counts the Result reports."""

    def __init__(self, problem, z, params: Params):
        self.problem, self.params, self.clock = problem, params, problem.clock
        size = len(z)
        self.z, self.g = z.copy(), np.empty(size)
        self.zt, self.gt = np.empty(size), np.empty(size)
        self.sigma = params.sigma if params.sigma is not None else (
            0.9 if params.method == "lbfgs" else 0.1)
        self.mem = Memory(params.memory, size)
        self.factor = None
        self.refreshes = self.newton_steps = self.resets = self.tries = self.evals = 0
        self.path = params.method if params.precon == "identity" else "p" + params.method
        self.last: dict = {}
        self.trials: dict[int, int] = {}
        self.d = None
        self.d_prev = self.g_prev = self.zg_prev = None  # CG: last direction, gradient, P^-1 g
        self.t_prev = self.dphi_prev = None
        self.newton_at = params.newton_at
        self.since = params.refresh
        self.phi = self.u = self.conv = None

    def run(self, progress, report_every: int):
        t_start = time.process_time()
        status = "max_iter"
        it = 0
        self.evaluate()
        while True:
            if self.problem.converged(self.conv):
                status = "converged"
                break
            if it >= self.params.max_iter:
                break
            if progress is not None and it % report_every == 0:
                progress(it, *self.conv)
            if self.handover():
                continue
            if self.since >= self.params.refresh:
                self.refresh()
            outcome = self.step()
            if outcome == "failed":
                status = "line_search_failed"
                break
            if outcome == "reset":
                continue
            it += 1
            self.since += 1
        self.clock.sec["total"] = time.process_time() - t_start
        return self.z, Result(status == "converged", status, it, self.evals, self.conv[0],
                              self.conv[1], self.path, self.refreshes, 0, self.newton_steps,
                              self.resets, self.clock.sec, dict(sorted(self.trials.items())))

    def evaluate(self) -> None:
        self.phi, self.u, self.conv = self.problem.evaluate(self.z, self.g)
        self.evals += 1

    def probe(self, t: float) -> linesearch.Trial:
        """The line search's trial z + t d, evaluated into (zt, gt)."""
        t0 = time.process_time()
        enthalpy.axpy_to(self.zt, self.z, t, self.d)
        phi, u, conv = self.problem.evaluate(self.zt, self.gt)
        self.evals += 1
        self.clock.add("evaluate", t0)
        self.last.update(u=u, conv=conv)
        return linesearch.Trial(t, phi, enthalpy.dot(self.gt, self.d))

    def forget(self) -> None:
        """Drop the curvature history (the L-BFGS pairs, CG's last direction)."""
        self.mem.clear()
        self.d_prev = None

    def handover(self) -> bool:
        """Newton's method once the residual is below newton_at; True if it converged
        (a failed try drops the history and waits for a 10x smaller residual)."""
        p = self.params
        if self.newton_at is None or self.conv[0] > self.newton_at or \
                self.tries >= p.newton_tries:
            return False
        self.tries += 1
        ok, steps = self.problem.handover(self.z)
        self.newton_steps += steps
        self.evaluate()
        if ok:
            self.path += "+newton"
            return True
        self.forget()
        self.newton_at *= 0.1
        return False

    def refresh(self) -> None:
        self.factor = self.problem.refresh(self.z)
        self.refreshes += 1
        self.since = 0
        self.d_prev = None  # CG restarts with a new P (its beta needs one P)
        self.evaluate()

    def step(self) -> str:
        """One direction and line search: "moved", "reset" (no acceptable step: the
        history dropped) or "failed" (none along steepest descent either)."""
        p, clock, g = self.params, self.clock, self.g
        t0 = time.process_time()
        d, zg = _direction(p, self.mem, self.factor, g, self.d_prev, self.g_prev,
                           self.zg_prev, clock)
        t0 = clock.add("direction", t0)
        dphi0 = enthalpy.dot(g, d)
        if not dphi0 < 0.0:
            self.forget()
            self.resets += 1
            zg = self.factor.solve(g)
            d = -zg
            dphi0 = enthalpy.dot(g, d)
        self.d = d
        fresh = self.mem.count == 0 and self.d_prev is None
        grain_step = max(enthalpy.max_grain_step(d, self.problem.n, self.problem.dim), 1e-300)
        t_init = self.first_trial(fresh, dphi0, grain_step)
        eps_k = linesearch.EPS_REL * abs(self.u)
        tr, n_probes = linesearch.search(self.probe, self.phi, dphi0, t_init, self.sigma,
                                         eps_k, p.max_move / grain_step)
        self.trials[n_probes] = self.trials.get(n_probes, 0) + 1
        clock.add("linesearch", t0)
        if tr is None:
            if fresh:
                return "failed"
            self.forget()
            self.resets += 1
            return "reset"
        self.accept(tr, d, zg, dphi0)
        return "moved"

    def first_trial(self, fresh: bool, dphi0: float, grain_step: float) -> float:
        """The line search's first step: capped at max_step of grain motion without a
        history; unpreconditioned CG's t_prev dphi_prev / dphi0; else t_grow x the
        last step, at most 1."""
        p = self.params
        if fresh:
            return min(1.0, p.max_step / grain_step)
        if p.method == "cg" and p.precon == "identity" and self.t_prev is not None:
            return self.t_prev * self.dphi_prev / dphi0
        if p.t_grow is not None and self.t_prev is not None:
            return min(1.0, p.t_grow * self.t_prev)
        return 1.0

    def accept(self, tr, d, zg, dphi0: float) -> None:
        """Move to the accepted trial (zt, gt) and record the curvature pair."""
        t0 = time.process_time()
        if self.params.method == "lbfgs":
            self.mem.push(self.zt - self.z, self.gt - self.g)
        else:
            self.d_prev, self.g_prev, self.zg_prev = d, self.g.copy(), zg
        self.t_prev, self.dphi_prev = tr.t, dphi0
        self.z, self.zt = self.zt, self.z
        self.g, self.gt = self.gt, self.g
        self.phi, self.u, self.conv = tr.phi, self.last["u"], self.last["conv"]
        self.clock.add("update", t0)


def _direction(params, mem, factor, g, d_prev, g_prev, zg_prev, clock):
    """(the search direction at gradient g, P^-1 g for CG): the L-BFGS two-loop
    recursion with P^-1 (or gamma I) in the middle, or preconditioned PR+ CG."""
    if params.method == "lbfgs":
        q = g.copy()
        order = mem.order()
        _first_loop(q, mem.s, mem.y, mem.rho, mem.alpha, order)
        t0 = time.process_time()
        r = mem.gamma * q if params.precon == "identity" and mem.count else factor.solve(q)
        clock.add("solve", t0)
        _second_loop(r, mem.s, mem.y, mem.rho, mem.alpha, order)
        return -r, None
    t0 = time.process_time()
    zg = factor.solve(g)
    clock.add("solve", t0)
    if d_prev is None:
        return -zg, zg
    beta = max(0.0, enthalpy.dot(g - g_prev, zg) / enthalpy.dot(g_prev, zg_prev))
    return -zg + beta * d_prev, zg
