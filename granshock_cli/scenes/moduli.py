"""Elastic moduli, longitudinal sound speed and contact excess of a static packing.

Disks (a 2D System, or arrays) and spheres (arrays), D = 2 or 3, walled in x and
periodic in the D - 1 other directions (:mod:`~granshock_cli.scenes.statics`).
Small affine strains with non-affine relaxation to linear order, on the rigid
network (rattlers, grains with fewer than D + 1 contacts, removed: they carry no
load, so in linear response they do not move). The exact Hessian
(:mod:`~granshock_cli.scenes.hessian`) has D - 1 zero modes, the uniform
translations along the periods, removed by pinning the periodic coordinates of
one grain; a chain is treated on its line (x only). Uniaxial strains e_xx, e_yy
(, e_zz) of either sign (a box walled in x cannot take a shear strain), of
amplitude ``STRAIN_PER_OVERLAP`` x delta0 (overlaps change by 0.2 %: the few
near-touching pairs that open or close are counted and their effect bounded), are
each relaxed by one Newton step on the unstrained Hessian (one sparse LU for
all); central differences cancel that step's O(strain^2) error. Stresses and
strains are the bulk's, more than ``BULK_MARGIN`` from either wall, whose layers
are ordered and strain differently; the whole-box values (``*_box``) and the
unrelaxed ones (``*_affine``) are reported beside them.

From the D x D diagonal stiffness block C (tension positive), the nearest
isotropic medium's C_ii = lambda + 2 mu, C_ij = lambda (theory.elastic): in 2D B =
(C11 + C22 + C12 + C21)/4, G = (C11 + C22 - C12 - C21)/4; in 3D B = sum C_ij / 9,
G = (sum C_ii - sum_(i != j) C_ij / 2) / 6. ``longitudinal_modulus`` = C11,
``isotropy_error`` = C11 / M - 1 with M = B + 2 (D - 1) / D G (B + G for disks,
B + 4G/3 for spheres); Cauchy-stress responses, so they hold the pre-stress terms
(relative order delta0). ``c_longitudinal`` = sqrt(M / rho), rho the network's
bulk mass per area (disks) or volume (spheres) (a linear wave leaves rattlers at
rest). The precision of disordered moduli is that of the bulk estimator, not of
the solve (docs/packing.md). Isostatic count (frictionless grains,
theory.jamming): N_iso = D N_nr - (D - 1) + max(n_box, 1): the degrees of freedom
of the non-rattlers less the zero modes, one self-stress for a positive pressure,
and one equation per box length the packing is balanced against (n_box = 2 for
the disordered protocol); a chain has N + 1.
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

from granshock_cli.md.system import System
from granshock_cli.scenes.packing import find_rattlers
from granshock_cli.scenes.statics import ArrayGrains, DiskGrains, as_grains
from granshock_cli.theory.elastic import isotropic_moduli, longitudinal_modulus
from granshock_cli.theory.jamming import isostatic_contact_count

STRAIN_PER_OVERLAP = 2e-3  # applied strain / delta0: overlaps change by 0.2 %
BULK_MARGIN = 5.0  # [d] grains closer than this to a wall are not "bulk" (wall layering)
SOLVE_TOL = 1e-8  # relative residual |H u - F| / |F| the linear solve must reach
# Beyond this many grains the moduli are skipped, with a note, rather than risk a
# shared machine's memory (benchmarks/NOTES.md): the sparse LU took 2.8 GB at
# 4 x 10^5 disks, and for spheres it fills far more and grows as N^1.9: 0.73 GB at
# 2 x 10^4, 16.3 GB (and 412 s) at 10^5, so about 4 GB at 5 x 10^4.
MAX_GRAINS = {2: 400_000, 3: 50_000}


@dataclass(frozen=True)
class Network:
    """The rigid part of a packing and its bulk region.

    grains: the non-rattlers as grains of their own (same box and law; see
    :mod:`~granshock_cli.scenes.statics`). rattler ((N,) bool): which grains of the
    packing were removed. bulk ((n_nr,) bool): network grains with centres in
    [x_lo + margin, x_hi - margin). margin: the bulk margin used [d].
    one_dimensional: a chain (x only).
    """

    grains: DiskGrains | ArrayGrains
    rattler: np.ndarray
    bulk: np.ndarray
    margin: float
    one_dimensional: bool

    @property
    def system(self) -> System:
        """The network as a 2D System (disks and chains only)."""
        return self.grains.system


def network(system, one_dimensional: bool = False, margin: float = BULK_MARGIN) -> Network:
    """The non-rattler network of ``system`` (a 2D System, or grains of
    :mod:`~granshock_cli.scenes.statics`) and its bulk grains. A grain needs
    D + 1 contacts to be held (2 on a line)."""
    g = as_grains(system)
    i, j = g.pairs()
    walls = g.observe().wall_contacts.astype(np.int64)
    rattler = find_rattlers(g.n, i, j, walls, 2 if one_dimensional else g.dim + 1)
    net = g.subset(~rattler)
    margin = min(margin, 0.25 * g.lx)  # a small box keeps half its length as bulk
    x = net.pos[:, 0]
    bulk = (x >= g.walls[0] + margin) & (x < g.walls[1] - margin)
    return Network(net, rattler, bulk, float(margin), one_dimensional)


def hessian(system: System) -> sp.csr_matrix:
    """The (2N, 2N) Hessian of the contact energy at ``system.pos`` (DOF 2i + a).

    Exact for U = eps / alpha delta^alpha: per contact the 2x2 block
    K = k n n^T - (f / r)(1 - n n^T) enters +K on (i, i), (j, j) and -K on
    (i, j), (j, i); wall contacts add k_w on (x_i, x_i). Assembled by
    :func:`granshock_cli.scenes.hessian.assemble`. Units [E* d] (force per length).
    """
    return DiskGrains(system).hessian()


def free_dofs(n: int, one_dimensional: bool, dim: int = 2) -> np.ndarray:
    """Degrees of freedom kept in the solve: x only on a line; else all but the
    periodic coordinates of grain 0 (y, and z in 3D: pinned, which removes the
    uniform translations along the periods)."""
    if one_dimensional:
        return np.arange(0, 2 * n, 2)
    dofs = np.arange(dim * n)
    return dofs[dofs != 1] if dim == 2 else dofs[(dofs == 0) | (dofs >= dim)]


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
    """A 2D ``system`` under the affine strain diag(exx, eyy) about (x_lo, 0), box
    included (see :class:`~granshock_cli.scenes.statics.DiskGrains`)."""
    return DiskGrains(system).strained((exx, eyy)).system


def isostatic_contacts(n_nonrattlers: int, box_dof: int, one_dimensional: bool,
                       dim: int = 2) -> int:
    """N_iso = D N_nr - (D - 1) + max(box_dof, 1) (theory.jamming), N_nr + max(box_dof, 1)
    on a line; see the module doc."""
    if one_dimensional:
        return n_nonrattlers + max(box_dof, 1)
    return isostatic_contact_count(n_nonrattlers, dim, box_dof)


def contact_keys(grains) -> np.ndarray:
    """A sorted integer key per contact (pairs i < j, then left and right wall)."""
    g = as_grains(grains)
    n = g.n
    i, j = g.pairs()
    x = g.pos[:, 0]
    left = np.flatnonzero(g.radius > x - g.walls[0])
    right = np.flatnonzero(g.radius > g.walls[1] - x)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    return np.sort(np.concatenate([lo * n + hi, n * n + left, n * n + n + right]))


def slope(x: np.ndarray, u: np.ndarray) -> float:
    """Least-squares slope du/dx."""
    xc = x - x.mean()
    return float(xc @ (u - u.mean()) / (xc @ xc))


@dataclass(frozen=True)
class Reference:
    """The unstrained network: bulk volume and densities.

    area: the bulk grains' volume (an area for disks, a length on a line), sum of
    their W_xx over the exact sigma_xx of the walls [d^D]; strip: the geometric
    slab (x_hi - x_lo - 2 margin) times the section normal to x, for comparison;
    rho, rho_all: bulk mass density of the network, and with the rattlers in the
    slab added [rho] (mass per volume in the dimension's units).
    """

    area: float
    strip: float
    rho: float
    rho_all: float


def reference(net: Network, full) -> Reference:
    """The Reference of ``net``, a network of ``full`` (a System or grains)."""
    s = net.grains
    full = as_grains(full)
    obs = s.observe()
    per_length = 1.0 if net.one_dimensional else s.cross
    sigma_xx = 0.5 * (obs.f_left - obs.f_right) / per_length  # uniform in x when balanced
    area = float(obs.wxx[net.bulk].sum() / sigma_xx)
    strip = (s.lx - 2.0 * net.margin) * per_length
    xr = full.pos[net.rattler, 0]
    in_strip = (xr >= s.walls[0] + net.margin) & (xr < s.walls[1] - net.margin)
    m_net = float(s.mass[net.bulk].sum())
    m_rat = float(full.mass[net.rattler][in_strip].sum())
    return Reference(area, strip, m_net / area, (m_net + m_rat) / area)


def loadings(amplitude: float, one_dimensional: bool, dim: int = 2) -> list[tuple]:
    """Diagonal strains (e_xx, e_yy (, e_zz)) of the strained states, in +/- pairs:
    uniaxial x, then y (, then z)."""
    axes = [tuple(float(a == b) for b in range(dim))
            for a in range(1 if one_dimensional else dim)]
    return [tuple(sign * amplitude * ax for ax in axis) for axis in axes for sign in (1.0, -1.0)]


def strained_volume(volume: float, strain, one_dimensional: bool) -> float:
    """``volume`` under the diagonal ``strain``: its x extent only on a line."""
    out = volume * (1.0 + strain[0])
    for e in strain[1:]:
        out = out * (1.0 if one_dimensional else 1.0 + e)
    return out


def stresses(s, bulk: np.ndarray, bulk_area: float, one_dimensional: bool):
    """(bulk, box) virial stresses (diagonal, then shear columns, see
    :mod:`~granshock_cli.scenes.statics`), compression positive [E*]."""
    s = as_grains(s)
    virial = s.observe().virial
    box_area = s.lx if one_dimensional else s.volume
    return virial[bulk].sum(axis=0) / bulk_area, virial.sum(axis=0) / box_area


@dataclass
class Response:
    """Stresses and bulk strains of the strained states (one row per state).

    affine_bulk, affine_box, bulk, box ((k, D (D + 1) / 2)): stresses (diagonal,
    then shear) before and after the Newton step [E*]; strain ((k, 2 D - 1)):
    bulk strain (xx, yy (, zz), then xy (, xz)) after it; residual: largest
    relative residual of the linear solve; changed: contacts opened or closed in
    any state; energy ((k,)): F . u of each step (positive for a stable
    network); nonaffine: rms non-affine displacement of the bulk grains per
    unit strain [d].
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
    """One relaxed strained state: bulk and box stress [E*], bulk strain (see
    :class:`Response`), and the mean square non-affine displacement of the bulk
    grains per unit strain squared [d^2]."""

    bulk: np.ndarray
    box: np.ndarray
    strain: np.ndarray
    nonaffine_sq: float


def relaxed_state(net: Network, ref: Reference, s: System, exx: float, eyy: float,
                  u: np.ndarray) -> State:
    """:func:`state_of` a 2D System strained by diag(exx, eyy), displaced by ``u``."""
    return state_of(net, ref, DiskGrains(s), (exx, eyy), u)


def state_of(net: Network, ref: Reference, s, strain, u: np.ndarray) -> State:
    """Measure ``s``: the network strained by diag(``strain``) and then displaced by
    ``u`` ((n_nr, D), the non-affine relaxation, periodic coordinates unwrapped) [d].

    The bulk e_xx is the applied one plus the slope of u_x over the bulk grains;
    e_yy (and e_zz) the applied ones (periodicity); e_xy (and e_xz) half the
    slope of u_y (u_z) (the layers may slide along the frictionless walls).
    """
    x0 = net.grains.pos[net.bulk, 0]
    ub = u[net.bulk]
    dim = ub.shape[1]
    shear = [0.5 * slope(x0, ub[:, a]) for a in range(1, dim)]
    e = np.array([strain[0] + slope(x0, ub[:, 0]), *strain[1:], *shear])
    grad = [e[0] - strain[0], *(2.0 * e[dim + a] for a in range(dim - 1))]
    rest = ub - ub.mean(axis=0) - np.outer(x0 - x0.mean(), grad)
    norm2 = 0.0
    for v in strain:
        norm2 += v * v
    sq = float(np.mean(np.sum(rest**2, axis=1))) / max(norm2, 1e-300)
    area = strained_volume(ref.area, e[:dim], net.one_dimensional)
    b, x = stresses(s, net.bulk, area, net.one_dimensional)
    return State(b, x, e, sq)


def respond(net: Network, ref: Reference, relaxer: LinearRelaxer, states: list) -> Response:
    """Strain, relax by one Newton step, and measure every state of ``states``
    (diagonal strains, see :func:`loadings`)."""
    one_d = net.one_dimensional
    keys0 = contact_keys(net.grains)
    systems = [net.grains.strained(e) for e in states]
    forces = []
    aff_bulk, aff_box = [], []
    for s, e in zip(systems, states, strict=True):
        forces.append(s.forces())
        b, x = stresses(s, net.bulk, strained_volume(ref.area, e, one_d), one_d)
        aff_bulk.append(b)
        aff_box.append(x)
    forces = np.array(forces)
    if one_d:
        forces[:, :, 1] = 0.0
    disp, residual = relaxer.solve(forces)
    relaxed = []
    changed = 0
    for s, u, e in zip(systems, disp, states, strict=True):
        s.move(u)
        relaxed.append(state_of(net, ref, s, e, u))
        changed += len(np.setxor1d(keys0, contact_keys(s), assume_unique=True))
    energy = np.einsum("kna,kna->k", forces, disp)
    return Response(np.array(aff_bulk), np.array(aff_box), np.array([r.bulk for r in relaxed]),
                    np.array([r.box for r in relaxed]), np.array([r.strain for r in relaxed]),
                    residual, changed, energy, math.sqrt(max(r.nonaffine_sq for r in relaxed)))


def stiffness(stress: np.ndarray, strain: np.ndarray, amplitude: float) -> np.ndarray:
    """C (tension positive) from +/- pairs of states by central differences.

    stress ((2m, k)): stresses of states in +/- pairs (compression positive,
    diagonal columns first); strain ((2m, k')): their strains (the same). m = D
    (uniaxial x, then y (, then z)) gives the D x D diagonal block, m = 1 (a
    chain) C11 alone.
    """
    m = len(stress) // 2
    ds = -(stress[0::2, :m] - stress[1::2, :m]).T / (2.0 * amplitude)  # columns: loadings
    de = (strain[0::2, :m] - strain[1::2, :m]).T / (2.0 * amplitude)
    return ds @ np.linalg.inv(de)


def isotropic(c: np.ndarray) -> tuple[float | None, float | None, float]:
    """(B, G, C11) of the isotropic medium nearest a D x D diagonal stiffness block
    (theory.elastic.isotropic_moduli: in 2D B = (C11 + C22 + C12 + C21) / 4, G =
    (C11 + C22 - C12 - C21) / 4; in 3D B = sum C_ij / 9, G = (sum C_ii - sum_(i !=
    j) C_ij / 2) / 6); (None, None, C11) on a line."""
    return isotropic_moduli(c)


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
    n_nr = net.grains.n
    if n_nr == 0:  # nothing rigid (e.g. a crystal of just-touching grains)
        return {"isostatic_contacts": None, "excess_contacts": None,
                "excess_contact_number": None}
    n_c = len(contact_keys(net.grains))
    n_iso = isostatic_contacts(n_nr, box_dof, net.one_dimensional, net.grains.dim)
    return {"isostatic_contacts": n_iso, "excess_contacts": n_c - n_iso,
            # Z - Z_iso with Z = 2 N_c / N_nr, the usual per-grain measure
            "excess_contact_number": 2.0 * (n_c - n_iso) / n_nr}


def elastic_constants(net: Network, ref: Reference, resp: Response,
                      amplitude: float) -> dict:
    """The moduli and sound speed from a measured response (see the module doc)."""
    one_d = net.one_dimensional
    dim = net.grains.dim
    applied = np.array([[*e, *([0.0] * (dim - 1))] for e in loadings(amplitude, one_d, dim)])
    b, g, c11 = isotropic(stiffness(resp.bulk, resp.strain, amplitude))
    b_aff, g_aff, _ = isotropic(stiffness(resp.affine_bulk, applied, amplitude))
    b_box, g_box, c11_box = isotropic(stiffness(resp.box, applied, amplitude))
    c_mod = c11 if one_d else float(longitudinal_modulus(b, g, dim))
    return {
        "bulk_modulus": b, "shear_modulus": g,
        "c_longitudinal": math.sqrt(max(c_mod, 0.0) / ref.rho),
        # the piston compresses along x: in a finite (not quite isotropic) packing
        # its wave speed is set by C11 itself
        "c_longitudinal_xx": math.sqrt(max(c11, 0.0) / ref.rho),
        "longitudinal_modulus": c11,
        "isotropy_error": None if one_d else c11 / c_mod - 1.0,
        "bulk_modulus_affine": b_aff, "shear_modulus_affine": g_aff,
        "bulk_modulus_box": b_box, "shear_modulus_box": g_box,
        "longitudinal_modulus_box": c11_box,
        "density_bulk": ref.rho, "density_bulk_all": ref.rho_all,
        "c_longitudinal_all_mass": math.sqrt(max(c_mod, 0.0) / ref.rho_all),
        "moduli_solve_residual": resp.residual,
        "moduli_contact_changes": resp.changed,
        "moduli_shear_coupling": float(np.abs(2.0 * resp.strain[:, dim:]).max() / amplitude),
        "moduli_nonaffine_rms": resp.nonaffine,
        "moduli_bulk_area_ratio": ref.area / ref.strip,
    }


def measure(system, delta0: float, box_dof: int = 2, one_dimensional: bool = False,
            log=None) -> dict:
    """Moduli, c_longitudinal and the contact excess of a static packing.

    system: a 2D System, or grains of :mod:`~granshock_cli.scenes.statics` (spheres
    as :class:`~granshock_cli.scenes.statics.ArrayGrains`); delta0: the packing's
    mean overlap (sets the strain amplitude) [d];
    box_dof: box lengths the packing was balanced against (2: Lx and Ly);
    one_dimensional: a chain (on its line; B and G are then None).
    Returns the diagnostics of :data:`MODULI_KEYS` plus ``excess_contacts``,
    ``isostatic_contacts``, ``excess_contact_number``, ``moduli_strain``,
    ``moduli_bulk_grains``, ``moduli_bulk_margin`` and ``moduli_measured``
    (False, with None moduli and a logged reason, when they could not be
    measured or would be wrong).
    """
    log = log or (lambda msg: None)
    system = as_grains(system)
    net = network(system, one_dimensional)
    out = contact_excess(net, box_dof)
    out.update(dict.fromkeys(MODULI_KEYS), moduli_measured=False)
    amplitude = STRAIN_PER_OVERLAP * delta0
    out.update(moduli_strain=amplitude, moduli_bulk_grains=int(net.bulk.sum()),
               moduli_bulk_margin=net.margin)
    if delta0 <= 0.0 or net.grains.n == 0:
        # no precompression: the linear stiffness of every contact vanishes
        out.update(bulk_modulus=None if one_dimensional else 0.0,
                   shear_modulus=None if one_dimensional else 0.0, c_longitudinal=0.0,
                   c_longitudinal_xx=0.0,
                   longitudinal_modulus=0.0, moduli_measured=True)
        return out
    limit = MAX_GRAINS[net.grains.dim]
    if system.n > limit:
        grains = "spheres" if net.grains.dim == 3 else "disks"
        log(f"moduli skipped: N = {system.n} > {limit} {grains} (the sparse LU's memory)")
        return out
    if out["moduli_bulk_grains"] < 2:
        log("moduli skipped: fewer than two network grains in the bulk")
        return out
    ref = reference(net, system)
    try:
        relaxer = LinearRelaxer(net.grains.hessian(),
                                free_dofs(net.grains.n, one_dimensional, net.grains.dim))
    except RuntimeError as exc:  # SuperLU: an exactly singular pivot (a floppy mode)
        log(f"moduli not reported: the network Hessian is singular ({exc})")
        return out
    negative = relaxer.negative_modes()
    resp = respond(net, ref, relaxer, loadings(amplitude, one_dimensional, net.grains.dim))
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
