"""The piston and the far wall of an imported run: which atoms they are, how the piston moves.

Another engine's piston is a group of grains moved rigidly at u_P (LAMMPS: a
frozen layer under ``fix move linear``), its far wall a group that never
moves. The user names each by a layer (grains whose centre is within W of the
low-x, or high-x, end of the grains in the first frame: ``min(x - R)``,
``max(x + R)``, the packing's wall planes) or by an atom type. The piston's
speed is measured from the frames (the mean x of its grains), which must move
it at one constant speed; a stated speed must agree with the measured one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame

# A stated piston speed and the one the frames show may differ by this fraction: the
# text of a dump rounds positions, and a larger gap is a unit or option mistake.
SPEED_AGREEMENT = 1e-2
# The piston's mean x may stray from x0 + u_P t by this fraction of its travel (plus
# POSITION_FLOOR d, the rounding of the dump's text) before it is "not moving at a
# constant speed".
TRACK_TOLERANCE = 1e-3
POSITION_FLOOR = 1e-9


def group(frame: Frame, *, layer: float | None, type_id: int | None, side: str,
          option: str) -> np.ndarray:
    """The (N,) mask of the group on ``side`` ("low" or "high" x) named by ``layer``
    (a width, in the frame's lengths) or ``type_id``; all False when neither is given."""
    if layer is not None and type_id is not None:
        raise InputError(f"{option}-layer and {option}-type: give one of them")
    if layer is None and type_id is None:
        return np.zeros(frame.n, dtype=bool)
    if type_id is not None:
        mask = frame.types == type_id
        if not mask.any():
            found = ", ".join(str(t) for t in np.unique(frame.types))
            raise InputError(f"{option}-type {type_id}: no atom of that type in the first "
                             f"frame (its types: {found})")
    else:
        if not layer > 0.0:
            raise InputError(f"{option}-layer {layer:g}: must be a positive width")
        x, r = frame.pos[:, 0], frame.radius
        mask = x < (x - r).min() + layer if side == "low" else x > (x + r).max() - layer
        if not mask.any():
            raise InputError(f"{option}-layer {layer:g}: no grain centre within {layer:g} of "
                             f"the {side}-x end of the first frame")
    if mask.all():
        raise InputError(f"{option}: every atom is in it; nothing is left to shock")
    return mask


@dataclass
class PistonTrack:
    """The piston's mean x frame after frame: its speed, and the check that it is one.

    x0, t0: the mean x of the piston's grains [d] and the time [t] in the first
    frame; stated: the speed the user gave [d/t] or None.
    """

    x0: float
    t0: float
    stated: float | None = None
    speed: float | None = None
    measured: float | None = None

    def update(self, index: int, step: int, time: float, x: float) -> None:
        """Take frame ``index``'s mean piston x; InputError naming the frame when the
        piston does not move, or not at one speed, or not at the stated one."""
        where = f"frame {index} (timestep {step})"
        travel = x - self.x0
        if self.measured is None:
            if abs(travel) <= POSITION_FLOOR * max(1.0, abs(self.x0)):
                raise InputError(f"{where}: the piston has not moved since frame 0 (mean x "
                                 f"{x:.10g} d): a piston that does not move drives no shock; "
                                 "check --piston-layer / --piston-type")
            self.measured = travel / (time - self.t0)
            if self.measured < 0.0:
                raise InputError(f"{where}: the piston moves towards -x ({self.measured:.4g} "
                                 "d/t): it must push from the low-x end")
            if self.stated is not None and abs(self.stated - self.measured) > (
                    SPEED_AGREEMENT * self.measured):
                raise InputError(f"--piston-speed: {self.stated:.6g} d/t stated, but the "
                                 f"frames move the piston at {self.measured:.6g} d/t ({where}); "
                                 "check the units (--units, --length-unit)")
            self.speed = self.stated if self.stated is not None else self.measured
            return
        expected = self.x0 + self.measured * (time - self.t0)
        if abs(x - expected) > TRACK_TOLERANCE * abs(travel) + POSITION_FLOOR * max(1.0, abs(x)):
            raise InputError(f"{where}: the piston's mean x is {x:.10g} d, not {expected:.10g} "
                             f"d (x0 + u_P t at u_P = {self.measured:.6g} d/t): it does not "
                             "move at a constant speed")

    def position(self, time: float) -> float:
        """Where the piston's mean x is at ``time`` on its measured line [d]."""
        return self.x0 + (self.measured or 0.0) * (time - self.t0)
