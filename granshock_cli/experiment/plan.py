"""Everything a shock run decides before its first step.

The time step: dt = dt_factor * sqrt(m_red / k_max), with m_red half the
lightest mass and k_max = (alpha - 1) eps_max delta_stiff^(alpha - 2) the
stiffness of the stiffest contact the run is expected to see, delta_stiff =
overlap_factor * max(delta_S, largest overlap of the packing), where delta_S is
the shocked overlap predicted by the 1D theory of the paper's Sec. IV for this
u_P and delta0 (:func:`granshock_cli.theory.shocked_overlap`). With a dashpot
the step also resolves the damping time m_red / eta.

The fastest signal ahead of the front: 1.5 x the larger of the theory's v_S and
its sound speed c0 of the undisturbed packing (a shock is subsonic with respect
to the material behind it, so nothing from behind overtakes the front, and the
1D chain is stiffer than the 2D packing, so both are upper bounds; the fcc
crystal's [100] waves, whose layers form a chain, run at the chain's c0 less the
pre-stress term, 2 delta0 / 3 r). The
activation boundary is kept ahead of the farthest disturbed grain by what that
signal covers between two checks plus a margin.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from granshock_cli import theory
from granshock_cli.analysis.profiles import auto_strips, bin_edges
from granshock_cli.config import ShockConfig
from granshock_cli.errors import InputError
from granshock_cli.experiment.limits import chain_of, max_duration, of_packing, refusal
from granshock_cli.scenes import Packing

SIGNAL_SAFETY = 1.5
DIVERGENCE_OVERLAP = 0.45  # [d]: an overlap this large means the integration blew up
DAMPING_RESOLUTION = 0.1  # dt <= this x m_red / eta
# A packing's sound speed over the 1D chain's, when its file carries no measured
# c_longitudinal: disordered packings 0.61-0.65 at alpha = 2.5 (delta0 = 1e-5-2e-3),
# the triangular lattice's long waves sqrt(9/8)
C0_RATIO_DISORDERED = 0.63
C0_RATIO_HEXAGONAL = math.sqrt(9.0 / 8.0)
# The fcc crystal along [100]: a sphere's four bonds to the next layer, d / sqrt(2)
# away at 45 degrees, stiffen it as 2k over half the squared spacing, the chain's k
# over d^2 (sqrt(C11 / rho) = (2R - delta0) sqrt(k / m) sqrt(1 - F / (k r)): 1 to O(delta0))
C0_RATIO_FCC = 1.0


def c0_ratio(kind: str) -> float:
    """The packing's sound speed over the 1D chain's, when not measured."""
    return {"chain": 1.0, "hexagonal": C0_RATIO_HEXAGONAL,
            "fcc": C0_RATIO_FCC}.get(kind, C0_RATIO_DISORDERED)


def sound_ratio(packing, c0_theory: float) -> float:
    """How much faster than the 1D theory's a disturbance runs in this packing: its
    measured c_longitudinal over the chain's c0 when the file carries one (a
    disordered packing), else :func:`c0_ratio`. It scales the predicted front
    speed, so that ``record.n_records`` is about the number of records a run makes."""
    c_l = (getattr(packing, "diagnostics", None) or {}).get("c_longitudinal")
    measured = packing.kind == "disordered" or packing.box.lz is not None
    if measured and c_l and c0_theory > 0 and math.isfinite(c_l):
        return float(c_l) / c0_theory
    return c0_ratio(packing.kind)


@dataclass(frozen=True)
class Plan:
    u_p: float  # piston speed [d/t]
    delta0: float  # the packing's mean overlap [d]
    eta: float
    dt: float
    dt_auto: bool
    contact_time: float  # sqrt(m_red / k_max) [t]
    delta_stiff: float  # [d]
    delta_s_theory: float  # 1D theory's shocked overlap [d]
    v_s_theory: float  # 1D theory's shock speed [d/t]
    c0_theory: float  # 1D sound speed at delta0 [d/t]
    u_star: float  # crossover speed u_P* [d/t]
    duration: float | None  # None: until the front nears the far wall
    max_duration: float
    stop_front: float  # x at which an auto-duration run stops [d]
    record_every: int
    expected_steps: int
    edges: np.ndarray
    n_strips: int
    v_signal: float
    delta_limit: float
    chain: tuple  # (R, m, eps) of the 1D theory for mean grains

    def as_attrs(self) -> dict:
        d = asdict(self)
        d.pop("edges")
        d["chain"] = list(self.chain)
        d["duration"] = -1.0 if self.duration is None else self.duration
        return d


def uniform_in_y(packing: Packing) -> bool:
    """Whether the scene is uniform in y by construction: a chain (one line) or a
    crystal of minimal height (``scene.height: minimal``, a few rows whose planar
    shock has no room to roughen). Packings written before the key are full."""
    height = (packing.config.get("scene") or {}).get("height")
    return packing.kind == "chain" or (packing.kind == "hexagonal" and height == "minimal")


def record_strips(cfg: ShockConfig, packing: Packing) -> int:
    """y strips whose fronts the recorder measures (the roughness): strips about 5 d
    high for ``record.strips: auto``; one for a scene uniform in y, whose strips
    would all be the same front (or, on a chain's line, empty: a front at the
    piston), so more are refused. Spheres: the side k of a k x k grid of y-z
    columns (ly / k x lz / k each), about 5 d a side on a square section for
    ``auto`` (k = sqrt(ly lz) / 5 rounded, at least 1)."""
    strips = cfg.record.strips
    box = packing.box
    if box.lz is not None or not uniform_in_y(packing):
        return auto_strips(box.ly, box.lz) if strips == "auto" else int(strips)
    if strips != "auto" and strips > 1:
        what = "a chain is one line" if packing.kind == "chain" else (
            "a crystal of minimal height is uniform in y (scene.height: full for a roughness)")
        raise InputError(f"record.strips = {strips}: {what}; it has one y strip")
    return 1


def fields_refusal(cfg: ShockConfig, packing: Packing) -> str | None:
    """The coarse-grained fields (``analysis.fields: cg``) are computed for disks only."""
    if packing.box.lz is not None and cfg.analysis.fields == "cg":
        return ("analysis.fields = cg: the coarse-grained fields are computed for disks (a 2D "
                "packing); a sphere packing records the bins' fields (analysis.fields: bins)")
    return None


def make_plan(cfg: ShockConfig, packing: Packing) -> Plan:
    law = packing.law
    alpha = law.alpha
    r, m, eps = chain_of(packing)
    tk = {"alpha": alpha, "R": r, "m": m, "eps": eps}
    subject = of_packing(packing)
    delta0 = subject.delta0
    u_star = float(theory.crossover_speed(delta0, alpha=alpha, R=r, m=m, eps=eps))
    why = refusal(cfg, subject) or fields_refusal(cfg, packing)
    if why is not None:
        raise InputError(why)
    if cfg.piston.speed_ratio is not None:
        u_p = cfg.piston.speed_ratio * u_star
    else:
        u_p = float(cfg.piston.speed)
    integ = cfg.integration
    delta_s = float(theory.shocked_overlap(u_p, delta0, **tk))
    v_s = float(theory.shock_speed(u_p, delta0, **tk))
    c0 = float(theory.sound_speed(delta0, **tk))
    over_max = float(packing.diagnostics.get("overlap_max", delta0) or 0.0)
    delta_stiff = integ.overlap_factor * max(delta_s, over_max, 1e-12)
    radius = packing.radius
    eps_max = float(law.pair_eps(radius.max(), radius.max()))
    k_max = (alpha - 1.0) * eps_max * delta_stiff ** (alpha - 2.0)
    m_red = 0.5 * float(packing.mass.min())
    t_c = math.sqrt(m_red / k_max)
    eta = float(cfg.dissipation.eta)
    if integ.dt == "auto":
        dt = integ.dt_factor * t_c
        if eta > 0.0:
            dt = min(dt, DAMPING_RESOLUTION * m_red / eta)
    else:
        dt = float(integ.dt)
    box = packing.box
    lx = box.lx
    v_signal = SIGNAL_SAFETY * max(v_s, c0)
    stop_front = box.x_hi - integ.front_margin * lx
    crossing = (stop_front - box.x_lo) / v_s
    longest = max_duration(integ, lx, v_s)
    duration = None if integ.duration == "auto" else float(integ.duration)
    # the front's real speed: the 1D theory's scaled by the packing's sound speed, so
    # that records follow n_records (the theory alone gave ~1.55 x as many in 2D)
    crossing_real = crossing / sound_ratio(packing, c0) if v_s > 0 else crossing
    expected = (duration if duration is not None else min(crossing_real, longest)) / dt
    rec = cfg.record
    every = max(1, round(expected / rec.n_records)) if rec.every == "auto" else int(rec.every)
    strips = record_strips(cfg, packing)
    return Plan(
        u_p=u_p, delta0=delta0, eta=eta, dt=dt, dt_auto=integ.dt == "auto", contact_time=t_c,
        delta_stiff=delta_stiff, delta_s_theory=delta_s, v_s_theory=v_s, c0_theory=c0,
        u_star=u_star, duration=duration, max_duration=longest,
        stop_front=float(stop_front), record_every=every,
        expected_steps=math.ceil(expected),
        edges=bin_edges(box.x_lo, box.x_hi, rec.bin_width), n_strips=int(strips),
        v_signal=float(v_signal), delta_limit=DIVERGENCE_OVERLAP, chain=(r, m, eps),
    )
