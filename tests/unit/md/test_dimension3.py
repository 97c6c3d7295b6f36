"""The MD layer in 3D: Hertzian spheres between flat walls in x, periodic in y and z.

The references are independent of granshock's kernels: the O(N^2) numpy model of
the LAMMPS harness (benchmarks/reference/validate_lammps3d.py ``model_forces3d``:
forces, energies, the piston force), the per-grain table and the virial written
out again below in numpy, brute-force pair lists, and the compressed fcc crystal
of lammps_ref3d (force-balanced by construction: every contact overlapped by
delta0, the walls by the overlap that balances a boundary layer).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from granshock_cli.md import neighbors
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.contact_table import contact_table
from granshock_cli.md.fire import FireParams, minimize
from granshock_cli.md.geometry import Plane, Space, period, separation
from granshock_cli.md.grain_table import (
    G_CONTACTS,
    G_ENERGY,
    G_OVERLAP,
    G_WALL_CONTACTS,
    G_WXX,
    G_WXY,
    G_WXZ,
    G_WYY,
    G_WYZ,
    G_WZZ,
    WIDTH,
    WIDTH_3D,
)
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.law_scales import time_unit
from granshock_cli.md.system import Box, System

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks" / "reference"))
from lammps_ref3d import fcc_crystal, sphere_mass
from validate_lammps3d import model_forces3d, model_verlet3d

HERTZ = ContactLaw(2.5, "hertz")
KN = 4.0 / 3.0
LX, LY, LZ = 6.0, 4.6, 4.2
# Forces agree to round-off on the scale of the largest contact force: both codes
# round delta = R_i + R_j - r to ~1e-16 d and sum at most ~20 contacts per sphere.
FORCE_RTOL = 1e-12


def random_spheres(n=160, seed=4, lx=LX, ly=LY, lz=LZ, skin=0.1):
    """Random (overlapping, not balanced) polydisperse spheres, radii 0.4-0.6, with
    spheres placed across the y and z periods and on both walls."""
    rng = np.random.default_rng(seed)
    radius = 0.5 * rng.uniform(0.8, 1.2, n)
    pos = np.column_stack([rng.uniform(0.3, lx - 0.3, n), rng.uniform(0.0, ly, n),
                           rng.uniform(0.0, lz, n)])
    # pairs across the y period, the z period and the yz corner; spheres on each wall
    pos[0] = (2.0, 0.05, 1.0)
    pos[1] = (2.1, ly - 0.3, 1.1)
    pos[2] = (4.0, 2.0, 0.1)
    pos[3] = (4.2, 2.1, lz - 0.4)
    pos[4] = (3.0, 0.1, 0.1)
    pos[5] = (3.1, ly - 0.2, lz - 0.3)
    pos[6] = (radius[6] - 0.02, 1.0, 2.0)
    pos[7] = (lx - radius[7] + 0.03, 3.0, 3.0)
    vel = rng.normal(scale=1e-3, size=(n, 3))
    return System(pos, vel, radius, sphere_mass(radius), Box(0.0, lx, ly, lz), HERTZ, skin=skin)


def naive_table(s, periods):
    """The per-grain table and the total virial (3, 3), O(N^2) in numpy: half of
    each pair's energy, r_ij (x) f_ij and overlap to each sphere, the walls' in full."""
    n = s.n
    d = s.pos[:, None, :] - s.pos[None, :, :]
    for k, length in ((1, periods[0]), (2, periods[1])):
        d[..., k] -= length * np.round(d[..., k] / length)
    r = np.sqrt((d**2).sum(-1))
    np.fill_diagonal(r, np.inf)
    rs = s.radius[:, None] + s.radius[None, :]
    delta = np.clip(rs - r, 0.0, None)
    eps = KN * np.sqrt(s.radius[:, None] * s.radius[None, :] / rs)
    fmag = eps * delta**1.5
    with np.errstate(invalid="ignore", divide="ignore"):
        fr = np.where(delta > 0, fmag / r, 0.0)  # f_ij = fr r_ij
    w = 0.5 * np.einsum("ij,ija,ijb->iab", fr, d, d)  # half of each pair to each sphere
    table = np.zeros((n, WIDTH_3D))
    table[:, G_ENERGY] = 0.5 * (eps * delta**2.5 / 2.5).sum(1)
    table[:, G_CONTACTS] = (delta > 0).sum(1)
    table[:, G_OVERLAP] = delta.sum(1)
    x = s.pos[:, 0]
    ew = KN * np.sqrt(s.radius)
    for plane, normal in ((s.box.x_lo, 1.0), (s.box.x_hi, -1.0)):
        dw = np.clip(s.radius - normal * (x - plane), 0.0, None)
        table[:, G_ENERGY] += ew * dw**2.5 / 2.5
        w[:, 0, 0] += normal * ew * dw**1.5 * (x - plane)
        table[:, G_WALL_CONTACTS] += dw > 0
    for col, (a, b) in ((G_WXX, (0, 0)), (G_WYY, (1, 1)), (G_WZZ, (2, 2)), (G_WXY, (0, 1)),
                        (G_WXZ, (0, 2)), (G_WYZ, (1, 2))):
        table[:, col] = w[:, a, b]
    return table, w.sum(0)


def test_the_geometry_parts_pick_the_dimension_and_the_images():
    """period(ly) is a Plane, period(ly, lz) a Space; the minimum image folds y and
    z by their own periods, never x; and a Plane ignores a z column."""
    assert isinstance(period(4.0), Plane) and isinstance(period(4.0, 5.0), Space)
    pos = np.array([[0.0, 0.0, 0.0], [7.0, 3.9, 0.2]])
    dx, dy, dz = separation(period(4.0, 5.0), (2.0, 0.1, 4.9), pos, 1)
    assert (dx, dy, dz) == pytest.approx((-5.0, 0.2, -0.3), abs=1e-14)
    assert separation(period(4.0), (2.0, 0.1), pos, 1) == pytest.approx((-5.0, 0.2), abs=1e-14)
    # the periods swapped: the z image is wrong, so the check above can fail
    assert separation(period(5.0, 4.0), (2.0, 0.1, 4.9), pos, 1)[2] != pytest.approx(-0.3)


def test_the_dimension_parts_compile_per_case_and_refuse_an_unknown_one():
    """The geometry and D-tuple helpers give the same answer in Python and compiled,
    for D = 2 and 3 (the closed forms |a|^2 and a . b); a D-tuple of length 4 or a
    geometry that is neither Plane nor Space is refused in both, naming the function
    and the case."""
    import numba
    from numba.core.errors import TypingError

    from granshock_cli.md.geometry import dim, dot, norm2
    norm_c = numba.njit(lambda a: norm2(a))
    for a in ((3.0, 4.0), (1.0, 2.0, 2.0)):
        assert norm2(a) == norm_c(a) == (25.0 if len(a) == 2 else 9.0)
    assert dot((1.0, 2.0, 3.0), (1.0, 1.0, 1.0)) == 6.0
    dim_c = numba.njit(lambda g: dim(g))
    assert (dim(period(4.0)), dim_c(period(4.0, 5.0))) == (2, 3)
    with pytest.raises(TypeError, match=r"norm2: no implementation for a tuple of length 4 "
                                        r"\(known: 2, 3\)"):
        norm2((1.0, 1.0, 1.0, 1.0))
    with pytest.raises(TypingError, match="norm2: no implementation for a tuple of length 4"):
        norm_c((1.0, 1.0, 1.0, 1.0))
    with pytest.raises(TypeError, match="dim: no implementation for a geometry of type tuple"):
        dim((4.0, 2.0))
    with pytest.raises(TypingError, match="dim: no implementation for a geometry of type"):
        dim_c((4.0, 2.0))


@pytest.mark.parametrize("lz", [LZ, 3.2])
def test_the_3d_list_is_every_pair_within_the_cutoff_once(lz):
    """Rows j > i, no duplicates, every pair with |r_ij| < R_i + R_j + skin under the
    minimum image in y and z: with 3 cells in z (lz = 4.2) and with one (3.2 < 3
    cutoffs of 1.3); the same pairs without the z image differ (the check sees them)."""
    s = random_spheres(n=140 if lz == LZ else 80, lz=lz)
    s.ensure_list()
    nl = s.nl
    got = [(i, int(j)) for i in range(s.n) for j in nl.index[nl.start[i]:nl.start[i + 1]]]
    assert len(got) == len(set(got)) and all(j > i for i, j in got)

    def brute(periods):
        d = s.pos[:, None, :] - s.pos[None, :, :]
        for k, length in ((1, periods[0]), (2, periods[1])):
            d[..., k] -= length * np.round(d[..., k] / length)
        cut = s.radius[:, None] + s.radius[None, :] + s.skin
        i, j = np.nonzero(np.triu(np.sqrt((d**2).sum(-1)) < cut, 1))
        return set(zip(i.tolist(), j.tolist(), strict=True))

    want = brute((LY, lz))
    assert set(got) == want
    assert brute((LY, 1e9)) != want  # pairs across the z period are in the list
    assert nl.ref_lz == lz and nl.ref_pos.shape == (s.n, 3)


def test_a_3d_list_refuses_a_period_below_two_cutoffs():
    with pytest.raises(ValueError, match="Lz"):
        random_spheres(n=20, lz=2.0).ensure_list()


@pytest.mark.parametrize("threads", [1, 2])
def test_3d_forces_and_walls_match_the_numpy_model(threads):
    """Every sphere's force, both wall forces and Newton's third law against the
    O(N^2) model, in the serial and the parallel force pass; a model that ignores
    the z image, or an exponent off by 1e-3, fails the same comparison."""
    from granshock_cli.md.jit import set_threads

    set_threads(threads)
    s = random_spheres()
    summ = s.compute_forces()
    f_ref, _, _, f_piston = model_forces3d(s.pos, s.radius, 0.0, LX, (LY, LZ))
    scale = np.abs(f_ref).max()
    err = np.abs(s.force - f_ref).max()
    assert err <= FORCE_RTOL * scale, err / scale
    no_z = model_forces3d(s.pos, s.radius, 0.0, LX, (LY, 1e9))[0]
    assert np.abs(s.force - no_z).max() > 1e3 * FORCE_RTOL * scale
    off = System(s.pos.copy(), s.vel, s.radius, s.mass, s.box, ContactLaw(2.501, "hertz"))
    off.compute_forces()
    assert np.abs(off.force - f_ref).max() > 1e3 * FORCE_RTOL * scale
    assert summ.wall_lo == pytest.approx(-f_piston, rel=1e-13)
    x, ew = s.pos[:, 0], KN * np.sqrt(s.radius)
    f_far = -(ew * np.clip(s.radius - (LX - x), 0.0, None) ** 1.5).sum()
    assert summ.wall_lo > 0.0 > summ.wall_hi  # both walls touched
    assert summ.wall_hi == pytest.approx(f_far, rel=1e-13)
    # Newton's third law: the pairs cancel, the grains' total is the walls' force
    total = s.force.sum(0)
    sum_abs = np.abs(s.force).sum()
    np.testing.assert_allclose(total, [summ.wall_lo + summ.wall_hi, 0.0, 0.0], rtol=0,
                               atol=1e-14 * sum_abs)
    s.force[9, 1] += 1e-9 * scale  # one reaction off by a part in 1e9: caught
    assert abs(s.force.sum(0)[1]) > 1e-14 * sum_abs


def test_3d_virials_and_the_per_grain_table_match_numpy():
    """The force pass's virial diagonal and the (N, WIDTH_3D) table column by column
    against numpy; the 2D table's columns are the 3D one's first; a table of the
    wrong geometry (no z image) differs."""
    s = random_spheres()
    summ = s.compute_forces()
    obs, totals = s.grain_observables()
    want, w = naive_table(s, (LY, LZ))
    assert obs.shape == (s.n, WIDTH_3D) and WIDTH_3D == WIDTH + 3
    for col in range(WIDTH_3D):
        np.testing.assert_allclose(obs[:, col], want[:, col], rtol=0,
                                   atol=FORCE_RTOL * np.abs(want[:, col]).max())
    for got, ref in ((summ.virial_xx, w[0, 0]), (summ.virial_yy, w[1, 1]),
                     (summ.virial_zz, w[2, 2])):
        assert got == pytest.approx(ref, rel=1e-12)
    assert obs[:, G_WXZ].any() and obs[:, G_WYZ].any()  # off-diagonal terms in play
    f_left, f_right, n_contacts, _, _ = totals
    assert f_left == pytest.approx(summ.wall_lo, rel=1e-14)
    assert f_right == pytest.approx(summ.wall_hi, rel=1e-14)
    assert n_contacts == int(want[:, G_CONTACTS].sum()) // 2
    wrong, _ = naive_table(s, (LY, 1e9))
    assert np.abs(obs[:, G_WZZ] - wrong[:, G_WZZ]).max() > 1e-6 * np.abs(want[:, G_WZZ]).max()


def test_a_frozen_3d_list_gives_the_tables_bits_with_its_prefactors_derived():
    """A run's records take the untouched spheres' rows from a frozen list, which
    keeps no eps_ij (48 B a sphere): the table derived from the radii has the
    bits of the full list's, and a tail 1 ulp off is seen."""
    s = random_spheres()
    s.rebuild()
    want = s.grain_observables()
    static = s.nl
    s.nl = neighbors.empty_list(s.n, s.skin, 3)
    s.rebuild(60)
    ice = neighbors.frozen(static)
    assert ice.eps.size == 0 and len(ice.index) == static.n_pairs
    got = s.grain_observables(ice)
    assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))
    assert want[0][:, G_CONTACTS].sum() > s.n  # contacts to compare
    off = neighbors.frozen(static)
    off.eps = np.nextafter(static.eps[: static.n_pairs], np.inf)
    assert not np.array_equal(s.grain_observables(off)[0], want[0])


def fcc_system(nx=4, ny=3, nz=3, delta0=1e-3):
    cfg = fcc_crystal(nx, ny, nz, delta0=delta0)
    box = Box(cfg["x_lo"], cfg["x_hi"], cfg["y_hi"] - cfg["y_lo"], cfg["z_hi"] - cfg["z_lo"])
    pos = cfg["pos"].copy()
    return System(pos, np.zeros_like(pos), cfg["radius"], cfg["mass"], box, HERTZ)


def test_a_compressed_fcc_crystal_is_static():
    """Every sphere of the uniformly compressed fcc crystal (12 contacts at delta0,
    the walls balancing the boundary layers) feels no net force, to round-off on
    the scale of one contact force F0 = eps delta0^1.5: delta0 = 1e-3 carries the
    positions' rounding (1e-16 d) as 1e-13 relative, summed over 12 contacts
    (measured: 2.2e-12 F0). One sphere moved by 1e-9 d (a force k 1e-9 ~ 1e-6 F0)
    is caught."""
    delta0 = 1e-3
    s = fcc_system(delta0=delta0)
    s.compute_forces()
    obs, _ = s.grain_observables()
    f0 = KN * math.sqrt(0.25) * delta0**1.5
    wall = obs[:, G_WALL_CONTACTS] == 1  # the two boundary layers: 8 spheres and a wall
    assert wall.sum() == 2 * 18 and np.all(obs[wall, G_CONTACTS] == 8)
    assert np.all(obs[~wall, G_CONTACTS] == 12)
    assert np.abs(s.force).max() < 1e-11 * f0
    moved = fcc_system(delta0=delta0)
    moved.pos[30, 2] += 1e-9
    moved.compute_forces()
    assert np.abs(moved.force).max() > 1e-8 * f0


def test_a_system_checks_its_arrays_against_the_box_dimension():
    """(N, 3) arrays need a 3D box, (N, 2) a 2D one; a 3D box has a volume, not an area."""
    pos, r = np.zeros((3, 3)), np.full(3, 0.5)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        System(pos, pos, r, r, Box(0.0, 5.0, 5.0), HERTZ)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        System(pos[:, :2], pos[:, :2], r, r, Box(0.0, 5.0, 5.0, 5.0), HERTZ)
    box = Box(0.0, 5.0, 4.0, 3.0)
    assert box.dim == 3 and box.volume == 60.0 and box.section == 12.0
    with pytest.raises(ValueError, match="volume"):
        _ = box.area
    flat = Box(0.0, 5.0, 4.0)
    assert flat.dim == 2 and flat.area == flat.volume == 20.0 and flat.section == 4.0


def test_needs_rebuild_counts_the_z_period_change():
    """The list is stale once 2 max|x - x_ref| + |dLy| + |dLz| reaches the skin."""
    s = random_spheres(n=60)
    s.ensure_list()
    assert not neighbors.needs_rebuild(s.nl, s.pos, LY, LZ + 0.099)
    assert neighbors.needs_rebuild(s.nl, s.pos, LY, LZ + 0.101)
    assert neighbors.needs_rebuild(s.nl, s.pos, LY + 0.05, LZ + 0.051)


# The velocity-Verlet step in 3D (md/integrate.py).


def total_energy(s):
    obs, _ = s.grain_observables()
    return obs[:, G_ENERGY].sum() + 0.5 * np.sum(s.mass[:, None] * s.vel**2)


def thermal_fcc(seed=0, scale=3e-4, **shape):
    """The fcc crystal with random velocities: displacements ~ scale / omega ~ delta0,
    so contacts open and close (the Hertz law's non-linear part in play)."""
    s = fcc_system(**shape)
    s.vel[:] = np.random.default_rng(seed).normal(scale=scale, size=s.vel.shape)
    return s


def nve_error(dt, t_end=200.0, eta=0.0):
    """(max |E - E0| / E0 at 20 times, the momentum's largest change (3,),
    the momentum's scale sum |m v|) of an NVE run of the thermal crystal."""
    s = thermal_fcc()
    vv = VelocityVerlet(s, dt, eta=eta)
    vv.prime()
    e0 = total_energy(s)
    p0 = (s.mass[:, None] * s.vel).sum(0)
    err, dp = 0.0, np.zeros(3)
    steps = round(t_end / dt)
    for _ in range(20):
        vv.run(steps // 20)
        err = max(err, abs(total_energy(s) - e0) / e0)
        dp = np.maximum(dp, np.abs((s.mass[:, None] * s.vel).sum(0) - p0))
    return err, dp, np.abs(s.mass[:, None] * s.vel).sum()


def test_3d_nve_energy_error_is_second_order_and_y_z_momentum_is_conserved():
    """Halving dt divides the largest energy error by ~4 (dt^2: 3-5 allows the O(dt^4)
    terms and the sampling at 20 times); a dashpot's loss is far above that error.
    The walls are normal to x: the momentum along y and z stays to round-off (the
    pair forces cancel pair by pair; measured 3e-16 of sum |m v| over 2000 steps,
    bound 1e-14), along x it does not (the walls push: the check can fail).
    Measured: ratio 4.07, largest error 7.4e-4 at dt = 0.2."""
    e1, dp1, scale = nve_error(0.2)
    e2, dp2, _ = nve_error(0.1)
    assert e1 < 1e-3
    assert 3.0 < e1 / e2 < 5.0, e1 / e2
    for dp in (dp1, dp2):
        assert dp[1] < 1e-14 * scale and dp[2] < 1e-14 * scale, dp / scale
        assert dp[0] > 1e-6 * scale
    damped, _, _ = nve_error(0.1, eta=0.05)
    assert damped > 100.0 * e2


def test_3d_verlet_follows_the_numpy_velocity_verlet_with_a_moving_piston():
    """200 steps of the fcc crystal pushed by the piston, against the numpy Verlet of
    the LAMMPS harness's model (its own forces, kick factor dt / 2m): the two round
    differently, so they agree to round-off grown over the run (measured 2.5e-14
    of the largest displacement, 2.2e-13 of the largest speed; bound 1e-11), not
    bit for bit; the piston's speed off by 1 % is caught."""
    cfg = fcc_crystal(4, 3, 3, delta0=1e-3)
    vel = np.random.default_rng(2).normal(scale=3e-4, size=cfg["pos"].shape)
    s = fcc_system()
    s.vel[:] = vel
    vv = VelocityVerlet(s, 0.1, piston=Piston(s.box.x_lo, 2e-3))
    vv.prime()
    vv.run(200)
    pos, v_ref, _, _ = model_verlet3d(cfg, 2e-3, 0.1, 200, vel=vel)
    moved = np.abs(pos - cfg["pos"]).max()
    assert np.abs(s.pos - pos).max() < 1e-11 * moved
    assert np.abs(s.vel - v_ref).max() < 1e-11 * np.abs(v_ref).max()
    slow, _, _, _ = model_verlet3d(cfg, 1.98e-3, 0.1, 200, vel=vel)
    assert np.abs(s.pos - slow).max() > 1e-6 * moved


V_IN = 1e-2  # approach speed [d / t]: the largest overlap ~0.019 d
NORMAL = np.array([0.6, 0.64, 0.48])  # the line of centres, oblique to every axis


def collide(v_in=V_IN, eta=0.0, dt=5e-3):
    """Two equal spheres touching at the box centre along NORMAL, closing at v_in;
    returns (contact time, restitution, momentum change (3,) / m v_in)."""
    c = np.array([10.0, 5.0, 5.0])
    pos = np.array([c - 0.5 * NORMAL, c + 0.5 * NORMAL])
    vel = np.array([0.5 * v_in * NORMAL, -0.5 * v_in * NORMAL])
    radius = np.full(2, 0.5)
    s = System(pos, vel, radius, sphere_mass(radius), Box(0.0, 20.0, 10.0, 10.0), HERTZ)
    p0 = (s.mass[:, None] * s.vel).sum(0)
    vv = VelocityVerlet(s, dt, eta=eta)
    vv.prime()
    touching, steps = 0, 0
    while steps < 10**5:
        vv.run(1)
        steps += 1
        if 1.0 - np.linalg.norm(s.pos[1] - s.pos[0]) > 0.0:
            touching += 1
        elif touching:
            break
    e = float((s.vel[1] - s.vel[0]) @ NORMAL) / v_in
    dp = ((s.mass[:, None] * s.vel).sum(0) - p0) / (s.mass[0] * v_in)
    return touching * dt, e, dp


def hertz_contact_time(v_in):
    """The closed form: m_eff delta'' = -eps delta^1.5, eps = 4/3 sqrt(R_eff), gives
    delta_max = (5 m_eff v^2 / (4 eps))^(2/5) and t_c = 2 delta_max / v
    int_0^1 dx / sqrt(1 - x^(5/2)) = 2 delta_max / v sqrt(pi) Gamma(7/5) / Gamma(9/10)."""
    m_eff = 0.5 * sphere_mass(np.array([0.5]))[0]
    eps = KN * math.sqrt(0.25)
    dmax = (5.0 * m_eff * v_in**2 / (4.0 * eps)) ** 0.4
    return 2.0 * dmax / v_in * math.sqrt(math.pi) * math.gamma(1.4) / math.gamma(0.9)


def test_a_3d_head_on_hertz_collision_has_the_closed_form_time_and_no_loss():
    """An oblique head-on pair: the contact time within 2 steps of the closed form
    (the onset and the end are resolved to a step each; measured -0.37 dt),
    restitution 1 to the step's O((omega dt)^2) error (measured |e - 1| = 1.2e-8 at
    1100 steps of contact, bound 1e-6), no momentum created in any direction.
    Twice the speed shortens the contact by 2^(1/5) (13 %, caught by the same
    tolerance), and a dashpot makes e < 1."""
    dt = 5e-3
    t_c, e, dp = collide(dt=dt)
    assert t_c == pytest.approx(hertz_contact_time(V_IN), abs=2 * dt)
    assert abs(e - 1.0) < 1e-6
    assert np.abs(dp).max() < 1e-13
    fast, _, _ = collide(v_in=2 * V_IN, dt=dt)
    assert fast == pytest.approx(hertz_contact_time(2 * V_IN), abs=2 * dt)
    assert abs(fast - hertz_contact_time(V_IN)) > 2 * dt
    _, e_damped, _ = collide(eta=0.01, dt=dt)
    assert e_damped < 1.0 - 1e-3


def test_3d_verlet_is_thread_independent():
    """The serial build (reactions scattered) and the parallel one (rows, then
    columns) give the same bits in 3D, with a moving piston, a dashpot and list
    rebuilds; a run with another time step differs (the comparison can fail)."""
    import numba

    from granshock_cli.md import jit
    from granshock_cli.md.jit import set_threads

    if numba.config.NUMBA_NUM_THREADS < 2 or jit.PARALLEL_MIN > 1000:
        pytest.skip("needs 2 Numba threads and the parallel build at N ~ 1000")
    out = []
    for threads, dt in ((1, 0.1), (2, 0.1), (2, 0.1001)):
        set_threads(threads)
        s = thermal_fcc(seed=5, scale=1e-3, nx=16, ny=6, nz=6)
        vv = VelocityVerlet(s, dt, piston=Piston(s.box.x_lo, 1e-2), eta=0.01)
        vv.prime()
        vv.run(300)
        out.append((s.pos.copy(), s.vel.copy(), s.force.copy(), vv.totals.copy(),
                    s.nl.n_builds))
    set_threads(1)
    assert s.n > 2 * jit.CHUNK and out[0][4] > 1  # chunks and rebuilds in play
    for a, b in zip(out[0], out[1], strict=True):
        assert np.array_equal(a, b)
    assert not np.array_equal(out[0][0], out[2][0])


# FIRE with the box degrees of freedom in 3D (md/fire.py).


def dense_spheres(n=120, seed=6, box=(5.6, 4.2, 4.0)):
    """Random polydisperse spheres (radii 0.4-0.6) at a packing fraction ~0.75: above
    jamming, so FIRE ends at a force-balanced, compressed packing."""
    lx, ly, lz = box
    rng = np.random.default_rng(seed)
    radius = 0.5 * rng.uniform(0.8, 1.2, n)
    pos = np.column_stack([rng.uniform(0.4, lx - 0.4, n), rng.uniform(0.0, ly, n),
                           rng.uniform(0.0, lz, n)])
    return System(pos, np.zeros((n, 3)), radius, sphere_mass(radius), Box(0.0, lx, ly, lz),
                  HERTZ)


def wall_pressures(s):
    """The walls' forces per area, left and right [E*] (the right wall's sign flipped)."""
    summ = s.compute_forces()
    return summ.wall_lo / s.box.section, -summ.wall_hi / s.box.section


def test_3d_fire_in_a_fixed_box_balances_every_sphere_and_the_walls_read_the_virial():
    """A fixed box: FIRE ends with max |F_i| below its tolerance (1e-10 of the mean
    contact force), and then sigma_xx = W_xx / V equals the wall force per area
    ly lz on both walls (a balanced packing's virial theorem) to ~1e-9; the random
    start, far from balance, does not satisfy it."""
    s = dense_spheres()
    start = wall_pressures(s)
    _, w0 = naive_table(s, (s.box.ly, s.box.lz))
    assert abs(start[0] - w0[0, 0] / s.box.volume) > 0.1 * abs(start[0])
    res = minimize(s, FireParams(force_tol=1e-10), time_unit(s.law, 1e-2))
    assert res.converged and res.sigma_zz is not None
    f_lo, f_hi = wall_pressures(s)
    fmax = np.sqrt((s.force**2).sum(1)).max()
    assert fmax <= 1e-10 * res.mean_contact_force * (1 + 1e-9)
    _, w = naive_table(s, (s.box.ly, s.box.lz))
    sxx = w[0, 0] / s.box.volume
    assert res.sigma_xx == pytest.approx(sxx, rel=1e-12)
    assert f_lo == pytest.approx(sxx, rel=1e-8) and f_hi == pytest.approx(sxx, rel=1e-8)
    assert res.pressure == pytest.approx(np.trace(w) / 3.0 / s.box.volume, rel=1e-12)


@pytest.mark.parametrize("box_mode", ["independent", "isotropic"])
def test_3d_fire_relaxes_the_box_to_the_target_pressure(box_mode):
    """With the three box lengths free, the stress reaches P_t on every axis (or on
    average with one scale, which keeps the box's shape); the naive virial over the
    volume and the walls' force per area agree; a target off by 1 % is not met."""
    s = dense_spheres(seed=7)
    shape = np.array([s.box.x_hi, s.box.ly, s.box.lz])
    p_target = 2e-4
    res = minimize(s, FireParams(force_tol=1e-9, pressure_tol=1e-5), time_unit(s.law, 5e-3),
                   target_pressure=p_target, box_mode=box_mode)
    assert res.converged
    _, w = naive_table(s, (s.box.ly, s.box.lz))
    sigma = np.diag(w) / s.box.volume
    assert res.pressure == pytest.approx(p_target, rel=1e-5)
    assert sigma.mean() == pytest.approx(p_target, rel=1e-5)
    assert sigma.mean() != pytest.approx(1.01 * p_target, rel=1e-5)
    if box_mode == "independent":
        np.testing.assert_allclose(sigma, p_target, rtol=1e-5)
        np.testing.assert_allclose([res.sigma_xx, res.sigma_yy, res.sigma_zz], sigma,
                                   rtol=1e-12)
    else:
        now = np.array([s.box.x_hi, s.box.ly, s.box.lz])
        np.testing.assert_allclose(now / now[0], shape / shape[0], rtol=1e-12)
    f_lo, f_hi = wall_pressures(s)
    assert f_lo == pytest.approx(sigma[0], rel=1e-6) and f_hi == pytest.approx(sigma[0], rel=1e-6)
    assert s.box.x_lo == 0.0 and s.nl.ref_lz == pytest.approx(s.box.lz, abs=s.skin)


def test_a_3d_run_resumes_bit_for_bit_from_its_checkpoint():
    """300 steps at once, or 120 then a checkpoint restored into a fresh system and
    180 more (the list rebuilt from its reference, z period included): the same
    bits; the fresh system without the restore differs."""
    def pushed():
        s = thermal_fcc(seed=3, scale=1e-3)
        vv = VelocityVerlet(s, 0.1, piston=Piston(s.box.x_lo, 1e-2), eta=0.01)
        vv.prime()
        return s, vv

    s, vv = pushed()
    vv.run(300)
    a, b = pushed()
    b.run(120)
    arrays, attrs = b.checkpoint_state()
    assert attrs["nl_ref_lz"] == a.box.lz
    c, d = pushed()
    d.restore_state({k: np.array(v) for k, v in arrays.items()}, dict(attrs))
    d.run(180)
    assert np.array_equal(c.pos, s.pos) and np.array_equal(c.vel, s.vel)
    assert np.array_equal(d.totals, vv.totals) and c.box == s.box
    e, f = pushed()
    f.run(180)
    assert not np.array_equal(e.pos, s.pos)
    with pytest.raises(ValueError, match="2D"):
        contact_table(s)
