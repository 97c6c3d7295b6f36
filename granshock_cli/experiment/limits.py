"""What the model and the measurement admit: the refusals a shock run meets before its
first step.

A run is refused (InputError, exit 2) when one of these holds, checked in this
order; each message names the keys to change and by how much:

1. ``piston.speed_ratio`` with delta0 = 0: u_P* ~ delta0^(alpha/2) is 0 there (the
   sonic vacuum), so the speed must be given as ``piston.speed``;
2. delta0 already reaches ``integration.max_overlap`` (a shock only adds to it);
3. the 1D theory's shocked overlap delta_S(u_P, delta0) (Sec. IV) exceeds
   ``integration.max_overlap`` (Hertz contacts assume overlaps small against the
   radius); the largest admitted speed is the one whose delta_S equals it;
4. the box is too short for the front-speed fit (:func:`fit_window`): fewer than
   :data:`MIN_FIT_BINS` bins between 2 ``analysis.piston_exclusion`` off the piston
   and the far-wall margin;
5. the piston is too weak for the packing's residual forces (:func:`drift_speed`):
   the largest net force F would set a free grain of mass m_min moving at
   F T / m_min over the run's time T, which fakes or hides the front (where u_x
   falls below u_P/2) once it reaches :data:`DRIFT_LIMIT` u_P. Float64 positions
   (2^-52 Lx) leave a residual force (alpha - 1) 2^-52 Lx / delta0 of a contact
   force even in a perfect lattice, which is what limits the chain and the crystal.

The thresholds of 4 and 5 were measured on chains, crystals and disordered
packings (docs/validation.md). :class:`Subject` is what the checks know about the
packing: its own numbers (:func:`of_packing`, used by
:func:`~granshock_cli.experiment.plan.make_plan`), or those its config implies
before it is built (:func:`config_refusal`: sweeps classify their points with it,
and ``shock`` checks it before building a packing). The config's numbers are
estimates, used leniently (the ``*_SLACK`` factors) so that a point refused up
front is refused by the plan too; the plan's check on the packing is the exact one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from granshock_cli import theory
from granshock_cli.config import ShockConfig
from granshock_cli.md.material import grain_mass
from granshock_cli.scenes.geometry import expected_box, height_refusal, target_overlap
from granshock_cli.scenes.law import law_from
from granshock_cli.scenes.packing import residual_floor

MIN_FIT_BINS = 3  # bins the fit window must span: one above the 2 measured to suffice
DRIFT_LIMIT = 0.5  # refuse when the residual drift may reach this x u_P
# A config's residual force is estimated from minimize.force_tol (the protocol stops
# just below it: measured 0.95-0.99 of it) or the float64 floor (measured 0.4-0.5 of
# the formula in the chain and the crystal); up front only a quarter of it counts.
RESIDUAL_SLACK = 0.25
# A disordered box's length is estimated at PHI_JAMMED (+-0.5 % over delta0 <= 1e-2,
# shorter at larger delta0); up front it is taken 3 % longer.
LENGTH_SLACK = 0.03


@dataclass(frozen=True)
class Subject:
    """What the refusals know of a packing (its own numbers, or its config's estimate).

    delta0 [d]; lx: box length [d]; residual_force: the largest net force on a grain
    of the static packing [E* d^2]; m_min: the lightest grain's mass [rho d^3];
    chain: (R, m, eps) of the 1D theory; measured: False for a config's estimate;
    dim: 2 for disks, 3 for spheres (the box length's scaling with N).
    """

    kind: str
    n: int
    aspect_ratio: float
    delta0: float
    lx: float
    residual_force: float
    m_min: float
    chain: tuple
    alpha: float
    measured: bool
    dim: int = 2


def chain_of(packing) -> tuple[float, float, float]:
    """(R, m, eps) of the 1D theory's chain of mean grains of this packing's material."""
    law = packing.law
    return theory.chain_parameters(law.alpha, law.prefactor, law.eps, packing.mass_model)


def estimated_residual(kind: str, alpha: float, eps: float, delta0: float, extent: float,
                       force_tol: float) -> float:
    """The largest net force [E* d^2] a packing built from a config is expected to have:
    the relative residual (the float64 floor of a box of largest coordinate
    ``extent``; a disordered packing: also force_tol, raised to twice the floor as
    the protocol does) times the contact force eps delta0^(alpha - 1)."""
    floor = residual_floor(alpha, extent, delta0)
    rel = max(force_tol, 2.0 * floor) if kind == "disordered" else floor
    return rel * eps * delta0 ** (alpha - 1.0) if delta0 > 0 else 0.0


def of_packing(packing) -> Subject:
    """The packing's own numbers (a Packing, or the dry run's PackingEstimate, whose
    residual force is then estimated from its config)."""
    d = packing.diagnostics
    delta0 = float(d.get("delta0", 0.0) or 0.0)
    law, box = packing.law, packing.box
    force = d.get("max_net_force")
    if force is None and d.get("force_residual") is not None:
        force = float(d["force_residual"]) * float(d.get("mean_contact_force") or 0.0)
    measured = force is not None
    if force is None:
        tol = float((packing.config.get("minimize") or {}).get("force_tol", 1e-9))
        force = RESIDUAL_SLACK * estimated_residual(
            packing.kind, law.alpha, float(law.pair_eps(0.5, 0.5)), delta0,
            max(box.x_hi, box.ly), tol)
    scene = packing.config.get("scene") or {}
    return Subject(packing.kind, packing.n, float(scene.get("aspect_ratio", box.lx / box.ly)),
                   delta0, box.lx, float(force), float(packing.mass.min()), chain_of(packing),
                   law.alpha, measured, box.dim)


def of_config(cfg: ShockConfig) -> Subject:
    """The numbers a shock config's own scene/target/contact sections imply."""
    pc = cfg.pack_config()
    sc, c = pc.scene, pc.contact
    law = law_from(pc)
    delta0 = target_overlap(pc)
    lx, ly = expected_box(pc)
    force = RESIDUAL_SLACK * estimated_residual(
        sc.kind, c.alpha, float(law.pair_eps(0.5, 0.5)), delta0, max(lx, ly),
        pc.minimize.force_tol)
    if sc.kind == "disordered":
        lx *= 1.0 + LENGTH_SLACK
    m_min = float(grain_mass(0.5 * (1.0 - sc.polydispersity), c.mass))
    chain = theory.chain_parameters(c.alpha, c.prefactor, c.eps, c.mass)
    return Subject(sc.kind, sc.n_particles, sc.aspect_ratio, delta0, lx, force, m_min, chain,
                   c.alpha, False, sc.dimension)


def simulated_time(integ, lx: float, v_s: float) -> float:
    """The simulated time of a run [t]: integration.duration, or until the front (at
    v_s [d/t]) is front_margin x lx from the far wall, capped at max_duration."""
    if integ.duration != "auto":
        return float(integ.duration)
    return min((1.0 - integ.front_margin) * lx / v_s, max_duration(integ, lx, v_s))


def max_duration(integ, lx: float, v_s: float) -> float:
    """integration.max_duration, by default 3 x the time the front needs to cross lx [t]."""
    return float(integ.max_duration or 3.0 * lx / v_s)


def fit_window(cfg: ShockConfig, lx: float) -> float:
    """Length of the stretch of the box over which the front speed is fitted [d]
    (:func:`granshock_cli.analysis.shock_analysis.front_speed`, the run's auto stop)."""
    excl = cfg.analysis.piston_exclusion
    return min(lx - excl, (1.0 - cfg.integration.front_margin) * lx) - 2.0 * excl


def drift_speed(s: Subject, t: float) -> float:
    """Speed [d/t] the largest residual force gives the lightest grain, free, in time t."""
    return s.residual_force * t / s.m_min


def speed_of(cfg: ShockConfig, s: Subject) -> tuple[float, str | None]:
    """(u_P [d/t], None), or (nan, why) when piston.speed_ratio has no meaning."""
    r, m, eps = s.chain
    if cfg.piston.speed_ratio is None:
        return float(cfg.piston.speed), None
    u_star = float(theory.crossover_speed(s.delta0, alpha=s.alpha, R=r, m=m, eps=eps))
    if u_star > 0.0:
        return cfg.piston.speed_ratio * u_star, None
    return math.nan, (
        f"piston.speed_ratio = {cfg.piston.speed_ratio:g}: the packing has delta0 = 0, where "
        "the crossover speed u_P* ~ delta0^(alpha/2) is 0 (for alpha > 2 the sonic vacuum: "
        "every piston is a strong one), so u_P/u_P* has no meaning; give piston.speed [d/t] "
        "instead")


def rounded(x: float, digits: int, up: bool) -> str:
    """``x`` to ``digits`` significant figures, rounded away from the limit it states
    (up for an "at least", down for an "at most"), so the value a message suggests is
    admitted when pasted back."""
    if not (math.isfinite(x) and x > 0.0):
        return f"{x:.{digits}g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    q = x / scale
    q = math.ceil(q * (1.0 - 1e-12)) if up else math.floor(q * (1.0 + 1e-12))
    return f"{q * scale:.{digits}g}"


def _ratio(u: float, s: Subject, up: bool | None = None) -> str:
    r, m, eps = s.chain
    u_star = float(theory.crossover_speed(s.delta0, alpha=s.alpha, R=r, m=m, eps=eps))
    if u_star <= 0:
        return ""
    text = f"{u / u_star:.3g}" if up is None else rounded(u / u_star, 3, up)
    return f" (u_P/u_P* = {text})"


def overlap_refusal(cfg: ShockConfig, s: Subject, u_p: float) -> str | None:
    """Refusals 2 and 3: the packing's or the shocked overlap above max_overlap."""
    r, m, eps = s.chain
    tk = {"alpha": s.alpha, "R": r, "m": m, "eps": eps}
    limit = cfg.integration.max_overlap
    if s.delta0 >= limit:
        return (f"target.delta0 = {s.delta0:.4g}: the packing's own mean overlap already "
                f"reaches integration.max_overlap = {limit:.3g} d and a shock only adds to it, "
                "so every piston is refused (Hertz contacts assume overlaps small against the "
                "radius 0.5 d); lower target.delta0 below integration.max_overlap, or raise "
                "integration.max_overlap if you accept the model outside its range")
    delta_s = float(theory.shocked_overlap(u_p, s.delta0, **tk))
    if delta_s <= limit:
        return None
    u_max = float(theory.piston_speed_from_overlap(limit, s.delta0, **tk))
    return (f"piston.speed = {u_p:.4g}{_ratio(u_p, s)}: the 1D shock theory predicts a shocked "
            f"overlap of {delta_s:.4g} d, above integration.max_overlap = {limit:.3g} d (Hertz "
            "contacts assume overlaps small against the radius 0.5 d); lower the piston speed "
            f"to at most {rounded(u_max, 4, False)} d/t{_ratio(u_max, s, False)}, or raise "
            "integration.max_overlap "
            "if you accept the model outside its range")


def window_refusal(cfg: ShockConfig, s: Subject) -> str | None:
    """Refusal 4: a box too short for the front-speed fit."""
    window = fit_window(cfg, s.lx)
    need = MIN_FIT_BINS * cfg.record.bin_width
    if window >= need:
        return None
    excl, fm = cfg.analysis.piston_exclusion, cfg.integration.front_margin
    lx_min = max(need + 3.0 * excl, (need + 2.0 * excl) / (1.0 - fm))
    scale = lx_min / s.lx
    if s.kind == "chain":
        keys = f"scene.n_particles = {s.n}"
        fix = f"raise scene.n_particles to at least {math.ceil(s.n * scale) + 1}"
    elif s.dim == 3:
        # spheres on a square y-z section: N ~ Lx^3 / aspect_ratio^2
        keys = f"scene.n_particles = {s.n}, scene.aspect_ratio = {s.aspect_ratio:g}"
        fix = (f"raise scene.n_particles to about {math.ceil(s.n * scale**3)} or "
               f"scene.aspect_ratio to about {s.aspect_ratio * scale**1.5:.3g} (Lx ~ "
               "(N x aspect_ratio^2)^(1/3))")
    else:
        keys = f"scene.n_particles = {s.n}, scene.aspect_ratio = {s.aspect_ratio:g}"
        fix = (f"raise scene.n_particles to about {math.ceil(s.n * scale**2)} or "
               f"scene.aspect_ratio to about {s.aspect_ratio * scale**2:.3g} (Lx ~ "
               "sqrt(N x aspect_ratio))")
    far = min(excl, fm * s.lx)
    return (f"{keys}: the box is {s.lx:.3g} d long, and the front-speed fit sees the front "
            f"from 2 x analysis.piston_exclusion = {2.0 * excl:g} d off the piston to {far:.3g} "
            "d off the far wall (the nearer of analysis.piston_exclusion and "
            f"integration.front_margin x Lx): a window of {window:.3g} d, shorter than the "
            f"{need:g} d ({MIN_FIT_BINS} record.bin_width bins) a front speed needs; {fix}, or "
            "lower analysis.piston_exclusion")


def drift_refusal(cfg: ShockConfig, s: Subject, u_p: float) -> str | None:
    """Refusal 5: a piston too weak for the packing's residual forces."""
    if s.residual_force <= 0.0:
        return None
    r, m, eps = s.chain
    v_s = float(theory.shock_speed(u_p, s.delta0, alpha=s.alpha, R=r, m=m, eps=eps))
    t = simulated_time(cfg.integration, s.lx, v_s)
    v_res = drift_speed(s, t)
    if v_res <= DRIFT_LIMIT * u_p:
        return None
    u_min = v_res / DRIFT_LIMIT
    what = "largest net force on a grain" if s.measured else "expected largest net force"
    return (f"piston.speed = {u_p:.3g} d/t{_ratio(u_p, s)}: too weak for this packing: its "
            f"residual forces ({what} {s.residual_force:.2g} E* d^2) can set its lightest "
            f"grain moving at up to {v_res:.2g} d/t over the run's {t:.3g} t, more than "
            f"{DRIFT_LIMIT:g} u_P, and the front is where u_x falls below u_P/2; raise "
            f"piston.speed (or piston.speed_ratio) to at least {rounded(u_min, 3, True)} d/t"
            f"{_ratio(u_min, s, True)}, or use a packing with smaller residual forces "
            "(minimize.force_tol; at small delta0 float64 positions floor them at ~(alpha - 1) "
            "2^-52 Lx / delta0 of a contact force: a shorter box)")


def refusal(cfg: ShockConfig, s: Subject) -> str | None:
    """Why the model or the measurement cannot do this run (None if they can)."""
    u_p, why = speed_of(cfg, s)
    return (why or overlap_refusal(cfg, s, u_p) or window_refusal(cfg, s)
            or drift_refusal(cfg, s, u_p))


def config_refusal(cfg: ShockConfig) -> str | None:
    """:func:`refusal` for a config that builds its packing, before it is built
    (the scene's height first: :func:`granshock_cli.scenes.geometry.height_refusal`)."""
    return height_refusal(cfg.pack_config()) or refusal(cfg, of_config(cfg))
