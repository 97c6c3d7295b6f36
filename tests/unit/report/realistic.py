"""Report data as a small sweep gives them, without running one.

Each disordered run is a front moving at the v_S of the chain's master curve with
a disordered packing's c0 (0.63 of the chain's, as measured) and u_P* (1.8 x the
chain's), through profiles that satisfy the jump conditions; the real analysis
(:func:`granshock_cli.analysis.shock_analysis.analyze`) turns each into its summary and
analysis, and the real :func:`granshock_cli.analysis.collapse.collapse` turns the
table into collapse.json. So every figure sees the keys and shapes it sees in a
report of a real sweep, with values of the right size. The crystal runs are a
ringing front (no dashpot) and two damped ones, below and above eta_c.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from granshock_cli import config as cfgmod
from granshock_cli import theory
from granshock_cli.analysis import shock_analysis as runmod
from granshock_cli.analysis.collapse import collapse
from granshock_cli.analysis.paper.crystal import critical_dashpot
from granshock_cli.md.system import Box
from granshock_cli.report.data import ReportData, Run
from granshock_cli.storage import RunData
from granshock_cli.summary import plain

C0_RATIO = 0.63  # a disordered packing's c0 over the chain's
USTAR_RATIO = 1.8  # its u_P* over the chain's
CHAIN = np.array([0.5, math.pi / 4, 2.0 / 3.0])  # R, m, eps of unit-diameter disks
RHO0 = 0.84
OPTIONS = cfgmod.Analysis()


def _json(value):
    """As a run file stores it: JSON, non-finite numbers as null."""
    return json.loads(json.dumps(plain(value)))


def front_fraction(x: np.ndarray, width: float) -> np.ndarray:
    """The shocked fraction of a front of width u_P/max|du/dx| = ``width`` (logistic)."""
    return 1.0 / (1.0 + np.exp(np.clip(4.0 * x / width, -700.0, 700.0)))


def disordered_run(delta0: float, ratio: float, rng, n_records: int = 80,
                   x_hi: float = 160.0, ly: float = 8.0) -> Run:
    """A shock at u_P = ratio u_P* in a packing at delta0, analysed."""
    c0 = C0_RATIO * float(theory.sound_speed(delta0))
    u_p = ratio * USTAR_RATIO * float(theory.crossover_speed(delta0))
    mach = float(theory.master_curve(ratio, delta0=delta0))
    v_s = mach * c0
    width = 14.0 * mach ** -1.5
    t = 0.85 * x_hi / v_s * np.arange(n_records) / n_records
    front = 1.0 + v_s * t + 0.3 * rng.normal(size=n_records)
    piston = u_p * t
    edges = np.arange(0.0, x_hi + 0.5, 1.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    shocked = np.stack([front_fraction(centres - f, width) for f in front])
    shocked = shocked * (1.0 + 0.02 * rng.normal(size=shocked.shape))
    sxx0, syy0 = 0.3 * delta0**1.5, 0.29 * delta0**1.5
    rho_s = RHO0 * v_s / (v_s - u_p)
    delta_s = 0.9 * float(theory.overlap_from_shock_speed(mach / C0_RATIO * c0, delta0))
    state = {"sigma_xx": (sxx0, sxx0 + RHO0 * v_s * u_p), "sigma_yy": (syy0, syy0 * 1.2 + 0.5
                                                                        * RHO0 * v_s * u_p),
             "density": (RHO0, rho_s), "packing_fraction": (RHO0, rho_s),
             "u_x": (0.0, u_p), "temperature": (0.0, 0.05 * u_p**2),
             "kinetic_xx": (0.0, 0.05 * RHO0 * u_p**2), "overlap": (delta0, delta_s)}
    profiles = {k: a + (b - a) * shocked for k, (a, b) in state.items()}
    profiles.update(count=np.full_like(shocked, 8.0), u_y=np.zeros_like(shocked),
                    sigma_xy=np.zeros_like(shocked), kinetic_yy=np.zeros_like(shocked),
                    elastic_energy=np.zeros_like(shocked),
                    pressure=0.5 * (profiles["sigma_xx"] + profiles["sigma_yy"]))
    n_grains = int(x_hi * ly / (math.pi / 4) * 0.84)
    name = f"d{delta0:.0e}-r{ratio:g}"
    data = RunData(
        path=name, config={"dissipation": {"eta": 0.0}},
        summary={"piston_speed": u_p, "speed_ratio": ratio, "scene_kind": "disordered",
                 "c0_theory": float(theory.sound_speed(delta0)), "energy_balance_error": 1e-7,
                 "dt": 0.03, "n_steps": 10_000, "wall_seconds": 1.2},
        plan={"chain": CHAIN}, edges=edges, profiles=profiles,
        series={"time": t, "step": np.arange(n_records) * 100, "front": front,
                "piston_position": piston, "piston_force": np.linspace(0.0, 1e-3, n_records),
                "wall_force": np.full(n_records, 2e-4)},
        strips=front[:, None] + 0.5 * rng.normal(size=(n_records, 4)),
        packing_diagnostics={"delta0": delta0, "pressure": 0.5 * (sxx0 + syy0),
                             "sigma_xx": sxx0, "c_longitudinal": 1.05 * c0},
        frames_step=np.array([0, 100 * (n_records - 1)]), frames_time=t[[0, -1]], alpha=2.5,
        box=Box(0.0, x_hi, ly), scene_kind="disordered",
        radius=0.5 * rng.uniform(0.8, 1.2, n_grains))
    data.positions = np.stack([np.column_stack([rng.uniform(piston[k], x_hi, n_grains),
                                                rng.uniform(0.0, ly, n_grains)])
                               for k in (0, -1)])
    analysis = _json(runmod.analyze_shock(data, c0, OPTIONS, c0_source="given", c0_err=0.01 * c0))
    data.analysis = analysis
    summary = {**data.summary, **{k: v for k, v in analysis.items()
                                  if not isinstance(v, (dict, list))}}
    run = Run(Path(f"/nonexistent/{name}.h5"), summary)
    run.data = data  # the cached properties, without a file
    run.frames = data
    return run


def crystal_run(eta_over_c: float, n_records: int = 60, x_hi: float = 120.0) -> Run:
    """A shock in the hexagonal crystal (delta0 = 0) with a dashpot eta_over_c x the
    critical one (0: none), ringing behind the front below the critical value."""
    u_p = 1e-3
    eta = eta_over_c * critical_dashpot(u_p, 0.0, CHAIN)
    v_s = float(theory.shock_speed(u_p, 0.0))
    t = 0.85 * x_hi / v_s * np.arange(n_records) / n_records
    front = 1.0 + v_s * t
    edges = np.arange(0.0, x_hi + 0.5, 1.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ring = 0.4 * math.exp(-3.0 * eta_over_c)
    u = []
    for f in front:
        x = centres - f
        behind = np.where(x < 0, ring * np.cos(x / 1.5) * np.exp(x / 30.0), 0.0)
        u.append(u_p * (front_fraction(x, 3.0) + behind))
    u = np.array(u)
    name = f"crystal-eta{eta_over_c:g}"
    data = RunData(
        path=name, config={"dissipation": {"eta": eta}},
        summary={"piston_speed": u_p, "scene_kind": "hexagonal"}, plan={"chain": CHAIN},
        series={"time": t, "front": front, "piston_position": u_p * t}, edges=edges,
        profiles={"u_x": u}, strips=front[:, None], packing_diagnostics={"delta0": 0.0},
        frames_step=np.array([0]), frames_time=np.array([0.0]), alpha=2.5,
        box=Box(0.0, x_hi, 10.0), scene_kind="hexagonal")
    i = len(front) - 1
    X = centres - front[i]
    data.analysis = _json({"profile": {"X": X.tolist(), "u": u[i].tolist()}})
    run = Run(Path(f"/nonexistent/{name}.h5"),
              {"scene_kind": "hexagonal", "eta": eta, "piston_speed": u_p, "delta0": 0.0,
               "v_S": v_s, "mach": math.nan})
    run.data = data
    return run


def sweep_table(runs: list[Run]) -> pd.DataFrame:
    """The per-(delta0, u_P) table collapse() reads, from the runs' summaries."""
    rows = []
    for r in runs:
        s = r.summary
        rows.append({"delta0_group": s["delta0"], "delta0": s["delta0"],
                     "piston_speed": s["piston_speed"], "v_S": s["v_S"], "v_S_err": s["v_S_err"],
                     "c0": s["c0"], "c0_err": s["c0_err"], "n_seeds": 1, "rho0": RHO0,
                     "P0": s.get("P0"), "rho_S": s.get("rho_S"), "P_S": s.get("P_S")})
    return pd.DataFrame(rows)


DELTA0S = (1e-4, 1e-3)
RATIOS = (0.3, 1.0, 4.0, 15.0, 40.0)


def realistic_data(seed: int = 0, delta0s=DELTA0S, ratios=RATIOS, crystal=True
                   ) -> ReportData:
    """A sweep of ``delta0s`` x ``ratios`` (u_P/u_P*) with its collapse, and the crystal."""
    rng = np.random.default_rng(seed)
    dis = [disordered_run(d, q, rng) for d in delta0s for q in ratios]
    coll = _json(collapse(sweep_table(dis), 2.5)) if len(dis) > 1 else None
    cry = [crystal_run(e) for e in (0.0, 0.3, 2.0)] if crystal else []
    return ReportData(["realistic"], dis + cry, pd.DataFrame(), None, coll, {}, [])
