"""Validate the LAMMPS reference harness against an independent numpy model.

Checks, each printed with its measured error:

1. masses: LAMMPS's per-atom mass equals pi R^2 bit for bit (density column);
2. pair law: forces of isolated pairs equal 4/3 sqrt(R_ij) delta^1.5, and the
   energy of the same law written as a lepton/sphere potential equals the
   integral 4/3 sqrt(R_ij) delta^2.5 / 2.5;
3. wall law: forces of disks touching the piston plane and the fixed plane
   equal 4/3 sqrt(R_i) delta^1.5, for both wall models of in.flatwall;
4. elastic collisions: disk-disk, disk-piston and disk-wall bounces return the
   kinetic energy (no damping anywhere);
5. trajectories: in.flatwall (serial, omp2, mpi2) against a numpy velocity
   Verlet of the same model on a triangular crystal and on a random-radius
   configuration, both with a moving piston; energy balance of the numpy run.

Usage: python validate_lammps.py [--json-out FILE] [--modes serial,omp2,mpi2]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_ref as lr

KN = lr.KN_HERTZ


# --------------------------------------------------------------------------- numpy model


def model_forces(pos, rad, x_piston, x_wall, ly, kn=KN):
    """Forces and elastic energy of the flat-wall Hertz model, O(N^2).

    Returns (forces (N, 2), pair energy, wall energy, x-force ON the piston).
    """
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 1] -= ly * np.round(d[..., 1] / ly)
    r = np.sqrt((d**2).sum(-1))
    np.fill_diagonal(r, np.inf)
    rsum = rad[:, None] + rad[None, :]
    delta = np.clip(rsum - r, 0.0, None)
    reff = rad[:, None] * rad[None, :] / rsum
    eps = kn * np.sqrt(reff)
    fmag = eps * delta**1.5
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(delta[..., None] > 0, d / r[..., None], 0.0)
    f = (fmag[..., None] * unit).sum(1)
    e_pair = 0.5 * (eps * delta**2.5 / 2.5).sum()
    dl = np.clip(rad - (pos[:, 0] - x_piston), 0.0, None)
    dr = np.clip(rad - (x_wall - pos[:, 0]), 0.0, None)
    ew = kn * np.sqrt(rad)
    f[:, 0] += ew * dl**1.5 - ew * dr**1.5
    e_wall = (ew * (dl**2.5 + dr**2.5) / 2.5).sum()
    return f, e_pair, e_wall, -(ew * dl**1.5).sum()


def model_verlet(pos, vel, rad, mass, x_lo, x_hi, ly, u_p, dt, nsteps, kn=KN):
    """Velocity Verlet with the piston at x_lo + u_p n dt at step n (as in.flatwall).

    Returns the final positions, velocities, forces and the energy balance
    (E_final - E_initial - piston work, relative to the piston work).
    """
    pos = pos.copy()
    vel = vel.copy()
    # LAMMPS's fix nve factors, to keep the rounding close to LAMMPS's
    dtfm = (0.5 * dt) / mass
    f, ep, ew, fp = model_forces(pos, rad, x_lo, x_hi, ly, kn)
    e0 = 0.5 * (mass * (vel**2).sum(1)).sum() + ep + ew
    work = 0.0
    for n in range(nsteps):
        vel += dtfm[:, None] * f
        pos += dt * vel
        xp = x_lo + u_p * (n + 1) * dt
        fp_old = fp
        f, ep, ew, fp = model_forces(pos, rad, xp, x_hi, ly, kn)
        vel += dtfm[:, None] * f
        # trapezoidal work of the piston on the grains: -(force on piston) * dx
        work += -0.5 * (fp_old + fp) * u_p * dt
    e1 = 0.5 * (mass * (vel**2).sum(1)).sum() + ep + ew
    balance = (e1 - e0 - work) / work if work != 0 else e1 - e0
    return pos, vel, f, {"e0": e0, "e1": e1, "work": work, "balance": balance}


# --------------------------------------------------------------------------- scenes


def random_config(seed=1, ncol=12, nrow=8, spacing=1.1, jitter=0.03):
    """Random radii U[0.4, 0.6] on a jittered triangular grid: overlapping, not jammed."""
    rng = np.random.default_rng(seed)
    h = spacing * math.sqrt(3.0) / 2.0
    k, j = np.meshgrid(np.arange(ncol), np.arange(nrow), indexing="ij")
    pos = np.column_stack([(1.0 + k * h).ravel(), ((j + 0.5 * (k % 2)) * spacing).ravel()])
    pos += rng.uniform(-jitter, jitter, pos.shape)
    rad = rng.uniform(0.4, 0.6, len(pos))
    x_lo = float((pos[:, 0] - rad).min() + 0.01)
    x_hi = float((pos[:, 0] + rad).max() - 0.01)
    return {
        "pos": pos,
        "radius": rad,
        "mass": math.pi * rad**2,
        "x_lo": x_lo,
        "x_hi": x_hi,
        "y_lo": 0.0,
        "y_hi": nrow * spacing,
    }


def isolated_pairs(seed=2, npair=40):
    """Isolated overlapping pairs (random radii, overlaps 1e-6..5e-2) and wall contacts."""
    rng = np.random.default_rng(seed)
    ri = rng.uniform(0.4, 0.6, npair)
    rj = rng.uniform(0.4, 0.6, npair)
    delta = 10 ** rng.uniform(-6, np.log10(5e-2), npair)
    theta = rng.uniform(0, 2 * np.pi, npair)
    centres = np.column_stack([np.full(npair, 5.0), 3.0 * np.arange(npair) + 1.5])
    sep = ri + rj - delta
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    pi = centres - 0.5 * sep[:, None] * u
    pj = centres + 0.5 * sep[:, None] * u
    # disks touching the left plane (x = 0) and the right plane (x = 10)
    nw = npair // 2
    rw = rng.uniform(0.4, 0.6, 2 * nw)
    dw = 10 ** rng.uniform(-6, np.log10(5e-2), 2 * nw)
    yw = 3.0 * np.arange(2 * nw) + 0.1
    xw = np.concatenate([rw[:nw] - dw[:nw], 10.0 - (rw[nw:] - dw[nw:])])
    pos = np.vstack([pi, pj, np.column_stack([xw, yw])])
    rad = np.concatenate([ri, rj, rw])
    ly = 3.0 * max(npair, 2 * nw) + 3.0
    return {
        "pos": pos,
        "radius": rad,
        "mass": math.pi * rad**2,
        "x_lo": 0.0,
        "x_hi": 10.0,
        "y_lo": 0.0,
        "y_hi": ly,
    }, {"npair": npair, "ri": ri, "rj": rj, "delta": delta, "nw": nw, "rw": rw, "dw": dw}


def collision_config(v0=0.1, gap=0.2):
    """Three isolated elastic collisions: pair head-on, disk into piston, disk into wall."""
    r = np.array([0.45, 0.55, 0.5, 0.6])
    x_lo, x_hi = 0.0, 20.0
    pos = np.array(
        [
            [10.0 - r[0] - gap / 2, 2.0],
            [10.0 + r[1] + gap / 2, 2.0],
            [x_lo + r[2] + gap, 6.0],
            [x_hi - r[3] - gap, 10.0],
        ]
    )
    vel = np.array([[v0, 0.0], [-v0, 0.0], [-v0, 0.0], [v0, 0.0]])
    return {
        "pos": pos,
        "radius": r,
        "mass": math.pi * r**2,
        "x_lo": x_lo,
        "x_hi": x_hi,
        "y_lo": 0.0,
        "y_hi": 14.0,
    }, vel


# --------------------------------------------------------------------------- checks


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def check_mass_and_laws(work: Path) -> dict:
    cfg, meta = isolated_pairs()
    data = lr.write_lammps_data(work / "pairs.data", **cfg)
    out = {}
    for wm in ("granular", "hertzhist"):
        dump = work / f"pairs_{wm}.dump"
        lr.run_lammps(data, 0, 0.01, 0.1, 0.0, "serial", nwarm=0, dump=dump, wallmodel=wm)
        d = lr.read_lammps_dump(dump)
        idx = d["id"] - 1
        f = np.zeros((len(idx), 2))
        f[idx, 0], f[idx, 1] = d["fx"], d["fy"]
        mass = np.empty(len(idx))
        mass[idx] = d["mass"]
        npair, nw = meta["npair"], meta["nw"]
        pos, rad = cfg["pos"], cfg["radius"]
        # overlaps from the positions as written, not the intended ones: d = R_i+R_j-r
        # loses ~ulp(|x|)/d relative accuracy to cancellation when d is 1e-6
        ri, rj = rad[:npair], rad[npair : 2 * npair]
        dvec = pos[npair : 2 * npair] - pos[:npair]
        # sqrt of the sum of squares, as LAMMPS computes r (hypot rounds differently)
        r = np.sqrt(dvec[:, 0] ** 2 + dvec[:, 1] ** 2)
        delta = ri + rj - r
        f_pair_expect = KN * np.sqrt(ri * rj / (ri + rj)) * delta**1.5
        f_pair = np.hypot(f[:npair, 0], f[:npair, 1])
        rw = rad[2 * npair :]
        xw = pos[2 * npair :, 0]
        dw = np.concatenate([rw[:nw] - xw[:nw], rw[nw:] - (10.0 - xw[nw:])])
        f_wall_expect = KN * np.sqrt(rw) * dw**1.5
        fw = f[2 * npair :, 0]
        f_wall = np.concatenate([fw[:nw], -fw[nw:]])
        f_model = model_forces(pos, rad, 0.0, 10.0, cfg["y_hi"])[0]
        out[wm] = {
            "mass_max_abs_diff": float(np.max(np.abs(mass - np.pi * cfg["radius"] ** 2))),
            "mass_bitwise_equal": bool(np.array_equal(mass, np.pi * cfg["radius"] ** 2)),
            "pair_force_max_rel_err": float(np.max(np.abs(f_pair - f_pair_expect) / f_pair_expect)),
            "pair_newton3_max_abs": float(np.max(np.abs(f[:npair] + f[npair : 2 * npair]))),
            "wall_force_max_rel_err": float(np.max(np.abs(f_wall - f_wall_expect) / f_wall_expect)),
            "all_forces_vs_numpy_max_rel": _rel(f, f_model),
            "overlap_range": [float(min(delta.min(), dw.min())), float(max(delta.max(), dw.max()))],
        }
    out["lepton_energy"] = check_lepton_energy(work, cfg, meta)
    return out


def check_lepton_energy(work: Path, cfg, meta) -> dict:
    """pe of lepton/sphere U = 4/3 sqrt(R_ij) d^2.5/2.5 vs the analytic sum, forces vs gran."""
    npair = meta["npair"]
    sub = {k: (v[: 2 * npair] if k in ("pos", "radius", "mass") else v) for k, v in cfg.items()}
    data = lr.write_lammps_data(work / "pairs_only.data", **sub)
    deck = work / "in.lepton"
    deck.write_text(
        "\n".join(
            [
                "units lj",
                "dimension 2",
                "atom_style sphere",
                "atom_modify map array",
                "boundary f p p",
                f"read_data {data}",
                "variable s index gran",
                'if "${s} == gran" then "pair_style gran/hertz/history '
                '1.3333333333333333 0 0 0 0 0" "pair_coeff * *" "comm_modify vel yes" '
                'else "pair_style lepton/sphere 1.2" '
                "\"pair_coeff * * '(4.0/3.0)*sqrt(radi*radj/(radi+radj))/2.5*"
                "max(0,radi+radj-r)^2.5'\"",
                "thermo_style custom step pe",
                "thermo_modify norm no format float %.17g",
                "run 0",
                'print "PE=$(pe:%.17g)"',
                "write_dump all custom ${dmp} id fx fy modify sort id format float %.17g",
                "",
            ]
        ),
        encoding="ascii",
    )
    res = {}
    for style in ("gran", "lepton"):
        dump = work / f"lep_{style}.dump"
        proc = subprocess.run(
            [
                str(lr._venv_tool("lmp")),
                *("-in", str(deck), "-log", "none", "-nocite"),
                *("-var", "s", style, "-var", "dmp", str(dump)),
            ],
            capture_output=True,
            text=True,
            check=True,
            cwd=work,
            env=lr.lammps_command("serial")[1],
        )
        pe = float(proc.stdout.split("PE=")[1].split()[0])
        d = lr.read_lammps_dump(dump)
        res[style] = (pe, np.column_stack([d["fx"], d["fy"]]))
    pos, rad = cfg["pos"], cfg["radius"]
    ri, rj = rad[:npair], rad[npair : 2 * npair]
    dvec = pos[npair : 2 * npair] - pos[:npair]
    delta = ri + rj - np.sqrt(dvec[:, 0] ** 2 + dvec[:, 1] ** 2)
    u_expect = float((KN * np.sqrt(ri * rj / (ri + rj)) * delta**2.5 / 2.5).sum())
    return {
        "gran_pe": res["gran"][0],
        "lepton_pe": res["lepton"][0],
        "analytic_energy": u_expect,
        "lepton_energy_rel_err": abs(res["lepton"][0] - u_expect) / u_expect,
        "lepton_vs_gran_force_max_rel": _rel(res["lepton"][1], res["gran"][1]),
    }


def check_collisions(work: Path) -> dict:
    cfg, vel = collision_config()
    data = lr.write_lammps_data(work / "coll.data", velocity=vel, **cfg)
    m = cfg["mass"]
    # 1D elastic outcome for the head-on pair, reflection for the wall bounces
    v1, v2 = vel[0, 0], vel[1, 0]
    expect = np.array(
        [
            ((m[0] - m[1]) * v1 + 2 * m[1] * v2) / (m[0] + m[1]),
            ((m[1] - m[0]) * v2 + 2 * m[0] * v1) / (m[0] + m[1]),
            -vel[2, 0],
            -vel[3, 0],
        ]
    )
    ke0 = 0.5 * (m * (vel**2).sum(1))
    out = {"vx_expected": [float(x) for x in expect]}
    for dt in (0.02, 0.01, 0.005):
        nsteps = round(14.0 / dt)
        dump = work / f"coll_{dt}.dump"
        lr.run_lammps(data, nsteps, dt, 0.1, 0.0, "serial", nwarm=0, dump=dump)
        d = lr.read_lammps_dump(dump)
        ke = 0.5 * m * (d["vx"] ** 2 + d["vy"] ** 2)
        out[f"dt={dt}"] = {
            "vx_rel_err": [float(x) for x in (d["vx"] - expect) / np.abs(expect)],
            "ke_rel_err_pair": float((ke[:2].sum() - ke0[:2].sum()) / ke0[:2].sum()),
            "ke_rel_err_piston_bounce": float((ke[2] - ke0[2]) / ke0[2]),
            "ke_rel_err_wall_bounce": float((ke[3] - ke0[3]) / ke0[3]),
            "momentum_pair_abs_err": float(
                abs((m[:2] * d["vx"][:2]).sum() - (m[:2] * vel[:2, 0]).sum())
            ),
        }
    return out


def check_trajectories(work: Path, modes) -> dict:
    scenes = {
        "crystal_20x10": (lr.triangular_lattice(20, 10, delta0=1e-3), 1e-2, 0.01, 400),
        "random_radii_96": (random_config(), 5e-2, 0.01, 400),
    }
    out = {}
    for name, (cfg, u_p, dt, nsteps) in scenes.items():
        data = lr.write_lammps_data(work / f"{name}.data", **cfg)
        ly = cfg["y_hi"] - cfg["y_lo"]
        n = len(cfg["radius"])
        pos_m, vel_m, _, bal = model_verlet(
            cfg["pos"],
            np.zeros((n, 2)),
            cfg["radius"],
            cfg["mass"],
            cfg["x_lo"],
            cfg["x_hi"],
            ly,
            u_p,
            dt,
            nsteps,
        )
        _, _, _, fp_m = model_forces(
            pos_m, cfg["radius"], cfg["x_lo"] + u_p * nsteps * dt, cfg["x_hi"], ly
        )
        res = {"numpy_energy_balance": bal, "n_atoms": n, "nsteps": nsteps, "u_piston": u_p}
        for mode in modes:
            dump = work / f"{name}_{mode}.dump"
            r = lr.run_lammps(data, nsteps - 100, dt, 0.1, u_p, mode, nwarm=100, dump=dump)
            d = lr.read_lammps_dump(dump)
            dpos = np.column_stack([d["x"], d["y"]]) - pos_m
            # LAMMPS wraps y into [y_lo, y_hi); the numpy run does not
            dpos[:, 1] -= ly * np.round(dpos[:, 1] / ly)
            vel_l = np.column_stack([d["vx"], d["vy"]])
            ke_m = 0.5 * (cfg["mass"] * (vel_m**2).sum(1)).sum()
            res[mode] = {
                "procs": r["procs"],
                "max_abs_dpos": float(np.max(np.abs(dpos))),
                "max_rel_dvel": _rel(vel_l, vel_m),
                "ke_lammps": r["kinetic_energy"],
                "ke_numpy": float(ke_m),
                "piston_force_lammps": r["piston_force"],
                "piston_force_numpy": float(fp_m),
                "piston_position_lammps": r["piston_position"],
                "piston_position_numpy": cfg["x_lo"] + u_p * nsteps * dt,
            }
        out[name] = res
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json-out", default=None, help="write all results here")
    ap.add_argument("--modes", default="serial,omp2,mpi2")
    ns = ap.parse_args(argv)
    modes = [m for m in ns.modes.split(",") if m]
    with tempfile.TemporaryDirectory(prefix="lmp_validate_") as tmp:
        work = Path(tmp)
        results = {
            "laws": check_mass_and_laws(work),
            "collisions": check_collisions(work),
            "trajectories": check_trajectories(work, modes),
        }
    text = json.dumps(results, indent=2)
    print(text)
    if ns.json_out:
        Path(ns.json_out).write_text(text + "\n", encoding="ascii")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
