"""Elastic moduli, longitudinal sound speed and contact excess of a static packing.

Small affine strains with non-affine relaxation to linear order, on the rigid
network (rattlers removed: they carry no load, so in linear response they do not
move). The exact Hessian (:mod:`~granshock_cli.scenes.hessian`) has one zero mode
with walls in x and periodic y, the uniform y translation, removed by pinning the
y of one grain; a chain is treated on its line (x only). Uniaxial strains e_xx and
e_yy of either sign (a rectangular box cannot take e_xy), of amplitude
``STRAIN_PER_OVERLAP`` x delta0 (overlaps change by 0.2 %: the few near-touching
pairs that open or close are counted and their effect bounded), are each
relaxed by one Newton step on the unstrained Hessian (one sparse LU for all);
central differences cancel that step's O(strain^2) error. Stresses and strains
are the bulk's, more than ``BULK_MARGIN`` from either wall, whose layers are
ordered and strain differently; the whole-box values (``*_box``) and the
unrelaxed ones (``*_affine``) are reported beside them.

From the stiffness block C (xx, yy; tension positive): B = (C11 + C22 + C12 +
C21)/4, G = (C11 + C22 - C12 - C21)/4 (pure shear), ``longitudinal_modulus`` =
C11, ``isotropy_error`` = C11/(B + G) - 1; Cauchy-stress responses, so they hold
the pre-stress terms (relative order delta0). ``c_longitudinal`` = sqrt((B + G) /
rho), rho the network's bulk density (a linear wave leaves rattlers at rest).
The precision of disordered moduli is that of the bulk estimator, not of the
solve (docs/packing.md). Isostatic count (frictionless disks): N_iso = 2 N_nr - 1
+ max(n_box, 1): the degrees of freedom of the non-rattlers less the y zero mode,
one self-stress for a positive pressure, and one equation per box length the
packing is balanced against (n_box = 2 for the disordered protocol); a chain has
N + 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

# scipy.sparse is imported in the functions that use it: a shock from a stored
# packing never does, and it is 0.3 s of every command's start-up.
if TYPE_CHECKING:
    import scipy.sparse as sp

from granshock_cli.md.grain_table import G_VIRIAL, G_WALL_CONTACTS, G_WXX
from granshock_cli.md.system import Box, System
from granshock_cli.scenes.hessian import assemble, contacts
from granshock_cli.scenes.packing import MIN_CONTACTS, contact_pairs, find_rattlers

STRAIN_PER_OVERLAP = 2e-3  # applied strain / delta0: overlaps change by 0.2 %
BULK_MARGIN = 5.0  # [d] grains closer than this to a wall are not "bulk" (wall layering)
SOLVE_TOL = 1e-8  # relative residual |H u - F| / |F| the linear solve must reach
# The sparse LU took 2.8 GB at 4 x 10^5 grains (benchmarks/NOTES.md): beyond this
# many the moduli are skipped, with a note, rather than risk a shared machine's memory.
MAX_GRAINS = 400_000


@dataclass(frozen=True)
class Network:
    """The rigid part of a packing and its bulk region.

    system: the non-rattlers as a System of their own (same box and law).
    rattler ((N,) bool): which grains of the packing were removed.
    bulk ((n_nr,) bool): network grains with centres in [x_lo + margin, x_hi - margin).
    margin: the bulk margin used [d]. one_dimensional: a chain (x only).
    """

    system: System
    rattler: np.ndarray
    bulk: np.ndarray
    margin: float
    one_dimensional: bool


def network(system: System, one_dimensional: bool = False,
            margin: float = BULK_MARGIN) -> Network:
    """The non-rattler network of ``system`` and its bulk grains."""
    i, j, _, _ = contact_pairs(system)
    table, _ = system.grain_observables()
    walls = table[:, G_WALL_CONTACTS].astype(np.int64)
    rattler = find_rattlers(system.n, i, j, walls, 2 if one_dimensional else MIN_CONTACTS)
    keep = ~rattler
    net = System(system.pos[keep], np.zeros((int(keep.sum()), 2)), system.radius[keep],
                 system.mass[keep], system.box, system.law, skin=system.skin)
    margin = min(margin, 0.25 * system.box.lx)  # a small box keeps half its length as bulk
    x = net.pos[:, 0]
    bulk = (x >= system.box.x_lo + margin) & (x < system.box.x_hi - margin)
    return Network(net, rattler, bulk, float(margin), one_dimensional)


def hessian(system: System) -> sp.csr_matrix:
    """The (2N, 2N) Hessian of the contact energy at ``system.pos`` (DOF 2i + a).

    Exact for U = eps / alpha delta^alpha: per contact the 2x2 block
    K = k n n^T - (f / r)(1 - n n^T) enters +K on (i, i), (j, j) and -K on
    (i, j), (j, i); wall contacts add k_w on (x_i, x_i). Assembled by
    :func:`granshock_cli.scenes.hessian.assemble`. Units [E* d] (force per length).
    """
    c = contacts(system)
    return assemble(system, c.i, c.j, c.k, c.f / c.r, c.nvec, diagonal_first=True)


def free_dofs(n: int, one_dimensional: bool) -> np.ndarray:
    """Degrees of freedom kept in the solve: x only on a line; in 2D all but
    the y of grain 0 (pinned: it removes the uniform y translation)."""
    if one_dimensional:
        return np.arange(0, 2 * n, 2)
    dofs = np.arange(2 * n)
    return dofs[dofs != 1]


class LinearRelaxer:
    """One Newton step u = H^-1 F on the free DOFs, with one sparse LU factorisation.

    SuperLU with the minimum-degree ordering of H + H^T and no pivoting (H is
    symmetric positive definite on the free DOFs of a stable packing); one
    step of iterative refinement, and the relative residual is checked
    against ``SOLVE_TOL``.
    """

    def __init__(self, hess: sp.csr_matrix, dofs: np.ndarray):
        from scipy.sparse.linalg import splu
        self.dofs = dofs
        self.n_total = hess.shape[0]
        self.h = hess[dofs][:, dofs].tocsc()
        self.lu = splu(self.h, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})

    def negative_modes(self) -> int:
        """Negative eigenvalues of H on the free DOFs (-1 if unknown).

        Without row pivoting the factorisation is P^T H P = L U with U = D L^T,
        and by Sylvester's law of inertia H has as many negative eigenvalues
        as U has negative pivots: a stable packing has none.
        """
        if not np.array_equal(self.lu.perm_r, self.lu.perm_c):
            return -1
        return int(np.count_nonzero(self.lu.U.diagonal() < 0.0))

    def solve(self, force: np.ndarray) -> tuple[np.ndarray, float]:
        """Displacements (k, N, 2) for forces (k, N, 2); and the largest relative residual."""
        rhs = force.reshape(len(force), -1)[:, self.dofs].T
        u = self.lu.solve(rhs)
        u += self.lu.solve(rhs - self.h @ u)
        res = np.linalg.norm(rhs - self.h @ u, axis=0) / np.maximum(
            np.linalg.norm(rhs, axis=0), 1e-300)
        out = np.zeros((len(force), self.n_total))
        out[:, self.dofs] = u.T
        return out.reshape(force.shape), float(res.max())


def strained(system: System, exx: float, eyy: float) -> System:
    """``system`` under the affine strain diag(exx, eyy) about (x_lo, 0), box included.

    Scaling every y (wrapped or not) by 1 + eyy maps the periodic images
    consistently onto the new period.
    """
    box = system.box
    pos = system.pos.copy()
    pos[:, 0] = box.x_lo + (pos[:, 0] - box.x_lo) * (1.0 + exx)
    pos[:, 1] *= 1.0 + eyy
    new = Box(box.x_lo, box.x_lo + box.lx * (1.0 + exx), box.ly * (1.0 + eyy))
    return System(pos, np.zeros_like(pos), system.radius, system.mass, new, system.law,
                  skin=system.skin)


def isostatic_contacts(n_nonrattlers: int, box_dof: int, one_dimensional: bool) -> int:
    """N_iso = d N_nr - (global zero modes) + max(box_dof, 1), see the module doc."""
    if one_dimensional:
        return n_nonrattlers + max(box_dof, 1)
    return 2 * n_nonrattlers - 1 + max(box_dof, 1)


def contact_keys(system: System) -> np.ndarray:
    """A sorted integer key per contact (pairs i < j, then left and right wall)."""
    n = system.n
    i, j, _, _ = contact_pairs(system)
    box = system.box
    x = system.pos[:, 0]
    left = np.flatnonzero(system.radius > x - box.x_lo)
    right = np.flatnonzero(system.radius > box.x_hi - x)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    return np.sort(np.concatenate([lo * n + hi, n * n + left, n * n + n + right]))


def slope(x: np.ndarray, u: np.ndarray) -> float:
    """Least-squares slope du/dx."""
    xc = x - x.mean()
    return float(xc @ (u - u.mean()) / (xc @ xc))


@dataclass(frozen=True)
class Reference:
    """The unstrained network: bulk area and densities.

    area: the bulk grains' area, sum of their W_xx over the exact sigma_xx of
    the walls [d^2] (a length [d] on a line); strip: the geometric strip area
    (x_hi - x_lo - 2 margin) ly, for comparison; rho, rho_all: bulk mass
    density of the network, and with the rattlers in the strip added [rho].
    """

    area: float
    strip: float
    rho: float
    rho_all: float


def reference(net: Network, full: System) -> Reference:
    s = net.system
    table, totals = s.grain_observables()
    box = s.box
    per_length = 1.0 if net.one_dimensional else box.ly
    sigma_xx = 0.5 * (totals[0] - totals[1]) / per_length  # uniform in x when balanced
    area = float(table[net.bulk, G_WXX].sum() / sigma_xx)
    strip = (box.lx - 2.0 * net.margin) * per_length
    xr = full.pos[net.rattler, 0]
    in_strip = (xr >= box.x_lo + net.margin) & (xr < box.x_hi - net.margin)
    m_net = float(s.mass[net.bulk].sum())
    m_rat = float(full.mass[net.rattler][in_strip].sum())
    return Reference(area, strip, m_net / area, (m_net + m_rat) / area)


def loadings(amplitude: float, one_dimensional: bool) -> list[tuple[float, float]]:
    """(e_xx, e_yy) of the strained states, in +/- pairs: uniaxial x, then y."""
    axes = [(1.0, 0.0)] if one_dimensional else [(1.0, 0.0), (0.0, 1.0)]
    return [(sign * amplitude * ax, sign * amplitude * ay) for ax, ay in axes
            for sign in (1.0, -1.0)]


def stresses(s: System, bulk: np.ndarray, bulk_area: float, one_dimensional: bool):
    """(bulk, box) virial stresses (xx, yy, xy), compression positive [E*]."""
    table, _ = s.grain_observables()
    box_area = s.box.lx if one_dimensional else s.box.area
    return (table[bulk, G_VIRIAL].sum(axis=0) / bulk_area,
            table[:, G_VIRIAL].sum(axis=0) / box_area)


@dataclass
class Response:
    """Stresses and bulk strains of the strained states (one row per state).

    affine_bulk, affine_box, bulk, box ((k, 3)): stresses (xx, yy, xy) before
    and after the Newton step [E*]; strain ((k, 3)): bulk strain (xx, yy, xy)
    after it; residual: largest relative residual of the linear solve;
    changed: contacts opened or closed in any state; energy ((k,)): F . u of
    each step (positive for a stable network); nonaffine: rms non-affine
    displacement of the bulk grains per unit strain [d].
    """

    affine_bulk: np.ndarray
    affine_box: np.ndarray
    bulk: np.ndarray
    box: np.ndarray
    strain: np.ndarray
    residual: float
    changed: int
    energy: np.ndarray
    nonaffine: float


@dataclass(frozen=True)
class State:
    """One relaxed strained state: bulk and box stress (xx, yy, xy) [E*], bulk
    strain (xx, yy, xy), and the mean square non-affine displacement of the
    bulk grains per unit strain squared [d^2]."""

    bulk: np.ndarray
    box: np.ndarray
    strain: np.ndarray
    nonaffine_sq: float


def relaxed_state(net: Network, ref: Reference, s: System, exx: float, eyy: float,
                  u: np.ndarray) -> State:
    """Measure ``s``: the network strained by diag(exx, eyy) and then displaced by
    ``u`` ((n_nr, 2), the non-affine relaxation, y unwrapped) [d].

    The bulk e_xx is the applied one plus the slope of u_x over the bulk
    grains; e_yy is the applied one (periodicity); e_xy is half the slope of
    u_y (the layers may slide along the frictionless walls).
    """
    x0 = net.system.pos[net.bulk, 0]
    ub = u[net.bulk]
    e = np.array([exx + slope(x0, ub[:, 0]), eyy, 0.5 * slope(x0, ub[:, 1])])
    rest = ub - ub.mean(axis=0) - np.outer(x0 - x0.mean(), [e[0] - exx, 2.0 * e[2]])
    sq = float(np.mean(np.sum(rest**2, axis=1))) / max(exx * exx + eyy * eyy, 1e-300)
    area = ref.area * (1.0 + e[0]) * (1.0 if net.one_dimensional else 1.0 + e[1])
    b, x = stresses(s, net.bulk, area, net.one_dimensional)
    return State(b, x, e, sq)


def respond(net: Network, ref: Reference, relaxer: LinearRelaxer,
            states: list[tuple[float, float]]) -> Response:
    """Strain, relax by one Newton step, and measure every state of ``states``."""
    one_d = net.one_dimensional
    keys0 = contact_keys(net.system)
    systems = [strained(net.system, exx, eyy) for exx, eyy in states]
    forces = []
    aff_bulk, aff_box = [], []
    for s, (exx, eyy) in zip(systems, states, strict=True):
        s.compute_forces(stats=False)
        forces.append(s.force.copy())
        area = ref.area * (1.0 + exx) * (1.0 if one_d else 1.0 + eyy)
        b, x = stresses(s, net.bulk, area, one_d)
        aff_bulk.append(b)
        aff_box.append(x)
    forces = np.array(forces)
    if one_d:
        forces[:, :, 1] = 0.0
    disp, residual = relaxer.solve(forces)
    relaxed = []
    changed = 0
    for s, u, (exx, eyy) in zip(systems, disp, states, strict=True):
        s.pos += u
        relaxed.append(relaxed_state(net, ref, s, exx, eyy, u))
        changed += len(np.setxor1d(keys0, contact_keys(s), assume_unique=True))
    energy = np.einsum("kna,kna->k", forces, disp)
    return Response(np.array(aff_bulk), np.array(aff_box), np.array([r.bulk for r in relaxed]),
                    np.array([r.box for r in relaxed]), np.array([r.strain for r in relaxed]),
                    residual, changed, energy, math.sqrt(max(r.nonaffine_sq for r in relaxed)))


def stiffness(stress: np.ndarray, strain: np.ndarray, amplitude: float) -> np.ndarray:
    """C (tension positive) from +/- pairs of states by central differences.

    stress ((2m, 3)): stresses of states in +/- pairs (compression positive);
    strain ((2m, 3)): their strains. m = 2 (uniaxial x, then y) gives the
    (xx, yy) block, m = 1 (a chain) C11 alone.
    """
    m = len(stress) // 2
    ds = -(stress[0::2, :m] - stress[1::2, :m]).T / (2.0 * amplitude)  # columns: loadings
    de = (strain[0::2, :m] - strain[1::2, :m]).T / (2.0 * amplitude)
    return ds @ np.linalg.inv(de)


def isotropic(c: np.ndarray) -> tuple[float | None, float | None, float]:
    """(B, G, C11) of a 2x2 (xx, yy) stiffness block; (None, None, C11) on a line."""
    if c.shape == (1, 1):
        return None, None, float(c[0, 0])
    b = 0.25 * (c[0, 0] + c[1, 1] + c[0, 1] + c[1, 0])
    g = 0.25 * (c[0, 0] + c[1, 1] - c[0, 1] - c[1, 0])
    return float(b), float(g), float(c[0, 0])


MODULI_KEYS = (
    "bulk_modulus", "shear_modulus", "c_longitudinal", "c_longitudinal_xx",
    "longitudinal_modulus", "isotropy_error", "bulk_modulus_affine", "shear_modulus_affine",
    "bulk_modulus_box", "shear_modulus_box", "longitudinal_modulus_box", "density_bulk",
    "density_bulk_all", "c_longitudinal_all_mass", "moduli_solve_residual",
    "moduli_contact_changes", "moduli_shear_coupling", "moduli_nonaffine_rms",
    "moduli_bulk_area_ratio", "hessian_negative_modes",
)


def contact_excess(net: Network, box_dof: int) -> dict:
    """Contacts of the network (wall contacts included) against the isostatic count."""
    n_nr = net.system.n
    if n_nr == 0:  # nothing rigid (e.g. a crystal of just-touching grains)
        return {"isostatic_contacts": None, "excess_contacts": None,
                "excess_contact_number": None}
    n_c = len(contact_keys(net.system))
    n_iso = isostatic_contacts(n_nr, box_dof, net.one_dimensional)
    return {"isostatic_contacts": n_iso, "excess_contacts": n_c - n_iso,
            # Z - Z_iso with Z = 2 N_c / N_nr, the usual per-grain measure
            "excess_contact_number": 2.0 * (n_c - n_iso) / n_nr}


def elastic_constants(net: Network, ref: Reference, resp: Response,
                      amplitude: float) -> dict:
    """The moduli and sound speed from a measured response (see the module doc)."""
    one_d = net.one_dimensional
    applied = np.array([[exx, eyy, 0.0] for exx, eyy in loadings(amplitude, one_d)])
    b, g, c11 = isotropic(stiffness(resp.bulk, resp.strain, amplitude))
    b_aff, g_aff, _ = isotropic(stiffness(resp.affine_bulk, applied, amplitude))
    b_box, g_box, c11_box = isotropic(stiffness(resp.box, applied, amplitude))
    c_mod = c11 if one_d else b + g
    return {
        "bulk_modulus": b, "shear_modulus": g,
        "c_longitudinal": math.sqrt(max(c_mod, 0.0) / ref.rho),
        # the piston compresses along x: in a finite (not quite isotropic) packing
        # its wave speed is set by C11 itself
        "c_longitudinal_xx": math.sqrt(max(c11, 0.0) / ref.rho),
        "longitudinal_modulus": c11,
        "isotropy_error": None if one_d else c11 / (b + g) - 1.0,
        "bulk_modulus_affine": b_aff, "shear_modulus_affine": g_aff,
        "bulk_modulus_box": b_box, "shear_modulus_box": g_box,
        "longitudinal_modulus_box": c11_box,
        "density_bulk": ref.rho, "density_bulk_all": ref.rho_all,
        "c_longitudinal_all_mass": math.sqrt(max(c_mod, 0.0) / ref.rho_all),
        "moduli_solve_residual": resp.residual,
        "moduli_contact_changes": resp.changed,
        "moduli_shear_coupling": float(np.abs(2.0 * resp.strain[:, 2]).max() / amplitude),
        "moduli_nonaffine_rms": resp.nonaffine,
        "moduli_bulk_area_ratio": ref.area / ref.strip,
    }


def measure(system: System, delta0: float, box_dof: int = 2, one_dimensional: bool = False,
            log=None) -> dict:
    """Moduli, c_longitudinal and the contact excess of a static packing.

    delta0: the packing's mean overlap (sets the strain amplitude) [d];
    box_dof: box lengths the packing was balanced against (2: Lx and Ly);
    one_dimensional: a chain (on its line; B and G are then None).
    Returns the diagnostics of :data:`MODULI_KEYS` plus ``excess_contacts``,
    ``isostatic_contacts``, ``excess_contact_number``, ``moduli_strain``,
    ``moduli_bulk_grains``, ``moduli_bulk_margin`` and ``moduli_measured``
    (False, with None moduli and a logged reason, when they could not be
    measured or would be wrong).
    """
    log = log or (lambda msg: None)
    net = network(system, one_dimensional)
    out = contact_excess(net, box_dof)
    out.update(dict.fromkeys(MODULI_KEYS), moduli_measured=False)
    amplitude = STRAIN_PER_OVERLAP * delta0
    out.update(moduli_strain=amplitude, moduli_bulk_grains=int(net.bulk.sum()),
               moduli_bulk_margin=net.margin)
    if delta0 <= 0.0 or net.system.n == 0:
        # no precompression: the linear stiffness of every contact vanishes
        out.update(bulk_modulus=None if one_dimensional else 0.0,
                   shear_modulus=None if one_dimensional else 0.0, c_longitudinal=0.0,
                   c_longitudinal_xx=0.0,
                   longitudinal_modulus=0.0, moduli_measured=True)
        return out
    if system.n > MAX_GRAINS:
        log(f"moduli skipped: N = {system.n} > {MAX_GRAINS} (sparse LU memory)")
        return out
    if out["moduli_bulk_grains"] < 2:
        log("moduli skipped: fewer than two network grains in the bulk")
        return out
    ref = reference(net, system)
    try:
        relaxer = LinearRelaxer(hessian(net.system), free_dofs(net.system.n, one_dimensional))
    except RuntimeError as exc:  # SuperLU: an exactly singular pivot (a floppy mode)
        log(f"moduli not reported: the network Hessian is singular ({exc})")
        return out
    negative = relaxer.negative_modes()
    resp = respond(net, ref, relaxer, loadings(amplitude, one_dimensional))
    out["hessian_negative_modes"] = negative
    if resp.residual > SOLVE_TOL or negative > 0 or np.any(resp.energy <= 0.0):
        log(f"moduli not reported: linear solve residual {resp.residual:.2e} "
            f"(tolerance {SOLVE_TOL:.0e}), {negative} negative Hessian modes, "
            f"min F.u = {resp.energy.min():.3g} (the network is not a stable minimum)")
        return out
    out.update(elastic_constants(net, ref, resp, amplitude), moduli_measured=True,
               hessian_negative_modes=negative)
    if resp.changed:
        # a pair that opens or closes within the strain has an overlap below
        # amplitude d, so its force increment is at most (amplitude / delta0)^(alpha-2)
        # of a typical contact's: this bounds the relative effect on the moduli
        alpha = system.law.alpha
        bound = resp.changed / max(out["excess_contacts"] + out["isostatic_contacts"], 1) * (
            STRAIN_PER_OVERLAP ** (alpha - 2.0) if alpha > 2.0 else 1.0)
        log(f"moduli: {resp.changed} near-touching contacts opened or closed under the "
            f"strain {amplitude:.2e}; their effect on the moduli is below {bound:.1e}")
    return out
