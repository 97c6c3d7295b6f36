"""Run the piston experiment in LAMMPS on a granshock packing and dump every frame.

The committed fixture ``tests/data/lammps_piston_300.dump`` (with the data file
``lammps_piston_300.data`` it read, which holds the radii the dump leaves out) is
made by this script from ``tests/data/jammed_300.h5``::

    python -m tests.data.make_lammps_dump

with granshock's own environment; LAMMPS is the reference environment's ``lmp``
(:data:`LMP`, benchmarks/reference/README.md).
The deck is ``benchmarks/reference/in.frozen``'s piston (the packing's own grains
within ``wall`` of each x end frozen, the left layer moved at u_P by ``fix
move``, ``gran/hertz/history`` with Kn = 4/3 E*, granshock's hertz law), with the
piston and far-wall layers given atom types 2 and 3 and a ``dump custom`` of id,
type, x, y, vx, vy every ``every`` steps. :func:`run_piston` is also what
tests/validation/test_import_lammps.py runs at N ~ 2000, and, on a sphere packing,
what tests/validation/test_lammps_3d.py runs: the same deck in 3D (:data:`DECK3D`:
``dimension 3``, no ``enforce2d``, z periodic, x y z vx vy vz dumped).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks" / "reference"))

from lammps_ref import KN_HERTZ, mass_file_for, write_lammps_data  # noqa: E402
from lammps_ref3d import write_lammps_data3d  # noqa: E402

HERE = Path(__file__).resolve().parent
LMP = Path("/work/main/.venv-ref/bin/lmp")

DECK = """\
units       lj
dimension   2
atom_style  sphere
atom_modify map array
newton      on
read_data   ${data} extra/atom/types 2
variable    mfile atomfile ${massfile}
set         group all mass v_mfile
change_box  all boundary f p p
variable    xl equal xlo
variable    xh equal xhi
region      rpist block INF $(v_xl+v_wall) INF INF INF INF
region      rwall block $(v_xh-v_wall) INF INF INF INF INF
group       piston region rpist
group       wall   region rwall
group       frozen union piston wall
group       mobile subtract all frozen
set         group piston type 2
set         group wall type 3
change_box  all x final $(v_xl-2.0) $(v_xh+2.0)
pair_style  gran/hertz/history ${kn} 0.0 0.0 0.0 0.0 0
pair_coeff  * *
comm_modify vel yes
neighbor     0.1 bin
neigh_modify delay 0 every 1 check yes
velocity     all set 0.0 0.0 0.0
fix          int  mobile nve
fix          pist piston move linear ${uP} 0.0 0.0
fix          2d   all enforce2d
timestep     ${dt}
dump         d all custom ${every} ${dump} id type x y vx vy
dump_modify  d sort id time yes format line "FORMAT"
thermo       ${every}
run          ${nsteps}
"""

# The 3D deck: DECK less enforce2d, in three dimensions (the data file has z bounds
# as the period, so change_box makes only x fixed, as in 2D).
DECK3D = (DECK.replace("dimension   2", "dimension   3")
          .replace("fix          2d   all enforce2d\n", "")
          .replace("id type x y vx vy", "id type x y z vx vy vz"))

# Positions to 10 digits (overlaps of 1e-3 d resolved to 1e-5 of themselves at x ~ 30 d),
# velocities to 5: the committed fixture stays under 300 KB.
FIXTURE_FORMAT = "%d %d %.10g %.10g %.5g %.5g"
FULL_FORMAT = "%d %d %.17g %.17g %.17g %.17g"
FULL_FORMAT3D = "%d %d %.17g %.17g %.17g %.17g %.17g %.17g"


def layer_margin(x: np.ndarray, radius: np.ndarray, wall: float) -> float:
    """How far the nearest grain centre is from either layer boundary of the deck
    (x_lo + wall, x_hi - wall, x_lo and x_hi the packing's walls) [d]: the
    importer's --piston-layer (from min(x - R)) selects the same grains when
    this exceeds the grains' wall overlap."""
    return float(min(np.abs(x - wall).min(), np.abs(x - (x.max() + radius.max()
                                                         - wall)).min()))


def run_piston(packing, work: Path, *, u_p: float, dt: float, nsteps: int, every: int,
               wall: float = 1.0, fmt: str | None = None, kn: float = KN_HERTZ,
               timeout: float = 3600) -> dict:
    """Run the deck on ``packing`` (a granshock Packing, disks or spheres) in ``work``;
    the paths of the data file and the dump, and the LAMMPS log. ``fmt``: the dump's
    line format (None: every column to 17 digits); ``kn``: the pair style's Kn
    (granshock's hertz law unless a test means to break it)."""
    work = Path(work)
    box = packing.box
    if box.dim == 3:
        data = write_lammps_data3d(work / "packing.data", packing.pos, packing.radius,
                                   packing.mass, box.x_lo, box.x_hi, 0.0, box.ly, 0.0, box.lz)
        deck_text, full = DECK3D, FULL_FORMAT3D
    else:
        data = write_lammps_data(work / "packing.data", packing.pos, packing.radius,
                                 packing.mass, box.x_lo, box.x_hi, 0.0, box.ly)
        deck_text, full = DECK, FULL_FORMAT
    deck = work / "in.piston"
    deck.write_text(deck_text.replace("FORMAT", fmt or full))  # no ${} substituted in quotes
    dump = work / "piston.dump"
    variables = {"data": data, "massfile": mass_file_for(data), "wall": wall, "kn": kn,
                 "uP": u_p, "dt": dt, "every": every, "dump": dump, "nsteps": nsteps}
    cmd = [str(LMP), "-in", str(deck), "-log", str(work / "log.lammps"), "-screen", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, repr(v) if isinstance(v, float) else str(v)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    log = (work / "log.lammps").read_text() if (work / "log.lammps").exists() else ""
    if proc.returncode != 0:
        errors = [line for line in (log + proc.stdout + proc.stderr).splitlines()
                  if "ERROR" in line]
        raise RuntimeError(f"LAMMPS failed ({proc.returncode}): {errors or proc.stderr[-500:]}")
    return {"data": data, "dump": dump, "log": log}


def main() -> None:
    from granshock_cli import storage

    packing = storage.read_packing(HERE / "jammed_300.h5")
    margin = layer_margin(packing.pos[:, 0], packing.radius, 1.0)
    assert margin > 1e-2, f"a grain centre within {margin} of a layer boundary"
    with tempfile.TemporaryDirectory() as tmp:
        out = run_piston(packing, Path(tmp), u_p=5e-3, dt=0.02, nsteps=6750, every=450,
                         fmt=FIXTURE_FORMAT)
        (HERE / "lammps_piston_300.dump").write_bytes(out["dump"].read_bytes())
        (HERE / "lammps_piston_300.data").write_bytes(Path(out["data"]).read_bytes())
    size = (HERE / "lammps_piston_300.dump").stat().st_size
    print(f"wrote {HERE / 'lammps_piston_300.dump'} ({size / 1024:.0f} KB)")


if __name__ == "__main__":
    main()
