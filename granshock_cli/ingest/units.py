"""An engine's units turned into granshock's: lengths in d, times in d sqrt(rho/E*).

granshock's units are the mean grain diameter d, the grain density rho (a disk
of mass rho d pi R^2) and the effective modulus E* (docs/units). A run in
LAMMPS ``units lj`` states its E* (force per length squared, e.g. Kn = 4/3 E*
for ``gran/hertz/history``) and rho in LJ units; its length unit is the first
frame's mean diameter unless given, and its time unit follows:
T = L sqrt(rho / E*). A run already in granshock's units (``granshock``)
converts nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame

SYSTEMS = ("granshock", "lj")


@dataclass(frozen=True)
class Units:
    """How much of the engine's unit of length and of time make granshock's d and t."""

    system: str
    length: float  # engine length per d
    time: float  # engine time per d sqrt(rho / E*)

    @property
    def velocity(self) -> float:
        """Engine velocity per d/t."""
        return self.length / self.time

    def frame(self, frame: Frame) -> Frame:
        """``frame`` in granshock's units (time None stays None)."""
        if self.length == 1.0 and self.time == 1.0:
            return frame
        lu = self.length
        return replace(
            frame, pos=frame.pos / lu, vel=frame.vel / self.velocity,
            radius=None if frame.radius is None else frame.radius / lu,
            box_lo=frame.box_lo / lu, box_hi=frame.box_hi / lu,
            time=None if frame.time is None else frame.time / self.time)

    def as_attrs(self) -> dict:
        return {"units": self.system, "length_unit": self.length, "time_unit": self.time}


def units_of(system: str, radius: np.ndarray, modulus: float | None = None,
             density: float | None = None, length: float | None = None) -> Units:
    """The units of a run in ``system`` whose first frame has ``radius`` (engine units).

    lj: ``modulus`` E* and ``density`` rho in LJ units are required; ``length``
    (engine length per d) defaults to the mean diameter 2 <R>. granshock: nothing
    to state (``length``, if given, must be 1).
    """
    if system not in SYSTEMS:
        raise InputError(f"--units {system}: one of {', '.join(SYSTEMS)}")
    if system == "granshock":
        for name, value in (("--modulus", modulus), ("--density", density)):
            if value is not None:
                raise InputError(f"{name} {value:g}: only with --units lj (granshock units "
                                 "have E* = 1 and rho = 1)")
        if length not in (None, 1.0):
            raise InputError(f"--length-unit {length:g}: only with --units lj (granshock "
                             "lengths are in d already)")
        return Units("granshock", 1.0, 1.0)
    for name, value in (("--modulus", modulus), ("--density", density)):
        if value is None:
            raise InputError(f"--units lj needs {name}: the run's E* (--modulus, e.g. "
                             "3/4 Kn of gran/hertz/history) and grain density (--density) "
                             "in LJ units")
        if not (value > 0.0 and math.isfinite(value)):
            raise InputError(f"{name} {value:g}: must be a positive number")
    if length is None:
        length = 2.0 * float(np.mean(radius))
    if not (length > 0.0 and math.isfinite(length)):
        raise InputError(f"--length-unit {length:g}: must be a positive number")
    return Units("lj", float(length), float(length * math.sqrt(density / modulus)))
