"""The piston run loop.

Pseudocode (HOOMD-style: the order of one run written out)::

    grains at rest in the packing, piston (left wall) at x = 0, moving at u_P
    forces at t = 0; record 0
    boundary = piston + margin + v_signal * record interval
    loop:
        n_active = grains whose initial x is left of the boundary (a prefix:
                   packings are sorted by x); grains beyond are static
        advance record.every steps (velocity Verlet; the neighbour list covers
                   the active rows and is rebuilt when a grain moved skin/2)
        record: profiles, fronts (global and per strip), energies, work
        guard: the energy balance error within integration.max_energy_error
                   (once the piston's work means something, see
                   :meth:`PistonLoop.check_energy`); the kernels stop on an
                   overlap beyond the divergence limit or a grain that moves
                   farther than the skin in one step (RunFailure, exit 1)
        boundary = max(boundary, min(farthest grain with |v| > threshold u_P,
                                     x_lo + v_signal t) + margin + v_signal * record interval)
        checkpoint if checkpoint.every seconds have passed
        stop: duration reached; or (duration: auto) the front is within
              front_margin of the far wall, or max_duration

Grains beyond the boundary are force-balanced and nothing that moves at the
fastest signal speed can have reached them, so leaving them out changes
nothing the records see (tests/integration/test_shock_cli.py measures it).

The integrator is the least the scene requires (``integration.reduced_models``):
a chain is a 1D system (:mod:`granshock_cli.md.chain`, no neighbour list),
anything else the kernels of its dimension (disks in 2D, spheres in 3D) with a
neighbour list over the active rows. Both
present the same interface (:class:`~granshock_cli.md.integrate.PistonVerlet`)
to this loop and to the recorder.
"""

from __future__ import annotations

import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from granshock_cli import interrupts, provenance, storage
from granshock_cli.config import ShockConfig
from granshock_cli.errors import InputError, RunFailure
from granshock_cli.experiment.plan import Plan
from granshock_cli.experiment.recorder import Recorder
from granshock_cli.md import neighbors
from granshock_cli.md.chain import ChainSystem, ChainVerlet, not_a_line
from granshock_cli.md.integrate import Diverged, Piston, PistonVerlet, RanAway, VelocityVerlet
from granshock_cli.md.neighbors import max_cutoff
from granshock_cli.md.system import frozen_list
from granshock_cli.scenes import Packing

# The energy guard judges a run from its second record on, and once 5 contact
# times (Plan.contact_time) have passed: the piston's start-up impulse dominates
# the error while the work is still small (docs/validation.md, the energy guard).
ENERGY_GUARD_RECORD = 2
ENERGY_GUARD_CONTACT_TIMES = 5.0
# ... and once the work times the bound exceeds this many times the rounding of
# the elastic energy, so that the ratio measures the integration, not float64: a
# coordinate ~ Lx is known to 2^-52 Lx, an overlap delta so to 2^-52 Lx / delta
# relative, and an energy ~ delta^alpha to alpha times that.
ENERGY_GUARD_ROUNDING = 10.0


@dataclass
class Outcome:
    recorder: Recorder
    vv: PistonVerlet
    stop_reason: str
    wall_seconds: float
    particle_steps: int  # sum over steps of the grains integrated
    extra: dict = field(default_factory=dict)


class PistonLoop:
    """One piston experiment on ``packing`` following ``plan``."""

    def __init__(self, cfg: ShockConfig, packing: Packing, plan: Plan, config_hash: str = ""):
        self.cfg = cfg
        self.packing = packing
        self.plan = plan
        self.config_hash = config_hash
        self.resume_warning = ""  # set by restore_checkpoint: written by another build
        self.vv = integrator(cfg, packing, plan)
        rec = cfg.record
        self.recorder = Recorder(plan.edges, packing.box.ly, plan.u_p, plan.n_strips,
                                 rec.trajectory_every if rec.trajectory else 0,
                                 cfg.analysis.cg_width if cfg.analysis.fields == "cg" else None,
                                 lz=packing.box.lz)
        self.x_initial = packing.pos[:, 0].copy()
        if np.any(np.diff(self.x_initial) < 0) and cfg.activation.enabled:
            raise InputError("the packing is not sorted by x (write it with granshock pack)")
        act = cfg.activation
        self.activation = act.enabled
        self.reach = act.margin + plan.v_signal * plan.record_every * plan.dt
        self.boundary = packing.box.x_lo + self.reach
        # The list of the untouched packing: records take the rows of grains the
        # activation front has not reached from it, instead of rebuilding the
        # run's partial list in full at every record (measured: ~300 full
        # rebuilds, 10 % of a strong-shock run at N = 10^4). Frozen: trimmed to its
        # pairs, with none of the arrays a rebuild or a gather needs. Set by start
        # (a copy of the run's own first list) or restore_checkpoint.
        self.static_nl = None
        self.particle_steps = 0
        self.wall_seconds = 0.0

    # -- activation -----------------------------------------------------------

    def n_active(self) -> int:
        if not self.activation:
            return self.packing.n
        return int(np.searchsorted(self.x_initial, self.boundary, side="right"))

    def _advance_boundary(self) -> None:
        """Move the boundary to the farthest disturbed grain plus the reach, but
        never past the signal cone x_lo + v_signal t plus the reach.

        v_signal is an upper bound on the speed of any disturbance (1.5 x the 1D
        theory's, itself ~1.6 x a disordered packing's: experiment.plan), so a
        grain beyond the cone moves only by the packing's own residual forces:
        a drift of ~1e-13 d/t from the 1e-9 residuals of a packing, above a weak
        piston's threshold of 1e-9 u_P. Following that drift, the boundary would
        run on by its reach every record and integrate grains the front has not
        reached (benchmarks/NOTES.md).
        """
        if not self.activation:
            return
        s = self.vv.sys
        n = self.vv.n_active
        speed2 = np.einsum("ij,ij->i", s.vel[:n], s.vel[:n])
        thr = (self.cfg.activation.velocity_threshold * self.plan.u_p) ** 2
        moving = np.nonzero(speed2 > thr)[0]
        far = s.pos[moving, 0].max() if len(moving) else s.box.x_lo
        cone = self.packing.box.x_lo + self.plan.v_signal * self.vv.step * self.plan.dt
        self.boundary = max(self.boundary, min(far, cone) + self.reach)

    # -- the loop -------------------------------------------------------------

    def _keeps_static_list(self) -> bool:
        return self.activation and isinstance(self.vv, VelocityVerlet)

    def start(self) -> None:
        self.vv.prime()  # forces on every grain, static ones included
        if self._keeps_static_list():
            # prime built the full list of the untouched packing: the static list's
            # bits, without a second system (its arrays were the peak of a 3D run's
            # memory, benchmarks/NOTES.md)
            self.static_nl = neighbors.frozen(self.vv.sys.nl)
        self.vv.n_active = self.n_active()
        self.vv.set_rows(self._rows())
        self.recorder.record(self.vv, self.vv.n_active, self.static_nl)

    def _rows(self) -> int:
        """List rows to build: the active grains plus the next stretch of the box."""
        n = self.packing.n
        if not self.activation:
            return n
        ahead = int(np.searchsorted(self.x_initial, self.boundary + 2.0 * self.reach))
        return min(n, max(self.vv.n_active, ahead))

    def finished(self) -> str | None:
        p = self.plan
        t = self.vv.step * p.dt
        if p.duration is not None:
            return "duration" if self.vv.step >= round(p.duration / p.dt) else None
        if self.recorder.series["front"][-1] >= p.stop_front:
            return "front_reached_far_wall"
        if t >= p.max_duration:
            return "max_duration"
        return None

    def steps_now(self) -> int:
        p = self.plan
        if p.duration is not None:
            return max(0, min(p.record_every, round(p.duration / p.dt) - self.vv.step))
        return p.record_every

    def run(self, on_record=None, checkpoint: Path | None = None,
            checkpoint_every: float = 0.0) -> Outcome:
        """Run to the stop criterion. ``on_record(run, values)`` after each record.

        A SIGINT or SIGTERM (under :func:`granshock_cli.interrupts.handled`) is
        acted on after the record in progress: the state is whole there, so a
        checkpoint is written (when checkpoints are on) before
        :class:`~granshock_cli.interrupts.Interrupted` is raised.
        """
        t_start = time.perf_counter() - self.wall_seconds
        last_ckpt = time.perf_counter()
        reason = self.finished()
        while reason is None:
            with interrupts.deferred():
                values = self._advance()
                self.wall_seconds = time.perf_counter() - t_start
                if on_record is not None:
                    on_record(self, values)
                reason = self.finished()
                keep = checkpoint is not None and checkpoint_every > 0 and reason is None
                if keep and time.perf_counter() - last_ckpt >= checkpoint_every:
                    self.save_checkpoint(checkpoint)
                    last_ckpt = time.perf_counter()
            if interrupts.pending() is not None and reason is None:
                self._stop(checkpoint if keep else None)
        self.wall_seconds = time.perf_counter() - t_start
        return Outcome(self.recorder, self.vv, reason, self.wall_seconds, self.particle_steps)

    def _advance(self) -> dict:
        """One stretch of steps and the record after it."""
        n_act = self.n_active()
        if n_act != self.vv.n_active:
            self.vv.n_active = n_act
            if not self.vv.rows_cover(n_act):
                self.vv.set_rows(self._rows())
        steps = self.steps_now()
        try:
            self.vv.run(steps)
        except RanAway as exc:
            raise RunFailure(
                f"the integration ran away: {exc}",
                hint="lower integration.dt (or integration.dt_factor for dt: auto), use a "
                "slower piston, or a larger neighbors.skin; a step this long cannot resolve "
                "the contacts",
            ) from None
        except Diverged as exc:
            raise RunFailure(
                f"the integration diverged: {exc}",
                hint="lower integration.dt (or integration.dt_factor for dt: auto) or use a "
                "slower piston; the contacts are stiffer than the step resolves",
            ) from None
        self.particle_steps += steps * self.vv.n_active
        values = self.recorder.record(self.vv, self.vv.n_active, self.static_nl)
        if not np.isfinite(values["kinetic_energy"]):
            raise RunFailure("the kinetic energy is not finite: the integration blew up",
                             hint="lower integration.dt")
        self.check_energy()
        self._advance_boundary()
        return values

    def check_energy(self) -> None:
        """RunFailure if the energy balance error exceeds
        ``integration.max_energy_error``, judged once the work means something:
        from the second record and 5 contact times on, over the work done since
        the first record judged, and with that work far above the elastic
        energy's rounding.

        The window leaves out the start-up impulse, an energy offset that a
        dashpot makes large: at 10 eta_c the error since the first record is
        2.1e-3 at 5 contact times and falls as 1/t to its first-order plateau
        (1.5e-4), while over the window it is 1.8e-4 at most (chain and
        disordered packing, the extremes grid); undamped runs, below 4e-5 either
        way. A step too long for its contacts shows in the window as it does
        since the start.
        """
        rec = self.recorder
        bound = self.cfg.integration.max_energy_error
        ser = rec.series
        start = ENERGY_GUARD_CONTACT_TIMES * self.plan.contact_time
        if rec.n_records <= ENERGY_GUARD_RECORD or ser["time"][-1] < start:
            return
        ref = next(k for k in range(ENERGY_GUARD_RECORD, rec.n_records)
                   if ser["time"][k] >= start)
        if ref == rec.n_records - 1:
            return  # the window opens here
        work = abs(ser["work"][-1] - ser["work"][ref])
        delta = max(self.plan.delta0, self.plan.delta_s_theory, 1e-300)
        rounding = (2.0**-52 * self.packing.law.alpha * self.packing.box.lx / delta
                    * max(abs(ser["elastic_energy"][0]), abs(ser["elastic_energy"][-1])))
        if work * bound <= ENERGY_GUARD_ROUNDING * rounding:
            return
        err = rec.energy_balance_error(ref)
        if not err > bound:  # a NaN error is the kinetic-energy check's to report
            return
        raise RunFailure(
            f"the energy balance error {err:.3g} (|W - dE| / W from step "
            f"{ser['step'][ref]}, at step {self.vv.step}) exceeds its bound "
            f"integration.max_energy_error = {bound:.3g}: the integration does not conserve "
            "energy to the accuracy asked",
            hint="lower integration.dt (or integration.dt_factor for dt: auto) or use a "
            "slower piston; or raise integration.max_energy_error if this accuracy is enough",
        )

    def _stop(self, checkpoint: Path | None) -> None:
        """Act on a SIGINT / SIGTERM noted during the last stretch: checkpoint, raise."""
        signum = interrupts.pending()
        interrupts.clear()
        where = f"at step {self.vv.step}"
        if checkpoint is not None:
            self.save_checkpoint(checkpoint)
            where += f"; checkpoint {checkpoint} written: continue with --resume"
        name = signal.Signals(signum).name
        raise interrupts.Interrupted(signum, f"interrupted by {name} {where}")

    # -- checkpoints ----------------------------------------------------------

    def save_checkpoint(self, path: Path) -> None:
        arrays, attrs = self.vv.checkpoint_state()
        arrays = dict(arrays)
        arrays.update({f"rec/{k}": v for k, v in self.recorder.state().items()})
        attrs = {"config_hash": self.config_hash, "boundary": self.boundary,
                 "particle_steps": self.particle_steps, "wall_seconds": self.wall_seconds,
                 **provenance.versions(), **attrs}
        storage.write_state(path, arrays, attrs)

    def restore_checkpoint(self, path: Path) -> None:
        arrays, attrs = storage.read_state(path)
        if attrs.get("config_hash") != self.config_hash:
            raise InputError(f"{path}: checkpoint of a different config (hash "
                             f"{attrs.get('config_hash')}, this config {self.config_hash})")
        if self._keeps_static_list():  # of the packing, as start makes it
            pk = self.packing
            self.static_nl = frozen_list(pk.pos, pk.radius, pk.box, pk.law,
                                         self.cfg.neighbors.skin)
        self.vv.restore_state(arrays, attrs)
        self.resume_warning = provenance.against_this(
            f"checkpoint {path}", provenance.recorded_versions(attrs),
            "the resumed run continues with another build, so it may differ from an "
            "uninterrupted run by more than rounding")
        self.boundary = float(attrs["boundary"])
        self.particle_steps = int(attrs["particle_steps"])
        self.wall_seconds = float(attrs["wall_seconds"])
        self.recorder.restore({k[4:]: v for k, v in arrays.items() if k.startswith("rec/")})


def integrator(cfg: ShockConfig, packing: Packing, plan: Plan) -> PistonVerlet:
    """The integrator of a run: the 1D chain for a chain scene with
    ``integration.reduced_models`` (the default), else the velocity Verlet of the
    packing's dimension (its box: disks in 2D, spheres in 3D)."""
    piston = Piston(packing.box.x_lo, plan.u_p)
    if cfg.integration.reduced_models and packing.kind == "chain":
        vel = np.zeros_like(packing.pos)
        why = not_a_line(packing.pos, vel, packing.radius)
        if why:
            raise InputError(f"the chain packing cannot be integrated as a 1D system: {why}; "
                             "set integration.reduced_models: false")
        system = ChainSystem(packing.pos.copy(), vel, packing.radius, packing.mass, packing.box,
                             packing.law)
        return ChainVerlet(system, plan.dt, piston=piston, eta=plan.eta,
                           delta_limit=plan.delta_limit)
    twice = 2.0 * max_cutoff(packing.radius, cfg.neighbors.skin)
    remedies = ("build the packing with this skin (a minimal-height crystal has the rows its "
                "own skin needs)", "a packing with a wider z period")
    for name, period, remedy in zip(("Ly", "Lz"), packing.box.periods, remedies, strict=False):
        if period < twice:
            raise InputError(
                f"neighbors.skin = {cfg.neighbors.skin:g}: the packing's period {name} = "
                f"{period:.6g} d is shorter than twice the neighbour cutoff ({twice:.6g} d; "
                f"a pair would meet through two images); use a smaller skin, or {remedy}")
    system = packing.system(skin=cfg.neighbors.skin)
    return VelocityVerlet(system, plan.dt, piston=piston, eta=plan.eta,
                          delta_limit=plan.delta_limit)
