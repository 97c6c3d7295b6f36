"""The jammed-packing protocol: targets, statics, determinism, the stored fixture."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.jit import set_threads
from granshock_cli.scenes import build
from granshock_cli.scenes.disordered import effective_force_tol, stage_pressures
from tests.conftest import pack_config
from tests.data.make_fixtures import jammed_config
from tests.naive import forces_energy_virial


@pytest.mark.parametrize("delta0", [1e-2, 1e-4])
def test_hits_the_overlap_target_force_balanced(delta0):
    p = build(pack_config(target__delta0=delta0))
    d = p.diagnostics
    assert d["delta0"] == pytest.approx(delta0, rel=5e-3)  # target_tol 1e-3, +contacts
    f, _, _ = forces_energy_virial(p.pos, p.radius, p.box.ly, p.box.x_lo, p.box.x_hi, 2.5,
                                   "hertz")
    # the residual, recomputed by the naive O(N^2) code, is the FIRE tolerance
    assert np.hypot(f[:, 0], f[:, 1]).max() / d["mean_contact_force"] <= 1.01e-9
    assert d["stress_anisotropy"] <= 0.02
    # a jammed frictionless packing is nearly isostatic: Z of the network above 4
    assert 3.9 < d["contact_number_no_rattlers"] < 5.5


def test_hits_the_pressure_target_and_the_walls_agree():
    d = build(pack_config(target__pressure=1e-4)).diagnostics
    assert d["pressure"] == pytest.approx(1e-4, rel=5e-3)
    # static balance: the contact virial equals the wall force per length
    assert d["sigma_xx"] == pytest.approx(d["wall_pressure_left"], rel=1e-6)
    assert d["sigma_xx"] == pytest.approx(d["wall_pressure_right"], rel=1e-6)


def test_rattlers_counted_independently(jammed):
    """Rattlers from the naive contact network (grains with < 3 contacts among
    non-rattlers, walls counted, removed until none is left)."""
    p = jammed
    dd = p.pos[:, None] - p.pos[None]
    dd[..., 1] -= p.box.ly * np.round(dd[..., 1] / p.box.ly)
    touch = np.hypot(dd[..., 0], dd[..., 1]) < p.radius[:, None] + p.radius[None]
    np.fill_diagonal(touch, False)
    walls = ((p.pos[:, 0] < p.radius) | (p.pos[:, 0] > p.box.x_hi - p.radius)).astype(int)
    alive = np.ones(p.n, bool)
    while True:
        z = (touch & alive[None, :]).sum(axis=1) + walls
        drop = alive & (z < 3)
        if not drop.any():
            break
        alive &= ~drop
    assert p.diagnostics["n_rattlers"] == (~alive).sum()
    assert p.diagnostics["rattler_fraction"] == pytest.approx((~alive).mean(), rel=1e-15)


def test_packing_is_sorted_by_x(jammed):
    assert np.all(np.diff(jammed.pos[:, 0]) >= 0)


def test_pack_is_thread_independent():
    out = []
    for threads in (1, 2):
        set_threads(threads)
        out.append(build(pack_config(target__delta0=1e-3, scene__n_particles=120)).pos)
    set_threads(1)
    assert np.array_equal(out[0], out[1])


def test_the_stored_fixture_is_what_the_protocol_builds(jammed):
    """tests/data/jammed_300.h5 stands in for a FIRE run in every session; if the
    protocol or the kernels change its result, this says so (rebuild it with
    python -m tests.data.make_fixtures)."""
    fresh = build(jammed_config())
    for name in ("pos", "radius", "mass"):
        assert np.array_equal(getattr(fresh, name), getattr(jammed, name)), name
    assert fresh.box == jammed.box and fresh.config_hash == jammed.config_hash
    skip = {"wall_seconds"}
    assert {k: v for k, v in fresh.diagnostics.items() if k not in skip} == {
        k: v for k, v in jammed.diagnostics.items() if k not in skip}


def test_stage_pressures_descend_by_decades_to_the_target():
    assert stage_pressures(1e-4) == pytest.approx([1e-2, 1e-3])
    assert stage_pressures(5e-3) == []  # already within a decade of the start


def test_force_tol_is_raised_to_the_float64_floor(jammed):
    notes = []
    s = jammed.system()
    assert effective_force_tol(s, 1e-3, 1e-9, notes.append) == 1e-9 and notes == []
    raised = effective_force_tol(s, 1e-9, 1e-9, notes.append)  # delta0 far below d eps
    assert raised > 1e-9 and "float64" in notes[0]
