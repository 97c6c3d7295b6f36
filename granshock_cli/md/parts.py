"""Contact models as parts: a normal part and a damping part, composed at compile time.

As in LAMMPS's granular package (``pair granular``: normal, damping, ...
slots), a contact model is a bundle of parts (:class:`~granshock_cli.md.bundles.Law`)
and the kernels call each part's functions, never the arithmetic of one
model. A part is a small NamedTuple type; each function below is compiled
for the type of the part it is given (``numba.extending.overload``), so a
kernel holds only the code of its parts: with :class:`NoDamping` no dashpot
arithmetic is compiled at all (a not-taken dashpot branch cost a Verlet step
1.6-3.5 % at eta = 0, N = 300 to 10^4; benchmarks/bench_scenes.py, dashpot).

Normal parts, for an overlap delta > 0 and the pair prefactor eps of
:mod:`granshock_cli.md.material`:

* :class:`PowerLaw`: U = eps / alpha delta^alpha, force eps delta^(alpha - 1);
* :class:`Hookean`: a linear spring, U = k / 2 delta^2, force k delta (eps unused).

Damping parts, for the normal relative velocity of a contact:

* :class:`Dashpot`: the force -eta v_n along the line of centres, power eta v_n^2;
* :class:`NoDamping`: nothing.

Adding a part: its type, one implementation per function of its slot in the
tables below, and its name in :func:`granshock_cli.md.bundles.law_terms` if a
config selects it. Units: lengths [d], forces [E* d^2], eta [E* d t].
"""

from __future__ import annotations

from typing import NamedTuple

from granshock_cli.md.contact import LAW_HERTZ, force_magnitude, pair_prefactor
from granshock_cli.md.jit import part_class, slot


class PowerLaw(NamedTuple):
    """U = eps / alpha delta^alpha.

    alpha (float): exponent of the potential (>= 2). am1 (float): alpha - 1.
    exponent_code (int): fast path of :func:`~granshock_cli.md.contact.force_magnitude`.
    prefactor_code (int), eps (float): the rule eps_ij of two radii
    (:func:`~granshock_cli.md.contact.pair_prefactor`; ``eps`` is the value of
    ``constant``). The hot loops read eps_ij from the neighbour list's slots
    (recomputing it there cost the 3D step 6 %, benchmarks/NOTES.md); what keeps
    no slots (the untouched packing's list) derives it by :func:`pair_eps`.
    """

    alpha: float
    am1: float
    exponent_code: int
    prefactor_code: int
    eps: float


class Hookean(NamedTuple):
    """A linear spring: force k delta whatever the grains' radii.

    k (float): stiffness [E* d].
    """

    k: float


class Dashpot(NamedTuple):
    """The normal dashpot: force -eta v_n on each grain of an overlapping contact.

    eta (float): coefficient [E* d t] (> 0).
    """

    eta: float


class NoDamping(NamedTuple):
    """No damping: the kernels are compiled without dashpot code."""


# The normal slot.

def _power_force(normal, eps, d):
    return eps * force_magnitude(d, normal.am1, normal.exponent_code)


def _hooke_force(normal, eps, d):
    return normal.k * d


def _power_lean_pull(normal, eps, d):
    return -eps * force_magnitude(d, normal.am1, LAW_HERTZ)


def _hooke_lean_pull(normal, eps, d):
    return -normal.k * d


def _power_pair_eps(normal, r_i, r_j):
    return pair_prefactor(r_i, r_j, normal.prefactor_code, normal.eps)


def _hooke_pair_eps(normal, r_i, r_j):
    return 1.0  # unused by the spring's force and energy


def _power_energy(normal, fm, d):
    return fm * d / normal.alpha


def _hooke_energy(normal, fm, d):
    return fm * d / 2.0


def _power_sweeps(normal):
    return normal.exponent_code == LAW_HERTZ


def _hooke_sweeps(normal):
    return True


def _slot(name: str, table: dict, doc: str):
    """A part function: :func:`~granshock_cli.md.jit.slot` keyed by the first
    argument's part class."""
    return slot(name, table, doc, part_class(0))


_FORCE = {PowerLaw: _power_force, Hookean: _hooke_force}
_LEAN_PULL = {PowerLaw: _power_lean_pull, Hookean: _hooke_lean_pull}
_ENERGY = {PowerLaw: _power_energy, Hookean: _hooke_energy}
_PAIR_EPS = {PowerLaw: _power_pair_eps, Hookean: _hooke_pair_eps}
_SWEEPS = {PowerLaw: _power_sweeps, Hookean: _hooke_sweeps}

normal_force = _slot("normal_force", _FORCE, """\
Force magnitude [E* d^2] of a contact of overlap d > 0 and prefactor eps.""")

pair_eps = _slot("pair_eps", _PAIR_EPS, """\
The prefactor eps_ij of a contact of grains of radii r_i, r_j, as the neighbour
list stores it for its slots (the same operations, so the same bits).""")

normal_energy = _slot("normal_energy", _ENERGY, """\
Energy [E* d^3] of a contact of overlap d > 0 whose force magnitude is fm
(linear in fm: half of fm gives half of the energy).""")

sweeps = _slot("sweeps", _SWEEPS, """\
Whether :func:`lean_pull` is the part's force (the chain's vectorized sweep).""")

lean_pull = _slot("lean_pull", _LEAN_PULL, """\
-:func:`normal_force` (the force of a chain bond on its left grain) without a
branch, exact also at d = 0 (force 0), so that a loop over bonds vectorizes;
valid where :func:`sweeps` says so (a PowerLaw: the Hertz exponent, whose fast
path is a product and a square root). The sign goes on the prefactor, not
on the product: so placed, the elastic chain sweep was measured 3-5 % faster
(LLVM folds it into the prefactor's load).""")


# The damping slot.

def _dashpot_pair(damp, f, diss, vn, r2):
    return f - damp.eta * vn / r2, diss + damp.eta * vn * vn / r2


def _undamped_pair(damp, f, diss, vn, r2):
    return f, diss


def _dashpot_line(damp, f, dv):
    return f - damp.eta * dv, damp.eta * dv * dv


def _undamped_line(damp, f, dv):
    return f, 0.0


def _dashpot_dissipates(damp):
    return True


def _undamped_dissipates(damp):
    return False


_PAIR = {Dashpot: _dashpot_pair, NoDamping: _undamped_pair}
_LINE = {Dashpot: _dashpot_line, NoDamping: _undamped_line}
_DISSIPATES = {Dashpot: _dashpot_dissipates, NoDamping: _undamped_dissipates}

pair_damping = _slot("pair_damping", _PAIR, """\
A pair (any dimension): (f, diss) with the damping added. f: the pair's force on grain i
divided by |r| along r = x_i - x_j [E* d]; vn = (v_i - v_j) . r [d^2 / t];
r2 = |r|^2; diss: a running dissipated power [E* d^3 / t].""")

line_damping = _slot("line_damping", _LINE, """\
A contact along x (a wall, a chain bond): (f with the damping force added, the
dissipated power). f: the contact's x force on the grain; dv: the grain's x
velocity relative to the other body [d / t].""")

dissipates = _slot("dissipates", _DISSIPATES, """\
Whether the part removes energy: a constant of the part's type in compiled code.""")
