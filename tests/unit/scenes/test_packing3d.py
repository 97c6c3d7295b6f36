"""Sphere packings (scene.dimension 3): the jammed protocol and the fcc crystal against a
naive O(N^2) numpy reference of their contacts and statics, and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import build, crystal
from granshock_cli.scenes.disordered import initial_state
from granshock_cli.scenes.geometry import expected_box, height_refusal
from granshock_cli.scenes.packing import diagnose, residual_floor
from tests.conftest import pack_config


def spheres(**kw):
    return pack_config(scene__dimension=3, scene__n_particles=kw.pop("n", 200), **kw)


def naive_statics(pos, radius, box, z_image=True):
    """Contacts, forces and the virial of Hertz spheres (eps = 4/3 sqrt(R_ij), walls
    4/3 sqrt(R)) from every pair, written out apart from the package: minimum images
    in y and z (``z_image`` False: in y only, the check that must fail).

    Returns a dict: pairs (i, j, delta) of the touching pairs, wall_contacts (N,),
    force (N, 3), virial (3, 3) = sum over contacts of branch (x) force, the wall
    branch from the plane to the centre."""
    n = len(radius)
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 1] -= box.ly * np.round(d[..., 1] / box.ly)
    if z_image:
        d[..., 2] -= box.lz * np.round(d[..., 2] / box.lz)
    r = np.sqrt((d**2).sum(-1))
    iu = np.triu_indices(n, 1)
    delta = (radius[:, None] + radius[None, :] - r)[iu]
    touch = delta > 0
    i, j, delta = iu[0][touch], iu[1][touch], delta[touch]
    reff = radius[i] * radius[j] / (radius[i] + radius[j])
    fmag = 4.0 / 3.0 * np.sqrt(reff) * delta**1.5
    branch = d[i, j]
    fvec = fmag[:, None] * branch / r[i, j][:, None]
    force = np.zeros((n, 3))
    np.add.at(force, i, fvec)
    np.add.at(force, j, -fvec)
    virial = np.einsum("ma,mb->ab", branch, fvec)
    walls = np.zeros(n, dtype=np.int64)
    for plane, sign in ((box.x_lo, 1.0), (box.x_hi, -1.0)):
        gap = sign * (pos[:, 0] - plane)
        over = np.clip(radius - gap, 0.0, None)
        fw = sign * 4.0 / 3.0 * np.sqrt(radius) * over**1.5
        force[:, 0] += fw
        virial[0, 0] += np.sum((pos[:, 0] - plane) * fw)
        walls += over > 0
    return {"i": i, "j": j, "delta": delta, "fmag": fmag, "walls": walls, "force": force,
            "virial": virial}


def naive_rattlers(n, i, j, walls, need=4):
    """Spheres with fewer than 4 (D + 1) contacts among non-rattlers, removed until none."""
    rattler = np.zeros(n, dtype=bool)
    while True:
        keep = ~rattler[i] & ~rattler[j]
        z = np.bincount(i[keep], minlength=n) + np.bincount(j[keep], minlength=n) + walls
        new = (z < need) & ~rattler
        if not new.any():
            return rattler
        rattler |= new


def check_against_naive(p, diag):
    """diagnose's 3D numbers against :func:`naive_statics` of the same spheres."""
    ref = naive_statics(p.pos, p.radius, p.box)
    vol = p.box.lx * p.box.ly * p.box.lz
    assert diag["n_contacts"] == len(ref["i"])
    assert diag["n_wall_contacts"] == int(ref["walls"].sum())
    sigma = ref["virial"] / vol
    scale = np.abs(np.diag(sigma)).max()
    for key, (a, b) in {"sigma_xx": (0, 0), "sigma_yy": (1, 1), "sigma_zz": (2, 2),
                        "sigma_xy": (0, 1), "sigma_xz": (0, 2), "sigma_yz": (1, 2)}.items():
        assert diag[key] == pytest.approx(sigma[a, b], rel=1e-9, abs=1e-12 * scale), key
    # the pressure: sum over contacts of f r / (3 V)
    assert diag["pressure"] == pytest.approx(np.trace(ref["virial"]) / (3.0 * vol), rel=1e-10)
    fnet = np.sqrt((ref["force"] ** 2).sum(1))
    mean_f = (ref["fmag"].sum() + _wall_force_sum(p)) / (len(ref["i"]) + ref["walls"].sum())
    assert diag["mean_contact_force"] == pytest.approx(mean_f, rel=1e-10)
    assert diag["max_net_force"] == pytest.approx(fnet.max(), rel=1e-6, abs=1e-9 * mean_f)
    rattler = naive_rattlers(p.n, ref["i"], ref["j"], ref["walls"])
    assert diag["n_rattlers"] == int(rattler.sum())
    network = ~(rattler[ref["i"]] | rattler[ref["j"]])
    assert diag["delta0"] == pytest.approx(ref["delta"][network].mean(), rel=1e-12)
    phi = 4.0 / 3.0 * math.pi * np.sum(p.radius**3) / vol
    assert diag["packing_fraction"] == pytest.approx(phi, rel=1e-12)
    return ref


def _wall_force_sum(p):
    total = 0.0
    for gap in (p.pos[:, 0] - p.box.x_lo, p.box.x_hi - p.pos[:, 0]):
        over = np.clip(p.radius - gap, 0.0, None)
        total += np.sum(4.0 / 3.0 * np.sqrt(p.radius) * over**1.5)
    return total


@pytest.fixture(scope="module")
def packed3d():
    return build(spheres(target__delta0=1e-3))


def test_3d_packing_hits_delta0_force_balanced(packed3d):
    p = packed3d
    d = p.diagnostics
    assert p.box.dim == 3 and p.pos.shape == (200, 3)
    # the protocol stops within target_tol (1e-3) of the target, with the network
    # changing by a contact or two at N = 200: 5e-3, as the 2D test
    assert d["delta0"] == pytest.approx(1e-3, rel=5e-3)
    ref = check_against_naive(p, d)
    # the residual, recomputed by the naive code, is within the FIRE tolerance
    fnet = np.sqrt((ref["force"] ** 2).sum(1))
    assert fnet.max() / d["mean_contact_force"] <= 1.01e-9
    # static balance: sigma_xx is the wall force per area (the box section ly lz)
    assert d["sigma_xx"] == pytest.approx(d["wall_pressure_left"], rel=1e-6)
    assert d["sigma_xx"] == pytest.approx(d["wall_pressure_right"], rel=1e-6)
    # the box relaxes each normal stress to stress_tol (1e-4)
    assert d["stress_anisotropy"] <= 2.1e-4
    # jammed frictionless spheres: about isostatic, Z of the network ~ 6 (> 2D's 4)
    assert 5.6 < d["contact_number_no_rattlers"] < 7.0
    assert 0.60 < d["packing_fraction"] < 0.68
    np.testing.assert_array_equal(p.mass, 4.0 / 3.0 * np.pi * p.radius**3)
    assert np.all(np.diff(p.pos[:, 0]) >= 0.0)  # sorted by x
    assert d["moduli_measured"] and d["bulk_modulus"] > 0 and d["shear_modulus"] > 0


def test_the_naive_checks_fail_on_what_must_fail(packed3d):
    """The references discriminate: a perturbed packing is not force-balanced, and
    contacts found without the z image are not the packing's."""
    p = packed3d
    rng = np.random.default_rng(0)
    moved = p.pos + rng.normal(scale=1e-4, size=p.pos.shape)
    f = naive_statics(moved, p.radius, p.box)["force"]
    assert np.sqrt((f**2).sum(1)).max() / p.diagnostics["mean_contact_force"] > 1e-3
    flat = naive_statics(p.pos, p.radius, p.box, z_image=False)
    assert len(flat["i"]) < p.diagnostics["n_contacts"]


def test_diagnose_of_an_unbalanced_state_matches_the_naive_reference():
    """A random, over-compressed start (many pairs across the y and z periods):
    contacts, stresses and net forces as the naive code finds them."""
    s = initial_state(spheres(n=150))
    diag = diagnose(s)
    assert diag["force_residual"] > 1e-2  # not a packing: the reference sees the forces
    ref = check_against_naive(s, diag)
    wrapped = np.abs(s.pos[ref["i"], 2] - s.pos[ref["j"], 2]) > 0.5 * s.box.lz
    assert wrapped.sum() > 5  # the state tests the z image


def test_3d_pressure_target_is_a_force_per_area():
    p = build(spheres(target__pressure=1e-4))
    d = p.diagnostics
    assert d["pressure"] == pytest.approx(1e-4, rel=5e-3)
    ref = naive_statics(p.pos, p.radius, p.box)
    vol = p.box.lx * p.box.ly * p.box.lz
    assert np.trace(ref["virial"]) / (3.0 * vol) == pytest.approx(1e-4, rel=5e-3)
    # the 2D definition (trace / 2 over an area) would be a different number
    assert np.trace(ref["virial"][:2, :2]) / (2.0 * p.box.lx * p.box.ly) > 2.0 * 1e-4


@pytest.mark.parametrize("delta0", [1e-3, 1e-2])
def test_fcc_is_force_balanced_at_float64_and_its_stress_is_the_closed_form(delta0):
    cfg = pack_config(scene__kind="fcc", scene__n_particles=256, scene__aspect_ratio=2.0,
                      target__delta0=delta0)
    p = build(cfg)
    d = p.diagnostics
    nx, n = d["fcc_layers"], d["fcc_cells"]
    assert p.n == nx * 2 * n * n and p.kind == "fcc"
    law = ContactLaw()
    r = 1.0 - delta0
    f = 4.0 / 3.0 * math.sqrt(0.25) * delta0**1.5  # R_ij = 1/4
    floor = residual_floor(2.5, p.box.x_hi, delta0)
    assert d["force_residual"] <= floor
    ref = check_against_naive(p, d)
    assert np.sqrt((ref["force"] ** 2).sum(1)).max() <= floor * f
    # sigma_xx = 2 sqrt(2) f / r^2 between the walls, exactly; sigma_yy = sigma_zz =
    # (2 nx - 1) f / (Lx r): the closed forms of the lattice sums
    p_bulk = 2.0 * math.sqrt(2.0) * f / r**2
    assert crystal.fcc_pressure(law, delta0) == pytest.approx(p_bulk, rel=1e-14)
    assert d["sigma_xx"] == pytest.approx(p_bulk, rel=1e-12)
    assert d["wall_pressure_left"] == pytest.approx(p_bulk, rel=1e-12)
    syy = (2 * nx - 1) * f / (p.box.x_hi * r)
    assert d["sigma_yy"] == pytest.approx(syy, rel=1e-12)
    assert d["sigma_zz"] == pytest.approx(syy, rel=1e-12)
    assert d["pressure"] == pytest.approx((p_bulk + 2 * syy) / 3.0, rel=1e-12)
    # 12 contacts inside, 8 + a wall at both boundary layers
    assert d["n_contacts"] == 6 * p.n - 8 * n * n and d["n_wall_contacts"] == 4 * n * n
    assert d["delta0"] == pytest.approx(delta0, rel=1e-12) and d["n_rattlers"] == 0
    assert d["packing_fraction"] == pytest.approx(math.pi / (3 * math.sqrt(2)) / r**3
                                                  * (nx * r / math.sqrt(2)) / p.box.x_hi,
                                                  rel=1e-12)
    assert (p.box.lx, p.box.ly) == pytest.approx(expected_box(cfg), rel=1e-14)


def test_fcc_with_unbalanced_walls_is_not_force_balanced():
    """The counter-check of the wall balance 2 sqrt(2): the hexagonal crystal's
    sqrt(3) leaves the boundary layers with a net force of order a contact force."""
    law = ContactLaw()
    pos, radius, x_hi, period = crystal.fcc_lattice(law, 8, 2, 1e-3)
    dw = crystal._wall_overlap(law, 1e-3, 2.0 * math.sqrt(2.0))
    dw_hex = crystal._wall_overlap(law, 1e-3, math.sqrt(3.0))
    shift = dw - dw_hex
    box = Box(0.0, x_hi + 2 * shift, period, period)
    moved = pos + np.array([shift, 0.0, 0.0])
    s = System(moved, np.zeros_like(pos), radius, np.ones(len(radius)), box, law)
    assert diagnose(s)["force_residual"] > 0.05


def test_fcc_pressure_target():
    p = build(pack_config(scene__kind="fcc", scene__n_particles=256, scene__aspect_ratio=2.0,
                          target__pressure=1e-4))
    d = p.diagnostics
    assert d["sigma_xx"] == pytest.approx(1e-4, rel=1e-12)
    assert crystal.fcc_pressure(ContactLaw(), d["delta0"]) == pytest.approx(1e-4, rel=1e-12)


def test_a_box_too_thin_for_the_list_is_refused_in_3d():
    low = spheres(n=30)
    why = height_refusal(low)
    assert why is not None and "scene.n_particles" in why and "scene.aspect_ratio" in why
    assert height_refusal(spheres(n=200)) is None
    with pytest.raises(InputError, match="periodic height"):
        build(low)
    # the suggested N is admitted at this aspect ratio
    n_min = int(why.split("at least about ")[1].split()[0])
    assert height_refusal(spheres(n=n_min)) is None
    # 64 spheres at aspect 4: 2 cells across, a period of 2 sqrt(2) d < 2 (1 + 0.5) d
    fcc = pack_config(scene__kind="fcc", scene__n_particles=64, neighbors__skin=0.5)
    assert "neighbors.skin" in (height_refusal(fcc) or "")
    assert height_refusal(pack_config(scene__kind="fcc", scene__n_particles=64)) is None


def test_3d_refusal_of_disk_masses():
    with pytest.raises(InputError, match=r"contact\.mass"):
        cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "disordered", "dimension": 3},
                                            "contact": {"mass": "disk"}}, "cfg")


def test_newton_finishes_a_sphere_packing_in_the_same_minimum(packed3d):
    """Newton's finish and FIRE alone (the 3D default) reach the same 3D packing: the
    same force network, positions to 1e-5 d (as the 2D test_newton), the same
    overlap, both within their force tolerance."""
    fire = packed3d
    b = fire.diagnostics
    packed3d = build(spheres(target__delta0=1e-3, minimize__newton=True))
    a = packed3d.diagnostics
    assert a["newton_steps"] > 0 and a["newton_fallbacks"] == 0 and b["newton_steps"] == 0
    for d in (a, b):
        assert d["force_residual"] <= d["force_tol_effective"]
    assert abs(a["delta0"] / b["delta0"] - 1.0) < 1e-4
    ref_a = naive_statics(packed3d.pos, packed3d.radius, packed3d.box)
    ref_b = naive_statics(fire.pos, fire.radius, fire.box)
    rat = naive_rattlers(packed3d.n, ref_a["i"], ref_a["j"], ref_a["walls"])
    net_a = {(i, j) for i, j in zip(ref_a["i"], ref_a["j"], strict=True)
             if not (rat[i] or rat[j])}
    net_b = {(i, j) for i, j in zip(ref_b["i"], ref_b["j"], strict=True)
             if not (rat[i] or rat[j])}
    assert net_a == net_b
    shift = packed3d.pos[~rat] - fire.pos[~rat]
    shift[:, 1:] -= np.median(shift[:, 1:], axis=0)  # the free translations in y and z
    assert np.abs(shift).max() < 1e-5
