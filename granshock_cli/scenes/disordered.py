"""Jammed amorphous packings at a target mean overlap or pressure.

Protocol (walls in x, periodic in y, and in z for spheres, the geometry of the
shock runs; disks in 2D, spheres with ``scene.dimension: 3``):

1. radii uniform in [(1-p), (1+p)]/2, random positions at packing fraction
   ``minimize.phi_initial`` (over-compressed: every grain starts in contact), in
   a box Lx = aspect_ratio Ly (and Lz = Ly);
2. FIRE 2.0 on the enthalpy U + P V (V = Lx Ly, or Lx Ly Lz) with the box lengths as degrees of
   freedom (:mod:`granshock_cli.md.fire`), first loosely (forces and stresses
   to 1 %) at pressures a decade apart from 1e-2 down to the target (tighter
   intermediate stages only polish states the next stage rearranges anyway),
   then to ``minimize.force_tol`` at the target, Newton's method on the exact
   Hessian (:mod:`granshock_cli.scenes.newton`) finishing it when
   ``minimize.newton`` is on (by default for disks; spheres use FIRE alone);
3. a target overlap is reached by updating the pressure, P <- P (delta0 /
   delta)^(alpha - 1) (the Hertzian scaling), and re-minimising;
4. grains are sorted by x, so grain 0 is next to the piston and a shock run
   can integrate a prefix of the arrays.

A minimisation at the final force tolerance that stalls (no progress over a
window of iterations, see :class:`~granshock_cli.md.fire.FireParams`) is
restarted by FIRE a few times with a shorter step; if it still stalls, its
state is accepted with a warning (``fire_warning`` in the diagnostics and the
packing file) when its residual is within ``minimize.stall_accept_factor`` of
the tolerance, and is a RunFailure otherwise. The first minimisation, from
random positions, may use a wider neighbour skin (``minimize.push_off_skin``).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from granshock_cli.config import PackConfig
from granshock_cli.errors import RunFailure
from granshock_cli.md.fire import STALL_NEAR, FireParams, minimize
from granshock_cli.md.grain_table import G_WALL_CONTACTS
from granshock_cli.md.law_scales import time_unit
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import moduli, newton
from granshock_cli.scenes.law import law_from, overlap_guess, pressure_guess
from granshock_cli.scenes.packing import (
    Packing,
    contact_pairs,
    diagnose,
    find_rattlers,
    float64_residual_floor,
    masses,
    min_contacts,
)

STAGE_TOL = 1e-2  # force and stress tolerance of the intermediate pressure stages
ROUND_TOL = 1e-5  # force tolerance while hunting a target overlap
STAGE_START = 1e-2  # highest stage pressure [E*]
# From this many grains on, each minimisation starts from the grains renumbered
# in x order, so that a grain's neighbours are near it in memory (the random
# start's numbering misses the cache on every neighbour once the arrays outgrow
# it; benchmarks/NOTES.md). Smaller packings gain little, and keep their numbering
# and so their bits.
SORT_MIN = 4096


def mean_network_overlap(system: System) -> float:
    system.compute_forces(stats=False)
    i, j, delta, _ = contact_pairs(system)
    table, _ = system.grain_observables()
    rattler = find_rattlers(system.n, i, j, table[:, G_WALL_CONTACTS].astype(np.int64),
                            min_contacts(system.box.dim))
    keep = ~(rattler[i] | rattler[j])
    return float(delta[keep].mean()) if keep.any() else 0.0


def initial_state(cfg: PackConfig) -> System:
    """Random positions at packing fraction minimize.phi_initial: disks in Lx x Ly
    with Lx = aspect_ratio Ly, or spheres (4/3 pi R^3) in Lx x Ly x Ly."""
    sc = cfg.scene
    rng = np.random.default_rng(sc.seed)
    radius = 0.5 * rng.uniform(1.0 - sc.polydispersity, 1.0 + sc.polydispersity, sc.n_particles)
    n = sc.n_particles
    if sc.dimension == 3:
        volume = 4.0 / 3.0 * np.pi * np.sum(radius**3) / cfg.minimize.phi_initial
        ly = float(np.cbrt(volume / sc.aspect_ratio))
        lx = sc.aspect_ratio * ly
        pos = np.column_stack([rng.uniform(0.0, lx, n), rng.uniform(0.0, ly, n),
                               rng.uniform(0.0, ly, n)])
        box = Box(0.0, lx, ly, ly)
    else:
        area = np.pi * np.sum(radius**2) / cfg.minimize.phi_initial
        lx = math.sqrt(area * sc.aspect_ratio)
        ly = area / lx
        pos = np.column_stack([rng.uniform(0.0, lx, n), rng.uniform(0.0, ly, n)])
        box = Box(0.0, lx, ly)
    return System(
        pos, np.zeros_like(pos), radius, masses(radius, cfg.contact.mass), box,
        law_from(cfg), skin=cfg.neighbors.skin,
    )


def push_off_skin(cfg: PackConfig, system: System) -> float:
    """The skin [d] of the first minimisation: ``minimize.push_off_skin`` (default
    neighbors.skin), capped so that the periodic box stays wider than twice the
    neighbour cutoff (with room for the box to shrink by 10 %), never below
    neighbors.skin."""
    wanted = cfg.minimize.push_off_skin
    skin = cfg.neighbors.skin
    if wanted is None or wanted <= skin:
        return skin
    room = 0.45 * system.box.ly - 2.0 * float(system.radius.max())
    return max(skin, min(wanted, room))


class Relaxer:
    """FIRE on ``system`` at a set pressure, counting iterations and restarts.

    A minimisation that converges is returned; one that stalls (after FIRE's
    restarts) within ``minimize.stall_accept_factor`` of its tolerances is
    returned with a warning in :attr:`warnings`; anything else is a
    :class:`RunFailure` that says what to change. The first call runs at
    ``first_skin`` (the push-off from random positions), the rest at the
    system's own skin.
    """

    def __init__(self, system: System, cfg: PackConfig, progress=None, log=None,
                 first_skin: float | None = None, stall_tol: float = 0.0):
        mz = cfg.minimize
        self.system = system
        self.box_mode = mz.box
        self.stress_tol = mz.stress_tol
        self.accept = mz.stall_accept_factor
        # a stall is judged wherever its state could be accepted
        self.params = FireParams(force_tol=mz.force_tol, pressure_tol=mz.stress_tol,
                                 max_iter=mz.max_iter, dt_max=mz.dt_max,
                                 stall_near=max(STALL_NEAR, mz.stall_accept_factor))
        self.progress = progress
        # Stalls are judged only at force tolerances down to ``stall_tol``, the
        # final one, where float64 can be the limit. The loose stages and the overlap hunt
        # plateau for up to 92,000 iterations within 10x of their tolerance and
        # then converge by themselves (make fig5, delta0 = 1e-5; FIRE's
        # STALL_WINDOW): there a stall is left to max_iter.
        self.stall_tol = stall_tol
        self.log = log or (lambda msg: None)
        self.first_skin = first_skin
        self.iterations = 0
        self.newton = mz.newton
        self.newton_steps = 0
        self.newton_fallbacks = 0
        self.restarts = 0
        self.warnings: list[str] = []

    def __call__(self, pressure: float, force_tol: float, stage: str,
                 stress_tol: float | None = None):
        system = self.system
        law = system.law
        prm = replace(self.params, force_tol=force_tol,
                      pressure_tol=stress_tol or self.stress_tol,
                      stall_window=self.params.stall_window if force_tol <= self.stall_tol
                      else 0)
        report = self.progress
        skin = system.skin
        wide = self.iterations == 0 and self.first_skin is not None and self.first_skin != skin
        if system.n >= SORT_MIN:
            system.reorder(np.argsort(system.pos[:, 0], kind="stable"))
        if wide:
            system.set_skin(self.first_skin)
        res = minimize(
            system, prm, time_unit(law, overlap_guess(law, pressure, system.box.dim)), pressure,
            box_mode=self.box_mode,
            progress=(lambda it, r: report(stage, it, r)) if report else None,
        )
        if wide:
            system.set_skin(skin)
        self.iterations += res.iterations
        self.restarts += res.restarts
        if res.restarts:
            self.log(f"stage '{stage}': FIRE restarted {res.restarts} times after stalls")
        if res.converged:
            return res
        stalled = res.status in ("stalled", "no_progress")
        if stalled and res.excess <= self.accept:
            note = (f"stage '{stage}': FIRE stalled ({res.status}, {res.restarts} restarts) at "
                    f"force residual {res.force_residual:.3g} against a tolerance of "
                    f"{force_tol:.3g} (worst of force and stress: {res.excess:.3g} x their "
                    f"tolerances); accepted, within minimize.stall_accept_factor = "
                    f"{self.accept:g}")
            self.warnings.append(note)
            self.log("warning: " + note)
            return res
        raise self._failure(res, pressure, force_tol, stage, stalled)

    def _failure(self, res, pressure: float, force_tol: float, stage: str,
                 stalled: bool) -> RunFailure:
        what = (f"FIRE did not converge ({res.status}) at stage '{stage}' after "
                f"{res.iterations} iterations and {res.restarts} restarts: force residual "
                f"{res.force_residual:.3g} (tolerance {force_tol:.3g}), pressure "
                f"{res.pressure:.6g} (target {pressure:.6g})")
        if not stalled:
            return RunFailure(what, hint="raise minimize.max_iter, loosen minimize.force_tol, "
                              "or lower minimize.dt_max (FIRE steps larger than the contact "
                              "time scale stall)")
        return RunFailure(
            what + f"; it stopped making progress {res.excess:.3g} x from its tolerances, "
            f"beyond minimize.stall_accept_factor = {self.accept:g}",
            hint=f"loosen minimize.force_tol (the force residual is "
            f"{res.force_residual / force_tol:.3g} x it) or minimize.stress_tol, raise "
            "minimize.stall_accept_factor to accept a state this far from the tolerance, or "
            "try another scene.seed (some random starts reach a state FIRE cannot polish "
            "further in float64)",
        )

    def polish(self, pressure: float, force_tol: float, stage: str, log) -> None:
        """From a state FIRE has brought to ROUND_TOL, to ``force_tol``: Newton's
        method on the exact Hessian (:mod:`granshock_cli.scenes.newton`), FIRE
        from where it stopped if it does not converge to a minimum."""
        if self.newton:
            res = newton.relax(self.system, pressure, self.box_mode, force_tol,
                               self.stress_tol)
            self.newton_steps += res.steps
            if res.converged:
                return
            self.newton_fallbacks += 1
            log(f"{stage}: Newton stopped after {res.steps} steps ({res.why}, force residual "
                f"{res.force_residual:.3g}); FIRE goes on from there")
        self(pressure, force_tol, stage)


def effective_force_tol(system: System, delta_est: float, force_tol: float, log) -> float:
    """``force_tol``, raised to twice the float64 floor where positions cannot resolve it."""
    floor = float64_residual_floor(system, delta_est)
    if force_tol >= 2.0 * floor:
        return force_tol
    log(
        f"force_tol {force_tol:.3g} is below what float64 positions resolve at "
        f"delta0 ~ {delta_est:.3g} in a box of {system.box.x_hi:.4g} d; using "
        f"{2.0 * floor:.3g} (2x the estimated floor)"
    )
    return 2.0 * floor


def stage_pressures(p_target: float) -> list[float]:
    """The loose stages' pressures, a decade apart, from STAGE_START down to the target."""
    stages = []
    p = p_target
    while p * 10.0 <= STAGE_START * 1.0001:
        p *= 10.0
        stages.append(p)
    return stages[::-1]


def hit_overlap(relax: Relaxer, cfg: PackConfig, p_target: float, force_tol: float,
                log) -> float:
    """Update the pressure until the mean network overlap is within target_tol of
    target.delta0 (loosely first, then polished at force_tol); the final pressure."""
    mz = cfg.minimize
    system = relax.system
    alpha = system.law.alpha
    target = cfg.target.delta0
    loose = max(ROUND_TOL, force_tol)
    tight = False
    last_err = 0.0
    damping = 1.0
    for rounds in range(mz.max_rounds):
        if tight:
            relax.polish(p_target, force_tol, f"delta round {rounds + 1}", log)
        else:
            relax(p_target, loose, f"delta round {rounds + 1}")
        delta = mean_network_overlap(system)
        err = delta / target - 1.0
        log(f"round {rounds + 1}: P = {p_target:.6g} gives delta0 = {delta:.6g} ({err:+.2e})")
        if tight and abs(err) <= mz.target_tol:
            return p_target
        if not tight and abs(err) <= 0.25 * mz.target_tol:
            tight = True  # close enough: polish at the same pressure
            continue
        # In a small packing the mean overlap jumps when a contact opens or closes
        # (measured: +-1e-3 at N = 500), so a pressure update can overshoot back
        # and forth; halve the step whenever the error changes sign.
        if tight and err * last_err < 0:
            damping *= 0.5
        last_err = err if tight else 0.0
        p_target *= (target / delta) ** ((alpha - 1.0) * damping)
    raise RunFailure(
        f"mean overlap {delta:.6g} still {err:+.2e} off the target {target:.6g} "
        f"after {mz.max_rounds} pressure updates",
        hint="raise minimize.max_rounds or minimize.target_tol",
    )


def build(cfg: PackConfig, log=None, progress=None) -> Packing:
    """Build the packing of ``cfg`` (scene.kind == 'disordered').

    ``log(msg)`` receives human-readable notes; ``progress(stage, it, result)``
    FIRE progress. Raises :class:`RunFailure` if a minimisation does not converge.
    """
    log = log or (lambda msg: None)
    t0 = time.perf_counter()
    system = initial_state(cfg)
    law = system.law
    dim = system.box.dim
    by_pressure = cfg.target.pressure is not None
    p_target = (cfg.target.pressure if by_pressure
                else pressure_guess(law, cfg.target.delta0, dim))
    delta_est = overlap_guess(law, p_target, dim) if by_pressure else cfg.target.delta0
    force_tol = effective_force_tol(system, delta_est, cfg.minimize.force_tol, log)
    relax = Relaxer(system, cfg, progress, log, first_skin=push_off_skin(cfg, system),
                    stall_tol=force_tol)
    for p in stage_pressures(p_target):
        relax(p, STAGE_TOL, f"P = {p:.3g}", stress_tol=STAGE_TOL)
        log(f"stage P = {p:.3g}: {relax.iterations} FIRE iterations so far")
    if by_pressure:
        relax(p_target, max(ROUND_TOL, force_tol), "target")
        relax.polish(p_target, force_tol, "target", log)
    else:
        p_target = hit_overlap(relax, cfg, p_target, force_tol, log)

    order = np.argsort(system.pos[:, 0], kind="stable")
    packed = System(
        system.pos[order], np.zeros_like(system.pos), system.radius[order], system.mass[order],
        system.box, law, skin=cfg.neighbors.skin,
    )
    diag = diagnose(packed)
    # the protocol balances the packing against every box length (independent) or
    # one scale factor (isotropic): that sets the isostatic count
    box_dof = dim if cfg.minimize.box == "independent" else 1
    t_moduli = time.perf_counter()
    diag.update(moduli.measure(packed, diag["delta0"], box_dof=box_dof, log=log))
    log(f"moduli: {time.perf_counter() - t_moduli:.3g} s")
    if relax.restarts:
        diag["fire_restarts"] = relax.restarts
    if relax.warnings:
        diag["fire_warning"] = "; ".join(relax.warnings)
    diag.update(
        fire_iterations=relax.iterations,
        newton_steps=relax.newton_steps,
        newton_fallbacks=relax.newton_fallbacks,
        force_tol_effective=force_tol,
        target_pressure=float(p_target),
        wall_seconds=time.perf_counter() - t0,
    )
    return Packing("disordered", packed.pos, packed.radius, packed.mass, packed.box, law,
                   cfg.neighbors.skin, diag)
