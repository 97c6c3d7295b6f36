"""LAMMPS reference engine for granshock's piston benchmarks in 3D (spheres, flat walls).

The 3D side of ``lammps_ref.py``: writes a sphere packing as a LAMMPS
``atom_style sphere`` data file (``dimension 3``, x walled, y and z periodic),
runs ``in.flatwall3d`` (flat granular walls, Hertz law
``F = 4/3 sqrt(R_eff) delta^1.5``, NVE velocity Verlet, no damping) in one of
three parallel modes and returns the same dict as ``lammps_ref.run_lammps``.
Two test scenes (a compressed fcc crystal, a polydisperse loose configuration)
and the fcc crystal's longitudinal sound speed in closed form.

Library use::

    from lammps_ref3d import fcc_crystal, write_lammps_data3d, run_lammps3d
    cfg = fcc_crystal(50, 10, 10, delta0=1e-3)
    write_lammps_data3d("fcc.data", **cfg)
    res = run_lammps3d("fcc.data", 2000, 0.01, 0.1, 1e-3, "mpi2")

CLI::

    python lammps_ref3d.py fcc --nx 50 --ny 10 --nz 10 -o fcc.data
    python lammps_ref3d.py run fcc.data --mode serial --nsteps 2000 --json

Units: mean diameter 1, material density 1, E* = 1.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_ref as lr

DECK3D = Path(__file__).with_name("in.flatwall3d")
KN_HERTZ = lr.KN_HERTZ
MODES = lr.MODES
PAIRS = ("hertzhist", "granular", "lepton")


# --------------------------------------------------------------------------- data files


def sphere_mass(radius) -> np.ndarray:
    """granshock's sphere mass at density 1, in its order of operations
    (md.material.grain_mass: (4/3 pi) R**3), which can differ from LAMMPS's
    4 pi / 3 r r r by an ulp: hence the exact mass file."""
    r = np.asarray(radius, dtype=np.float64)
    return 1.0 * (4.0 / 3.0 * math.pi) * r**3


def write_lammps_data3d(path, pos, radius, mass, x_lo, x_hi, y_lo, y_hi, z_lo, z_hi, *,
                        velocity=None, mass_file=True,
                        title="granshock sphere packing (benchmarks/reference/lammps_ref3d.py)"):
    """Write a 3D atom_style sphere data file of spheres for ``in.flatwall3d``.

    pos: (N, 3); x_lo/x_hi are the wall planes (the LAMMPS x bounds, boundary f),
    y and z are wrapped into their periodic boxes. The density column is
    ``lammps_ref.density_for_mass`` (LAMMPS's 4/3 pi r^3 is the spheres' own
    volume, so it is 1 to an ulp); the exact masses go to ``<path>.mass`` as in
    2D. velocity: optional (N, 3). Returns the path.
    """
    pos = np.asarray(pos, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    mass = np.asarray(mass, dtype=np.float64)
    n = len(radius)
    if pos.shape != (n, 3) or mass.shape != (n,):
        raise ValueError("pos must be (N, 3) and radius, mass (N,)")
    if not (x_lo < x_hi and y_lo < y_hi and z_lo < z_hi):
        raise ValueError("need x_lo < x_hi, y_lo < y_hi and z_lo < z_hi")
    if np.any(pos[:, 0] <= x_lo) or np.any(pos[:, 0] >= x_hi):
        raise ValueError("every centre must lie strictly between the walls x_lo and x_hi")
    wrapped = [pos[:, 0]]
    for k, (lo, hi) in ((1, (y_lo, y_hi)), (2, (z_lo, z_hi))):
        c = lo + np.mod(pos[:, k] - lo, hi - lo)
        wrapped.append(np.where(c >= hi, lo, c))  # LAMMPS rejects atoms outside the box
    x, y, z = wrapped
    dens = lr.density_for_mass(radius, mass)
    f = lr._f
    lines = [f"LAMMPS data file: {title}", "", f"{n} atoms", "1 atom types", "",
             f"{f(x_lo)} {f(x_hi)} xlo xhi", f"{f(y_lo)} {f(y_hi)} ylo yhi",
             f"{f(z_lo)} {f(z_hi)} zlo zhi", "", "Atoms # sphere", ""]
    lines += [f"{i + 1} 1 {f(2.0 * radius[i])} {f(dens[i])} {f(x[i])} {f(y[i])} {f(z[i])}"
              for i in range(n)]
    if velocity is not None:
        vel = np.asarray(velocity, dtype=np.float64)
        if vel.shape != (n, 3):
            raise ValueError("velocity must be (N, 3)")
        lines += ["", "Velocities", ""]
        lines += [f"{i + 1} {f(vel[i, 0])} {f(vel[i, 1])} {f(vel[i, 2])} 0.0 0.0 0.0"
                  for i in range(n)]
    path = Path(path)
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    mpath = lr.mass_file_for(path)
    if mass_file:
        rows = [f"# exact per-atom masses for {path.name} (id mass)", str(n)]
        rows += [f"{i + 1} {f(mass[i])}" for i in range(n)]
        mpath.write_text("\n".join(rows) + "\n", encoding="ascii")
    elif mpath.exists():
        mpath.unlink()  # a stale companion would silently override the new masses
    return path


def max_diameter(data_path) -> float:
    """Largest diameter in a data file (lepton/sphere's cutoff is global, not per pair)."""
    lines = Path(data_path).read_text(encoding="ascii").splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms")) + 2
    best = 0.0
    for ln in lines[start:]:
        if not ln.strip():
            break
        best = max(best, float(ln.split()[2]))
    return best


def read_trajectory(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps (F,), x (F, N), vx (F, N)) of the deck's sorted ``id x vx`` dump."""
    steps, xs, vs = [], [], []
    with open(path, encoding="ascii") as fh:
        lines = fh.read().splitlines()
    i = 0
    while i < len(lines):
        steps.append(int(lines[i + 1]))
        n = int(lines[i + 3])
        block = np.array([ln.split() for ln in lines[i + 9 : i + 9 + n]], dtype=np.float64)
        xs.append(block[:, 1])
        vs.append(block[:, 2])
        i += 9 + n
    return np.array(steps), np.array(xs), np.array(vs)


def momentum_front_speed(traj, mass, u_piston: float, line_mass: float, dt: float,
                         window=(0.2, 0.8)) -> tuple[float, float]:
    """Front speed from an ``id x vx`` trajectory (``run_lammps3d(traj=...)``).

    The momentum centroid X(t) = sum_i m_i v_x,i / (u_P line_mass), the length
    of material at rest ahead (mass line_mass per unit x length) that the
    piston's momentum would fill at u_P, fitted by a line over ``window``
    (fractions of the run): a fixed velocity level of a dispersive front lags
    as t^(1/3), X does not (the Airy profile's first moment is zero). Valid
    until the front reaches the far wall. Returns (speed, fit rms / X's span).
    """
    steps, _, vx = read_trajectory(traj)
    x = vx @ np.asarray(mass, dtype=np.float64) / (u_piston * line_mass)
    t = steps * dt
    sel = (t >= window[0] * t[-1]) & (t <= window[1] * t[-1])
    p = np.polyfit(t[sel], x[sel], 1)
    resid = x[sel] - np.polyval(p, t[sel])
    return float(p[0]), float(np.sqrt(np.mean(resid**2)) / (x[sel].max() - x[sel].min()))


# --------------------------------------------------------------------------- test scenes


def fcc_wall_overlap(delta0: float, radius: float = 0.5) -> float:
    """Wall overlap that force-balances a boundary (100) layer of ``fcc_crystal``.

    A boundary sphere has four contacts with the next layer at 45 degrees to x
    (the four in its own layer are normal to x), so 4/3 sqrt(R) dw^1.5 =
    4 cos(45) eps_pair delta0^1.5 with eps_pair = 4/3 sqrt(R/2):
    dw = (2 sqrt(2) / sqrt(2))^(2/3) delta0 = 2^(2/3) delta0.
    """
    eps_pair = KN_HERTZ * math.sqrt(radius / 2.0)
    eps_wall = KN_HERTZ * math.sqrt(radius)
    return (2.0 * math.sqrt(2.0) * eps_pair / eps_wall) ** (2.0 / 3.0) * delta0


def fcc_crystal(nx: int, ny: int, nz: int, delta0: float = 1e-3, radius: float = 0.5) -> dict:
    """Force-balanced monodisperse fcc crystal, cube axes along x, y, z, between flat walls.

    Uniformly compressed: nearest-neighbour distance r = 2R - delta0 (every one
    of the 12 contacts overlapped by delta0), cubic lattice constant a = r sqrt(2).
    nx (100) layers along x at spacing a/2, each holding 2 ny nz spheres (ny x nz
    conventional cells in the periodic y-z box, which fits the lattice exactly);
    the walls overlap the boundary layers by ``fcc_wall_overlap``. Returns the
    keyword arguments of ``write_lammps_data3d``; spheres are sorted by layer.
    """
    if nx < 2 or ny < 2 or nz < 2:
        raise ValueError("need nx, ny, nz >= 2 (a period below 2a would see its own images)")
    r = 2.0 * radius - delta0
    a = r * math.sqrt(2.0)
    dw = fcc_wall_overlap(delta0, radius)
    k, j, m = np.meshgrid(np.arange(nx), np.arange(2 * ny), np.arange(2 * nz), indexing="ij")
    keep = ((k + j + m) % 2 == 0).ravel()
    x = (radius - dw) + k.ravel()[keep] * (a / 2.0)
    pos = np.column_stack([x, j.ravel()[keep] * (a / 2.0), m.ravel()[keep] * (a / 2.0)])
    rad = np.full(len(pos), radius)
    return {"pos": pos, "radius": rad, "mass": sphere_mass(rad), "x_lo": 0.0,
            "x_hi": 2.0 * (radius - dw) + (nx - 1) * (a / 2.0),
            "y_lo": 0.0, "y_hi": ny * a, "z_lo": 0.0, "z_hi": nz * a}


def random_config3d(nx=6, ny=5, nz=5, seed=1, spacing=1.1, jitter=0.03, spread=0.2):
    """Random radii (uniform, mean 0.5, +-spread/2 relative: 20 % wide by default)
    on a jittered simple-cubic grid of the given spacing: a loose configuration
    with a few overlapping pairs (the largest radius is 0.55), not jammed; the
    walls overlap the outermost spheres by 0.01 at most."""
    rng = np.random.default_rng(seed)
    k, j, m = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    grid = np.column_stack([k.ravel(), j.ravel(), m.ravel()]).astype(np.float64)
    pos = (grid + np.array([1.0, 0.5, 0.5])) * spacing + rng.uniform(-jitter, jitter, grid.shape)
    rad = rng.uniform(0.5 * (1 - spread / 2), 0.5 * (1 + spread / 2), len(pos))
    return {"pos": pos, "radius": rad, "mass": sphere_mass(rad),
            "x_lo": float((pos[:, 0] - rad).min() + 0.01),
            "x_hi": float((pos[:, 0] + rad).max() - 0.01),
            "y_lo": 0.0, "y_hi": ny * spacing, "z_lo": 0.0, "z_hi": nz * spacing}


# --------------------------------------------------------------------------- closed form


def fcc_contact_stiffness(delta0: float, radius: float = 0.5) -> tuple[float, float]:
    """(k, F0): the linearised normal stiffness k = 3/2 eps delta0^(1/2) and the
    contact force F0 = eps delta0^(3/2) of a monodisperse Hertz pair, eps = 4/3 sqrt(R/2)."""
    eps = KN_HERTZ * math.sqrt(radius / 2.0)
    return 1.5 * eps * math.sqrt(delta0), eps * delta0**1.5


def fcc_sound_speed(delta0: float, radius: float = 0.5, density: float = 1.0) -> float:
    """Longitudinal sound speed along [100] of the uniformly compressed fcc crystal.

    Waves along [100] move whole (100) layers (spacing b = r / sqrt(2),
    r = 2R - delta0). Each sphere has 4 bonds to the next layer with
    n_x^2 = 1/2; a pre-compressed bond's stiffness along x is
    k n_x^2 - (F0 / r)(1 - n_x^2) (the second term: the pre-stress, relative
    size 2 delta0 / 3 r), so the layers form a chain of spring K = 2 (k - F0/r)
    and c = b sqrt(K / m) = r sqrt((k - F0 / r) / m), m = 4/3 pi R^3 rho. This
    is the lattice sum C11 = (1/2v) sum_b K_b,xx (r_b,x)^2 over the 12
    neighbours (v = a^3/4) over rho = m / v; without the pre-stress the 1D
    chain's c = 2R sqrt(k/m) at r -> 2R.
    """
    k, f0 = fcc_contact_stiffness(delta0, radius)
    r = 2.0 * radius - delta0
    m = density * 4.0 / 3.0 * math.pi * radius**3
    return r * math.sqrt((k - f0 / r) / m)


def fcc_lattice_sum_speed(delta0: float, direction=(1.0, 0.0, 0.0), radius: float = 0.5,
                          density: float = 1.0) -> float:
    """Longitudinal-branch long-wave speed along ``direction`` from the 12-bond
    dynamical matrix D = sum_b (q.r_b)^2 / 2 K_b / m (K_b = k nn + (-F0/r)(I - nn));
    the largest eigenvalue's square root. A numerical cross-check of the closed form."""
    k, f0 = fcc_contact_stiffness(delta0, radius)
    r = 2.0 * radius - delta0
    m = density * 4.0 / 3.0 * math.pi * radius**3
    q = np.asarray(direction, dtype=np.float64)
    q = q / np.linalg.norm(q)
    bonds = [(sx, sy, 0) for sx in (1, -1) for sy in (1, -1)]
    bonds += [(sx, 0, sz) for sx in (1, -1) for sz in (1, -1)]
    bonds += [(0, sy, sz) for sy in (1, -1) for sz in (1, -1)]
    mat = np.zeros((3, 3))
    for b in bonds:
        n = np.asarray(b, dtype=np.float64) / math.sqrt(2.0)
        kb = k * np.outer(n, n) - f0 / r * (np.eye(3) - np.outer(n, n))
        mat += 0.5 * (r * (q @ n)) ** 2 * kb
    return float(math.sqrt(np.linalg.eigvalsh(mat / m).max()))


def fcc_ustar(delta0: float, radius: float = 0.5) -> float:
    """Piston speed at which a [100] wave doubles the contact overlap: a layer
    strain e gives u_P = c e and a bond overlap change e b / sqrt(2) = e r / 2,
    so u_P* = 2 c delta0 / r (twice the 1D chain's c delta0 / 2R at r = 2R)."""
    return 2.0 * fcc_sound_speed(delta0, radius) * delta0 / (2.0 * radius - delta0)


# --------------------------------------------------------------------------- running


def deck_variables(data_path, nsteps, nwarm, dt, skin, u_piston, *, pair, wallmodel,
                   wallband, dump, traj, trajevery) -> dict:
    """The ``-var`` settings of one in.flatwall3d run (paths resolved, floats repr'd)."""
    if pair not in PAIRS:
        raise ValueError(f"pair must be one of {PAIRS}, not {pair!r}")
    f = lr._f
    variables = {"data": str(data_path), "nsteps": str(int(nsteps)), "nwarm": str(int(nwarm)),
                 "dt": f(dt), "skin": f(skin), "uP": f(u_piston), "pair": pair,
                 "wallmodel": wallmodel, "wallband": "-1" if wallband is None else f(wallband)}
    if pair == "lepton":
        variables["lcut"] = f(max_diameter(data_path))
    if dump is not None:
        variables["dump"] = str(Path(dump).resolve())
    if traj is not None:
        variables["traj"] = str(Path(traj).resolve())
        variables["trajevery"] = str(int(trajevery))
    mpath = lr.mass_file_for(data_path)
    if mpath.exists():
        variables["massfile"] = str(mpath)
    return variables


def run_lammps3d(data_path, nsteps: int, dt: float, skin: float, u_piston: float, mode: str,
                 nwarm: int = 200, dump=None, *, pair: str = "hertzhist",
                 wallmodel: str = "granular", wallband: float | None = None, traj=None,
                 trajevery: int = 100, timeout: float | None = None) -> dict:
    """Run ``in.flatwall3d`` on a 3D data file; the same dict as ``lammps_ref.run_lammps``.

    mode: serial / omp2 / mpi2 (``lammps_ref.lammps_command``). pair: hertzhist
    (the fastest), granular or lepton (the same law, see the deck). dump: final state (id x y
    z ix iy iz vx vy vz fx fy fz radius mass, sorted, %.17g); traj: an ``id x
    vx`` dump every ``trajevery`` steps from step 0. Adds ``pair``, ``traj``
    and ``potential_energy`` (non-zero only for lepton: granular styles tally none).
    """
    cmd, env = lr.lammps_command(mode)
    data_path = Path(data_path).resolve()
    if not data_path.exists():
        raise FileNotFoundError(f"data file {data_path} not found")
    variables = deck_variables(data_path, nsteps, nwarm, dt, skin, u_piston, pair=pair,
                               wallmodel=wallmodel, wallband=wallband, dump=dump, traj=traj,
                               trajevery=trajevery)
    args = ["-in", str(DECK3D), "-log", "none", "-nocite"]
    for key, val in variables.items():
        args += ["-var", key, val]
    with tempfile.TemporaryDirectory(prefix="lmp_ref3d_") as work:
        t0 = time.perf_counter()
        proc = subprocess.run(cmd + args, cwd=work, env=env, capture_output=True, text=True,
                              timeout=timeout, check=False)
        wall = time.perf_counter() - t0
    out = proc.stdout
    if proc.returncode != 0 or "ERROR" in out:
        errors = [ln for ln in (out + proc.stderr).splitlines() if "ERROR" in ln]
        tail = "\n".join(errors or (out + proc.stderr).splitlines()[-20:])
        raise RuntimeError(f"LAMMPS failed (exit {proc.returncode}) in mode {mode}:\n{tail}")
    res = lr.parse_lammps_output(out)
    done = lr._DONE_RE.search(out.split("FLATWALL_TIMED_RUN", 1)[1])
    kv = dict(item.split("=", 1) for item in done.group("kv").split())
    res.update({"mode": mode, "nwarm": int(nwarm), "dt": float(dt), "skin": float(skin),
                "u_piston": float(u_piston), "pair": pair, "wallmodel": wallmodel,
                "wallband": wallband, "dump": variables.get("dump"),
                "traj": variables.get("traj"), "mass_file": variables.get("massfile"),
                "potential_energy": float(kv["pe"]), "wall_seconds": wall,
                "command": " ".join(cmd + args)})
    return res


# --------------------------------------------------------------------------- CLI


def _main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    fcc = sub.add_parser("fcc", help="write a static fcc crystal data file")
    for name, default in (("--nx", 50), ("--ny", 10), ("--nz", 10)):
        fcc.add_argument(name, type=int, default=default)
    fcc.add_argument("--delta0", type=float, default=1e-3)
    fcc.add_argument("-o", "--output", required=True)
    rnd = sub.add_parser("random", help="write a polydisperse loose configuration")
    for name, default in (("--nx", 40), ("--ny", 16), ("--nz", 16), ("--seed", 1)):
        rnd.add_argument(name, type=int, default=default)
    rnd.add_argument("-o", "--output", required=True)
    run = sub.add_parser("run", help="run in.flatwall3d on a data file")
    run.add_argument("data")
    run.add_argument("--mode", choices=MODES, default="serial")
    run.add_argument("--pair", choices=PAIRS, default="hertzhist")
    run.add_argument("--nsteps", type=int, default=1000)
    run.add_argument("--nwarm", type=int, default=200)
    run.add_argument("--dt", type=float, default=0.01)
    run.add_argument("--skin", type=float, default=0.1)
    run.add_argument("--uP", type=float, default=1e-3, dest="u_piston")
    run.add_argument("--dump", default=None)
    run.add_argument("--json", action="store_true")
    ns = ap.parse_args(argv)
    if ns.cmd in ("fcc", "random"):
        cfg = (fcc_crystal(ns.nx, ns.ny, ns.nz, ns.delta0) if ns.cmd == "fcc"
               else random_config3d(ns.nx, ns.ny, ns.nz, seed=ns.seed))
        write_lammps_data3d(ns.output, **cfg)
        print(f"wrote {ns.output}: N={len(cfg['radius'])} Lx={cfg['x_hi'] - cfg['x_lo']:.6f} "
              f"Ly={cfg['y_hi']:.6f} Lz={cfg['z_hi']:.6f}", file=sys.stderr)
        return 0
    r = run_lammps3d(ns.data, ns.nsteps, ns.dt, ns.skin, ns.u_piston, ns.mode, nwarm=ns.nwarm,
                     dump=ns.dump, pair=ns.pair)
    print(json.dumps(r, indent=2) if ns.json else
          f"{r['mode']} {r['pair']}: N={r['n_atoms']} {r['particle_steps_per_second']:.3e} "
          f"particle-steps/s; KE={r['kinetic_energy']:.6e} F_piston={r['piston_force']:.6e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
