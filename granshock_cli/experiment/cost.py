"""What a packing, a shock run or a c0 measurement will cost, before it runs.

The model counts the work (FIRE particle-iterations; integrated particle-steps,
with the activation front; particles recorded) and prices it with a throughput
measured once on this machine (:mod:`granshock_cli.experiment.calibration`).
The parts of the model that are not geometry are empirical and stated here:

* a disordered packing not yet built is estimated from its config: the box of
  :func:`granshock_cli.scenes.geometry.expected_box` (the jammed packing
  fraction of disks or of spheres), largest overlap :data:`OVERLAP_MAX_RATIO` x
  delta0, FIRE iterations ``FIRE_ITERATIONS * (N/1000)^FIRE_N_EXPONENT *
  (delta0/1e-3)^FIRE_DELTA_EXPONENT`` (measured at N = 10^3-10^5, delta0 =
  1e-5-1e-2 on disks; one random start to the next scatters by up to 2x;
  spheres: :data:`FIRE_3D`), at the calibrated cost of a FIRE iteration of
  disks or of spheres;
* the 2D packing's sound speed is its measured c_longitudinal, or
  :data:`granshock_cli.experiment.plan.C0_RATIO_DISORDERED` of the 1D chain's
  unless the packing file has a measured c0, and a shock's speed is the 1D
  theory's v_S scaled by the same ratio;
* disturbances run ahead of the front at the sound speed, so the activation
  boundary sits ``reach`` ahead of max(v_S, c0) t; unless the packing's
  residual forces set the grains inside the boundary drifting faster than the
  activation threshold (activation.velocity_threshold x u_P) within the run:
  then every record finds a "moving" grain at the boundary, and the boundary
  runs with the signal cone v_signal t, which bounds it (benchmarks/NOTES.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granshock_cli import config as cfgmod
from granshock_cli.experiment.plan import Plan
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.material import grain_mass
from granshock_cli.md.system import Box
from granshock_cli.scenes.geometry import expected_box, target_overlap
from granshock_cli.scenes.law import law_from

OVERLAP_MAX_RATIO = 2.8  # largest overlap / mean overlap (measured 2.6-3.0)
FIRE_ITERATIONS = 2.0e4  # at N = 1000, delta0 = 1e-3
FIRE_N_EXPONENT = 0.55
FIRE_DELTA_EXPONENT = -0.42
# Spheres (FIRE alone, the 3D default): a least-squares fit of log iterations to
# 14 packings (benchmarks/NOTES.md): N = 2000 at delta0 = 1e-2, 1e-3, 1e-4, N =
# 5000 and 10^4 at 1e-3 (aspect 4, seed 1), and the nine of make fig5-3d (N = 2 x
# 10^4, aspect 10, 3 seeds at each of 1e-2, 1e-3, 1e-4). Within 1.7x of each. The
# growth slows with N and the delta0 dependence weakens with it (N = 2000: x6.6
# from 1e-3 to 1e-4; N = 2 x 10^4: x2.0), which one power law cannot follow; the
# fit before the N = 2 x 10^4 packings (N^1, delta0^-0.53) priced those 2-4x high.
FIRE_3D = {"iterations": 1.5e4, "n_exponent": 0.56, "delta_exponent": -0.39}


@dataclass
class PackingEstimate:
    """The parts of a packing a plan needs, estimated from a pack config (nothing built).

    radius, mass ((2,) float64): the smallest and the largest grain [d], [rho d^3].
    """

    kind: str
    n: int
    radius: np.ndarray
    mass: np.ndarray
    box: Box
    law: ContactLaw
    mass_model: str
    diagnostics: dict
    config: dict  # the resolved pack config, as a packing built from it would carry


def estimate_packing(cfg: cfgmod.PackConfig) -> PackingEstimate:
    """A disordered packing's geometry from its config (for the cost of a plan): disks
    or spheres (``scene.dimension``), the box and a pressure target's overlap as
    :mod:`granshock_cli.scenes.geometry` estimates them."""
    sc = cfg.scene
    law = law_from(cfg)
    p = sc.polydispersity
    radius = np.array([0.5 * (1.0 - p), 0.5 * (1.0 + p)])
    lx, ly = expected_box(cfg)
    delta0 = target_overlap(cfg)
    return PackingEstimate(
        sc.kind, sc.n_particles, radius, grain_mass(radius, cfg.contact.mass),
        Box(0.0, lx, ly, ly if sc.dimension == 3 else None), law, cfg.contact.mass,
        {"delta0": delta0, "overlap_max": OVERLAP_MAX_RATIO * delta0}, cfgmod.resolved(cfg),
    )


def fire_iterations(n: int, delta0: float, dim: int = 2) -> float:
    """Expected FIRE iterations of the disordered protocol of disks or spheres (see
    the module docstring)."""
    if dim == 3:
        return (FIRE_3D["iterations"] * (n / 1000.0) ** FIRE_3D["n_exponent"]
                * (max(delta0, 1e-9) / 1e-3) ** FIRE_3D["delta_exponent"])
    return (FIRE_ITERATIONS * (n / 1000.0) ** FIRE_N_EXPONENT
            * (max(delta0, 1e-9) / 1e-3) ** FIRE_DELTA_EXPONENT)


@dataclass(frozen=True)
class RunCost:
    """The predicted work and wall time of one shock run."""

    steps: int
    records: int
    particle_steps: float
    seconds: float
    v_s: float  # the speed the prediction assumed [d/t]

    def as_dict(self) -> dict:
        return {"steps": self.steps, "records": self.records,
                "particle_steps": self.particle_steps, "seconds": self.seconds,
                "v_s_assumed": self.v_s}


def active_fraction(reach: float, v_edge: float, t_end: float, length: float) -> float:
    """Mean over [0, t_end] of min(1, (reach + v_edge t) / length): the share of the
    grains the activation front integrates."""
    if t_end <= 0.0 or v_edge <= 0.0:
        return min(1.0, reach / length)
    a = reach / length
    b = v_edge * t_end / length
    if a >= 1.0:
        return 1.0
    t_full = (1.0 - a) / b  # fraction of the run after which everything is active
    if t_full >= 1.0:
        return a + 0.5 * b
    return t_full * (a + 0.5 * b * t_full) + (1.0 - t_full)


def drift_speed(packing, t_end: float) -> float:
    """How fast the packing's residual forces set a grain moving by ``t_end`` [d/t]:
    force residual x mean contact force x t / lightest mass."""
    d = packing.diagnostics
    f_mean = d.get("mean_contact_force")
    if f_mean is None:  # an estimate: eps delta0^(alpha - 1) of mean grains
        f_mean = float(packing.law.pair_eps(0.5, 0.5)) * d["delta0"] ** (packing.law.alpha - 1)
    residual = d.get("force_residual", packing.config.get("minimize", {}).get("force_tol", 1e-9))
    return float(residual) * float(f_mean) * t_end / float(np.min(packing.mass))


def run_cost(cfg: cfgmod.ShockConfig, plan: Plan, packing, c0: float, step_ns: float,
             record_ns: float) -> RunCost:
    """Steps, records, integrated particle-steps and seconds of a run under ``plan``.

    packing: the Packing or PackingEstimate; c0: its sound speed [d/t] (measured, or
    the 1D value times :func:`granshock_cli.experiment.plan.sound_ratio`); step_ns,
    record_ns: the calibrated costs per particle.
    """
    n, box = packing.n, packing.box
    ratio = c0 / plan.c0_theory if plan.c0_theory > 0 else 1.0
    v_s = plan.v_s_theory * ratio
    if plan.duration is not None:
        t_end = plan.duration
    else:
        t_end = min((plan.stop_front - box.x_lo) / v_s, plan.max_duration)
    steps = math.ceil(t_end / plan.dt)
    records = steps // plan.record_every + 1
    if cfg.activation.enabled:
        interval = plan.record_every * plan.dt
        reach = cfg.activation.margin + plan.v_signal * interval
        v_edge = max(v_s, c0)
        if drift_speed(packing, t_end) > cfg.activation.velocity_threshold * plan.u_p:
            v_edge = plan.v_signal  # the boundary runs with the signal cone
        frac = active_fraction(reach, v_edge, t_end, box.lx)
    else:
        frac = 1.0
    particle_steps = n * steps * frac
    seconds = 1e-9 * (particle_steps * step_ns + records * n * record_ns)
    return RunCost(steps, records, particle_steps, seconds, v_s)
