"""The packing an imported run starts from, measured on its first frame.

Another engine holds its packing between grain layers (LAMMPS: frozen layers)
or walls granshock cannot see in a dump, so the first frame's grains are given
flat walls like a granshock packing's: each wall plane where Hertz-law wall
contacts with the outermost grains carry the force the packing transmits
across its mid-plane (for a granshock packing written out and read back, its
own walls, up to its residual forces). On that packing: the diagnostics of
``granshock pack`` (delta0, pressure, contacts, :func:`scenes.packing.diagnose`)
and the moduli and c_longitudinal through the exact Hessian
(:func:`scenes.moduli.measure`), so that c0 has a source without a weak-piston
run.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import moduli
from granshock_cli.scenes.packing import diagnose

SKIN = 0.1  # [d] neighbour skin of the frame systems (the Neighbors default)
# Walls out of reach of every grain stand this far from the outermost edges [d].
CLEARANCE = 1.0


def free_system(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, mass: np.ndarray,
                ly: float, law: ContactLaw, lz: float | None = None) -> System:
    """A System of the grains with walls out of their reach: grain-grain contacts only;
    disks (lz None) or spheres in a box of z period lz [d]."""
    x = pos[:, 0]
    box = Box(float((x - radius).min() - CLEARANCE), float((x + radius).max() + CLEARANCE),
              float(ly), None if lz is None else float(lz))
    return System(pos.copy(), vel.copy(), radius, mass, box, law, skin=SKIN)


def wall_planes(system: System) -> tuple[float, float]:
    """(x_lo, x_hi) of flat walls that hold the grains of ``system`` (walls out of reach)
    at the force their contacts transmit across the mid-plane [d].

    A packing in tension or under no load gets walls touching its outermost edges."""
    system.compute_forces(stats=False)
    x, r = system.pos[:, 0], system.radius
    left = x < np.median(x)
    load = -float(system.force[left, 0].sum())  # > 0: the left half is pushed to -x
    edge_lo, edge_hi = float((x - r).min()), float((x + r).max())
    if not load > 0.0:
        return edge_lo, edge_hi
    eps = system.law.wall_eps(r)
    law = system.law

    def excess_lo(plane):
        return float(law.force(eps, plane - (x - r)).sum()) - load

    def excess_hi(plane):
        return float(law.force(eps, (x + r) - plane).sum()) - load

    return (_root(excess_lo, edge_lo, +1.0, float(r.mean())),
            _root(excess_hi, edge_hi, -1.0, float(r.mean())))


def _root(excess, edge: float, sign: float, scale: float) -> float:
    """The plane (from ``edge``, inwards by ``sign``) where ``excess`` crosses 0."""
    reach = 1e-12 * scale
    while excess(edge + sign * reach) < 0.0:
        reach *= 2.0
        if reach > scale:  # a load no wall overlap below a radius carries
            return edge + sign * scale
    return brentq(excess, edge, edge + sign * reach, xtol=1e-15 * max(1.0, abs(edge)),
                  rtol=4.0 * np.finfo(float).eps)


def measure(pos: np.ndarray, radius: np.ndarray, mass: np.ndarray, ly: float,
            law: ContactLaw, log=None, with_moduli: bool = True, lz: float | None = None) -> dict:
    """The pack diagnostics and (``with_moduli``) moduli of the first frame's grains
    between walls placed by :func:`wall_planes`, with the planes as ``wall_plane_lo``
    / ``_hi``; spheres when the z period ``lz`` [d] is given."""
    free = free_system(pos, np.zeros_like(pos), radius, mass, ly, law, lz)
    lo, hi = wall_planes(free)
    box = Box(lo, hi, float(ly), None if lz is None else float(lz))
    walled = System(pos.copy(), np.zeros_like(pos), radius, mass, box, law, skin=SKIN)
    diag = diagnose(walled)
    if with_moduli:  # balanced against every box length: Lx, Ly (and Lz)
        diag.update(moduli.measure(walled, diag["delta0"], box_dof=box.dim, log=log))
    else:
        diag["moduli_measured"] = False
    diag.update(wall_plane_lo=lo, wall_plane_hi=hi)
    return diag
