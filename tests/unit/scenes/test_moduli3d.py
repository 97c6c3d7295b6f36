"""The Hessian and the moduli in 3D (spheres, from arrays), and the 2D path unchanged.

References, each independent of the code under test:
* benchmarks/reference/validate_lammps3d.py's O(N^2) numpy model of the Hertz
  spheres between flat walls (``model_forces3d``: forces and energies, minimum
  image in y and z), differenced for the Hessian and the virial;
* the fcc crystal's lattice sums, derived below by hand, and its [100] sound
  speed in closed form (benchmarks/reference/lammps_ref3d.py, the speed the
  LAMMPS weak-piston runs of ``validate_lammps3d.check_sound`` are held to);
* the contact count of the fcc crystal by hand, and theory/jamming.py's
  isostatic count;
* the stored packing's diagnostics, written by the protocol before the array
  core existed, for the 2D bits.
"""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from granshock_cli.md.contact import ContactLaw
from granshock_cli.scenes import moduli
from granshock_cli.scenes.hessian import assemble_terms, contacts_of, touching_pairs, wall_terms
from granshock_cli.scenes.packing import find_rattlers
from granshock_cli.scenes.statics import ArrayGrains
from granshock_cli.theory.jamming import isostatic_contact_count, isostatic_contact_number

REFERENCE = Path(__file__).resolve().parents[3] / "benchmarks" / "reference"
PRESSURE = 1e-3  # [E*] the enthalpy's P


def reference_module(name: str):
    """A module of benchmarks/reference (scripts that import each other by name)."""
    if str(REFERENCE) not in sys.path:
        sys.path.insert(0, str(REFERENCE))
    return importlib.import_module(name)


l3 = reference_module("lammps_ref3d")
model_forces3d = reference_module("validate_lammps3d").model_forces3d


def overlapping_spheres(seed: int = 3) -> dict:
    """36 polydisperse spheres (radii 0.5 +- 8 %) on a jittered 4 x 3 x 3 grid of
    spacing 0.95 in a box walled at x = 0 and Lx, periodic in y and z with period
    3 x 0.95: neighbours overlap by up to ~0.1 d, the grid's last rows touch its
    first through both periods, and the end layers press on both walls."""
    rng = np.random.default_rng(seed)
    a = 0.95
    k, j, m = np.meshgrid(np.arange(4), np.arange(3), np.arange(3), indexing="ij")
    grid = np.column_stack([k.ravel(), j.ravel(), m.ravel()]).astype(float)
    pos = (grid + 0.5) * a + rng.uniform(-0.04, 0.04, grid.shape)
    radius = rng.uniform(0.46, 0.54, len(pos))
    return {"pos": pos, "radius": radius, "lx": 4 * a - 0.02, "periods": (3 * a, 3 * a)}


def naive_energy(q: np.ndarray, radius: np.ndarray) -> float:
    """U at q = (x_0, y_0, z_0, ..., Lx, Ly, Lz), left wall at 0 (the numpy model)."""
    n = len(radius)
    _, e_pair, e_wall, _ = model_forces3d(q[: 3 * n].reshape(n, 3), radius, 0.0, q[3 * n],
                                          (q[3 * n + 1], q[3 * n + 2]))
    return e_pair + e_wall


def naive_forces(q: np.ndarray, radius: np.ndarray) -> np.ndarray:
    n = len(radius)
    return model_forces3d(q[: 3 * n].reshape(n, 3), radius, 0.0, q[3 * n],
                          (q[3 * n + 1], q[3 * n + 2]))[0].ravel()


def fd_enthalpy_hessian(q0: np.ndarray, radius: np.ndarray, step: float) -> np.ndarray:
    """d^2 (U + P Lx Ly Lz) / dq^2 by central differences: the grains' rows from
    the model's forces, the box block from second differences of the enthalpy."""
    n, m = len(radius), len(q0)
    h = np.zeros((m, m))
    for col in range(m):
        dq = np.zeros(m)
        dq[col] = step
        h[: 3 * n, col] = -(naive_forces(q0 + dq, radius)
                            - naive_forces(q0 - dq, radius)) / (2.0 * step)

    def enthalpy(q):
        return naive_energy(q, radius) + PRESSURE * q[-3] * q[-2] * q[-1]

    eye = np.eye(m) * step
    for a in range(3 * n, m):
        for b in range(3 * n, m):
            h[a, b] = (enthalpy(q0 + eye[a] + eye[b]) - enthalpy(q0 + eye[a] - eye[b])
                       - enthalpy(q0 - eye[a] + eye[b]) + enthalpy(q0 - eye[a] - eye[b])
                       ) / (4.0 * step**2)
    return h


def test_touching_pairs_are_the_naive_ones_across_both_periods():
    cfg = overlapping_spheres()
    pos, radius, periods = cfg["pos"], cfg["radius"], cfg["periods"]
    i, j, delta = touching_pairs(pos, radius, periods)
    d = pos[:, None] - pos[None]
    for a, length in ((1, periods[0]), (2, periods[1])):
        d[..., a] -= length * np.round(d[..., a] / length)
    over = radius[:, None] + radius[None] - np.sqrt((d**2).sum(-1))
    want = np.argwhere(np.triu(over > 0.0, 1))
    assert np.array_equal(np.column_stack([i, j]), want)
    np.testing.assert_allclose(delta, over[want[:, 0], want[:, 1]], rtol=0, atol=1e-15)
    # the minimum image matters: without it the pairs through the periods are lost
    raw = radius[:, None] + radius[None] - np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    assert np.count_nonzero(np.triu(raw > 0.0, 1)) < len(i) - 10
    c = contacts_of(pos, radius, ContactLaw(), periods)
    assert np.count_nonzero(c.s[:, 0]) > 5 and np.count_nonzero(c.s[:, 1]) > 5
    # a period that lets a pair see two images of the other is refused
    with pytest.raises(ValueError, match="periods"):
        touching_pairs(pos, radius, (2.0, periods[1]))


def test_forces_and_virial_are_the_numpy_models():
    """The grains' forces against the model's (rounding of O(1) sums: 1e-13 of the
    largest; measured 3e-15); the diagonal virial against -dU/de_aa of the model
    under the affine strain of grains and box (central differences, step 1e-6:
    truncation ~ (step / delta)^2 ~ 1e-6 at the smallest overlap, rounding 1e-16 U
    / step ~ 1e-10 of W; measured 6e-11)."""
    cfg = overlapping_spheres()
    lx, (ly, lz) = cfg["lx"], cfg["periods"]
    g = ArrayGrains(cfg["pos"], cfg["radius"], np.ones(36), (0.0, lx), (ly, lz))
    f_model = model_forces3d(cfg["pos"], cfg["radius"], 0.0, lx, (ly, lz))[0]
    assert np.abs(g.forces() - f_model).max() < 1e-13 * np.abs(f_model).max()
    obs = g.observe()
    assert obs.f_left > 0.0 > obs.f_right  # both walls push inwards
    step = 1e-6
    total = obs.virial.sum(axis=0)
    for a in range(3):
        u = []
        for sign in (1.0, -1.0):
            scale = np.ones(3)
            scale[a] += sign * step
            q = np.concatenate([(cfg["pos"] * scale).ravel(), [lx, ly, lz] * scale])
            u.append(naive_energy(q, cfg["radius"]))
        assert total[a] == pytest.approx(-(u[0] - u[1]) / (2.0 * step), rel=1e-6)
    assert abs(total[3:]).max() > 1e-3 * total[:3].max()  # the shear columns are real


def test_3d_hessian_is_the_second_derivative_of_the_numpy_energy():
    """Step 1e-6 d against overlaps and gaps > 1e-3 d: truncation below (step /
    delta)^2 ~ 1e-6 of the stiffness, rounding ~ 1e-16 |f| / step ~ 1e-10 (the
    energy's second differences ~ 1e-16 U / step^2 ~ 1e-5 of the box block, which
    is why that block is held to 1e-5 of its own scale). Measured: 7e-10 on the
    grains' rows, 2.4e-6 on the box block; the tension term alone is 0.16 of the
    largest entry, the z image shift's box column 0.5."""
    cfg = overlapping_spheres()
    pos, radius, lx, periods = cfg["pos"], cfg["radius"], cfg["lx"], cfg["periods"]
    n = len(radius)
    law = ContactLaw()
    c = contacts_of(pos, radius, law, periods)
    walls = np.concatenate([radius - pos[:, 0], radius - (lx - pos[:, 0])])
    assert np.count_nonzero(walls > 0.0) >= 9  # wall contacts on both sides
    d = pos[:, None] - pos[None]
    for a, length in enumerate(periods, start=1):
        d[..., a] -= length * np.round(d[..., a] / length)
    gaps = np.abs(radius[:, None] + radius[None] - np.sqrt((d**2).sum(-1)))[np.triu_indices(n, 1)]
    assert min(gaps.min(), np.abs(walls).min()) > 1e-3
    wg, wk = wall_terms(pos[:, 0], radius, law.wall_eps(radius), (0.0, lx), law.alpha)
    right = radius[wg] > lx - pos[wg, 0]
    blocks = (c.i, c.j, c.k, c.f / c.r, c.nvec)
    h = assemble_terms(n, blocks, (wg, wk, right), (c.s, PRESSURE, (lx, *periods))).toarray()
    fd = fd_enthalpy_hessian(np.concatenate([pos.ravel(), [lx, *periods]]), radius, 1e-6)
    n3 = 3 * n
    scale = np.abs(fd[:n3]).max()
    assert np.abs(h[:n3] - fd[:n3]).max() < 1e-6 * scale
    box = np.abs(fd[n3:, n3:]).max()
    assert np.abs(h[n3:, n3:] - fd[n3:, n3:]).max() < 1e-5 * box
    assert np.abs(h - h.T).max() <= 1e-15 * scale
    # every term is resolved: the tension term, the z image shift's box column and
    # the pressure's P Lz on (Lx, Ly) each move H by far more than the tolerance
    no_tension = assemble_terms(n, (c.i, c.j, c.k, 0.0 * c.k, c.nvec), (wg, wk, right))
    assert np.abs(no_tension.toarray() - fd[:n3, :n3]).max() > 1e-3 * scale
    assert np.abs(h[:n3, n3 + 2]).max() > 1e-2 * scale
    assert h[n3, n3 + 1] == pytest.approx(PRESSURE * periods[1], rel=1e-15)
    grains = assemble_terms(n, blocks, (wg, wk, right), diagonal_first=True).toarray()
    assert np.abs(grains - h[:n3, :n3]).max() <= 1e-15 * scale
    # zero modes on the grains: uniform y and z translations, not x (the walls)
    for a, free in ((0, False), (1, True), (2, True)):
        t = np.zeros((n, 3))
        t[:, a] = 1.0
        assert (np.abs(grains @ t.ravel()).max() < 1e-13 * scale) == free


def fcc_grains(delta0: float, nx: int = 40, ny: int = 3, nz: int = 3) -> tuple[ArrayGrains, dict]:
    cfg = l3.fcc_crystal(nx, ny, nz, delta0)
    g = ArrayGrains(cfg["pos"], cfg["radius"], cfg["mass"], (cfg["x_lo"], cfg["x_hi"]),
                    (cfg["y_hi"] - cfg["y_lo"], cfg["z_hi"] - cfg["z_lo"]))
    return g, cfg


def fcc_constants(delta0: float, radius: float = 0.5) -> tuple[float, float, float]:
    """(C11, C12, rho) of the uniformly compressed fcc crystal, cubic axes x, y, z.

    Bond length r = 2R - delta0, cube side a = r sqrt(2), volume per sphere v =
    a^3 / 4, 12 bonds b along n = (+-1, +-1, 0) / sqrt(2) and permutations, force F
    and stiffness k (lammps_ref3d.fcc_contact_stiffness). The Cauchy stress
    (compression positive) sigma = (F r / 2v) sum_b n n changes under a strain e
    by the stiffness, the bonds' rotation under the tension F and the volume:
      d sigma_ab = -(1/2v) sum [k r^2 (n e n) n_a n_b - F r ((e n)_a n_b + n_a (e n)_b
                   - n_a n_b (n e n))] - sigma_ab tr e,
    and with sum n_x^4 = 2, sum n_x^2 = 4, sum n_x^2 n_y^2 = 1, sigma = 2 F r / v,
    tension positive:
      C11 = (k r^2 - F r) / v = 2 (k - F / r) / a,
      C12 = (k r^2 / 2 + 5 F r / 2) / v.
    The pre-stress terms are -F / (k r) = -2 delta0 / 3 r of C11. C11 is the [100]
    wave modulus rho c^2 of lammps_ref3d.fcc_sound_speed.
    """
    k, f0 = l3.fcc_contact_stiffness(delta0, radius)
    r = 2.0 * radius - delta0
    a = r * math.sqrt(2.0)
    v = a**3 / 4.0
    return (k * r * r - f0 * r) / v, (k * r * r / 2.0 + 2.5 * f0 * r) / v, (
        4.0 / 3.0 * math.pi * radius**3 / v)


@pytest.mark.parametrize("delta0", [1e-3, 1e-2])
def test_fcc_crystal_has_its_lattice_constants(delta0):
    """Central differences at a strain of 2e-3 delta0 (measured 4-6e-8 from the
    closed forms): 1e-6 is 10^3 below C11's pre-stress terms at delta0 = 1e-3
    (6.7e-4) and 10^4 below them at 1e-2, which the springs alone (2k / a) miss."""
    g, _ = fcc_grains(delta0)
    c11, c12, rho = fcc_constants(delta0)
    k, f0 = l3.fcc_contact_stiffness(delta0)
    # fcc_wall_overlap balances the wall layers: the crystal is static (measured
    # 6e-12 f0, rounding), and its moduli are those of its minimum
    assert np.abs(g.forces()).max() < 1e-10 * f0
    d = moduli.measure(g, delta0)
    a = (1.0 - delta0) * math.sqrt(2.0)
    assert d["moduli_measured"] and d["hessian_negative_modes"] == 0
    assert d["longitudinal_modulus"] == pytest.approx(c11, rel=1e-6)
    assert abs(d["longitudinal_modulus"] / (2.0 * k / a) - 1.0) > 500 * 1e-6
    # the nearest isotropic medium of a cubic block: B = (C11 + 2 C12) / 3,
    # G = (C11 - C12) / 2, so that B + 4G/3 = C11 (isotropy_error zero)
    assert d["bulk_modulus"] == pytest.approx((c11 + 2.0 * c12) / 3.0, rel=1e-6)
    assert d["shear_modulus"] == pytest.approx((c11 - c12) / 2.0, rel=1e-6)
    assert abs(d["isotropy_error"]) < 1e-6
    assert d["density_bulk"] == pytest.approx(rho, rel=1e-9)  # volume from the wall force
    # the [100] sound speed the LAMMPS weak-piston runs are checked against
    assert d["c_longitudinal"] == pytest.approx(l3.fcc_sound_speed(delta0), rel=1e-6)
    assert d["c_longitudinal_xx"] == pytest.approx(l3.fcc_sound_speed(delta0), rel=1e-6)
    # 2D's B + G in place of B + 4G/3 would be off by G / 3C11 ~ 8 %
    assert abs(math.sqrt((d["bulk_modulus"] + d["shear_modulus"]) / rho)
               / l3.fcc_sound_speed(delta0) - 1.0) > 1e-2
    # every site a centre of inversion: the bulk deforms affinely, without shear
    assert d["moduli_nonaffine_rms"] < 1e-6 and d["moduli_shear_coupling"] < 1e-9
    assert d["bulk_modulus_affine"] == pytest.approx(d["bulk_modulus"], rel=1e-6)


def test_spheres_have_their_own_size_limit(jammed, monkeypatch):
    """The sphere LU fills far more than the disk one (16 GB at 10^5, 0.73 GB at 2 x
    10^4): each dimension is skipped at its own limit, and the other is not."""
    g, _ = fcc_grains(1e-3, nx=8)
    assert moduli.MAX_GRAINS[3] < moduli.MAX_GRAINS[2]
    monkeypatch.setattr(moduli, "MAX_GRAINS", {2: 10**9, 3: g.n - 1})
    notes = []
    assert not moduli.measure(g, 1e-3, log=notes.append)["moduli_measured"]
    assert "spheres" in notes[0] and "skipped" in notes[0]
    assert moduli.measure(jammed.system(), jammed.diagnostics["delta0"])["moduli_measured"]
    monkeypatch.setattr(moduli, "MAX_GRAINS", {2: jammed.n - 1, 3: 10**9})
    assert moduli.measure(g, 1e-3)["moduli_measured"]


def test_fcc_contact_count_against_the_isostatic_one():
    """A sphere has 12 bonds, one on a wall layer 8 and the wall: with L = 2 ny nz
    spheres per (100) layer, N_gg = 6 N - 4 L and N_w = 2 L. N_iso = 3 N - 2 +
    max(n_box, 1) (theory.jamming: the y and z translations removed)."""
    nx, ny, nz = 12, 2, 3
    g, _ = fcc_grains(1e-3, nx, ny, nz)
    layer = 2 * ny * nz
    n = nx * layer
    n_gg, n_w = 6 * n - 4 * layer, 2 * layer
    for n_box in (1, 2, 3):
        d = moduli.measure(g, 1e-3, box_dof=n_box)
        n_iso = isostatic_contact_count(n, 3, n_box)
        assert d["isostatic_contacts"] == n_iso == 3 * n - 2 + n_box
        assert d["excess_contacts"] == n_gg + n_w - n_iso
        # Z - Z_iso, Z counting a wall contact at its one grain
        z = (2 * n_gg + n_w) / n
        assert d["excess_contact_number"] == pytest.approx(
            z - isostatic_contact_number(n, n_w, 3, n_box), rel=1e-14)
    # the 2D count (2 N - 1 + n_box) would call the crystal hypostatic, which it is not
    assert n_gg + n_w - isostatic_contact_count(n, 2, 2) > d["excess_contacts"] + n - 2


def test_a_sphere_on_three_contacts_is_a_rattler():
    """An interior sphere of the crystal moved by 0.05 d along (1, 1, 1) and shrunk
    to R = 0.47 touches only the three neighbours along (1, 1, 0), (1, 0, 1) and
    (0, 1, 1) (centre distances 0.958 against 0.97, the next six at 1.0004): held
    by D + 1 = 4 contacts in 3D, it is a rattler, which the disks' 3 would keep."""
    g, cfg = fcc_grains(1e-3, 12, 2, 3)
    layer = 12
    p = 6 * layer + 5  # an interior layer
    pos, radius = cfg["pos"].copy(), cfg["radius"].copy()
    pos[p] += 0.05 / math.sqrt(3.0)
    radius[p] = 0.47
    moved = ArrayGrains(pos, radius, cfg["mass"], g.walls, g.periods)
    i, j = moved.pairs()
    assert np.count_nonzero((i == p) | (j == p)) == 3
    net = moduli.network(moved)
    assert np.flatnonzero(net.rattler).tolist() == [p]
    assert net.grains.n == moved.n - 1
    walls = moved.observe().wall_contacts.astype(np.int64)
    assert not find_rattlers(moved.n, i, j, walls, 3).any()
    assert not moduli.network(g).rattler.any()  # the crystal itself has none
    d = moduli.measure(moved, 1e-3)
    assert d["isostatic_contacts"] == isostatic_contact_count(moved.n - 1, 3, 2)


def test_2d_arrays_give_the_system_moduli(jammed):
    """The stored disk packing through the array path (numpy forces, virials and
    cKDTree pairs) against the System path (md's kernels): the same moduli to the
    rounding a sum's order leaves after the solve (measured: 6e-10 on G, whose
    affine and non-affine parts cancel ~50x, 2e-11 or less on the others; a real
    difference, one contact, moves them by ~1 / n_contacts ~ 2e-3)."""
    delta0 = jammed.diagnostics["delta0"]
    box = jammed.box
    g = ArrayGrains(jammed.pos, jammed.radius, jammed.mass, (box.x_lo, box.x_hi), (box.ly,),
                    jammed.law)
    arrays = moduli.measure(g, delta0)
    system = moduli.measure(jammed.system(), delta0)
    assert arrays["moduli_measured"] and system["moduli_measured"]
    for key in ("isostatic_contacts", "excess_contacts", "moduli_contact_changes",
                "hessian_negative_modes", "moduli_bulk_grains"):
        assert arrays[key] == system[key]
    for key in ("bulk_modulus", "shear_modulus", "longitudinal_modulus", "c_longitudinal",
                "density_bulk", "bulk_modulus_affine", "longitudinal_modulus_box"):
        assert arrays[key] == pytest.approx(system[key], rel=1e-8)
    assert arrays["bulk_modulus"] != pytest.approx(1.002 * system["bulk_modulus"], rel=1e-8)


def test_2d_moduli_of_the_stored_packing_are_the_stored_ones(jammed):
    """The stored packing's diagnostics were written by the packing protocol before
    the moduli had an array core (tests/data/make_fixtures.py): measured again on
    its grains now, every moduli key agrees with the stored one to the fixture
    comparison's tolerance for derived numbers (tests/data/compare.py: a solve on
    the Hessian amplifies the rounding that OpenBLAS's per-CPU kernels leave, 1.3e-9
    measured across CPUs, while one contact more or less moves a modulus ~2e-3),
    every count exactly. On one machine the values are bit-identical (checked when
    the array core landed, against the previous tree)."""
    from tests.data.compare import DERIVED_RTOL, rounding_bounds

    stored = jammed.diagnostics
    fresh = moduli.measure(jammed.system(), stored["delta0"])
    keys = [*moduli.MODULI_KEYS, "isostatic_contacts", "excess_contacts",
            "excess_contact_number", "moduli_strain", "moduli_bulk_grains"]
    assert all(k in stored for k in keys)
    # zero up to rounding (the solve's residual, 4.4e-15 stored and 4.6e-15 on a Zen 5
    # EPYC): judged against its bound, as the fixture comparison judges it
    bounds = {k: v for k, v in rounding_bounds(jammed).items() if k in keys}
    assert bounds == {"moduli_solve_residual": 1e-12}

    def same(got):
        return all(abs(got[k]) <= bounds[k] if k in bounds
                   else got[k] == stored[k] if isinstance(stored[k], int | np.integer)
                   else got[k] == pytest.approx(stored[k], rel=DERIVED_RTOL, abs=1e-300)
                   for k in keys)

    assert same(fresh)
    # the comparison sees a change far below a contact's worth
    assert not same(dict(fresh, shear_modulus=fresh["shear_modulus"] * (1 + 10 * DERIVED_RTOL)))
    assert not same(dict(fresh, isostatic_contacts=fresh["isostatic_contacts"] + 1))
    assert not same(dict(fresh, moduli_solve_residual=2e-12))
