"""Coarse-grained fields (analysis/coarse.py) against a brute-force reference, exact
integral identities, a crystal's closed-form stress and the continuity equation of a
real step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.coarse import LUCY_CUTOFF, cg_profiles, lucy, lucy_cdf
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.contact_table import WALL_HI, WALL_LO, contact_table
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.system import Box, System
from tests import naive
from tests.conftest import random_system


def simpson(y, x):
    """Composite Simpson on an odd number of equal steps."""
    h = x[1] - x[0]
    return h / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum())


def state(seed=0, n=120, lx=12.0, ly=8.0):
    """Random overlapping disks touching both walls, velocities ~1e-3, the list built."""
    s = random_system(n=n, seed=seed, lx=lx, ly=ly, overlap_scale=1.15)
    grain, _ = s.grain_observables()
    return s, grain


def fields(s, x, width, u_lo=0.0):
    return cg_profiles(x, s.pos, s.vel, s.mass, contact_table(s), s.box.ly, s.box.x_lo,
                       s.box.x_hi, u_lo, width)


def test_lucy_kernel_is_normalised_with_standard_deviation_w():
    """int psi = 1, int t^2 psi = w^2 with cutoff c = w sqrt(21/2), and Phi' = psi:
    Simpson on 20001 points of a C2 piecewise quartic is exact to ~1e-15 here."""
    w = 0.7
    c = w * LUCY_CUTOFF
    t = np.linspace(-c, c, 20001)
    psi = np.array([lucy(v, c) for v in t])
    assert simpson(psi, t) == pytest.approx(1.0, abs=1e-12)
    assert math.sqrt(simpson(t * t * psi, t)) == pytest.approx(w, rel=1e-12)
    cdf = np.array([lucy_cdf(v, c) for v in t])
    for k in (2000, 10000, 15000):
        assert cdf[k] == pytest.approx(simpson(psi[: k + 1], t[: k + 1]), abs=1e-12)
    assert lucy_cdf(-2 * c, c) == 0.0 and lucy_cdf(2 * c, c) == 1.0


def test_contact_table_is_the_naive_contacts():
    """Every contact, grain-grain and wall, with its branch and force, as the O(N^2)
    reference finds them (1e-12), and sum f_x r_x is the recorded virial W_xx."""
    s, grain = state()
    table = contact_table(s)
    ref = naive.contacts(s.pos, s.radius, s.box.ly, s.box.x_lo, s.box.x_hi, 2.5, "hertz")
    assert len(table) == len(ref)
    assert {WALL_LO, WALL_HI} <= set(table[:, 1].astype(int))
    ours = {(int(r[0]), int(r[1])): r[2:] for r in table}
    for i, j, r, f in ref:
        np.testing.assert_allclose(ours[(i, j)], [*r, *f], rtol=1e-12, atol=1e-15)
    assert np.sum(table[:, 4] * table[:, 2]) == pytest.approx(grain[:, 1].sum(), rel=1e-12)


@pytest.mark.parametrize("width", [0.25, 1.0])
def test_cg_fields_match_the_brute_force_reference(width):
    """Density, momentum, kinetic and contact stresses at 61 points across the box,
    mirror images at both walls, against tests/naive.py (grains x points, line
    integrals by Simpson on 801 points): agreement to 1e-8 of each field's largest
    value (Simpson's error on a C2 piecewise quartic with 800 steps of a branch
    ~1 d long against a cutoff >= 0.8 d: ~(1/800)^4 c^-4, below 1e-10)."""
    s, _ = state(n=60, lx=8.0, ly=6.0)
    s.vel[:, 0] += 2e-3  # a mean flow, so the kinetic stress subtracts rho u^2
    x = np.linspace(s.box.x_lo - 0.5, s.box.x_hi + 0.5, 61)
    ours = fields(s, x, width, u_lo=2e-3)
    ref = naive.coarse_grained(x, s.pos, s.vel, s.mass, naive.contacts(
        s.pos, s.radius, s.box.ly, s.box.x_lo, s.box.x_hi, 2.5, "hertz"), s.box.ly,
        s.box.x_lo, s.box.x_hi, 2e-3, width * LUCY_CUTOFF, n_line=801)
    for name, key in (("cg_density", "rho"), ("cg_momentum_x", "p_x"),
                      ("cg_kinetic_xx", "k_xx"), ("cg_sigma_xx", "s_xx"),
                      ("cg_sigma_yy", "s_yy"), ("cg_sigma_xy", "s_xy")):
        scale = np.abs(ref[key]).max()
        assert scale > 0, name
        np.testing.assert_allclose(ours[name], ref[key], rtol=0, atol=1e-8 * scale,
                                   err_msg=name)
    assert np.all(ours["cg_density"][(x < s.box.x_lo) | (x > s.box.x_hi)] == 0.0)


def test_exact_integrals_over_the_box():
    """With the kernels mirrored at the walls no mass leaks out: int rho dx over the box
    is M / ly, and int sigma_xx dx, int sigma_yy dx are the total contact virials
    W_xx / ly, W_yy / ly (grain-grain and wall contacts), to 1e-12 (Simpson on 24001
    points). Grains touch both walls here, so a kernel without images loses ~5 % of
    the mass within a cutoff of each wall."""
    s, grain = state()
    x = np.linspace(s.box.x_lo, s.box.x_hi, 24001)
    f = fields(s, x, 0.5)
    ly = s.box.ly
    assert simpson(f["cg_density"], x) * ly == pytest.approx(s.mass.sum(), rel=1e-12)
    assert simpson(f["cg_sigma_xx"], x) * ly == pytest.approx(grain[:, 1].sum(), rel=1e-12)
    assert simpson(f["cg_sigma_yy"], x) * ly == pytest.approx(grain[:, 2].sum(), rel=1e-12)
    # without the images the wall layers' mass leaks out
    c = 0.5 * LUCY_CUTOFF
    plain = sum(simpson(naive.lucy(x - a, c), x) * m for a, m in zip(s.pos[:, 0], s.mass,
                                                                     strict=True))
    assert plain < 0.99 * s.mass.sum()


def test_a_compressed_square_crystal_has_its_closed_form_stress():
    """A square lattice of spacing a = 0.99 (overlap delta = 0.01, constant law eps = 1,
    force f = delta^(3/2)) between walls that carry the same force: sigma_xx = f/a at
    every point of the box, walls included (the x contacts chain from wall to wall, so
    the line integrals sum to int psi_m = 1), to 1e-12; a uniform velocity has no
    kinetic stress (round-off) farther than a cutoff from the walls (nearer, the
    images' mirrored velocity is a real fluctuation: the walls are at rest); the
    density averages to m/a^2 within 0.2 % (the kernel's ripple on the lattice)."""
    a, r, rows, cols = 0.99, 0.5, 6, 10
    delta = 2 * r - a
    # wall overlap delta: the constant law's wall force is then the pairs' f
    xs = (r - delta) + a * np.arange(cols)
    pos = np.array([(x, a * (k + 0.5)) for k in range(rows) for x in xs])
    vel = np.tile([3e-3, -1e-3], (len(pos), 1))
    box = Box(0.0, xs[-1] + r - delta, rows * a)
    law = ContactLaw(alpha=2.5, prefactor="constant", eps=1.0)
    s = System(pos, vel, np.full(len(pos), r), np.full(len(pos), 0.8), box, law, skin=0.1)
    s.grain_observables()
    x = np.linspace(box.x_lo, box.x_hi, 301)
    f = fields(s, x, 0.6)
    force = delta**1.5
    np.testing.assert_allclose(f["cg_sigma_xx"], force / a, rtol=1e-12)
    inner = (x > box.x_lo + 0.6 * LUCY_CUTOFF) & (x < box.x_hi - 0.6 * LUCY_CUTOFF)
    rho_u2 = f["cg_density"][inner] * 9e-6
    assert np.all(np.abs(f["cg_kinetic_xx"][inner]) < 1e-12 * rho_u2)
    np.testing.assert_allclose(f["cg_u_x"][inner], 3e-3, rtol=1e-12)
    assert f["cg_kinetic_xx"][0] > 0.5 * rho_u2[0]
    assert f["cg_density"][inner].mean() == pytest.approx(0.8 / a**2, rel=2e-3)


def continuity_residual(s, dt, x, h):
    """max |(rho(t + dt) - rho(t))/dt + (dp/dx(t) + dp/dx(t + dt))/2| / max |d rho/dt|
    over one velocity-Verlet step of a copy of ``s`` (piston at 1e-2)."""
    s = s.copy()
    vv = VelocityVerlet(s, dt, piston=Piston(s.box.x_lo, 1e-2))
    f1 = fields(s, x, 0.5, 1e-2)
    vv.run(1)
    f2 = fields(s, x, 0.5, 1e-2)

    def ddx(p):
        return (p[:-4] - 8 * p[1:-3] + 8 * p[3:-1] - p[4:]) / (12 * h)

    drho = (f2["cg_density"] - f1["cg_density"])[2:-2] / dt
    flux = 0.5 * (ddx(f1["cg_momentum_x"]) + ddx(f2["cg_momentum_x"]))
    return np.abs(drho + flux).max() / np.abs(drho).max()


def test_continuity_of_two_successive_states_of_a_real_step():
    """Two states one velocity-Verlet step apart of a real run (random disks, velocities
    ~1e-2, piston at 1e-2), at points away from the piston, dp/dx by fourth-order
    differences on a 1e-3 grid (their error ~1e-13 here): the residual of
    d rho/dt + dp/dx = 0 is the O(dt^2) of the two centred differences in time and
    nothing else: halving dt divides it by 4 (measured 4.1e-5 at dt = 0.01, ratio 4.26;
    accepted 3.5-4.5), so the CG fields conserve mass exactly in the limit. A wrong
    momentum field (images with +v, a kernel mismatch between rho and p) leaves an
    O(1) residual that does not shrink with dt."""
    s, _ = state(seed=4, n=70)
    s.vel *= 10.0
    VelocityVerlet(s, 0.01, piston=Piston(0.0, 1e-2)).run(3)
    h = 1e-3
    x = np.arange(3.0, s.box.x_hi - 0.5, h)
    coarse, fine = (continuity_residual(s, dt, x, h) for dt in (0.01, 0.005))
    print("continuity residual", coarse, fine, coarse / fine)
    assert coarse < 1e-4
    assert 3.5 < coarse / fine < 4.5


def test_cell_averages_are_the_exact_integrals_of_the_point_fields():
    """The recorder's form: fields averaged over cells (the bins, here 1 d, the first
    straddling the wall as a bin behind a moved piston does). Each cell's average is
    the integral of the point fields over its part inside the box, over its width
    (Simpson on 2001 points a cell, to 1e-10 of the field's scale), and the
    cells' mass sum_k rho_k dx ly is the total mass to round-off (1e-14)."""
    s, grain = state()
    edges = np.arange(-0.6, s.box.x_hi + 0.01, 1.0)
    edges[-1] = s.box.x_hi
    cells = cg_profiles(edges, s.pos, s.vel, s.mass, contact_table(s), s.box.ly,
                        s.box.x_lo, s.box.x_hi, 0.0, 0.4, cells=True)
    dx = np.diff(edges)
    assert np.sum(cells["cg_density"] * dx) * s.box.ly == pytest.approx(s.mass.sum(),
                                                                       rel=1e-14)
    assert np.sum(cells["cg_sigma_xx"] * dx) * s.box.ly == pytest.approx(grain[:, 1].sum(),
                                                                        rel=1e-13)
    for k in (0, 1, 5, len(dx) - 1):
        lo, hi = max(edges[k], s.box.x_lo), edges[k + 1]
        x = np.linspace(lo, hi, 2001)
        pts = fields(s, x, 0.4)
        for name in ("cg_density", "cg_momentum_x", "cg_sigma_xx", "cg_sigma_yy",
                     "cg_sigma_xy"):
            scale = np.abs(cells[name]).max()
            assert cells[name][k] == pytest.approx(simpson(pts[name], x) / dx[k],
                                                   abs=1e-10 * scale), (name, k)
