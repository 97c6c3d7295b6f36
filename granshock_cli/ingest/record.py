"""The records of an imported run: granshock's observables on each frame.

:class:`Layout` is what the first frame fixes: which rows are the piston, the
far wall and the grains (sorted by their first x, as a packing is), the run's
box (the piston's face, the far wall's face, the period in y, and in z for
spheres) and the bins. :class:`FrameRecorder` measures a frame as
:class:`experiment.recorder.Recorder` measures a native record (same fields,
same units, ``storage.SERIES``; the profiles of :data:`FIELDS_3D` and a k x k
grid of y-z columns' fronts for spheres) and keeps a thinned set of frames
within :data:`FRAME_BUDGET`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granshock_cli.analysis.front import front_position, strip_fronts
from granshock_cli.analysis.profiles import (
    FIELDS,
    FIELDS_3D,
    auto_strips,
    bin_edges,
    front_cells,
    profiles,
)
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.packing import free_system
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.grain_table import G_ENERGY
from granshock_cli.md.system import Box
from granshock_cli.storage import SERIES

# Bytes of positions and velocities of the frames kept for the run file (its
# trajectory, for the movie and the exports): every frame while they fit, then
# every second one, and so on. 128 MB keeps 500 frames of 2 x 10^4 grains and 4 of
# 10^6; the run file is built in memory, so this bounds its size too.
FRAME_BUDGET = 128 * 2**20


@dataclass(frozen=True)
class Layout:
    """Rows (of the first frame, in atom-id order) and geometry of an imported run.

    grains: the rows of the shocked grains, by increasing first x; piston, wall:
    masks of the piston's and the far wall's rows. box: the piston's face (its
    grains' largest x + R), the far wall's face (its grains' smallest x - R, or
    the grains' largest x + R without a wall), the period ly (and lz) [d]; y_lo,
    z_lo: the frame's lower y (z) bound (y and z are measured from them).
    """

    grains: np.ndarray
    piston: np.ndarray
    wall: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    law: ContactLaw
    box: Box
    y_lo: float
    edges: np.ndarray
    n_strips: int
    z_lo: float = 0.0

    @classmethod
    def build(cls, first: Frame, piston: np.ndarray, wall: np.ndarray, mass: np.ndarray,
              law: ContactLaw, bin_width: float, strips: int | None) -> Layout:
        x, r = first.pos[:, 0], first.radius
        mobile = np.nonzero(~piston & ~wall)[0]
        grains = mobile[np.argsort(x[mobile], kind="stable")]
        x_lo = float((x + r)[piston].max())
        x_hi = float((x - r)[wall].min()) if wall.any() else float((x + r)[grains].max())
        ly = float(first.box_hi[1] - first.box_lo[1])
        spheres = first.dimension == 3
        lz = float(first.box_hi[2] - first.box_lo[2]) if spheres else None
        box = Box(x_lo, x_hi, ly, lz)
        n_strips = strips if strips is not None else auto_strips(ly, lz)
        return cls(grains, piston, wall, first.radius, mass, law, box,
                   float(first.box_lo[1]), bin_edges(x_lo, x_hi, bin_width), int(n_strips),
                   float(first.box_lo[2]) if spheres else 0.0)

    @property
    def fields(self) -> dict[str, str]:
        """The profiles recorded and their units: FIELDS (disks) or FIELDS_3D (spheres)."""
        return FIELDS if self.box.lz is None else FIELDS_3D

    def positions(self, frame: Frame) -> np.ndarray:
        """The frame's positions with y in [0, ly) (and z in [0, lz)) (every row)."""
        pos = np.array(frame.pos, dtype=np.float64)
        pos[:, 1] = np.mod(pos[:, 1] - self.y_lo, self.box.ly)
        if self.box.lz is not None:
            pos[:, 2] = np.mod(pos[:, 2] - self.z_lo, self.box.lz)
        return pos

    def front_cells(self, pos: np.ndarray, vel: np.ndarray, mass: np.ndarray) -> np.ndarray:
        """u_x on the roughness cells, as the native recorder bins it
        (:func:`~granshock_cli.analysis.profiles.front_cells`)."""
        return front_cells(pos, vel, mass, self.edges, self.box.ly, self.box.lz, self.n_strips)


class FrameRecorder:
    """Records (series, profiles, strip fronts) of the frames, and the frames kept."""

    def __init__(self, layout: Layout, u_p: float):
        self.layout = layout
        self.u_p = u_p
        self.centres = 0.5 * (layout.edges[1:] + layout.edges[:-1])
        self.series = {k: [] for k in SERIES}
        self.profiles = {k: [] for k in layout.fields}
        self.strips: list[np.ndarray] = []
        self.kept: list[tuple[int, int, float, np.ndarray, np.ndarray]] = []
        self.stride = 1
        per_grain = 16 * layout.box.dim  # positions and velocities, float64
        self.capacity = max(2, FRAME_BUDGET // (per_grain * max(len(layout.grains), 1)))
        self.work = 0.0
        self.last = None  # (step, time, positions, velocities) of the grains, last frame

    def record(self, frame: Frame, step: int, time: float, piston_x: float) -> dict:
        """Measure one frame (granshock units); ``piston_x``: the piston's face [d]."""
        lay = self.layout
        pos = lay.positions(frame)
        system = free_system(pos, frame.vel, lay.radius, lay.mass, lay.box.ly, lay.law,
                             lay.box.lz)
        summ = system.compute_forces(stats=True)
        grain, _ = system.grain_observables()
        g = lay.grains
        piston_force = -float(system.force[lay.piston, 0].sum())
        wall_force = float(system.force[lay.wall, 0].sum())
        if self.series["step"]:
            travel = piston_x - self.series["piston_position"][-1]
            self.work += 0.5 * (piston_force + self.series["piston_force"][-1]) * travel
        gpos, gvel = system.pos[g], frame.vel[g]
        prof = profiles(gpos, gvel, lay.radius[g], lay.mass[g], grain[g], lay.edges,
                        lay.box.ly, lay.box.lz)
        ustrip = lay.front_cells(gpos, gvel, lay.mass[g])
        values = {
            "step": step, "time": time,
            "kinetic_energy": float(0.5 * np.sum(lay.mass[g, None] * gvel**2)),
            "elastic_energy": float(grain[:, G_ENERGY].sum()),
            "work": self.work, "dissipated": 0.0, "piston_position": piston_x,
            "piston_force": piston_force, "wall_force": wall_force,
            "front": front_position(self.centres, prof["u_x"], self.u_p),
            "n_active": len(g), "max_overlap": float(summ.max_overlap),
        }
        for k, v in values.items():
            self.series[k].append(v)
        for k in lay.fields:
            self.profiles[k].append(prof[k])
        self.strips.append(strip_fronts(self.centres, ustrip, self.u_p))
        self.keep(step, time, gpos, gvel)
        return values

    def keep(self, step: int, time: float, pos: np.ndarray, vel: np.ndarray) -> None:
        """Keep every ``stride``-th record's frame; halve them when over capacity."""
        k = len(self.strips) - 1
        self.last = (step, time, pos, vel)
        if k % self.stride:
            return
        self.kept.append((k, step, time, pos, vel))
        if len(self.kept) > self.capacity:
            self.stride *= 2
            self.kept = [f for f in self.kept if f[0] % self.stride == 0]

    def energy_balance_error(self) -> float:
        """|W - dE_kin - dE_el| / W over the frames (no dissipation is recorded)."""
        s = self.series
        w = s["work"][-1] - s["work"][0]
        de = (s["kinetic_energy"][-1] - s["kinetic_energy"][0]
              + s["elastic_energy"][-1] - s["elastic_energy"][0])
        return abs(w - de) / abs(w) if w != 0 else float("nan")

    def arrays(self) -> dict[str, np.ndarray]:
        """The records and kept frames as ``storage.write_run`` takes them."""
        out = {f"series/{k}": np.asarray(v) for k, v in self.series.items()}
        out.update({f"profiles/{k}": np.asarray(v) for k, v in self.profiles.items()})
        out["strips"] = np.asarray(self.strips)
        out["frames/step"] = np.array([f[1] for f in self.kept], dtype=np.int64)
        out["frames/time"] = np.array([f[2] for f in self.kept])
        out["frames/position"] = np.stack([f[3] for f in self.kept])
        out["frames/velocity"] = np.stack([f[4] for f in self.kept])
        return out
