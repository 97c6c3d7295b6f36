"""Elastic moduli of packings: closed forms, finite differences, FIRE, and the counts.

References, each independent of the code under test:
* the triangular lattice's elastic constants, derived below by hand;
* the chain's sound speed a sqrt(k/m);
* finite differences of the forces (System.compute_forces) for the Hessian;
* FIRE (md.fire.minimize at fixed box) for the non-affine relaxation;
* contacts counted from the naive pair distances for the isostatic excess.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.fire import FireParams, minimize
from granshock_cli.md.law_scales import time_unit
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import build, moduli
from granshock_cli.scenes.hessian import wall_stiffness
from granshock_cli.scenes.packing import masses
from granshock_cli.summary import PACK_KEYS
from tests.conftest import pack_config


def ordered(kind, delta0, n):
    return build(pack_config(scene__kind=kind, scene__polydispersity=0.0,
                             scene__n_particles=n, target__delta0=delta0))


def triangular_lattice(delta0, alpha=2.5):
    """(B, G, C11, rho) of the monodisperse triangular lattice, Hertz, spacing a.

    Bonds b of one cell (3, at 60 degrees), unit normals n, f = eps delta^(alpha-1),
    k = (alpha - 1) eps delta^(alpha - 2), cell area A = sqrt(3)/2 a^2. The Cauchy
    stress (compression positive) sigma = (f a / A) sum_b n n under a strain e
    changes by the bond stiffness, the rotation of the bonds under the tension f
    and the change of area:
      d sigma_ab = -(k a^2/A) sum n_a n_b n_c n_d e_cd
                   + (f a/A) sum [(e n)_a n_b + n_a (e n)_b - n_a n_b (n e n)]
                   - sigma_ab tr e,
    with sum n n = 3/2 I and sum nnnn = 3/8 (dd + dd + dd). So, tension positive,
    d T = lambda tr(e) I + 2 mu e with K = k a^2/A = 2k/sqrt(3), F = f a/A and
    lambda = 3K/8 + 15F/8, mu = 3K/8 - 9F/8, P = 3F/2 = sqrt(3) f / a:
      B = sqrt(3) k/2 + P/2,  G = sqrt(3) k/4 - 3P/4,  C11 = B + G = 3 sqrt(3) k/4 - P/4.
    The long-wave dynamical matrix gives the same rho c^2 = C11 (K 9/8 - F 3/8).
    """
    eps = 4.0 / 3.0 * math.sqrt(0.25)  # hertz, R_ij = 1/4
    a = 1.0 - delta0
    k = (alpha - 1.0) * eps * delta0 ** (alpha - 2.0)
    p = math.sqrt(3.0) * eps * delta0 ** (alpha - 1.0) / a
    rho = math.pi * 0.25 / (math.sqrt(3.0) / 2.0 * a * a)
    s3 = math.sqrt(3.0)
    return s3 * k / 2 + p / 2, s3 * k / 4 - 3 * p / 4, 3 * s3 * k / 4 - p / 4, rho, k


@pytest.mark.parametrize("delta0", [1e-3, 1e-2])
def test_hexagonal_crystal_has_the_triangular_lattice_constants(delta0):
    b, g, c11, rho, k = triangular_lattice(delta0)
    d = ordered("hexagonal", delta0, 800).diagnostics
    # Central differences at a strain of 2e-3 delta0: truncation ~ (2e-3)^2 of
    # the relative nonlinearity, measured 1.6e-7; 1e-5 leaves room for rounding.
    assert d["bulk_modulus"] == pytest.approx(b, rel=1e-5)
    assert d["shear_modulus"] == pytest.approx(g, rel=1e-5)
    assert d["longitudinal_modulus"] == pytest.approx(c11, rel=1e-5)
    assert d["c_longitudinal"] == pytest.approx(math.sqrt(c11 / rho), rel=1e-5)
    assert d["density_bulk"] == pytest.approx(rho, rel=1e-9)  # area from the wall force
    # the pre-stress terms are resolved: without them G would be off by 3P / (sqrt(3) k)
    g_springs = math.sqrt(3.0) * k / 4
    assert abs(g_springs / g - 1.0) > 100 * 1e-5
    assert abs(d["isotropy_error"]) < 1e-5


def test_crystal_bulk_has_no_non_affine_relaxation():
    """Every lattice site is a centre of inversion, so the bulk of the crystal
    deforms affinely: the relaxed bulk moduli equal the affine ones, and the
    bulk displacements are exactly a linear field. The walls do relax (their
    contact is not a lattice bond): the whole-box moduli differ at O(1/nx)."""
    d = ordered("hexagonal", 1e-3, 800).diagnostics
    assert d["bulk_modulus_affine"] == pytest.approx(d["bulk_modulus"], rel=1e-6)
    assert d["shear_modulus_affine"] == pytest.approx(d["shear_modulus"], rel=1e-6)
    assert d["moduli_nonaffine_rms"] < 1e-6  # [d per unit strain]; disordered: ~7
    assert d["moduli_shear_coupling"] < 1e-9
    assert abs(d["longitudinal_modulus_box"] / d["longitudinal_modulus"] - 1.0) > 1e-3


@pytest.mark.parametrize("delta0", [1e-3, 1e-2])
def test_chain_sound_speed_is_a_sqrt_k_over_m(delta0):
    p = ordered("chain", delta0, 200)
    d = p.diagnostics
    eps = 4.0 / 3.0 * math.sqrt(0.25)
    k = 1.5 * eps * delta0**0.5
    a = 1.0 - delta0
    assert d["c_longitudinal"] == pytest.approx(a * math.sqrt(k / p.mass[0]), rel=1e-5)
    assert d["longitudinal_modulus"] == pytest.approx(k * a, rel=1e-5)  # a force on a line
    assert d["bulk_modulus"] is None and d["shear_modulus"] is None
    assert d["excess_contacts"] == 0  # N + 1 contacts, N degrees of freedom + the length


def test_sonic_vacuum_has_no_linear_stiffness():
    d = ordered("hexagonal", 0.0, 200).diagnostics
    assert d["bulk_modulus"] == 0.0 and d["shear_modulus"] == 0.0
    assert d["c_longitudinal"] == 0.0 and d["moduli_measured"]


def test_hessian_equals_finite_differences_of_the_forces(jammed):
    """Every column of the sparse Hessian against -dF/dx by central differences
    of System.compute_forces (walls included). Step 1e-8 d: truncation
    (h / delta_min)^2 ~ 1e-7 at the smallest network overlap 3e-5 d, rounding
    ~ 1e-16 L k / h ~ 1e-7 of k."""
    s = moduli.network(jammed.system()).system
    h_exact = moduli.hessian(s).toarray()
    n = s.n
    h_fd = np.zeros((2 * n, 2 * n))
    step = 1e-8
    for dof in range(2 * n):
        i, a = divmod(dof, 2)
        cols = []
        for sign in (1.0, -1.0):
            s.pos[i, a] += sign * step
            s.compute_forces(stats=False)
            cols.append(s.force.ravel().copy())
            s.pos[i, a] -= sign * step
        h_fd[:, dof] = -(cols[0] - cols[1]) / (2 * step)
    scale = np.abs(h_exact).max()
    assert np.abs(h_fd - h_exact).max() < 1e-5 * scale
    assert np.abs(h_exact - h_exact.T).max() < 1e-14 * scale
    # the walls enter the xx entries of the grains that touch them
    # (counted naively on the network; the packing's count includes rattlers)
    walls, _ = wall_stiffness(s)
    x = s.pos[:, 0]
    naive = np.count_nonzero(s.radius > x - s.box.x_lo) + np.count_nonzero(
        s.radius > s.box.x_hi - x)
    assert len(walls) == naive > 0


def test_zero_modes_uniform_y_translation_only(jammed):
    s = moduli.network(jammed.system()).system
    h = moduli.hessian(s)
    ty = np.tile([0.0, 1.0], s.n)
    tx = np.tile([1.0, 0.0], s.n)
    scale = abs(h).max()
    assert np.abs(h @ ty).max() < 1e-14 * scale  # periodic y: free
    assert np.abs(h @ tx).max() > 1e-3 * scale  # the walls hold x
    relaxer = moduli.LinearRelaxer(h, moduli.free_dofs(s.n, False))
    assert relaxer.negative_modes() == 0  # a stable minimum
    # pinning another grain's y moves the solution by a uniform y shift only
    dofs = np.arange(2 * s.n)
    other = moduli.LinearRelaxer(h, dofs[dofs != 2 * (s.n // 2) + 1])
    st = moduli.strained(s, 2e-6, 0.0)
    st.compute_forces(stats=False)
    u1, _ = relaxer.solve(st.force[None].copy())
    u2, _ = other.solve(st.force[None].copy())
    shift = u2[0] - u1[0]
    assert np.abs(shift[:, 0]).max() < 1e-9 * np.abs(u1).max()
    assert np.ptp(shift[:, 1]) < 1e-9 * np.abs(u1).max()


def test_newton_relaxation_agrees_with_fire(jammed):
    """The one-step linear relaxation against FIRE at fixed box from the same
    affine states; the same stress and strain estimators read both. FIRE stops
    at force_tol x <f>, and the difference scales with it (measured: 2.5e-5 of
    max |C| at 1e-8, 2.5e-6 at 1e-9, 5e-7 at 1e-10)."""
    system = jammed.system()
    delta0 = jammed.diagnostics["delta0"]
    amp = moduli.STRAIN_PER_OVERLAP * delta0
    net = moduli.network(system)
    ref = moduli.reference(net, system)
    states = moduli.loadings(amp, False)
    relaxer = moduli.LinearRelaxer(moduli.hessian(net.system), moduli.free_dofs(net.system.n,
                                                                                False))
    newton = moduli.respond(net, ref, relaxer, states)
    fire = []
    for exx, eyy in states:
        s = moduli.strained(net.system, exx, eyy)
        start = s.pos.copy()
        res = minimize(s, FireParams(force_tol=1e-8), time_unit(jammed.law, delta0))
        assert res.converged
        u = s.pos - start
        u[:, 1] -= s.box.ly * np.round(u[:, 1] / s.box.ly)  # FIRE wraps y at list builds
        fire.append(moduli.relaxed_state(net, ref, s, exx, eyy, u))
    c_newton = moduli.stiffness(newton.bulk, newton.strain, amp)
    c_fire = moduli.stiffness(np.array([f.bulk for f in fire]),
                              np.array([f.strain for f in fire]), amp)
    assert np.abs(c_fire - c_newton).max() < 2e-4 * np.abs(c_newton).max()
    b_n, g_n, _ = moduli.isotropic(c_newton)
    b_f, g_f, _ = moduli.isotropic(c_fire)
    assert b_f == pytest.approx(b_n, rel=2e-4)
    assert g_f == pytest.approx(g_n, rel=2e-3)  # G is 80 times smaller than B here


def test_relaxation_softens_the_disordered_packing(jammed):
    """Near jamming the affine (unrelaxed) shear modulus is of the order of the
    contact stiffness, while the relaxed one vanishes with Z - Z_iso: the affine
    estimate is too large by far (x 47 on this packing), and B too (x 1.17)."""
    d = moduli.measure(jammed.system(), jammed.diagnostics["delta0"])
    assert d["shear_modulus_affine"] > 10.0 * d["shear_modulus"] > 0.0
    assert d["bulk_modulus_affine"] > 1.05 * d["bulk_modulus"] > 0.0
    assert d["shear_modulus"] / d["bulk_modulus"] < 0.1
    assert d["moduli_contact_changes"] == 0 and d["hessian_negative_modes"] == 0
    assert d["moduli_solve_residual"] < moduli.SOLVE_TOL


def test_excess_contacts_counted_by_hand(jammed):
    """Network contacts from the naive pair distances and wall overlaps, against
    N_iso = 2 N_nr - 1 + 2 (y translation removed; Lx and Ly balanced)."""
    p = jammed
    d = moduli.measure(p.system(), p.diagnostics["delta0"])
    keep = np.ones(p.n, bool)
    keep[np.flatnonzero(moduli.network(p.system()).rattler)] = False
    pos, r = p.pos[keep], p.radius[keep]
    dd = pos[:, None] - pos[None]
    dd[..., 1] -= p.box.ly * np.round(dd[..., 1] / p.box.ly)
    touch = np.hypot(dd[..., 0], dd[..., 1]) < r[:, None] + r[None]
    n_pairs = np.triu(touch, 1).sum()
    n_walls = (pos[:, 0] < r).sum() + (pos[:, 0] > p.box.x_hi - r).sum()
    n_iso = 2 * keep.sum() - 1 + 2
    assert d["isostatic_contacts"] == n_iso
    assert d["excess_contacts"] == n_pairs + n_walls - n_iso
    # a packing stable against both box lengths has at least the isostatic count
    assert d["excess_contacts"] >= 0
    # the crystal: 3N contacts (bonds plus wall contacts) against 2N + 1
    c = ordered("hexagonal", 1e-3, 200)
    assert c.diagnostics["excess_contacts"] == 3 * c.n - (2 * c.n + 1)


def square_lattice(delta0=1e-3, nx=8, ny=6):
    """A compressed square lattice: 4 contacts per grain, but under pressure the
    tension term makes its shear modes unstable (negative Hessian eigenvalues)."""
    a = 1.0 - delta0
    law = ContactLaw()
    dw = 2.0 ** (-1.0 / 3.0) * delta0  # wall eps is sqrt(2) x the pair's: equal force
    x = 0.5 - dw + a * np.arange(nx)
    pos = np.array([[xi, (j + 0.5) * a] for xi in x for j in range(ny)])
    radius = np.full(len(pos), 0.5)
    box = Box(0.0, x[-1] + 0.5 - dw, ny * a)
    return System(pos, np.zeros_like(pos), radius, masses(radius, "disk"), box, law)


def test_an_unstable_network_reports_no_moduli():
    notes = []
    d = moduli.measure(square_lattice(), 1e-3, log=notes.append)
    assert d["hessian_negative_modes"] > 0
    assert d["bulk_modulus"] is None and d["c_longitudinal"] is None
    assert not d["moduli_measured"] and "negative" in notes[0]


def test_large_packings_are_skipped_with_a_note(jammed, monkeypatch):
    monkeypatch.setattr(moduli, "MAX_GRAINS", {2: 100, 3: 100})
    notes = []
    d = moduli.measure(jammed.system(), 1e-3, log=notes.append)
    assert d["shear_modulus"] is None and not d["moduli_measured"]
    assert d["excess_contacts"] is not None  # the counts cost nothing
    assert "skipped" in notes[0]


def test_every_key_has_a_unit_and_the_public_ones_are_in_the_summary(jammed):
    d = moduli.measure(jammed.system(), jammed.diagnostics["delta0"])
    assert set(d) <= set(storage.UNITS)
    assert PACK_KEYS[-4:] == ("bulk_modulus", "shear_modulus", "c_longitudinal",
                              "excess_contacts")
