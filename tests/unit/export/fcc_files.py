"""3D packing and run files built by hand from the fcc crystal (scenes.crystal.fcc_lattice),
with sphere masses, written by storage: the files a 3D pack and shock write (issue 25),
without running either. The run's records are fakes; its frames move the spheres by
known displacements, some across the y and z periods."""

from __future__ import annotations

import numpy as np

from granshock_cli import provenance, storage
from granshock_cli.analysis.profiles import FIELDS
from granshock_cli.config import config_hash
from granshock_cli.experiment.recorder import SERIES
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.material import grain_mass
from granshock_cli.md.system import Box
from granshock_cli.scenes.crystal import fcc_lattice
from granshock_cli.scenes.packing import Packing

LAW = ContactLaw(2.5, "hertz", 1.0)
DELTA0 = 1e-3
U_P = 0.02  # [d/t] the fake run's piston speed


def fcc_packing(nx: int = 4, n: int = 2) -> Packing:
    """The fcc crystal of ``nx`` layers and ``n`` x ``n`` cells across (2 nx n^2 spheres),
    walls at x = 0 and x_hi, periodic in y and z; masses 4/3 pi R^3."""
    pos, radius, x_hi, period = fcc_lattice(LAW, nx, n, DELTA0)
    config = {"scene": {"kind": "fcc", "dimension": 3}, "contact": {"mass": "sphere"}}
    return Packing("fcc", pos, radius, grain_mass(radius, "sphere"), Box(0.0, x_hi, period,
                                                                         period),
                   LAW, 0.1, {"delta0": DELTA0}, config, config_hash(config), "sphere")


def write_fcc_packing(path, nx: int = 4, n: int = 2) -> Packing:
    packing = fcc_packing(nx, n)
    storage.write_packing(path, packing, provenance.record(1))
    return packing


def frame_motion(packing: Packing, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Frame k's (unwrapped) positions and velocities: every sphere moved by k v dt_frame
    with v a fixed field whose y and z parts carry some spheres across the periods."""
    rng = np.random.default_rng(7)
    vel = rng.normal(scale=0.2, size=packing.pos.shape)
    return packing.pos + 0.5 * k * vel, vel


def write_fcc_run(path, packing: Packing, n_records: int = 5) -> dict:
    """A run file of ``packing`` with fake records every 10 steps and a frame at every
    record; returns the records (``series/piston_position`` is U_P t)."""
    rng = np.random.default_rng(1)
    rec = {f"series/{k}": rng.normal(size=n_records) for k in SERIES}
    rec["series/step"] = np.arange(n_records) * 10
    rec["series/time"] = rec["series/step"] * 0.05
    rec["series/piston_position"] = U_P * rec["series/time"]
    n_bins = 4
    rec.update({f"profiles/{k}": rng.normal(size=(n_records, n_bins)) for k in FIELDS})
    rec["strips"] = rng.normal(size=(n_records, 2))
    motion = [frame_motion(packing, k) for k in range(n_records)]
    frames = {"frames/step": rec["series/step"][:-1], "frames/time": rec["series/time"][:-1],
              "frames/position": np.stack([m[0] for m in motion[:-1]]),
              "frames/velocity": np.stack([m[1] for m in motion[:-1]])}
    config = {"piston": {"speed": U_P}}
    storage.write_run(path, packing=packing, records=rec, series_units=SERIES,
                      profile_units=FIELDS,
                      edges=np.linspace(packing.box.x_lo, packing.box.x_hi, n_bins + 1),
                      frames=frames, config=config, config_yaml="piston: {speed: 0.02}\n",
                      config_hash=config_hash(config), provenance=provenance.record(1),
                      plan_attrs={"dt": 0.005}, summary={"piston_speed": U_P},
                      packing_source="fcc.h5", final_pos=motion[-1][0],
                      final_vel=motion[-1][1])
    return rec
