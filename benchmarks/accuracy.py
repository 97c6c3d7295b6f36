"""``make accuracy``: speed against accuracy, measured (issue 12).

For each preset (fast, default, precise) on weak (0.3 u_P*) and strong (30 u_P*)
shocks at delta0 = 1e-5 and 1e-3 and alpha = 2.5 and 3: the relative error of
v_S, c0, width, u_behind and roughness, the energy balance error and the wall
time of the run. Two references, because a number measured from a run has two
kinds of error:

* the *integration* error: against a run with the preset's own records, bins
  and a converged step (dt_factor a quarter of precise's, the widest
  activation margin), so both runs measure with the same estimator;
* the *estimator* systematic of the preset's records and bins: that
  converged run against one with finer bins (0.25 d) and twice precise's
  records ("fine").

The statistical error of v_S (its fit error) is quoted beside them: at N =
2000 it is larger than either. Then, on one packing: the order of convergence
in dt of v_S and of the energy error, the finite-size effect of Lx and Ly on
v_S, u_behind and roughness, and the effect of the packing's force tolerance
on a weak shock. Writes benchmarks/results/accuracy.json, accuracy.md and the
Pareto figure accuracy_pareto.png.

    python -m benchmarks.accuracy [--quick]
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from benchmarks.common import CACHE, RESULTS, write
from granshock_cli import api
from granshock_cli.config import PRESETS

N = 2000
ASPECT = 8.0
QUANTITIES = ("v_S", "c0", "width", "u_behind", "roughness")
PRECISE = PRESETS["precise"]
CONVERGED = {"integration": {"dt_factor": PRECISE["integration"]["dt_factor"] / 4.0},
             "activation": {"margin": PRECISE["activation"]["margin"]}}
FINE_RECORDS = {"n_records": 2 * PRECISE["record"]["n_records"], "bin_width": 0.25}
PRESET_NAMES = ("fast", "default", "precise")
SETTINGS = (*PRESET_NAMES, "fine")
SPEEDS = {"weak": 0.3, "strong": 30.0}
CASES = [(alpha, delta0) for alpha in (2.5, 3.0) for delta0 in (1e-5, 1e-3)]
DIR = CACHE / "accuracy"


def pack_config(alpha: float, delta0: float, n: int = N, aspect: float = ASPECT,
                force_tol: float | None = None, seed: int = 1) -> dict:
    cfg = {"scene": {"kind": "disordered", "n_particles": n, "aspect_ratio": aspect,
                     "seed": seed},
           "target": {"delta0": delta0}, "contact": {"alpha": alpha}}
    if force_tol is not None:
        cfg["minimize"] = {"force_tol": force_tol}
    return cfg


def packing(cfg: dict, log) -> Path:
    """The packing of ``cfg``, built once into benchmarks/results/cache/accuracy."""
    from granshock_cli import config as cfgmod

    path = DIR / f"pack_{cfgmod.config_hash(cfgmod.validate(cfgmod.PackConfig, cfg, 'a'))}.h5"
    if not path.exists():
        DIR.mkdir(parents=True, exist_ok=True)
        t = time.perf_counter()
        s = api.pack(cfg, path, threads=1, force=True)
        log(f"  packed {cfg['target']} alpha={cfg['contact']['alpha']} N={s['n_particles']}: "
            f"{time.perf_counter() - t:.0f} s, {s['fire_iterations']} FIRE iterations")
    return path


def settings(name: str) -> dict:
    """The config of a setting: a preset; ``NAME@converged`` the converged step with
    the preset's records and bins; ``fine`` the converged step with finer records."""
    if name == "fine":
        return {**CONVERGED, "record": dict(FINE_RECORDS)}
    if name.endswith("@converged"):
        preset = name.split("@")[0]
        return {"preset": preset, **CONVERGED}
    return {"preset": name}


def shock(pack: Path, ratio: float, extra: dict, tag: str) -> dict:
    cfg = {"packing": str(pack), "piston": {"speed_ratio": ratio}, "checkpoint": {"every": 0},
           **extra}
    t, c = time.perf_counter(), time.process_time()
    s = api.shock(cfg, DIR / f"{tag}.h5", threads=1, force=True)
    s["command_seconds"] = time.perf_counter() - t
    s["command_cpu_seconds"] = time.process_time() - c  # the c0 run and analysis included
    return s


def rel_err(value, ref) -> float | None:
    if value is None or ref is None or not ref:
        return None
    return abs(value / ref - 1.0)


def case_rows(alpha, delta0, regime, got: dict) -> list[dict]:
    """One row per preset: its errors against its converged twin (integration) and
    the twin's against the fine reference (estimator)."""
    rows = []
    fine = got["fine"]
    for name in PRESET_NAMES:
        s, twin = got[name], got[f"{name}@converged"]
        row = {"alpha": alpha, "delta0": delta0, "regime": regime, "setting": name,
               "speed_ratio": SPEEDS[regime], "wall_seconds": s["wall_seconds"],
               "particle_steps": s["particle_steps"], "n_records": s["n_records"],
               "command_cpu_seconds": s["command_cpu_seconds"], "n_steps": s["n_steps"],
               "dt": s["dt"], "energy_balance_error": s["energy_balance_error"],
               "v_S_err_stat": s["v_S_err"] / s["v_S"] if s.get("v_S") else None}
        for q in QUANTITIES:
            row[q] = s.get(q)
            row[f"{q}_rel_err"] = rel_err(s.get(q), twin.get(q))
            row[f"{q}_estimator"] = rel_err(twin.get(q), fine.get(q))
            row[f"{q}_total"] = rel_err(s.get(q), fine.get(q))
        rows.append(row)
    return rows


def preset_grid(log, speeds=SPEEDS, cases=CASES) -> list[dict]:
    rows = []
    names = (*PRESET_NAMES, *(f"{p}@converged" for p in PRESET_NAMES), "fine")
    for alpha, delta0 in cases:
        pack = packing(pack_config(alpha, delta0), log)
        for regime, ratio in speeds.items():
            got = {}
            for name in names:
                tag = f"a{alpha}_d{delta0:g}_{regime}_{name.replace('@', '_')}"
                got[name] = shock(pack, ratio, settings(name), tag)
            for row in case_rows(alpha, delta0, regime, got):
                rows.append(row)
                log(f"  alpha {alpha} delta0 {delta0:g} {regime} {row['setting']}: "
                    f"{row['wall_seconds']:.1f} s, v_S integration {row['v_S_rel_err']:.1e}, "
                    f"estimator {row['v_S_estimator']:.1e}, stat {row['v_S_err_stat']:.1e}, "
                    f"energy {row['energy_balance_error']:.1e}")
    return rows


def convergence(log, factors=(0.005, 0.01, 0.02, 0.04, 0.08)) -> dict:
    """v_S and the energy error against dt_factor (alpha 2.5, delta0 1e-3, strong)."""
    pack = packing(pack_config(2.5, 1e-3), log)
    ref = shock(pack, SPEEDS["strong"], settings("default@converged"), "conv_ref")
    out = {"reference_dt_factor": CONVERGED["integration"]["dt_factor"], "points": []}
    for f in factors:
        s = shock(pack, SPEEDS["strong"], {"integration": {"dt_factor": f}}, f"conv_{f}")
        out["points"].append({"dt_factor": f, "v_S_rel_err": rel_err(s["v_S"], ref["v_S"]),
                              "energy_balance_error": s["energy_balance_error"],
                              "wall_seconds": s["wall_seconds"]})
    out["energy_order"] = slope([p["dt_factor"] for p in out["points"]],
                                [p["energy_balance_error"] for p in out["points"]])
    out["v_S_order"] = slope([p["dt_factor"] for p in out["points"]],
                             [p["v_S_rel_err"] for p in out["points"]])
    log(f"  convergence: energy error ~ dt^{out['energy_order']:.2f}, v_S ~ "
        f"dt^{out['v_S_order']:.2f}")
    return out


def slope(x, y) -> float:
    """Least-squares slope of log y on log x over the positive points."""
    pts = [(math.log(a), math.log(b)) for a, b in zip(x, y, strict=True) if a and b and b > 0]
    if len(pts) < 2:
        return math.nan
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx else math.nan


def finite_size(log) -> dict:
    """Lx at fixed Ly (N and aspect ratio together) and Ly at fixed Lx (alpha 2.5,
    delta0 1e-3, strong shock, default settings)."""
    from granshock_cli.storage import read_packing

    out = {}
    for label, grid in (("Lx", ((1000, 4.0), (2000, 8.0), (4000, 16.0))),
                        ("Ly", ((1000, 16.0), (2000, 8.0), (4000, 4.0)))):
        out[label] = []
        for n, aspect in grid:
            pack = packing(pack_config(2.5, 1e-3, n=n, aspect=aspect), log)
            s = shock(pack, SPEEDS["strong"], {}, f"size_{n}_{aspect:g}")
            box = read_packing(pack).diagnostics
            row = {"n_particles": n, "aspect_ratio": aspect, "lx": box["lx"], "ly": box["ly"],
                   "v_S": s["v_S"], "v_S_err": s["v_S_err"],
                   "u_behind_over_u_P": s["u_behind"] / s["piston_speed"],
                   "roughness": s["roughness"]}
            out[label].append(row)
            log(f"  size {label}: N={n} aspect={aspect}: v_S {s['v_S']:.5f}, u/u_P "
                f"{row['u_behind_over_u_P']:.4f}, roughness {s['roughness']}")
    return out


def drift_ahead(run) -> float:
    """The largest |u_x| / u_P of the grains the shock cannot have reached yet: bins
    beyond half the box in the records before sound (at 1.5 x the 1D c0, an upper
    bound) can reach them. With the activation front off, their only motion is the
    drift that the packing's residual forces set off."""
    centres = 0.5 * (run.edges[1:] + run.edges[:-1])
    lx = run.box.x_hi - run.box.x_lo
    c_max = 1.5 * float(run.summary.get("c0_theory") or 0.0)
    u_p = float(run.summary["piston_speed"])
    worst = 0.0
    for t, u in zip(run.series["time"], run.profiles["u_x"], strict=True):
        reach = run.box.x_lo + c_max * t
        far = centres > max(run.box.x_lo + 0.5 * lx, reach + 10.0)
        if far.any():
            worst = max(worst, float(abs(u[far]).max()))
    return worst / u_p


def force_tolerance(log, tols=(1e-6, 1e-7, 1e-8, 1e-9)) -> list[dict]:
    """A weak shock (0.3 u_P*) at delta0 = 1e-5 on packings relaxed to several force
    tolerances, the activation front off so that the packing ahead of the shock is
    integrated: v_S, c0, and the drift the residual forces set off ahead of it."""
    from granshock_cli.storage import read_packing, read_run

    rows = []
    for tol in tols:
        pack = packing(pack_config(2.5, 1e-5, force_tol=tol), log)
        diag = read_packing(pack).diagnostics
        s = shock(pack, SPEEDS["weak"], {"activation": {"enabled": False}}, f"tol_{tol:g}")
        rows.append({"force_tol": tol, "fire_iterations": diag["fire_iterations"],
                     "pack_seconds": diag["wall_seconds"],
                     "force_residual": diag["force_residual"], "v_S": s["v_S"],
                     "v_S_err": s["v_S_err"], "c0": s["c0"],
                     "drift_ahead_over_u_P": drift_ahead(read_run(DIR / f"tol_{tol:g}.h5"))})
        log(f"  force_tol {tol:g}: {diag['fire_iterations']} FIRE iterations, v_S "
            f"{s['v_S']:.5g}, drift ahead {rows[-1]['drift_ahead_over_u_P']:.2e} u_P")
    return rows


def _median(values):
    values = sorted(values)
    return values[len(values) // 2] if values else None


def summarise(rows: list[dict]) -> dict:
    """Per preset: the largest error of each quantity (integration, estimator, total),
    the largest energy error and v_S statistical error, and the cost relative to
    default (median over the cases of the wall-time and particle-step ratios)."""
    out = {}
    key = ("alpha", "delta0", "regime")
    base = {tuple(r[k] for k in key): r for r in rows if r["setting"] == "default"}
    for name in PRESET_NAMES:
        mine = [r for r in rows if r["setting"] == name]
        ref = [base[tuple(r[k] for k in key)] for r in mine]
        entry = {
            "cost_vs_default": _median([r["wall_seconds"] / b["wall_seconds"]
                                        for r, b in zip(mine, ref, strict=True)]),
            "particle_steps_vs_default": _median([r["particle_steps"] / b["particle_steps"]
                                                  for r, b in zip(mine, ref, strict=True)]),
            "energy_balance_error_max": max(r["energy_balance_error"] for r in mine),
            "v_S_err_stat_max": max(r["v_S_err_stat"] or 0.0 for r in mine),
        }
        for q in QUANTITIES:
            for part in ("rel_err", "estimator", "total"):
                errs = [r[f"{q}_{part}"] for r in mine if r[f"{q}_{part}"] is not None]
                entry[f"{q}_{part}_max"] = max(errs) if errs else None
        out[name] = entry
    return out


PARTS = ("grid", "convergence", "finite_size", "force_tolerance")


def main(argv=None) -> int:
    """All parts, or those named (``--only grid,force_tolerance``), merged into
    the existing results; ``--quick``: the grid at delta0 = 1e-3 only."""
    args = list(argv if argv is not None else sys.argv[1:])
    quick = "--quick" in args
    parts = PARTS
    if "--only" in args:
        parts = tuple(args[args.index("--only") + 1].split(","))
    log = print
    t = time.perf_counter()
    path = RESULTS / "accuracy.json"
    data = json.loads(path.read_text()) if path.exists() and parts != PARTS else {}
    data.pop("environment", None)
    data.update({"n_particles": N, "aspect_ratio": ASPECT, "speeds": SPEEDS,
                 "presets": PRESETS, "converged": CONVERGED, "fine_records": FINE_RECORDS})
    if "grid" in parts:
        cases = [c for c in CASES if c[1] == 1e-3] if quick else CASES
        data["rows"] = preset_grid(log, cases=cases)
        data["summary"] = summarise(data["rows"])
    if "convergence" in parts and not quick:
        data["convergence"] = convergence(log)
    if "finite_size" in parts and not quick:
        data["finite_size"] = finite_size(log)
    if "force_tolerance" in parts and not quick:
        data["force_tolerance"] = force_tolerance(log)
    data["wall_minutes_last"] = (time.perf_counter() - t) / 60
    written = write("accuracy", data)
    from benchmarks.accuracy_report import write_report

    write_report(json.loads(written.read_text()), RESULTS)
    log(f"accuracy: {data['wall_minutes_last']:.1f} min; results in {RESULTS}/accuracy.*")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
