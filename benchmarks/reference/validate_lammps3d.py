"""Validate the 3D LAMMPS harness (in.flatwall3d, lammps_ref3d) against an independent numpy model.

Checks, each printed with its measured error and asserted against its tolerance:

1. masses: LAMMPS's per-atom mass equals granshock's 4/3 pi R^3 bit for bit
   with the mass file, and to one ulp from the density column alone; the fcc
   crystal with its wall overlap is static;
2. pair law: isolated pairs in random 3D orientations give 4/3 sqrt(R_ij)
   delta^1.5 for the three pair styles, lepton's energy is the integral;
3. wall law: spheres on the piston and the far plane give 4/3 sqrt(R_i) delta^1.5;
4. elastic bounces: an oblique head-on pair, a sphere into the piston at rest
   and into the far wall return the kinetic energy, to the time step's error;
5. trajectories: in.flatwall3d (serial, omp2, mpi2; the fcc crystal also with
   every pair style) against a numpy velocity Verlet of the same model, on an
   fcc crystal and a polydisperse configuration, with a moving piston; the
   numpy run's energy balance;
6. sound: the fcc crystal's [100] sound speed, closed form against the lattice
   sum, and against the front speed of weak-piston runs.

Usage: python validate_lammps3d.py [--json-out FILE] [--modes serial,omp2,mpi2] [--no-sound]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_ref as lr
import lammps_ref3d as l3

KN = l3.KN_HERTZ
FAILURES: list[str] = []


def check(name: str, value: float, tol: float, why: str) -> dict:
    """Print a measured error beside its tolerance and record a failure."""
    ok = bool(abs(value) <= tol)
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {value:.3e} (tolerance {tol:.1e}: {why})",
          flush=True)
    if not ok:
        FAILURES.append(name)
    return {"value": float(value), "tolerance": tol, "ok": ok}


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


# --------------------------------------------------------------------------- numpy model


def model_forces3d(pos, rad, x_piston, x_wall, periods, kn=KN):
    """Forces and elastic energy of the flat-wall Hertz model in 3D, O(N^2).

    periods: (Ly, Lz), minimum image. Returns (forces (N, 3), pair energy,
    wall energy, x-force ON the piston).
    """
    d = pos[:, None, :] - pos[None, :, :]
    for k, length in ((1, periods[0]), (2, periods[1])):
        d[..., k] -= length * np.round(d[..., k] / length)
    r = np.sqrt((d**2).sum(-1))
    np.fill_diagonal(r, np.inf)
    rsum = rad[:, None] + rad[None, :]
    delta = np.clip(rsum - r, 0.0, None)
    eps = kn * np.sqrt(rad[:, None] * rad[None, :] / rsum)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(delta[..., None] > 0, d / r[..., None], 0.0)
    f = ((eps * delta**1.5)[..., None] * unit).sum(1)
    e_pair = 0.5 * (eps * delta**2.5 / 2.5).sum()
    dl = np.clip(rad - (pos[:, 0] - x_piston), 0.0, None)
    dr = np.clip(rad - (x_wall - pos[:, 0]), 0.0, None)
    ew = kn * np.sqrt(rad)
    f[:, 0] += ew * dl**1.5 - ew * dr**1.5
    e_wall = (ew * (dl**2.5 + dr**2.5) / 2.5).sum()
    return f, e_pair, e_wall, -(ew * dl**1.5).sum()


def model_verlet3d(cfg, u_p, dt, nsteps, vel=None):
    """Velocity Verlet with the piston at x_lo + u_p n dt at step n (as in.flatwall3d).

    Returns final positions, velocities, the piston force and the energy
    balance (E_final - E_initial - piston work) / piston work.
    """
    pos, rad, mass = cfg["pos"].copy(), cfg["radius"], cfg["mass"]
    vel = np.zeros_like(pos) if vel is None else vel.copy()
    periods = (cfg["y_hi"] - cfg["y_lo"], cfg["z_hi"] - cfg["z_lo"])
    dtfm = (0.5 * dt) / mass  # LAMMPS's fix nve factor, to keep the rounding close
    f, ep, ew, fp = model_forces3d(pos, rad, cfg["x_lo"], cfg["x_hi"], periods)
    e0 = 0.5 * (mass * (vel**2).sum(1)).sum() + ep + ew
    work = 0.0
    for n in range(nsteps):
        vel += dtfm[:, None] * f
        pos += dt * vel
        fp_old = fp
        f, ep, ew, fp = model_forces3d(pos, rad, cfg["x_lo"] + u_p * (n + 1) * dt, cfg["x_hi"],
                                       periods)
        vel += dtfm[:, None] * f
        work += -0.5 * (fp_old + fp) * u_p * dt  # trapezoidal work done by the piston
    e1 = 0.5 * (mass * (vel**2).sum(1)).sum() + ep + ew
    return pos, vel, fp, {"e0": e0, "e1": e1, "work": work, "balance": (e1 - e0 - work) / work}


def dumped(path, n):
    """(pos, vel, force, mass) of a final-state dump, ordered by id."""
    d = lr.read_lammps_dump(path)
    idx = d["id"] - 1
    out = [np.empty((n, 3)) for _ in range(3)] + [np.empty(n)]
    for arr, keys in zip(out[:3], (("x", "y", "z"), ("vx", "vy", "vz"), ("fx", "fy", "fz")),
                         strict=True):
        for k, key in enumerate(keys):
            arr[idx, k] = d[key]
    out[3][idx] = d["mass"]
    return out


# --------------------------------------------------------------------------- scenes


def isolated_contacts(seed=2, npair=40):
    """Isolated overlapping pairs (random radii U[0.4, 0.6], random 3D directions,
    overlaps 1e-6 .. 5e-2, 3 apart along y) and spheres touching the planes x = 0 and x = 10."""
    rng = np.random.default_rng(seed)
    ri, rj = rng.uniform(0.4, 0.6, npair), rng.uniform(0.4, 0.6, npair)
    delta = 10 ** rng.uniform(-6, np.log10(5e-2), npair)
    u = rng.normal(size=(npair, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    centres = np.column_stack([np.full(npair, 5.0), 3.0 * np.arange(npair) + 1.5,
                               np.full(npair, 1.5)])
    sep = (ri + rj - delta)[:, None]
    nw = npair // 2
    rw = rng.uniform(0.4, 0.6, 2 * nw)
    dw = 10 ** rng.uniform(-6, np.log10(5e-2), 2 * nw)
    xw = np.concatenate([rw[:nw] - dw[:nw], 10.0 - (rw[nw:] - dw[nw:])])
    walls = np.column_stack([xw, 3.0 * np.arange(2 * nw) + 0.1, np.full(2 * nw, 1.5)])
    pos = np.vstack([centres - 0.5 * sep * u, centres + 0.5 * sep * u, walls])
    rad = np.concatenate([ri, rj, rw])
    cfg = {"pos": pos, "radius": rad, "mass": l3.sphere_mass(rad), "x_lo": 0.0, "x_hi": 10.0,
           "y_lo": 0.0, "y_hi": 3.0 * max(npair, 2 * nw) + 3.0, "z_lo": 0.0, "z_hi": 3.0}
    return cfg, {"npair": npair, "nw": nw}


def collision_config(v0=0.1, gap=0.2):
    """Three isolated elastic collisions: a pair head-on along (1, 1, 1)/sqrt(3),
    a sphere into the piston at rest, a sphere into the far wall."""
    r = np.array([0.45, 0.55, 0.5, 0.6])
    n = np.ones(3) / math.sqrt(3.0)
    mid = np.array([10.0, 3.0, 3.0])
    pos = np.array([mid - (r[0] + gap / 2) * n, mid + (r[1] + gap / 2) * n,
                    [r[2] + gap, 9.0, 3.0], [20.0 - r[3] - gap, 13.0, 3.0]])
    vel = np.array([v0 * n, -v0 * n, [-v0, 0, 0], [v0, 0, 0]])
    return {"pos": pos, "radius": r, "mass": l3.sphere_mass(r), "x_lo": 0.0, "x_hi": 20.0,
            "y_lo": 0.0, "y_hi": 16.0, "z_lo": 0.0, "z_hi": 6.0}, vel


# --------------------------------------------------------------------------- checks


def check_masses(work: Path) -> dict:
    """LAMMPS's masses with and without the exact mass file, for 2000 random radii."""
    rng = np.random.default_rng(5)
    n = 2000
    rad = rng.uniform(0.4, 0.6, n)
    side = math.ceil(n ** (1 / 3))
    grid = np.indices((side,) * 3).reshape(3, -1).T[:n].astype(np.float64)
    cfg = {"pos": 1.5 * grid + 1.0, "radius": rad, "mass": l3.sphere_mass(rad), "x_lo": 0.0,
           "x_hi": 1.5 * side + 0.5, "y_lo": 0.0, "y_hi": 1.5 * side, "z_lo": 0.0,
           "z_hi": 1.5 * side}
    out = {}
    for with_file in (True, False):
        data = l3.write_lammps_data3d(work / f"mass_{with_file}.data", mass_file=with_file, **cfg)
        dump = work / f"mass_{with_file}.dump"
        l3.run_lammps3d(data, 0, 0.01, 0.1, 0.0, "serial", nwarm=0, dump=dump)
        mass = dumped(dump, n)[3]
        ulps = np.abs(mass - cfg["mass"]) / np.spacing(cfg["mass"])
        key = "with_mass_file" if with_file else "density_column_only"
        out[key] = {"n": n, "max_ulps": float(ulps.max()),
                    "fraction_off": float(np.mean(ulps > 0))}
    out["with_mass_file"]["check"] = check(
        "masses with the mass file, max ulps from 4/3 pi R^3", out["with_mass_file"]["max_ulps"],
        0.0, "read from %.17g text: bit-identical")
    out["density_column_only"]["check"] = check(
        "masses from the density column alone, max ulps", out["density_column_only"]["max_ulps"],
        1.0, "density_for_mass picks the nearest reachable product")
    return out


def check_static_fcc(work: Path, delta0=1e-3) -> dict:
    """The fcc crystal with fcc_wall_overlap is static: no net force on any sphere,
    and the far wall carries each boundary sphere's 4/3 sqrt(R) dw^1.5."""
    cfg = l3.fcc_crystal(6, 3, 3, delta0)
    data = l3.write_lammps_data3d(work / "static.data", **cfg)
    dump = work / "static.dump"
    r = l3.run_lammps3d(data, 0, 0.01, 0.1, 0.0, "serial", nwarm=0, dump=dump)
    f = dumped(dump, len(cfg["radius"]))[2]
    f0 = l3.fcc_contact_stiffness(delta0)[1]
    wall = 18 * KN * math.sqrt(0.5) * l3.fcc_wall_overlap(delta0) ** 1.5
    why = "overlaps of 1e-3 from positions of ulp 1e-16: 1e-12 relative at worst"
    return {"max_force_over_f0": check("static fcc 6x3x3: max |F_i| / F0", np.abs(f).max() / f0,
                                       1e-10, why),
            "far_wall": check("static fcc: far-wall force / (18 x 4/3 sqrt(R) dw^1.5) - 1",
                              r["far_wall_force"] / wall - 1, 1e-10, why),
            "piston": check("static fcc: piston force + far-wall force, / far-wall",
                            (r["piston_force"] + r["far_wall_force"]) / wall, 1e-10, why)}


def contact_expectations(cfg, meta):
    """Expected |F| of the pairs and x-forces of the wall contacts, with the
    overlaps computed as LAMMPS does (r = sqrt(dx^2 + dy^2 + dz^2), d = R_i + R_j - r)."""
    npair, nw = meta["npair"], meta["nw"]
    pos, rad = cfg["pos"], cfg["radius"]
    ri, rj = rad[:npair], rad[npair : 2 * npair]
    dv = pos[npair : 2 * npair] - pos[:npair]
    delta = ri + rj - np.sqrt(dv[:, 0] * dv[:, 0] + dv[:, 1] * dv[:, 1] + dv[:, 2] * dv[:, 2])
    rw, xw = rad[2 * npair :], pos[2 * npair :, 0]
    dw = np.concatenate([rw[:nw] - xw[:nw], rw[nw:] - (10.0 - xw[nw:])])
    return (KN * np.sqrt(ri * rj / (ri + rj)) * delta**1.5, KN * np.sqrt(rw) * dw**1.5,
            delta, dw)


def check_laws(work: Path) -> dict:
    """Pair and wall forces of isolated contacts, three pair styles, two wall models."""
    cfg, meta = isolated_contacts()
    npair, nw = meta["npair"], meta["nw"]
    data = l3.write_lammps_data3d(work / "pairs.data", **cfg)
    f_pair_x, f_wall_x, delta, dw = contact_expectations(cfg, meta)
    periods = (cfg["y_hi"], cfg["z_hi"])
    f_model = model_forces3d(cfg["pos"], cfg["radius"], 0.0, 10.0, periods)[0]
    e_pair = float((KN * np.sqrt(cfg["radius"][:npair] * cfg["radius"][npair:2 * npair]
                                 / (cfg["radius"][:npair] + cfg["radius"][npair:2 * npair]))
                    * delta**2.5 / 2.5).sum())
    out = {"overlap_range": [float(min(delta.min(), dw.min())), float(max(delta.max(), dw.max()))]}
    why = "a few roundings; overlaps from the same operations as LAMMPS"
    styles = (("granular", "granular"), ("hertzhist", "hertzhist"), ("lepton", "granular"))
    for pair, wall in styles:
        dump = work / f"pairs_{pair}.dump"
        r = l3.run_lammps3d(data, 0, 0.01, 0.1, 0.0, "serial", nwarm=0, dump=dump, pair=pair,
                            wallmodel=wall)
        f = dumped(dump, len(cfg["radius"]))[2]
        fw = f[2 * npair :, 0]
        res = {"wallmodel": wall}
        res["pair_force"] = check(f"{pair}: pair |F| vs 4/3 sqrt(R_ij) d^1.5, max rel",
                                  np.max(np.abs(np.linalg.norm(f[:npair], axis=1) - f_pair_x)
                                         / f_pair_x), 1e-13, why)
        res["newton3"] = check(f"{pair}: F_i + F_j, max abs / max |F|",
                               np.max(np.abs(f[:npair] + f[npair : 2 * npair])) / f_pair_x.max(),
                               1e-15, "the pair's two forces are one number negated")
        res["wall_force"] = check(f"{pair}/{wall} walls: F_x vs 4/3 sqrt(R_i) d^1.5, max rel",
                                  np.max(np.abs(np.concatenate([fw[:nw], -fw[nw:]]) - f_wall_x)
                                         / f_wall_x), 1e-13, why)
        res["numpy_model"] = check(f"{pair}: all forces vs the numpy model, max rel",
                                   _rel(f, f_model), 1e-13, "independent O(N^2) sum")
        if pair == "lepton":
            res["energy"] = check("lepton: pe vs sum 4/3 sqrt(R_ij) d^2.5 / 2.5, rel",
                                  r["potential_energy"] / e_pair - 1.0, 1e-13,
                                  "the integral of the force law, summed in another order")
        out[pair] = res
    return out


def check_collisions(work: Path) -> dict:
    """Elastic bounces at three time steps: kinetic energy and outgoing velocities."""
    cfg, vel = collision_config()
    data = l3.write_lammps_data3d(work / "coll.data", velocity=vel, **cfg)
    m = cfg["mass"]
    n = np.ones(3) / math.sqrt(3.0)
    v1, v2 = vel[0] @ n, vel[1] @ n
    # the 1D elastic outcome along the line of centres, reflections at the walls
    expect = np.array([((m[0] - m[1]) * v1 + 2 * m[1] * v2) / (m[0] + m[1]) * n,
                       ((m[1] - m[0]) * v2 + 2 * m[0] * v1) / (m[0] + m[1]) * n,
                       -vel[2], -vel[3]])
    ke0 = 0.5 * m * (vel**2).sum(1)
    out = {}
    errs = {}
    for dt in (0.02, 0.01, 0.005):
        dump = work / f"coll_{dt}.dump"
        l3.run_lammps3d(data, round(14.0 / dt), dt, 0.1, 0.0, "serial", nwarm=0, dump=dump)
        v = dumped(dump, 4)[1]
        ke = 0.5 * m * (v**2).sum(1)
        errs[dt] = {"velocity_max_rel": float(np.max(np.linalg.norm(v - expect, axis=1)
                                                     / np.linalg.norm(expect, axis=1))),
                    "ke_rel_pair": float(ke[:2].sum() / ke0[:2].sum() - 1),
                    "ke_rel_piston": float(ke[2] / ke0[2] - 1),
                    "ke_rel_wall": float(ke[3] / ke0[3] - 1)}
    out["by_dt"] = {str(k): v for k, v in errs.items()}
    worst = max(abs(x) for x in errs[0.01].values())
    out["dt_0.01"] = check("bounces at dt 0.01: worst velocity / KE rel error", worst, 1e-5,
                           "velocity Verlet's O(dt^2) error over a contact of ~100 steps; "
                           "the 2D harness measured 7e-7")
    # a damping loss would not shrink with dt; the time step's error does, but not
    # at a clean second order (contacts start and end between steps): at least 4x
    shrink = errs[0.005]["velocity_max_rel"] / errs[0.02]["velocity_max_rel"]
    out["shrink"] = check("bounces: error(dt 0.005) / error(dt 0.02)", shrink, 0.25,
                          "an integration error, not a loss: it vanishes with dt")
    return out


def trajectory_scenes():
    """(config, u_P, dt, steps): a 10-layer fcc crystal and 150 polydisperse spheres."""
    return {"fcc_10x2x2": (l3.fcc_crystal(10, 2, 2, delta0=1e-3), 1e-2, 0.01, 400),
            "random_150": (l3.random_config3d(6, 5, 5), 5e-2, 0.01, 400)}


def check_trajectories(work: Path, modes) -> dict:
    """in.flatwall3d against the numpy velocity Verlet, every mode (and every pair style on fcc)."""
    out = {}
    for name, (cfg, u_p, dt, nsteps) in trajectory_scenes().items():
        data = l3.write_lammps_data3d(work / f"{name}.data", **cfg)
        periods = np.array([cfg["y_hi"] - cfg["y_lo"], cfg["z_hi"] - cfg["z_lo"]])
        pos_m, vel_m, fp_m, bal = model_verlet3d(cfg, u_p, dt, nsteps)
        ke_m = 0.5 * (cfg["mass"] * (vel_m**2).sum(1)).sum()
        res = {"n_atoms": len(cfg["radius"]), "nsteps": nsteps, "u_piston": u_p,
               "numpy_energy_balance": bal}
        res["balance"] = check(f"{name}: numpy run's (E1 - E0 - W) / W", bal["balance"], 1e-4,
                               "velocity Verlet at dt 0.01; the 2D harness measured 2e-6")
        runs = [(mode, "hertzhist") for mode in modes]
        if name.startswith("fcc"):
            runs += [("serial", "granular"), ("serial", "lepton")]
        for mode, pair in runs:
            dump = work / f"{name}_{mode}_{pair}.dump"
            r = l3.run_lammps3d(data, nsteps - 100, dt, 0.1, u_p, mode, nwarm=100, dump=dump,
                                pair=pair)
            pos, vel = dumped(dump, len(cfg["radius"]))[:2]
            dpos = pos - pos_m
            dpos[:, 1:] -= periods * np.round(dpos[:, 1:] / periods)  # LAMMPS wraps y and z
            tag = f"{name} {mode} {pair}"
            why = "rounding over 400 steps, far from chaotic growth at this length"
            res[f"{mode}_{pair}"] = {
                "procs": r["procs"], "ke_lammps": r["kinetic_energy"], "ke_numpy": float(ke_m),
                "piston_force_lammps": r["piston_force"], "piston_force_numpy": float(fp_m),
                "dpos": check(f"{tag}: max |dx|", np.max(np.abs(dpos)), 1e-12, why),
                "dvel": check(f"{tag}: max |dv| / max |v|", _rel(vel, vel_m), 1e-12, why),
                "ke": check(f"{tag}: KE rel", r["kinetic_energy"] / ke_m - 1, 1e-12, why),
                "piston_force": check(f"{tag}: piston force rel", r["piston_force"] / fp_m - 1,
                                      1e-12, why),
                "piston_position": check(f"{tag}: piston position",
                                         r["piston_position"] - (cfg["x_lo"] + u_p * nsteps * dt),
                                         1e-14, "x_lo + u_P n dt, one rounding")}
        out[name] = res
    return out


def check_sound(work: Path, mode="mpi2", delta0=1e-3, fractions=(0.01, 0.02)) -> dict:
    """Weak-piston front speed of an 80-layer fcc crystal against the closed form."""
    c = l3.fcc_sound_speed(delta0)
    out = {"delta0": delta0, "c_closed_form": c, "c_lattice_sum": l3.fcc_lattice_sum_speed(delta0),
           "u_star": l3.fcc_ustar(delta0)}
    out["lattice_sum"] = check("fcc [100]: closed form vs lattice-sum eigenvalue, rel",
                               out["c_lattice_sum"] / c - 1, 1e-14, "the same sum, two ways")
    ny = nz = 3
    cfg = l3.fcc_crystal(80, ny, nz, delta0)
    per_layer = 2 * ny * nz
    data = l3.write_lammps_data3d(work / "sound.data", **cfg)
    dt = 0.01
    nsteps = int(0.95 * (cfg["x_hi"] - cfg["x_lo"]) / c / dt)  # the front stays off the far wall
    speeds = {}
    for frac in fractions:
        u_p = frac * out["u_star"]
        traj = work / f"sound_{frac}.traj"
        r = l3.run_lammps3d(data, nsteps, dt, 0.1, u_p, mode, nwarm=0, traj=traj, trajevery=100)
        b = cfg["pos"][per_layer, 0] - cfg["pos"][0, 0]  # the (100) layer spacing
        v, resid = l3.momentum_front_speed(traj, cfg["mass"], u_p, cfg["mass"][0] * per_layer / b,
                                           dt, (0.2, 0.8))
        speeds[frac] = v
        out[f"uP/u*={frac}"] = {"u_piston": u_p, "front_speed": v, "fit_rms_rel": resid,
                                "v_over_c_minus_1": v / c - 1, "weak_shock_x_over_8": frac / 8,
                                "far_wall_force_end": r["far_wall_force"], "nsteps": nsteps}
        out[f"uP/u*={frac}"]["weak_shock"] = check(
            f"fcc front speed at u_P/u* = {frac}: v / (c (1 + x/8)) - 1", v / (c * (1 + frac / 8))
            - 1, 2e-4, "the layer chain's Hugoniot to first order in x = u_P/u*, whose next "
            "term -11 x^2/384 is 1e-5; the fit's ripple 1e-5")
    f1, f2 = fractions
    c_ext = (f2 * speeds[f1] - f1 * speeds[f2]) / (f2 - f1)
    out["c_extrapolated"] = c_ext
    out["extrapolated"] = check("fcc front speed extrapolated to u_P -> 0 vs closed form, rel",
                                c_ext / c - 1, 2e-4, "linear in u_P, so its limit is c itself")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json-out", default=None, help="write all results here")
    ap.add_argument("--modes", default="serial,omp2,mpi2")
    ap.add_argument("--no-sound", action="store_true", help="skip the weak-piston runs")
    ns = ap.parse_args(argv)
    modes = [m for m in ns.modes.split(",") if m]
    with tempfile.TemporaryDirectory(prefix="lmp_validate3d_") as tmp:
        work = Path(tmp)
        results = {"masses": check_masses(work), "static_fcc": check_static_fcc(work),
                   "laws": check_laws(work),
                   "collisions": check_collisions(work),
                   "trajectories": check_trajectories(work, modes)}
        if not ns.no_sound:
            results["sound"] = check_sound(work)
    results["failures"] = FAILURES
    if ns.json_out:
        Path(ns.json_out).write_text(json.dumps(results, indent=1) + "\n", encoding="ascii")
    print(f"{len(FAILURES)} failure(s)" + (": " + ", ".join(FAILURES) if FAILURES else ""))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    raise SystemExit(main())
