"""The hexagonal crystal and the chain against their closed-form geometry and statics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.scenes import build
from tests.conftest import pack_config
from tests.naive import forces_energy_virial


def crystal(kind, **kw):
    kw.setdefault("scene__polydispersity", 0.0)
    return build(pack_config(scene__kind=kind, **kw))


def neighbour_distances(p):
    """Centre distances of every pair closer than 1.5 d (naive, minimum image in y)."""
    d = p.pos[:, None, :] - p.pos[None, :, :]
    d[..., 1] -= p.box.ly * np.round(d[..., 1] / p.box.ly)
    r = np.hypot(d[..., 0], d[..., 1])
    iu = np.triu_indices(p.n, 1)
    r = r[iu]
    return r[r < 1.5]


@pytest.mark.parametrize("delta0", [0.0, 1e-3, 2e-2])
def test_hexagonal_neighbours_six_at_one_spacing(delta0):
    p = crystal("hexagonal", scene__n_particles=200, target__delta0=delta0)
    r = neighbour_distances(p)
    spacing = 1.0 - delta0 if delta0 > 0 else 1.0
    assert np.allclose(r, spacing, rtol=0, atol=1e-12)
    # a triangular lattice has 3 bonds per site; periodic in y, walls in x, so the
    # two wall columns miss their outer bonds: 3N - (2 per grain of both walls)
    n_wall_grains = 2 * round(p.box.ly / spacing)
    assert len(r) == 3 * p.n - n_wall_grains
    assert p.diagnostics["delta0"] == pytest.approx(delta0, abs=1e-14)


@pytest.mark.parametrize("kind", ["hexagonal", "chain"])
def test_ordered_scenes_are_force_balanced_walls_included(kind):
    p = crystal(kind, scene__n_particles=120, target__delta0=5e-3)
    f, _, _ = forces_energy_virial(p.pos, p.radius, p.box.ly, p.box.x_lo, p.box.x_hi, 2.5,
                                   "hertz")
    scale = float(p.law.pair_eps(0.5, 0.5)) * 5e-3**1.5
    # the wall overlap is solved in closed form: the residual is rounding only
    assert np.abs(f).max() < 1e-9 * scale
    assert p.diagnostics["force_residual"] < 1e-9


def lattice(p):
    """(columns, rows, spacing) of a built crystal."""
    xs = np.unique(np.round(p.pos[:, 0], 9))
    return len(xs), p.n // len(xs), 1.0 - p.diagnostics["delta0"]


def test_crystal_stress_is_the_lattice_sum():
    """sigma_yy counted bond by bond: every column has ny vertical bonds (dy = a,
    each f a), every pair of neighbouring columns 2 ny bonds at 30 degrees from x
    (dy = a/2, each f a/4); the walls push along x only. So sigma_yy = f (nx +
    (nx - 1)/2) / lx exactly, which tends to the bulk sqrt(3) f / a."""
    delta0 = 1e-2
    p = crystal("hexagonal", scene__n_particles=400, target__delta0=delta0)
    nx, ny, _ = lattice(p)
    f = float(p.law.pair_eps(0.5, 0.5)) * delta0**1.5
    want = f * (nx + (nx - 1) / 2.0) / p.box.lx
    assert p.diagnostics["sigma_yy"] == pytest.approx(want, rel=1e-12)
    assert nx * ny == p.n


@pytest.mark.parametrize("kind", ["hexagonal", "chain"])
def test_a_target_pressure_gives_that_pressure(kind):
    """The overlap is solved from the bulk law (chain: P = f; crystal: P = sqrt(3) f /
    a); the crystal's box pressure also counts the two wall layers, an O(1/nx)
    difference."""
    target = 1e-4
    p = crystal(kind, scene__n_particles=400, target__pressure=target)
    delta0 = p.diagnostics["delta0"]
    f = float(p.law.pair_eps(0.5, 0.5)) * delta0**1.5
    if kind == "chain":
        assert f == pytest.approx(target, rel=1e-12)
        assert p.diagnostics["pressure"] == pytest.approx(target, rel=1e-12)
    else:
        assert math.sqrt(3.0) * f / (1.0 - delta0) == pytest.approx(target, rel=1e-12)
        nx, _, _ = lattice(p)
        assert p.diagnostics["pressure"] == pytest.approx(target, rel=1.0 / nx)


def test_sonic_vacuum_chain_touches_without_force():
    p = crystal("chain", scene__n_particles=50, target__delta0=0.0)
    gaps = np.diff(p.pos[:, 0]) - 2 * p.radius[:-1]
    assert np.all(gaps >= 0) and np.all(gaps < 1e-12)
    assert p.diagnostics["pressure"] == 0.0 and p.diagnostics["n_contacts"] == 0
    assert np.all(p.pos[:, 1] == p.pos[0, 1])


@pytest.mark.parametrize(("delta0", "skin", "rows"), [(0.0, 0.1, 3), (2e-2, 0.1, 3),
                                                      (1e-3, 0.5, 4), (0.0, 1.2, 5)])
def test_minimal_height_has_the_fewest_rows_the_list_allows(delta0, skin, rows):
    """scene.height: minimal keeps the full crystal's columns (so its box length and
    the shock's path) and the fewest rows whose period is at least twice the
    neighbour cutoff 2 R + skin; the lattice stays triangular across the seam."""
    kw = {"scene__n_particles": 1500, "scene__aspect_ratio": 12.0, "target__delta0": delta0,
          "neighbors__skin": skin}
    full = crystal("hexagonal", scene__height="full", **kw)
    mini = crystal("hexagonal", **kw)
    nx_full, ny_full, a = lattice(full)
    nx, ny, _ = lattice(mini)
    assert (nx_full, ny_full) == (150, 10) and (nx, ny) == (150, rows)
    assert mini.box.lx == full.box.lx and mini.box.ly == pytest.approx(rows * a, rel=1e-15)
    twice = 2.0 * (1.0 + skin)
    assert mini.box.ly >= twice > (rows - 1) * a or rows == 3
    r = neighbour_distances(mini)
    assert np.allclose(r, a, rtol=0, atol=1e-12)
    assert len(r) == 3 * mini.n - 2 * rows  # six neighbours, less the walls' outer bonds
    assert mini.diagnostics["force_residual"] < 1e-9
    for key in ("delta0", "sigma_xx", "sigma_yy", "pressure", "packing_fraction"):
        assert mini.diagnostics[key] == pytest.approx(full.diagnostics[key], rel=1e-12,
                                                      abs=1e-300), key


def test_height_is_a_hexagonal_key():
    """Default minimal for the crystal; full for the scenes that have no other height,
    where the resolved config leaves it out (their packings keep their hashes)."""
    from granshock_cli import config as cfgmod

    assert pack_config(scene__kind="hexagonal", scene__polydispersity=0.0).scene.height == \
        "minimal"
    for kind in ("disordered", "chain"):
        cfg = pack_config(scene__kind=kind)
        assert cfg.scene.height == "full" and "height" not in cfgmod.resolved(cfg)["scene"]
        with pytest.raises(Exception, match="height: minimal applies to hexagonal"):
            pack_config(scene__kind=kind, scene__height="minimal")
    hexagonal = pack_config(scene__kind="hexagonal", scene__height="full")
    assert cfgmod.resolved(hexagonal)["scene"]["height"] == "full"


def _reference3d():
    """benchmarks/reference: the LAMMPS harness's own fcc builder and O(N^2) model forces,
    written apart from granshock's scenes."""
    import sys
    from pathlib import Path

    ref = Path(__file__).resolve().parents[3] / "benchmarks" / "reference"
    sys.path.insert(0, str(ref))
    import lammps_ref3d
    import validate_lammps3d

    return lammps_ref3d, validate_lammps3d


@pytest.mark.parametrize("delta0", [1e-3, 1e-2])
def test_fcc_lattice_is_the_harness_crystal_and_force_balanced(delta0):
    from granshock_cli.md.contact import ContactLaw
    from granshock_cli.scenes.crystal import fcc_lattice

    l3, v3 = _reference3d()
    pos, radius, x_hi, period = fcc_lattice(ContactLaw(), 6, 2, delta0)
    ref = l3.fcc_crystal(6, 2, 2, delta0)
    assert np.allclose(pos, ref["pos"], rtol=0, atol=1e-14)  # same lattice, to round-off
    assert x_hi == pytest.approx(ref["x_hi"], abs=1e-14)
    assert period == pytest.approx(ref["y_hi"], abs=1e-14) and period == ref["z_hi"]
    f, *_ = v3.model_forces3d(pos, radius, 0.0, x_hi, (period, period))
    f0 = l3.fcc_contact_stiffness(delta0)[1]
    # each of the 12 contacts carries f0; the sums cancel by symmetry to round-off of f0
    assert np.abs(f).max() < 1e-11 * f0
    # the counter-check: a crystal whose walls are not balanced has a net force ~ f0
    f_bad, *_ = v3.model_forces3d(pos, radius, 0.0, 1.001 * x_hi, (period, period))
    assert np.abs(f_bad).max() > 0.1 * f0


@pytest.mark.parametrize(("n", "aspect"), [(2000, 4.0), (20000, 2.0), (100, 1.0)])
def test_fcc_layers_give_the_count_and_the_shape_asked(n, aspect):
    from granshock_cli.scenes.crystal import fcc_layers

    nx, cells = fcc_layers(n, aspect)
    layer = 2 * cells**2
    assert abs(nx * layer - n) <= layer / 2  # the layer count is rounded
    # the cube root is rounded: cells off by <= 1/2 moves N / cells^3, so the aspect,
    # by a factor (1 + 1/(2 cells))^3 ~ 1 + 1.5 / cells, plus the layers' rounding
    assert nx / (2 * cells) == pytest.approx(aspect, rel=1.5 / cells + 0.5 / nx)
