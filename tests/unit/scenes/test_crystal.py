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
