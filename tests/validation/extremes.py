"""Stability at the extremes (issue 12, item 4): a grid over the edges of the model's range.

Each point is one ``granshock shock`` command (in process, one thread, its own
packing built into a shared cache) that must either finish cleanly or be
refused up front:

* **finished**: exit 0; every recorded series finite (no NaN or inf written), the
  energy balance error within :func:`energy_tol` of the point's preset, and v_S
  finite and inside :func:`speed_bounds`;
* **refused**: exit 2, no run file, and a message naming the limit's key (each
  point says which: ``max_overlap``, ``n_particles``, ``aspect_ratio``,
  ``speed_ratio``, ...) and what to change.

Anything else (exit 1, a traceback, a NaN, a bound broken) is a failure of the
point. The grid covers delta0 in {1e-6, 1e-5, 1e-1} x alpha in {2, 2.5, 3} at
u_P from 1e-3 u_P* to just below the largest speed ``integration.max_overlap``
admits (and just above it), eta up to 10 eta_c, chains from N = 2, aspect ratios
0.25 and 50 of the disordered packing and of the crystal, and delta0 = 0 (the
sonic vacuum) for the crystal and the chain. In 3D (:func:`sphere_points`, tag
"3d"): disordered spheres at delta0 in {1e-6, 1e-5, 1e-1} and alpha in {2, 2.5, 3},
the fcc crystal at delta0 = 0 and at its thinnest section, and what 3D refuses.
``tests/validation/test_extremes.py`` runs it (``make validate``),
``tests/integration/test_extremes.py`` a subset; ``python -m tests.validation.extremes``
runs it (``--tag 3d``: the 3D points alone) and writes
benchmarks/results/extremes.json and the envelope figure
(``extremes_envelope.png``/``.pdf``, :func:`write_figure`, a panel per dimension).
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from benchmarks.common import RESULTS, write
from granshock_cli import storage, theory
from granshock_cli.config import PRESETS

SCENE = {"kind": "disordered", "n_particles": 300, "aspect_ratio": 4.0, "seed": 1}
ALPHAS = (2.0, 2.5, 3.0)
OVERLAPS = (1e-6, 1e-5, 1e-1)
DAMPED_SCENE = {"n_particles": 1000, "aspect_ratio": 8.0}
# Disordered spheres: 500 at aspect ratio 10 are a box ~36 d x 3.6 d x 3.6 d, as long as
# the 2D points' (34 d), so the fit window is the same (N = 400 at aspect ratio 4, 17 d,
# is refused by it). Packing one took 20 s at delta0 = 1e-5, 4 s at 1e-1 and 100 s at
# 1e-6 (wall, one thread, a loaded machine), so 1e-6 is packed once, at alpha 2.5.
SPHERES = {"dimension": 3, "n_particles": 500, "aspect_ratio": 10.0}
SPHERE_OVERLAPS = (1e-5, 1e-1)
WEAK = 1e-3  # u_P / u_P* of the weakest piston
INSIDE, OUTSIDE = 0.97, 1.03  # x the largest admitted speed: just inside, just outside
# The energy balance converges as dt^1.98 (make accuracy, dt_factor 0.005-0.08), and
# default's target is 1e-4 (issue 12): a preset's tolerance is that, scaled by its
# dt_factor squared (fast 1.6e-3, precise 6.3e-6).
DEFAULT_ENERGY_TOL = 1e-4
DEFAULT_DT_FACTOR = 0.02
# v_S against the sound speed c_L of the packing's own moduli, less three fit errors of
# v_S (at N = 300 a weak front's fit error is ~6 %: measured v_S/c_L = 0.86 +- 0.06 at
# alpha = 3, 1.00 +- 0.03 at N = 1000) and a systematic: the weak-piston c0 agrees with
# c_L to 1-2 % at N = 2000 (README) and the front-speed estimator's own is 1.5 %.
SOUND_SYST = 0.03
# v_S against the strong-shock theory of the 1D chain (granshock_cli.theory, Sec. IV) as
# the scale: measured on this grid v_S / theory = 0.58-0.90 in the disordered packing
# (its front is slower than its chain's), 1.00-1.07 in the chain (the theory's own
# system), 1.00-1.11 in the crystal. Outside [SCALE_MIN, SCALE_MAX] x the theory (less
# or more three fit errors) a front is not a shock of this model: the band is a third
# wider than the measured spread on either side.
SCALE_MIN = 0.4
SCALE_MAX = 1.5
# Spheres, against the chain of sphere masses: measured 0.45-0.83 in disordered packings
# (N = 500; the weak fronts, at c_L, lowest: near jamming a sphere packing's c_L is ~0.5 of
# its chain's c0, a disk packing's ~0.6), 0.83-0.92 in the fcc crystal (whose [100]
# layers are a chain of 2^(2/alpha - 1) x the chain's strong-shock speed: 0.87 at alpha
# 2.5). The sound bound holds as in 2D (measured weak v_S / c_L: fcc 0.991 +- 0.006,
# disordered at delta0 = 0.1 0.982 +- 0.006, c_L / c0 within 1.7 % at N = 8000). The
# lower edge is a third below the lowest measured, as 2D's; 2D's upper edge contains 3D's.
SCALE_MIN_3D = 0.33


@dataclass(frozen=True)
class Point:
    """One grid point: its name, config (a shock config that builds its packing), and
    what it must do: ``expect`` "run", or "refuse" with ``match`` (text the message
    must contain: the key of the limit)."""

    name: str
    config: dict
    expect: str = "run"
    match: tuple[str, ...] = ()
    tags: tuple[str, ...] = field(default=())


def chain_params(alpha: float, mass: str = "disk") -> dict:
    """The 1D theory's chain of mean grains: disk masses in 2D, sphere masses in 3D."""
    r, m, eps = theory.chain_parameters(alpha, "hertz", 1.0, mass)
    return {"alpha": alpha, "R": r, "m": m, "eps": eps}


def dimension_of(cfg: dict) -> int:
    """The dimension of a point's scene: 3 for spheres (the fcc crystal is 3D only)."""
    scene = cfg["scene"]
    return 3 if scene.get("dimension") == 3 or scene["kind"] == "fcc" else 2


def mass_of(cfg: dict) -> str:
    """The grains' mass model a point's scene implies (spheres in 3D, as the config's)."""
    return "sphere" if dimension_of(cfg) == 3 else "disk"


def u_star(delta0: float, alpha: float, mass: str = "disk") -> float:
    return float(theory.crossover_speed(delta0, **chain_params(alpha, mass)))


def u_max(delta0: float, alpha: float, max_overlap: float = 0.1, mass: str = "disk") -> float:
    """The largest piston speed whose 1D shocked overlap is ``max_overlap`` [d/t]."""
    return float(theory.piston_speed_from_overlap(max_overlap, delta0,
                                                  **chain_params(alpha, mass)))


def eta_critical(u_p: float, delta0: float, alpha: float) -> float:
    """The dashpot [mass/t] of the critical damping eta_c of the 1D theory (App. B)."""
    tk = chain_params(alpha)
    v_s = float(theory.shock_speed(u_p, delta0, **tk))
    return float(theory.critical_viscosity(v_s, delta0, **tk)) * tk["m"]


def config(scene=None, delta0=1e-5, alpha=2.5, speed=None, ratio=None, **sections) -> dict:
    piston = {"speed": speed} if speed is not None else {"speed_ratio": ratio}
    out = {"scene": {**SCENE, **(scene or {})}, "target": {"delta0": delta0},
           "contact": {"alpha": alpha}, "piston": piston,
           "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}
    for key, value in sections.items():
        if key == "preset":
            out["preset"] = value
        else:
            out[key] = {**out.get(key, {}), **value}
    return out


def overlap_points() -> list[Point]:
    """delta0 x alpha x u_P for the disordered packing: weak, crossover, strongest."""
    pts = []
    for alpha in ALPHAS:
        for d0 in OVERLAPS[:2]:
            tag = f"a{alpha:g}_d{d0:g}"
            pts += [Point(f"weak_{tag}", config(delta0=d0, alpha=alpha, ratio=WEAK)),
                    Point(f"crossover_{tag}", config(delta0=d0, alpha=alpha, ratio=1.0)),
                    Point(f"strongest_{tag}", config(delta0=d0, alpha=alpha,
                                                     speed=INSIDE * u_max(d0, alpha)))]
        d0 = OVERLAPS[2]
        tag = f"a{alpha:g}_d{d0:g}"
        pts.append(Point(f"compressed_{tag}", config(delta0=d0, alpha=alpha, ratio=WEAK),
                         "refuse", ("target.delta0 = 0.1",
                                    "already reaches integration.max_overlap")))
        wide = {"max_overlap": 0.3}
        pts += [Point(f"compressed_weak_{tag}", config(delta0=d0, alpha=alpha, ratio=WEAK,
                                                       integration=wide)),
                Point(f"compressed_strongest_{tag}", config(
                    delta0=d0, alpha=alpha, speed=INSIDE * u_max(d0, alpha, 0.3),
                    integration=wide))]
    pts.append(Point("too_fast_a2.5_d1e-05", config(speed=OUTSIDE * u_max(1e-5, 2.5)),
                     "refuse", ("piston.speed", "integration.max_overlap")))
    return pts


def damping_points() -> list[Point]:
    """eta = eta_c and 10 eta_c (eta = 0 is every other point), 2D and chain.

    With a dashpot the energy balance error is first order in dt (the dashpot force
    jumps from 0 to eta w at a contact's onset, and the dissipation is counted with
    the half-step velocity): measured 5.2e-5 at eta_c, 1.66e-4 at 10 eta_c in the
    disordered packing at dt: auto, halving with dt. So 10 eta_c there runs with
    half the default dt_factor, the way out the README gives;
    :func:`damping_dt_points` keeps the first-order behaviour itself under test.
    The disordered box is 87 d long (N = 1000, aspect ratio 8): at 10 eta_c the
    front is tens of d wide, and in the 34 d of N = 300 its half-height point had
    not settled (v_S 0.77 c_L +- 19 %; 1.30 c_L +- 1.3 % at 87 d, as undamped).
    """
    pts = []
    u_p = 10.0 * u_star(1e-5, 2.5)
    eta_c = eta_critical(u_p, 1e-5, 2.5)
    for kind, scene in (("disordered", DAMPED_SCENE),
                        ("chain", {"kind": "chain", "n_particles": 100})):
        for k in (1.0, 10.0):
            integ = {"dt_factor": 0.01} if (kind, k) == ("disordered", 10.0) else {}
            pts.append(Point(f"eta{k:g}c_{kind}", config(
                scene=scene, speed=u_p, dissipation={"eta": k * eta_c}, integration=integ)))
    return pts


def damping_dt_points() -> list[Point]:
    """10 eta_c in the disordered packing at the default dt and at half of it."""
    u_p = 10.0 * u_star(1e-5, 2.5)
    eta = 10.0 * eta_critical(u_p, 1e-5, 2.5)
    return [Point(f"eta10c_dt_factor{f:g}", config(
        scene=DAMPED_SCENE, speed=u_p, dissipation={"eta": eta}, integration={"dt_factor": f}))
            for f in (0.02, 0.01)]


def size_points() -> list[Point]:
    """Chains from N = 2, aspect ratios 0.25 and 50, disordered and crystal."""
    chain = {"kind": "chain"}
    hexagonal = {"kind": "hexagonal"}
    return [
        Point("chain_N2", config(scene={**chain, "n_particles": 2}, ratio=10.0),
              "refuse", ("scene.n_particles",)),
        Point("chain_N19", config(scene={**chain, "n_particles": 19}, ratio=10.0)),
        *(Point(f"chain_a{alpha:g}", config(scene={**chain, "n_particles": 100}, alpha=alpha,
                                           ratio=10.0)) for alpha in ALPHAS),
        Point("aspect0.25_N300", config(scene={"aspect_ratio": 0.25}, ratio=10.0),
              "refuse", ("scene.n_particles", "scene.aspect_ratio")),
        Point("aspect0.25_N1500", config(scene={"aspect_ratio": 0.25, "n_particles": 1500},
                                         ratio=10.0)),
        Point("aspect50_N300", config(scene={"aspect_ratio": 50.0}, ratio=10.0),
              "refuse", ("scene.aspect_ratio", "periodic height")),
        Point("aspect50_N1000", config(scene={"aspect_ratio": 50.0, "n_particles": 1000},
                                       ratio=10.0)),
        Point("crystal_aspect0.25", config(
            scene={**hexagonal, "aspect_ratio": 0.25, "n_particles": 1500}, ratio=10.0)),
        Point("crystal_aspect50", config(
            scene={**hexagonal, "aspect_ratio": 50.0, "n_particles": 600}, ratio=10.0)),
        Point("crystal_aspect50_full_skin0.6", config(
            scene={**hexagonal, "aspect_ratio": 50.0, "n_particles": 600, "height": "full"},
            ratio=10.0, neighbors={"skin": 0.6}),
            "refuse", ("scene.aspect_ratio = 50", "periodic height", "neighbors.skin")),
    ]


def vacuum_points() -> list[Point]:
    """delta0 = 0: speed_ratio refused (u_P* = 0), piston.speed runs."""
    pts = []
    for kind, scene in (("chain", {"kind": "chain", "n_particles": 100}),
                        ("crystal", {"kind": "hexagonal", "n_particles": 300})):
        for alpha in (2.5, 3.0):
            pts += vacuum_pair("vacuum", f"{kind}_a{alpha:g}", scene, alpha)
    return pts


def vacuum_pair(prefix: str, tag: str, scene: dict, alpha: float) -> list[Point]:
    """The sonic vacuum of ``scene`` at ``alpha``: a speed ratio refused (u_P* = 0),
    piston.speed 1e-2 run."""
    return [Point(f"{prefix}_ratio_{tag}", config(scene=scene, delta0=0.0, alpha=alpha,
                                                  ratio=10.0),
                  "refuse", ("piston.speed_ratio", "sonic vacuum", "piston.speed")),
            Point(f"{prefix}_{tag}", config(scene=scene, delta0=0.0, alpha=alpha, speed=1e-2))]


def preset_points() -> list[Point]:
    """The strongest admitted shock with fast, the weakest near jamming with precise."""
    return [Point("fast_strongest_a2.5_d1e-05", config(speed=INSIDE * u_max(1e-5, 2.5),
                                                       preset="fast")),
            Point("precise_weak_a2.5_d1e-06", config(delta0=1e-6, ratio=WEAK,
                                                     preset="precise"))]


def sphere_overlap_points() -> list[Point]:
    """delta0 x alpha x u_P for disordered spheres (:data:`SPHERES`): weak, crossover
    and strongest at delta0 = 1e-5 for every alpha, 3 % too fast at alpha 2.5; weak and
    strongest at 1e-6 (alpha 2.5: its packing costs ~5 x the one at 1e-5); delta0 =
    1e-1 refused at the default max_overlap, run weak and strongest at 0.3.
    The speeds are those of the 1D chain of sphere masses, as the code's own."""
    pts, sphere = [], "sphere"
    d0 = SPHERE_OVERLAPS[0]
    for alpha in ALPHAS:
        tag = f"a{alpha:g}_d{d0:g}"
        pts += [Point(f"sphere_weak_{tag}", sphere_config(delta0=d0, alpha=alpha, ratio=WEAK)),
                Point(f"sphere_crossover_{tag}", sphere_config(delta0=d0, alpha=alpha,
                                                               ratio=1.0)),
                Point(f"sphere_strongest_{tag}", sphere_config(
                    delta0=d0, alpha=alpha, speed=INSIDE * u_max(d0, alpha, mass=sphere)))]
    pts.append(Point(f"sphere_too_fast_a2.5_d{d0:g}", sphere_config(
        delta0=d0, speed=OUTSIDE * u_max(d0, 2.5, mass=sphere)),
        "refuse", ("piston.speed", "integration.max_overlap")))
    d0 = SPHERE_OVERLAPS[0] / 10.0
    pts += [Point(f"sphere_weak_a2.5_d{d0:g}", sphere_config(delta0=d0, ratio=WEAK)),
            Point(f"sphere_strongest_a2.5_d{d0:g}", sphere_config(
                delta0=d0, speed=INSIDE * u_max(d0, 2.5, mass=sphere)))]
    d0, wide = SPHERE_OVERLAPS[1], {"max_overlap": 0.3}
    tag = f"a2.5_d{d0:g}"
    pts += [Point(f"sphere_compressed_{tag}", sphere_config(delta0=d0, ratio=WEAK), "refuse",
                  ("target.delta0 = 0.1", "already reaches integration.max_overlap")),
            Point(f"sphere_compressed_weak_{tag}", sphere_config(delta0=d0, ratio=WEAK,
                                                                 integration=wide)),
            Point(f"sphere_compressed_strongest_{tag}", sphere_config(
                delta0=d0, speed=INSIDE * u_max(d0, 2.5, 0.3, sphere), integration=wide))]
    return pts


def sphere_config(**kw) -> dict:
    """:func:`config` of a disordered sphere packing (:data:`SPHERES`), tagged 3D."""
    return config(scene={**SPHERES, **kw.pop("scene", {})}, **kw)


def sphere_refused_points() -> list[Point]:
    """What 3D refuses: a y-z section too thin for the cutoff, a box too short at aspect
    ratio 0.25 (which 2D admits at N = 1500), disk masses on spheres, a 2D scene (the
    hexagonal crystal) in 3D."""
    return [
        Point("sphere_aspect50_N500", sphere_config(scene={"aspect_ratio": 50.0}, ratio=10.0),
              "refuse", ("scene.aspect_ratio", "periodic height")),
        Point("sphere_aspect0.25_N1500", sphere_config(
            scene={"aspect_ratio": 0.25, "n_particles": 1500}, ratio=10.0),
              "refuse", ("scene.n_particles", "scene.aspect_ratio", "front-speed fit")),
        Point("sphere_disk_mass", sphere_config(ratio=10.0, contact={"mass": "disk"}),
              "refuse", ("contact.mass", "sphere")),
        Point("hexagonal_dimension3", config(
            scene={"kind": "hexagonal", "dimension": 3}, ratio=10.0),
              "refuse", ("dimension", "hexagonal")),
    ]


def fcc_points() -> list[Point]:
    """The fcc crystal at its extremes: delta0 = 0 (speed_ratio refused, piston.speed
    runs) at alpha 2.5 and 3; delta0 = 1e-5 weak and strongest; the thinnest section
    (2 cells, aspect ratio 50 asked) and that section refused at skin 0.6."""
    fcc, sphere = {"kind": "fcc", "n_particles": 500, "aspect_ratio": 10.0}, "sphere"
    pts = []
    for alpha in (2.5, 3.0):
        pts += vacuum_pair("fcc_vacuum", f"a{alpha:g}", fcc, alpha)
    d0 = SPHERE_OVERLAPS[0]
    thin = {**fcc, "aspect_ratio": 50.0}
    pts += [Point(f"fcc_weak_a2.5_d{d0:g}", config(scene=fcc, delta0=d0, ratio=WEAK)),
            Point(f"fcc_strongest_a2.5_d{d0:g}", config(
                scene=fcc, delta0=d0, speed=INSIDE * u_max(d0, 2.5, mass=sphere))),
            Point("fcc_aspect50", config(scene=thin, ratio=10.0)),
            Point("fcc_aspect50_skin0.6", config(scene=thin, ratio=10.0,
                                                 neighbors={"skin": 0.6}),
                  "refuse", ("neighbors.skin", "periodic section"))]
    return pts


def sphere_points() -> list[Point]:
    """The 3D points (tag "3d"): disordered spheres and the fcc crystal."""
    return [Point(p.name, p.config, p.expect, p.match, ("3d",))
            for p in (*sphere_overlap_points(), *sphere_refused_points(), *fcc_points())]


def grid() -> list[Point]:
    return [*overlap_points(), *damping_points(), *size_points(), *vacuum_points(),
            *preset_points(), *sphere_points()]


FAST_SUBSET = ("chain_N2", "vacuum_ratio_chain_a2.5", "vacuum_chain_a2.5",
               "weak_a2.5_d1e-06", "crystal_aspect50", "aspect50_N300",
               "sphere_aspect50_N500", "fcc_vacuum_ratio_a2.5")


def energy_tol(preset: str) -> float:
    """The energy balance error a run of ``preset`` must stay within."""
    dt_factor = PRESETS[preset].get("integration", {}).get("dt_factor", DEFAULT_DT_FACTOR)
    return DEFAULT_ENERGY_TOL * (dt_factor / DEFAULT_DT_FACTOR) ** 2


def speed_bounds(u_p: float, delta0: float, alpha: float, c_sound: float,
                 v_s_err: float = 0.0, dim: int = 2) -> tuple[float, float]:
    """(lowest, highest) v_S [d/t] a compressive shock may have, with v_S's fit error.

    Lowest: faster than the material behind it (u_P: V/V0 = 1 - u_P/v_S > 0), not
    slower than sound, c_sound (the packing's c_L; 0 in a sonic vacuum), within
    :data:`SOUND_SYST`, and at least :data:`SCALE_MIN` x the 1D strong-shock theory.
    Highest: :data:`SCALE_MAX` x that theory. Both theory bounds and the sound bound
    are widened by three fit errors. ``dim`` 3: the chain of sphere masses, and
    :data:`SCALE_MIN_3D`.
    """
    err = 3.0 * (v_s_err if v_s_err is not None and math.isfinite(v_s_err) else 0.0)
    mass, scale_min = ("sphere", SCALE_MIN_3D) if dim == 3 else ("disk", SCALE_MIN)
    scale = float(theory.shock_speed(u_p, delta0, **chain_params(alpha, mass)))
    lowest = max(u_p, (1.0 - SOUND_SYST) * c_sound - err, scale_min * scale - err)
    return lowest, SCALE_MAX * scale + err


def invoke(cfg: dict, out: Path, cache: Path):
    """``granshock shock`` in process: (exit code, stdout, stderr, exception)."""
    from typer.testing import CliRunner

    from granshock_cli.cli import app

    path = out.with_suffix(".json")
    path.write_text(json.dumps(cfg))
    res = CliRunner().invoke(app, ["shock", str(path), "-o", str(out), "--json", "--quiet",
                                   "--threads", "1", "--cache", str(cache), "--force"])
    crash = res.exception if not isinstance(res.exception, SystemExit) else None
    return res.exit_code, res.stdout, res.stderr, crash


def non_finite_series(path: Path) -> list[str]:
    """Names of the run file's series and profiles with a NaN or inf where grains are."""
    data = storage.read_run(path)
    bad = [k for k, v in data.series.items()
           if np.issubdtype(np.asarray(v).dtype, np.number) and not np.isfinite(v).all()]
    count = data.profiles.get("count")
    for k, v in data.profiles.items():
        v = np.asarray(v)
        where = (count > 0) if count is not None and count.shape == v.shape else slice(None)
        if np.issubdtype(v.dtype, np.number) and not np.isfinite(v[where]).all():
            bad.append(f"profiles/{k}")
    return bad


def judge_run(p: Point, summary: dict, out: Path) -> dict:
    """The checks of a finished point: finite records, energy balance, v_S bounds."""
    cfg = p.config
    preset = cfg.get("preset", "default")
    alpha = cfg["contact"]["alpha"]
    packing = storage.read_packing(summary["packing"])
    c_sound = float(packing.diagnostics.get("c_longitudinal") or 0.0)
    v_s, u_p, d0 = summary.get("v_S"), summary["piston_speed"], summary["delta0"]
    lo, hi = speed_bounds(u_p, d0, alpha, c_sound, summary.get("v_S_err"),
                          dimension_of(cfg))
    energy = summary.get("energy_balance_error")
    checks = {
        "non_finite": non_finite_series(out),
        "energy_ok": energy is not None and energy <= energy_tol(preset),
        "v_S_ok": v_s is not None and math.isfinite(v_s) and lo <= v_s <= hi,
    }
    return {"checks": checks, "v_S": v_s, "v_S_err": summary.get("v_S_err"),
            "v_S_bounds": [lo, hi], "c_longitudinal": c_sound,
            "v_s_theory": summary.get("v_s_theory"), "energy_balance_error": energy,
            "energy_tol": energy_tol(preset), "piston_speed": u_p, "delta0": d0,
            "speed_ratio": summary.get("speed_ratio"), "n_steps": summary.get("n_steps"),
            "dt": summary.get("dt"), "n_particles": summary.get("n_particles"),
            "ok": not checks["non_finite"] and checks["energy_ok"] and checks["v_S_ok"]}


def requested_speed(cfg: dict) -> float:
    """The piston speed a point asks for [d/t] (nan for a ratio of u_P* = 0)."""
    piston = cfg["piston"]
    if piston.get("speed") is not None:
        return float(piston["speed"])
    us = u_star(cfg["target"]["delta0"], cfg["contact"]["alpha"], mass_of(cfg))
    return piston["speed_ratio"] * us if us > 0 else math.nan


def run_point(p: Point, work: Path, cache: Path) -> dict:
    """Run one point and judge it: a dict with ``outcome`` (ran | refused | failed)
    and ``ok`` (it did what it must)."""
    out = work / f"{p.name}.h5"
    t = time.perf_counter()
    code, stdout, stderr, crash = invoke(p.config, out, cache)
    row = {"name": p.name, "expect": p.expect, "exit_code": code,
           "u_p_requested": requested_speed(p.config),
           "seconds": time.perf_counter() - t, "message": " ".join(stderr.split())[-1500:],
           "alpha": p.config["contact"]["alpha"], "scene": p.config["scene"]["kind"],
           "dimension": dimension_of(p.config),
           "delta0_target": p.config["target"]["delta0"]}
    if crash is not None:
        return {**row, "outcome": "failed", "ok": False, "crash": repr(crash)}
    if code == 2:
        named = all(m in row["message"] for m in p.match)
        return {**row, "outcome": "refused", "written": out.exists(),
                "ok": p.expect == "refuse" and named and not out.exists()}
    if code != 0:
        return {**row, "outcome": "failed", "ok": False}
    row.update(judge_run(p, json.loads(stdout), out))
    return {**row, "outcome": "ran", "ok": p.expect == "run" and row["ok"]}


def envelope(alpha: float = 2.5, n_particles: int = 1000, max_overlap: float = 0.1,
             delta0s=None, speeds=None, scene=None) -> dict:
    """Which (delta0, u_P) the limits admit for a disordered packing of ``n_particles``
    (``scene``: the 2D points' by default, aspect ratio 4; :data:`SPHERES` for 3D; default
    keys): the reason code (:data:`REASONS`) of every cell of a regular grid, from
    :func:`granshock_cli.experiment.limits.config_refusal` itself, so the figure draws
    the limits the code applies."""
    from granshock_cli import config as cfgmod
    from granshock_cli.experiment.limits import config_refusal

    # clipped: logspace's last value is 0.2 + 4e-17, above target.delta0's bound of 0.2
    delta0s = (np.minimum(np.logspace(-8, math.log10(0.2), 36), 0.2) if delta0s is None
               else np.asarray(delta0s))
    speeds = np.logspace(-18, 0, 55) if speeds is None else np.asarray(speeds)
    codes = np.zeros((len(speeds), len(delta0s)), int)
    scene = {**SCENE, **(scene or {}), "n_particles": n_particles}
    dim = dimension_of({"scene": scene})
    for j, d0 in enumerate(delta0s):
        for i, u in enumerate(speeds):
            cfg = cfgmod.validate(cfgmod.ShockConfig, config(
                scene=scene, delta0=float(d0), alpha=alpha, speed=float(u),
                integration={"max_overlap": max_overlap}), "envelope")
            codes[i, j] = reason_code(config_refusal(cfg))
    mass = mass_of({"scene": scene})
    return {"alpha": alpha, "n_particles": n_particles, "max_overlap": max_overlap,
            "dimension": dim, "aspect_ratio": scene["aspect_ratio"],
            "delta0": delta0s.tolist(), "u_p": speeds.tolist(),
            "u_star": [u_star(d, alpha, mass) for d in delta0s], "codes": codes.tolist(),
            "reasons": list(REASONS)}


REASONS = ("admitted", "shocked overlap above max_overlap", "delta0 above max_overlap",
           "residual forces: piston too weak", "box too short", "other")


def reason_code(why: str | None) -> int:
    """The index in :data:`REASONS` of a refusal message (0: admitted)."""
    if why is None:
        return 0
    if "shocked overlap" in why:
        return 1
    if "already reaches" in why:
        return 2
    if "too weak" in why:
        return 3
    if "front-speed fit" in why:
        return 4
    return 5


def write_figure(data: dict, out: Path = RESULTS) -> Path:
    import matplotlib.pyplot as plt

    from granshock_cli.report import style
    from tests.validation.extremes_figures import by_dimension, plot_envelope

    panels = by_dimension(data["envelopes"], data["points"])
    fig, axes = plt.subplots(len(panels), 1, figsize=(9.6, 4.8 * len(panels)), squeeze=False)
    for ax, (envelopes, points) in zip(axes[:, 0], panels.values(), strict=True):
        plot_envelope(envelopes, points, ax)
    fig.tight_layout()
    base = out / "extremes_envelope"
    style.save(fig, str(base))
    return base.with_suffix(".png")


def envelopes_of(dim: int) -> list[dict]:
    """The envelopes drawn for a dimension's points: 2D at N = 1000 for alpha 2.5, 2, 3;
    3D for the disordered spheres' scene (:data:`SPHERES`) at alpha 2.5."""
    if dim == 3:
        return [envelope(2.5, SPHERES["n_particles"], scene=SPHERES)]
    return [envelope(alpha) for alpha in (2.5, 2.0, 3.0)]


def merged(old: dict, rows: list[dict], envelopes: list[dict]) -> tuple[list, list]:
    """A selection's rows and envelopes over an earlier extremes.json: its rows of
    points not run again, and its envelopes of dimensions not drawn again, are kept."""
    names = {r["name"] for r in rows}
    dims = {e.get("dimension", 2) for e in envelopes}
    kept = [r for r in old.get("points", []) if r["name"] not in names]
    kept_env = [e for e in old.get("envelopes", []) if e.get("dimension", 2) not in dims]
    return kept + rows, kept_env + envelopes


def selection(args: list[str]) -> list[Point]:
    """The points ``--only NAME,NAME`` and ``--tag TAG`` (e.g. 3d) keep of the grid."""
    points = grid()
    if "--only" in args:
        keep = set(args[args.index("--only") + 1].split(","))
        points = [p for p in points if p.name in keep]
    if "--tag" in args:
        tag = args[args.index("--tag") + 1]
        points = [p for p in points if tag in p.tags]
    return points


def main(argv=None) -> int:
    """Run the grid, write extremes.json and the envelope figure; exit 1 if any point
    did not do what it must. ``--only NAME,NAME`` or ``--tag 3d``: only those points
    (and their dimension's envelopes), merged into the existing extremes.json.
    ``--figure``: only draw the figure again from extremes.json."""
    args = list(argv if argv is not None else sys.argv[1:])
    path = RESULTS / "extremes.json"
    if "--figure" in args:
        print(f"figure: {write_figure(json.loads(path.read_text()))}")
        return 0
    points = selection(args)
    t = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work, cache = Path(tmp) / "runs", Path(tmp) / "cache"
        work.mkdir()
        for p in points:
            row = run_point(p, work, cache)
            rows.append(row)
            print(f"{p.name}: {row['outcome']} ({'ok' if row['ok'] else 'NOT OK'}) "
                  f"{row['seconds']:.1f} s {row.get('v_S', '')} {row.get('v_S_bounds', '')}"
                  f" {row.get('energy_balance_error', '')}"
                  + ("" if row["outcome"] == "ran" else f" {row['message'][:160]}"))
    envelopes = [e for dim in sorted({dimension_of(p.config) for p in points})
                 for e in envelopes_of(dim)]
    earlier = {}
    if ("--only" in args or "--tag" in args) and path.exists():
        old = json.loads(path.read_text())
        rows, envelopes = merged(old, rows, envelopes)
        earlier = {"merged_into": {k: old[k] for k in ("environment", "wall_minutes",
                                                       "selection", "merged_into") if k in old}}
    data = {"points": rows, "envelopes": envelopes,
            "counts": {k: sum(r["outcome"] == k for r in rows)
                       for k in ("ran", "refused", "failed")},
            "not_ok": [r["name"] for r in rows if not r["ok"]],
            "wall_minutes": (time.perf_counter() - t) / 60, "selection": args, **earlier}
    write("extremes", data)
    print(f"figure: {write_figure(data)}; {data['counts']}, not ok: {data['not_ok']}")
    return 0 if not data["not_ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
