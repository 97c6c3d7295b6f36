"""What a shock run records, every ``record.every`` steps (docs/analysis.md).

With ``cg_width`` (``analysis.fields: cg``) each record also holds the
coarse-grained fields of :mod:`granshock_cli.analysis.coarse` averaged over
the bins, computed here where the per-grain positions, velocities and contact
forces are at hand (:func:`granshock_cli.md.contact_table.contact_table`); disks
only (a sphere run is refused them by the plan).

Spheres (a 3D box, ``lz`` given) record :data:`~granshock_cli.analysis.profiles.FIELDS_3D`
on slabs of bin width x ly x lz, and the front of each column of an n_strips x
n_strips grid over the y-z plane (``strips``: (n_records, n_strips, n_strips),
row y, column z) where disks record one per y strip ((n_records, n_strips)).
"""

from __future__ import annotations

import numpy as np

from granshock_cli.analysis.coarse import CG_FIELDS, cg_profiles
from granshock_cli.analysis.front import front_position, strip_fronts
from granshock_cli.analysis.profiles import FIELDS, FIELDS_3D, front_cells, profiles
from granshock_cli.md.contact_table import contact_table
from granshock_cli.md.grain_table import G_ENERGY
from granshock_cli.storage import SERIES

__all__ = ["SERIES", "Recorder"]


class Recorder:
    """Accumulates records in memory; :meth:`state` / :meth:`restore` for checkpoints."""

    def __init__(self, edges: np.ndarray, ly: float, u_p: float, n_strips: int,
                 trajectory_every: int = 0, cg_width: float | None = None,
                 lz: float | None = None):
        if lz is not None and cg_width:
            raise ValueError("the coarse-grained fields are of disks (a 2D box)")
        self.edges = edges
        self.lz = lz
        self.cg_width = cg_width
        self.centres = 0.5 * (edges[1:] + edges[:-1])
        self.ly = ly
        self.u_p = u_p
        self.n_strips = n_strips
        self.trajectory_every = trajectory_every
        self.series = {k: [] for k in SERIES}
        self.profiles = {k: [] for k in self.profile_units}
        self.strips: list[np.ndarray] = []
        self.frames: list[tuple[int, float, np.ndarray, np.ndarray]] = []

    @property
    def profile_units(self) -> dict[str, str]:
        """The profile fields this recorder writes, with units: the bins', and the CG
        fields when ``cg_width`` is set; a sphere run's :data:`FIELDS_3D`."""
        if self.lz is not None:
            return dict(FIELDS_3D)
        return {**FIELDS, **CG_FIELDS} if self.cg_width else dict(FIELDS)

    def cg(self, vv, static=None) -> dict[str, np.ndarray]:
        """The CG fields of the current state averaged over the bins."""
        s = vv.sys
        table = contact_table(s, static)
        return cg_profiles(self.edges, s.pos, s.vel, s.mass, table, self.ly, s.box.x_lo,
                           s.box.x_hi, vv.piston.speed, self.cg_width, cells=True)

    @property
    def n_records(self) -> int:
        return len(self.series["step"])

    def record(self, vv, n_active: int, static=None) -> dict:
        """Append one record; ``static``: see :meth:`System.grain_observables`."""
        s = vv.sys
        grain, totals = s.grain_observables(static)
        prof = profiles(s.pos, s.vel, s.radius, s.mass, grain, self.edges, self.ly, self.lz)
        if self.cg_width:
            prof.update(self.cg(vv, static))
        front = front_position(self.centres, prof["u_x"], self.u_p)
        ustrip = front_cells(s.pos, s.vel, s.mass, self.edges, self.ly, self.lz,
                             self.n_strips)
        values = {
            "step": vv.step,
            "time": vv.step * vv.dt,
            "kinetic_energy": float(0.5 * np.sum(s.mass[:, None] * s.vel**2)),
            "elastic_energy": float(grain[:, G_ENERGY].sum()),
            "work": vv.work,
            "dissipated": vv.dissipated,
            "piston_position": s.box.x_lo,
            "piston_force": float(totals[0]),
            "wall_force": float(-totals[1]),
            "front": front,
            "n_active": n_active,
            "max_overlap": vv.max_overlap,
        }
        for k, v in values.items():
            self.series[k].append(v)
        for k in self.profile_units:
            self.profiles[k].append(prof[k])
        self.strips.append(strip_fronts(self.centres, ustrip, self.u_p))
        if self.trajectory_every and (self.n_records - 1) % self.trajectory_every == 0:
            self.frames.append((vv.step, vv.step * vv.dt, s.pos.copy(), s.vel.copy()))
        return values

    def arrays(self) -> dict[str, np.ndarray]:
        out = {f"series/{k}": np.asarray(v) for k, v in self.series.items()}
        out.update({f"profiles/{k}": np.asarray(v) for k, v in self.profiles.items()})
        out["strips"] = np.asarray(self.strips)
        if self.frames:
            out["frames/step"] = np.array([f[0] for f in self.frames])
            out["frames/time"] = np.array([f[1] for f in self.frames])
            out["frames/position"] = np.stack([f[2] for f in self.frames])
            out["frames/velocity"] = np.stack([f[3] for f in self.frames])
        return out

    state = arrays

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        for k in SERIES:
            self.series[k] = list(arrays[f"series/{k}"])
        for k in self.profile_units:
            self.profiles[k] = list(arrays[f"profiles/{k}"])
        self.strips = list(arrays["strips"])
        self.frames = []
        if "frames/step" in arrays:
            for i in range(len(arrays["frames/step"])):
                self.frames.append((int(arrays["frames/step"][i]), float(arrays["frames/time"][i]),
                                    arrays["frames/position"][i], arrays["frames/velocity"][i]))

    def energy_balance_error(self, since: int = 0) -> float:
        """|W - dE_kin - dE_el - E_diss| / W from record ``since`` (the first) to the last."""
        ser = self.series
        w = ser["work"][-1] - ser["work"][since]
        de = (ser["kinetic_energy"][-1] - ser["kinetic_energy"][since]
              + ser["elastic_energy"][-1] - ser["elastic_energy"][since]
              + ser["dissipated"][-1] - ser["dissipated"][since])
        return abs(w - de) / abs(w) if w != 0 else float("nan")
