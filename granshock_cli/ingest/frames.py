"""One snapshot of another engine's run, in the engine's own units and atom order.

A :class:`Frame` holds what granshock needs of a snapshot: positions and
velocities of every atom (sorted by atom id, so that a row is the same atom in
every frame), their types and radii, the box and which of its sides are
periodic. Converting units, picking the piston and building a granshock run
from the frames happen downstream; a reader only reads and checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Frame:
    """A snapshot. Arrays are (N, dimension) or (N,), rows in increasing atom id.

    step: the engine's timestep number; time: its simulated time when the file
    records one, else None. box_lo, box_hi: (dimension,) box corners; periodic:
    (dimension,) bools. radius is None when the file has no radii.
    """

    index: int
    step: int
    time: float | None
    ids: np.ndarray
    types: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray | None
    box_lo: np.ndarray
    box_hi: np.ndarray
    periodic: np.ndarray

    @property
    def n(self) -> int:
        return len(self.ids)

    @property
    def dimension(self) -> int:
        return self.pos.shape[1]
