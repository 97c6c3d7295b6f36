"""Named bundles of the arrays and scalars that the kernels take.

The kernels of :mod:`granshock_cli.md` used to take 20-30 positional arrays and
numbers; these namedtuples group them by what they describe. The arrays are
the caller's: kernels mutate them in place.

Two rules keep them free (measured at N = 10^4, see md/forces.py): a function
takes its bundles apart once, before its loops (reading an array field inside
a loop can cost an atomic reference-count update per read), and a function
that writes through a bundle inside ``prange`` is called, not inlined (see
:data:`granshock_cli.md.jit.loop_body`).

Units: lengths [d], times [d sqrt(rho / E*)], forces [E* d^2].
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from granshock_cli.md.parts import Dashpot, Hookean, NoDamping, PowerLaw


class Grains(NamedTuple):
    """The N grains.

    pos ((N, D) float64, D = 2 or 3, C order): positions [d].
    vel ((N, D) float64): velocities [d / t].
    force ((N, D) float64): force on each grain [E* d^2] (written by the force pass).
    radius ((N,) float64): radii [d].
    inv_mass ((N,) float64): 1 / mass [1 / (rho d^3)].
    wall_eps ((N,) float64): prefactor of each grain against a flat wall.
    """

    pos: np.ndarray
    vel: np.ndarray
    force: np.ndarray
    radius: np.ndarray
    inv_mass: np.ndarray
    wall_eps: np.ndarray


class PairList(NamedTuple):
    """The half neighbour list (see :mod:`granshock_cli.md.neighbors`) and its pair forces.

    start ((n_rows + 1,) int32): row offsets, row i is ``index[start[i]:start[i+1]]``.
    index ((capacity,) int32): the neighbour j > i of each slot.
    eps ((capacity,) float64): the pair prefactor eps_ij of each slot.
    tr_start ((N + 1,) int32), tr_slot ((capacity,) int32): the transposed index
        (empty for the serial passes, which do not read it).
    pair_force ((capacity, D) float64): force of slot k's pair on its row grain
        [E* d^2] (written by the row pass, read by the column pass).
    ref_pos ((N, D) float64): positions at the last list build [d].
    """

    start: np.ndarray
    index: np.ndarray
    eps: np.ndarray
    tr_start: np.ndarray
    tr_slot: np.ndarray
    pair_force: np.ndarray
    ref_pos: np.ndarray


class Walls(NamedTuple):
    """The box: walls at x = x_lo (the piston, moving at u_lo) and x = x_hi; period ly
    in y and, in 3D, lz in z.

    x_lo, x_hi, ly [d]; u_lo [d / t]; lz [d], None in 2D: its type picks the
    kernels' dimension when Numba compiles them (md/geometry.py ``period``).
    Compiled code that builds one passes lz explicitly: Numba's namedtuple
    constructor leaves a default field out (numba 0.68: the value is one field
    short of its type, and reading lz fails the lowering).
    """

    x_lo: float
    x_hi: float
    u_lo: float
    ly: float
    lz: float | None = None


class Line(NamedTuple):
    """Grains on a line (see :mod:`granshock_cli.md.chain`): the x columns of a
    chain's (N, 2) arrays (contiguous: the chain stores them column-major) and
    its bonds (i, i + 1).

    x ((N,) float64): positions [d]. v ((N,) float64): velocities [d / t].
    f ((N,) float64): force on each grain [E* d^2] (written by the kernels).
    radius, inv_mass, wall_eps ((N,) float64): as in :class:`Grains`.
    bond_eps ((N - 1,) float64): prefactor eps of the bond (i, i + 1).
    bond_max ((N - 1,) float64): scratch: the largest overlap of each bond
        during one kernel call [d].
    bond_f, bond_p ((N - 1,) float64): scratch of the damped sweep: each bond's
        force on grain i [E* d^2] and dashpot power [E* d^3 / t] at the last step.
    """

    x: np.ndarray
    v: np.ndarray
    f: np.ndarray
    radius: np.ndarray
    inv_mass: np.ndarray
    wall_eps: np.ndarray
    bond_eps: np.ndarray
    bond_max: np.ndarray
    bond_f: np.ndarray
    bond_p: np.ndarray


class Law(NamedTuple):
    """The contact model as the kernels evaluate it: a bundle of parts (md/parts.py).

    normal (PowerLaw or Hookean): the force and energy of an overlap.
    damping (Dashpot or NoDamping): the force of the normal relative velocity.
    """

    normal: PowerLaw | Hookean
    damping: Dashpot | NoDamping


def law_terms(law, eta: float = 0.0) -> Law:
    """The kernel bundle of a :class:`~granshock_cli.md.contact.ContactLaw`: its power
    law, with a :class:`Dashpot` of ``eta`` > 0, else :class:`NoDamping`."""
    normal = PowerLaw(alpha=float(law.alpha), am1=law.alpha - 1.0, exponent_code=int(law.law),
                      prefactor_code=int(law.prefactor_code), eps=float(law.eps))
    return Law(normal=normal, damping=Dashpot(eta=float(eta)) if eta > 0.0 else NoDamping())
