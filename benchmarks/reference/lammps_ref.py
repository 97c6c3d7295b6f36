"""LAMMPS reference engine for granshock's piston benchmarks (flat walls).

Writes a granshock packing as a LAMMPS ``atom_style sphere`` data file, runs the
deck ``in.flatwall`` beside this file (flat granular walls, Hertz law
``F = 4/3 sqrt(R_eff) delta^1.5``, NVE velocity Verlet, no damping) in one of
three parallel modes, and parses LAMMPS's own timing so throughput can be put
beside granshock's.

Library use::

    from lammps_ref import write_lammps_data, run_lammps, triangular_lattice
    cfg = triangular_lattice(200, 50, delta0=1e-3)
    write_lammps_data("lat.data", **cfg)
    res = run_lammps("lat.data", 2000, 0.01, 0.1, 1e-3, "mpi2")

CLI::

    python lammps_ref.py lattice --nx 200 --ny 50 --delta0 1e-3 -o lat.data
    python lammps_ref.py run lat.data --mode serial --nsteps 2000 --json

Conventions: the data file's x box bounds are the two wall planes (piston at
``x_lo`` at t = 0, fixed wall at ``x_hi``), y is periodic with period
``y_hi - y_lo``. Units: mean diameter 1, density 1, E* = 1.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

DECK = Path(__file__).with_name("in.flatwall")
KN_HERTZ = 4.0 / 3.0
MODES = ("serial", "omp2", "mpi2")

_LOOP_RE = re.compile(
    r"Loop time of (?P<t>\S+) on (?P<p>\d+) procs for (?P<s>\d+) steps with (?P<n>\d+) atoms"
)
_CPU_RE = re.compile(r"(?P<c>[\d.]+)% CPU use with")
_VERSION_RE = re.compile(r"^LAMMPS \((?P<v>[^)]*)\)", re.MULTILINE)
_DONE_RE = re.compile(r"^FLATWALL_DONE (?P<kv>.*)$", re.MULTILINE)


# --------------------------------------------------------------------------- data files


def lammps_sphere_volume(radius: np.ndarray) -> np.ndarray:
    """Volume LAMMPS multiplies the data-file density by, for atom_style sphere.

    LAMMPS 2025.7.22 uses the 3D sphere volume even with ``dimension 2``
    (AtomVecSphere::data_atom_post: ``rmass = density * 4.0*MY_PI/3.0 * r*r*r``);
    the operation order is copied so that the product rounds as LAMMPS's does.
    """
    r = np.asarray(radius, dtype=np.float64)
    return 4.0 * math.pi / 3.0 * r * r * r


def density_for_mass(radius: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Per-atom density column whose LAMMPS product ``density * V`` is closest to ``mass``.

    m / V is within an ulp of the best value; the neighbouring doubles are tried
    and the one whose product (rounded as LAMMPS rounds it) is nearest wins.
    For radii in [0.4, 0.6] and m = pi R^2 the product is exact for about 93.5 %
    of atoms and one ulp off for the rest, since no double density reaches those
    masses: hence the exact per-atom mass file (see ``write_lammps_data``).
    """
    vol = lammps_sphere_volume(radius)
    mass = np.asarray(mass, dtype=np.float64)
    base = mass / vol
    best = base.copy()
    best_err = np.abs(base * vol - mass)
    for direction in (np.inf, -np.inf):
        cand = base.copy()
        for _ in range(3):
            cand = np.nextafter(cand, direction)
            err = np.abs(cand * vol - mass)
            better = err < best_err
            best = np.where(better, cand, best)
            best_err = np.where(better, err, best_err)
    return best


def _f(x) -> str:
    # repr of a Python float is the shortest decimal that round-trips exactly
    return repr(float(x))


def write_lammps_data(
    path,
    pos,
    radius,
    mass,
    x_lo,
    x_hi,
    y_lo,
    y_hi,
    *,
    velocity=None,
    mass_file=True,
    title="granshock packing (benchmarks/reference/lammps_ref.py)",
):
    """Write a 2D atom_style sphere data file of a packing for ``in.flatwall``.

    pos: (N, 2) positions; radius, mass: (N,) arrays (mass as granshock uses it,
    e.g. pi R^2 for ``contact.mass: disk``). x_lo/x_hi are the wall planes and
    become the LAMMPS x bounds (boundary f); y_lo/y_hi bound the periodic y
    direction. The density column is chosen by ``density_for_mass`` so that
    LAMMPS's per-atom mass is as close to ``mass`` as that column allows (one
    ulp off for about 6.5 % of disks); with mass_file (default) the exact
    masses also go to ``<path>.mass``, a LAMMPS atomfile that ``in.flatwall``
    loads (``-var massfile``, passed by ``run_lammps`` when the file exists) to
    make every mass bit-identical. velocity: optional (N, 2) initial velocities
    (a Velocities section); without it LAMMPS starts at rest. Atom ids are 1..N
    in the order given. Returns the path of the data file.
    """
    pos = np.asarray(pos, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    mass = np.asarray(mass, dtype=np.float64)
    n = len(radius)
    if pos.shape != (n, 2) or mass.shape != (n,):
        raise ValueError("pos must be (N, 2) and radius, mass (N,)")
    if not (x_lo < x_hi and y_lo < y_hi):
        raise ValueError("need x_lo < x_hi and y_lo < y_hi")
    if np.any(pos[:, 0] <= x_lo) or np.any(pos[:, 0] >= x_hi):
        raise ValueError("every centre must lie strictly between the walls x_lo and x_hi")
    ly = y_hi - y_lo
    # LAMMPS rejects atoms outside the periodic box at read time
    y = y_lo + np.mod(pos[:, 1] - y_lo, ly)
    y = np.where(y >= y_hi, y_lo, y)
    dens = density_for_mass(radius, mass)
    path = Path(path)
    lines = [
        f"LAMMPS data file: {title}",
        "",
        f"{n} atoms",
        "1 atom types",
        "",
        f"{_f(x_lo)} {_f(x_hi)} xlo xhi",
        f"{_f(y_lo)} {_f(y_hi)} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    lines += [
        f"{i + 1} 1 {_f(2.0 * radius[i])} {_f(dens[i])} {_f(pos[i, 0])} {_f(y[i])} 0.0"
        for i in range(n)
    ]
    if velocity is not None:
        vel = np.asarray(velocity, dtype=np.float64)
        if vel.shape != (n, 2):
            raise ValueError("velocity must be (N, 2)")
        lines += ["", "Velocities", ""]
        lines += [f"{i + 1} {_f(vel[i, 0])} {_f(vel[i, 1])} 0.0 0.0 0.0 0.0" for i in range(n)]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    mpath = mass_file_for(path)
    if mass_file:
        rows = [f"# exact per-atom masses for {path.name} (id mass)", str(n)]
        rows += [f"{i + 1} {_f(mass[i])}" for i in range(n)]
        mpath.write_text("\n".join(rows) + "\n", encoding="ascii")
    elif mpath.exists():
        # a stale companion would silently override the new masses
        mpath.unlink()
    return path


def mass_file_for(data_path) -> Path:
    """Companion exact-mass file of a data file: ``<data_path>.mass``."""
    data_path = Path(data_path)
    return data_path.with_name(data_path.name + ".mass")


def read_lammps_dump(path) -> dict[str, np.ndarray]:
    """Read the single-snapshot text dump that ``in.flatwall`` writes (sorted by id)."""
    with open(path, encoding="ascii") as fh:
        text = fh.read().splitlines()
    start = next(i for i, line in enumerate(text) if line.startswith("ITEM: ATOMS"))
    cols = text[start].split()[2:]
    data = np.loadtxt(text[start + 1 :], ndmin=2)
    out = {c: data[:, k] for k, c in enumerate(cols)}
    out["id"] = out["id"].astype(np.int64)
    return out


# --------------------------------------------------------------------------- test scenes


def crystal_wall_overlap(delta0: float, radius: float = 0.5) -> float:
    """Wall overlap that force-balances a boundary grain of ``triangular_lattice``.

    A boundary grain has two diagonal contacts at 30 degrees to x, so
    4/3 sqrt(R) dw^1.5 = sqrt(3) eps_pair delta0^1.5 with eps_pair = 4/3 sqrt(R/2).
    """
    eps_pair = KN_HERTZ * math.sqrt(radius / 2.0)
    eps_wall = KN_HERTZ * math.sqrt(radius)
    return (math.sqrt(3.0) * eps_pair / eps_wall) ** (2.0 / 3.0) * delta0


def triangular_lattice(nx: int, ny: int, delta0: float = 1e-3, radius: float = 0.5) -> dict:
    """Force-balanced monodisperse triangular crystal between two flat walls.

    nx columns along x (spacing a sqrt(3)/2), ny disks per column (spacing a in
    y, odd columns shifted by a/2), lattice constant a = 2R - delta0 so every
    grain-grain contact has overlap delta0; the walls overlap the boundary
    columns by ``crystal_wall_overlap(delta0, radius)``, so the whole crystal is
    static. Returns the keyword arguments of ``write_lammps_data``.
    """
    if nx < 2 or ny < 3:
        raise ValueError("need nx >= 2 and ny >= 3")
    a = 2.0 * radius - delta0
    dw = crystal_wall_overlap(delta0, radius)
    h = a * math.sqrt(3.0) / 2.0
    k, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = (radius - dw) + k * h
    y = (j + 0.5 * (k % 2)) * a
    pos = np.column_stack([x.ravel(), y.ravel()])
    rad = np.full(nx * ny, radius)
    return {
        "pos": pos,
        "radius": rad,
        "mass": math.pi * rad**2,
        "x_lo": 0.0,
        "x_hi": 2.0 * (radius - dw) + (nx - 1) * h,
        "y_lo": 0.0,
        "y_hi": ny * a,
    }


# --------------------------------------------------------------------------- running


def _venv_tool(name: str) -> Path:
    exe = Path(sys.prefix) / "bin" / name
    if not exe.exists():
        raise FileNotFoundError(
            f"{exe} not found: LAMMPS is not installed in the active environment "
            f"({sys.prefix}). Install it with: pip install 'lammps[mpi]==2025.7.22.4.0' "
            "(see benchmarks/reference/requirements-reference.txt)"
        )
    return exe


def lammps_command(mode: str) -> tuple[list[str], dict[str, str]]:
    """Command prefix and environment for one parallel mode."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    lmp = str(_venv_tool("lmp"))
    env = dict(os.environ)
    # pin threads explicitly: an inherited OMP_NUM_THREADS would skew serial timings
    env["OMP_NUM_THREADS"] = "2" if mode == "omp2" else "1"
    if mode == "serial":
        cmd = [lmp]
    elif mode == "omp2":
        cmd = [lmp, "-sf", "omp", "-pk", "omp", "2"]
    else:
        cmd = [str(_venv_tool("mpirun")), "-np", "2", lmp]
    return cmd, env


def loop_timing(loop: re.Match, timed: str) -> dict:
    """The timed run's figures from its "Loop time" line (``loop``) and the
    timed run's screen text ``timed``: loop time, procs, atoms, steps, the
    particle-steps per second and per CPU second (:func:`cpu_rate`)."""
    t_loop = float(loop.group("t"))
    n_atoms = int(loop.group("n"))
    steps = int(loop.group("s"))
    rate = n_atoms * steps / t_loop if t_loop > 0 else math.inf
    return {"loop_time_s": t_loop, "procs": int(loop.group("p")), "n_atoms": n_atoms,
            "nsteps": steps, "particle_steps_per_second": rate, **cpu_rate(timed, rate)}


def cpu_rate(timed: str, rate: float) -> dict:
    """LAMMPS's "% CPU use" of the timed run and the particle-steps per CPU second
    it implies (the wall-clock rate over the fraction of the loop the process
    ran: comparable with granshock's one-thread CPU-time rate on a shared
    machine; for one process and one thread only)."""
    m = _CPU_RE.search(timed)
    if m is None or float(m.group("c")) <= 0:
        return {"cpu_use_percent": None, "particle_steps_per_cpu_second": None}
    c = float(m.group("c"))
    return {"cpu_use_percent": c, "particle_steps_per_cpu_second": rate * 100.0 / c}


def parse_lammps_output(text: str) -> dict:
    """Timing of the timed run, version and final diagnostics from LAMMPS's screen."""
    if "FLATWALL_TIMED_RUN" not in text:
        raise RuntimeError("LAMMPS output lacks the FLATWALL_TIMED_RUN marker")
    timed = text.split("FLATWALL_TIMED_RUN", 1)[1]
    loop = _LOOP_RE.search(timed)
    done = _DONE_RE.search(timed)
    if loop is None or done is None:
        raise RuntimeError("LAMMPS output lacks the timed run's Loop time or FLATWALL_DONE")
    kv = dict(item.split("=", 1) for item in done.group("kv").split())
    version = _VERSION_RE.search(text)
    return {
        "lammps_version": version.group("v") if version else "unknown",
        **loop_timing(loop, timed),
        "final_step": int(kv["step"]),
        "final_time": float(kv["time"]),
        "piston_position": float(kv["xpist"]),
        "piston_force": float(kv["fpist"]),
        "far_wall_force": float(kv["ffar"]),
        "kinetic_energy": float(kv["ke"]),
    }


def run_lammps(
    data_path,
    nsteps: int,
    dt: float,
    skin: float,
    u_piston: float,
    mode: str,
    nwarm: int = 200,
    dump=None,
    *,
    wallmodel: str = "granular",
    wallband: float | None = None,
    timeout: float | None = None,
) -> dict:
    """Run ``in.flatwall`` on a data file and return timing and final diagnostics.

    mode: "serial" (one process, OMP_NUM_THREADS=1), "omp2" (-sf omp -pk omp 2)
    or "mpi2" (mpirun -np 2). ``particle_steps_per_second`` is N * nsteps /
    loop time of the timed run only (the nwarm warm-up steps run first and are
    not timed, but they are part of the trajectory). dump: path for the final
    state (id x y ix iy vx vy fx fy radius mass, sorted by id, %.17g). piston_force and
    far_wall_force are the x-forces ON the walls (piston_force < 0 under load).
    wallband: width of the bands of grains the wall fixes test (None: the
    deck's automatic 3 + 2 u_P (nwarm + nsteps) dt; the deck halts with an
    error if a grain outside them reaches a wall). wallmodel: "granular" or
    "hertzhist" (the same law, see in.flatwall).
    """
    cmd, env = lammps_command(mode)
    data_path = Path(data_path).resolve()
    if not data_path.exists():
        raise FileNotFoundError(f"data file {data_path} not found")
    dump_arg = None if dump is None else str(Path(dump).resolve())
    variables = {
        "data": str(data_path),
        "nsteps": str(int(nsteps)),
        "nwarm": str(int(nwarm)),
        "dt": _f(dt),
        "skin": _f(skin),
        "uP": _f(u_piston),
        "wallmodel": wallmodel,
        "wallband": "-1" if wallband is None else _f(wallband),
    }
    if dump_arg is not None:
        variables["dump"] = dump_arg
    mpath = mass_file_for(data_path)
    if mpath.exists():
        variables["massfile"] = str(mpath)
    args = ["-in", str(DECK), "-log", "none", "-nocite"]
    for key, val in variables.items():
        args += ["-var", key, val]
    # a scratch cwd keeps stray files (none expected with -log none) out of the caller's tree
    with tempfile.TemporaryDirectory(prefix="lmp_ref_") as work:
        t0 = time.perf_counter()
        proc = subprocess.run(
            cmd + args,
            cwd=work,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        wall = time.perf_counter() - t0
    out = proc.stdout
    if proc.returncode != 0 or "ERROR" in out:
        errors = [ln for ln in (out + proc.stderr).splitlines() if "ERROR" in ln]
        tail = "\n".join(errors or (out + proc.stderr).splitlines()[-20:])
        raise RuntimeError(f"LAMMPS failed (exit {proc.returncode}) in mode {mode}:\n{tail}")
    res = parse_lammps_output(out)
    res.update(
        {
            "mode": mode,
            "nwarm": int(nwarm),
            "dt": float(dt),
            "skin": float(skin),
            "u_piston": float(u_piston),
            "wallmodel": wallmodel,
            "wallband": wallband,
            "dump": dump_arg,
            "mass_file": variables.get("massfile"),
            "wall_seconds": wall,
            "command": " ".join(cmd + args),
        }
    )
    return res


def run_frozen(data_path, nsteps: int, dt: float, skin: float, u_piston: float, mode: str,
               nwarm: int = 200, *, timeout: float | None = None) -> dict:
    """Run ``in.frozen`` (the project's reference deck: walls of frozen grains,
    ``gran/hertz/history``) on a data file; timing of the timed run only.

    Not the same scene as :func:`run_lammps` (a grain layer, not a plane, is the
    wall, and Kn = 2/3), so only its speed is comparable; it is LAMMPS's fastest
    way to put walls on this packing and so the stricter reference.
    """
    cmd, env = lammps_command(mode)
    data_path = Path(data_path).resolve()
    if not data_path.exists():
        raise FileNotFoundError(f"data file {data_path} not found")
    deck = Path(__file__).with_name("in.frozen")
    variables = {"data": str(data_path), "style": "hertzhist", "nsteps": str(int(nsteps)),
                 "nwarm": str(int(nwarm)), "dt": _f(dt), "skin": _f(skin), "uP": _f(u_piston)}
    args = ["-in", str(deck), "-log", "none", "-nocite"]
    for key, val in variables.items():
        args += ["-var", key, val]
    with tempfile.TemporaryDirectory(prefix="lmp_ref_") as work:
        proc = subprocess.run(cmd + args, cwd=work, env=env, capture_output=True, text=True,
                              timeout=timeout, check=False)
    out = proc.stdout
    if proc.returncode != 0 or "ERROR" in out or "FROZEN_TIMED_RUN" not in out:
        tail = "\n".join((out + proc.stderr).splitlines()[-20:])
        raise RuntimeError(f"LAMMPS (in.frozen) failed (exit {proc.returncode}) in mode {mode}:"
                           f"\n{tail}")
    timed = out.split("FROZEN_TIMED_RUN", 1)[1]
    loop = _LOOP_RE.search(timed)
    if loop is None:
        raise RuntimeError("LAMMPS output lacks the timed run's Loop time")
    return {"deck": "in.frozen", "mode": mode, **loop_timing(loop, timed),
            "command": " ".join(cmd + args)}


# --------------------------------------------------------------------------- CLI


def _main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)

    lat = sub.add_parser("lattice", help="write a static triangular-lattice data file")
    lat.add_argument("--nx", type=int, default=200, help="columns along x (default 200)")
    lat.add_argument("--ny", type=int, default=50, help="disks per column (default 50)")
    lat.add_argument("--delta0", type=float, default=1e-3, help="contact overlap (1e-3)")
    lat.add_argument("-o", "--output", required=True, help="data file to write")

    def deck_parser(name, help_text):
        """A subcommand with the arguments both decks take."""
        p = sub.add_parser(name, help=help_text)
        p.add_argument("data", help="data file from write_lammps_data")
        p.add_argument("--mode", choices=MODES, default="serial")
        p.add_argument("--nsteps", type=int, default=1000)
        p.add_argument("--nwarm", type=int, default=200)
        p.add_argument("--dt", type=float, default=0.01)
        p.add_argument("--skin", type=float, default=0.1)
        p.add_argument("--uP", type=float, default=1e-3, dest="u_piston")
        return p

    run = deck_parser("run", "run in.flatwall on a data file")
    run.add_argument("--dump", default=None, help="write the final state here")
    run.add_argument("--wallmodel", choices=("granular", "hertzhist"), default="granular")
    run.add_argument(
        "--wallband", type=float, default=None, help="wall band width (default: automatic)"
    )
    run.add_argument("--repeat", type=int, default=1, help="runs; the median rate is shown")
    run.add_argument("--json", action="store_true", help="print the result(s) as JSON")

    frz = deck_parser("frozen", "run in.frozen (frozen-grain walls) on a data file")
    frz.add_argument("--json", action="store_true", help="print the result as JSON")

    ns = ap.parse_args(argv)
    if ns.cmd == "frozen":
        r = run_frozen(ns.data, ns.nsteps, ns.dt, ns.skin, ns.u_piston, ns.mode, nwarm=ns.nwarm)
        print(json.dumps(r, indent=2) if ns.json else
              f"{r['mode']}: {r['particle_steps_per_second']:.3e} particle-steps/s")
        return 0
    if ns.cmd == "lattice":
        cfg = triangular_lattice(ns.nx, ns.ny, ns.delta0)
        dw = crystal_wall_overlap(ns.delta0)
        write_lammps_data(ns.output, **cfg)
        print(
            f"wrote {ns.output}: N={ns.nx * ns.ny} Lx={cfg['x_hi']:.6f} "
            f"Ly={cfg['y_hi']:.6f} wall overlap={dw:.6e}",
            file=sys.stderr,
        )
        return 0

    results = [
        run_lammps(
            ns.data,
            ns.nsteps,
            ns.dt,
            ns.skin,
            ns.u_piston,
            ns.mode,
            nwarm=ns.nwarm,
            dump=ns.dump,
            wallmodel=ns.wallmodel,
            wallband=ns.wallband,
        )
        for _ in range(ns.repeat)
    ]
    rates = sorted(r["particle_steps_per_second"] for r in results)
    if ns.json:
        print(json.dumps(results if ns.repeat > 1 else results[0], indent=2))
    else:
        r = results[-1]
        print(
            f"{r['mode']}: N={r['n_atoms']} steps={r['nsteps']} "
            f"median {rates[len(rates) // 2]:.3e} particle-steps/s over {ns.repeat} run(s); "
            f"KE={r['kinetic_energy']:.6e} F_piston={r['piston_force']:.6e} "
            f"x_piston={r['piston_position']:.6f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
