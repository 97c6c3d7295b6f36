"""The jammed-packing protocol: targets, statics, determinism, the stored fixture."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import RunFailure
from granshock_cli.md.fire import FireParams
from granshock_cli.md.jit import set_threads
from granshock_cli.scenes import build, disordered
from granshock_cli.scenes.disordered import (
    effective_force_tol,
    initial_state,
    push_off_skin,
    stage_pressures,
)
from tests.conftest import pack_config
from tests.data.compare import (
    POS_TOL_DELTA0,
    STATE_RTOL,
    contact_network,
    packing_differences,
)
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


@pytest.mark.portable
def test_pack_is_thread_independent():
    """Bit for bit on one machine (same BLAS kernels): 1 and 2 threads."""
    out = []
    for threads in (1, 2):
        set_threads(threads)
        out.append(build(pack_config(target__delta0=1e-3, scene__n_particles=120)).pos)
    set_threads(1)
    assert np.array_equal(out[0], out[1])


@pytest.mark.portable
def test_the_stored_fixture_is_what_the_protocol_builds(jammed):
    """tests/data/jammed_300.h5 stands in for a FIRE run in every session; if the
    protocol or the kernels change its result, this says so (rebuild it with
    python -m tests.data.make_fixtures). The fixture was built on another CPU,
    so the comparison is to physics tolerances (tests/data/compare.py: positions
    to 1e-4 delta0, the same contact network, delta0 and the pressure to 1e-9),
    not bit for bit: OpenBLAS's per-CPU kernels round the Newton polish
    differently (docs/reproducibility.md). Bit identity is tested on one
    machine: test_pack_is_thread_independent, tests/integration/test_reproducible.py."""
    fresh = build(jammed_config())
    assert packing_differences(fresh, jammed) == []
    # the network check is well posed: no contact of the force network is within
    # 10x the position tolerance of opening, no gap of closing (measured: 2.7e-5 d,
    # 140x the 2e-7 d two grains may move apart within it)
    loose = 2 * POS_TOL_DELTA0 * jammed.diagnostics["delta0"]
    assert contact_network(jammed, loose).margin > 10 * loose


@pytest.mark.portable
def test_the_fixture_comparison_sees_small_changes(jammed):
    """The tolerances can fail: one grain moved by 10x the position tolerance,
    the pressure off by 10x STATE_RTOL, the mean contact force off by 10 contacts'
    worth, one contact of the force network opened."""
    same = dataclasses.replace(jammed, pos=jammed.pos.copy(),
                               diagnostics=dict(jammed.diagnostics))
    assert packing_differences(same, jammed) == []
    delta0 = jammed.diagnostics["delta0"]
    moved = dataclasses.replace(same, pos=jammed.pos.copy())
    moved.pos[150, 0] += 10 * POS_TOL_DELTA0 * delta0
    assert [d.split(":")[0] for d in packing_differences(moved, jammed)] == ["positions"]
    pressed = dataclasses.replace(same, diagnostics={
        **jammed.diagnostics, "pressure": jammed.diagnostics["pressure"] * (1 + 10 * STATE_RTOL)})
    assert [d.split(":")[0] for d in packing_differences(pressed, jammed)] == [
        "diagnostics['pressure']"]
    # the mean contact force may move by what the loose rattler contacts change in
    # its count (one more: 1 / n_all), not by 10x that
    d = jammed.diagnostics
    n_all = d["n_contacts"] + d["n_wall_contacts"]
    one_more = d["mean_contact_force"] * n_all / (n_all + 1)
    ten_off = d["mean_contact_force"] * (1 - 10 / n_all)
    for mean, found in ((one_more, []), (ten_off, ["diagnostics['mean_contact_force']"])):
        shifted = dataclasses.replace(same, diagnostics={**d, "mean_contact_force": mean})
        assert [x.split(":")[0] for x in packing_differences(shifted, jammed)] == found
    # the grain of the smallest overlap of the network (overlap_min, 0.027 delta0)
    # pulled off its neighbour: the positions and the network say so
    ly = jammed.box.ly

    def apart(p):  # the separation of a pair, minimum image in y
        d = jammed.pos[p[0]] - jammed.pos[p[1]]
        return d - [0.0, ly * np.round(d[1] / ly)]

    i, j = min(contact_network(jammed, 0.0).pairs,
               key=lambda p: jammed.radius[p[0]] + jammed.radius[p[1]] - np.hypot(*apart(p)))
    opened = dataclasses.replace(same, pos=jammed.pos.copy())
    opened.pos[i] += apart((i, j)) * 0.03 * delta0 / np.hypot(*apart((i, j)))
    found = [d.split(":")[0] for d in packing_differences(opened, jammed)]
    assert found[:2] == ["positions", "force network"]


def test_stage_pressures_descend_by_decades_to_the_target():
    assert stage_pressures(1e-4) == pytest.approx([1e-2, 1e-3])
    assert stage_pressures(5e-3) == []  # already within a decade of the start


def test_force_tol_is_raised_to_the_float64_floor(jammed):
    notes = []
    s = jammed.system()
    assert effective_force_tol(s, 1e-3, 1e-9, notes.append) == 1e-9 and notes == []
    raised = effective_force_tol(s, 1e-9, 1e-9, notes.append)  # delta0 far below d eps
    assert raised > 1e-9 and "float64" in notes[0]


# ---- a minimisation that stalls ----
# A constructed stall: the packer's own guard against tolerances below the float64
# floor (effective_force_tol) is switched off and force_tol set to 1e-12, about 5x
# below the floor of this packing (N = 120, delta0 = 1e-3, seed 3: FIRE stalls at
# residuals of 4.8e-12 to 5.6e-12, measured), inside the 10x where stalls are
# judged. The stall window is cut to 2000 iterations so the whole protocol takes
# a second; the detector's logic does not depend on the length.
STALL_TOL = 1e-12


@pytest.fixture
def stalling(monkeypatch):
    monkeypatch.setattr(disordered, "effective_force_tol", lambda system, d, tol, log: tol)
    monkeypatch.setattr(disordered, "FireParams", functools.partial(FireParams,
                                                                    stall_window=2000))

    def pack(**overrides):
        notes = []
        cfg = pack_config(target__delta0=1e-3, scene__n_particles=120,
                          minimize__force_tol=STALL_TOL, **overrides)
        return build(cfg, log=notes.append), notes

    return pack


def test_a_stall_within_the_accept_factor_is_accepted_with_a_warning(stalling):
    p, notes = stalling(minimize__stall_accept_factor=10.0)
    d = p.diagnostics
    # FIRE restarted (3 times, max_restarts) before giving up on the last stage
    assert d["fire_restarts"] >= 3
    assert any("FIRE restarted 3 times after stalls" in n for n in notes)
    assert "FIRE stalled (no_progress, 3 restarts)" in d["fire_warning"]
    assert "accepted, within minimize.stall_accept_factor = 10" in d["fire_warning"]
    assert any(n.startswith("warning: ") for n in notes)
    # the residual the diagnostics measure on the sorted packing is the accepted
    # one: above the unreachable tolerance, within the factor of it
    assert 3.0 * STALL_TOL < d["force_residual"] <= 10.0 * STALL_TOL


def test_a_stall_beyond_the_accept_factor_fails_saying_what_to_change(stalling):
    with pytest.raises(RunFailure, match=r"FIRE did not converge \(no_progress\) at stage "
                       r"'delta round \d+' .* and 3 restarts: .*beyond "
                       r"minimize.stall_accept_factor = 3\b") as err:
        stalling()
    assert err.value.exit_code == 1
    assert "loosen minimize.force_tol" in err.value.hint
    assert "raise minimize.stall_accept_factor" in err.value.hint


def fire_only_config():
    """The fixture's config with the tight stage left to FIRE (minimize.newton
    false): the stall detector acts only on FIRE at the final tolerance, which
    Newton's polish otherwise replaces."""
    cfg = jammed_config()
    return cfg.model_copy(update={"minimize": cfg.minimize.model_copy(update={"newton": False})})


def test_a_packing_that_does_not_stall_is_unchanged_by_the_detector(monkeypatch):
    """With the detector off, or at a window of 200 iterations (1000x shorter
    than the default), the FIRE-only protocol gives the packing it gives at the
    default window bit for bit, with no restart. The comparison can see a
    detector that acts: at 100 iterations the final rounds' plateaus within 10x
    of the tolerance are judged stalls, and the packing fails (measured)."""
    reference = build(fire_only_config())
    for window in (0, 200):
        monkeypatch.setattr(disordered, "FireParams",
                            functools.partial(FireParams, stall_window=window))
        fresh = build(fire_only_config())
        assert np.array_equal(fresh.pos, reference.pos), window
        assert fresh.diagnostics["fire_iterations"] == reference.diagnostics["fire_iterations"]
        assert "fire_restarts" not in fresh.diagnostics
    monkeypatch.setattr(disordered, "FireParams",
                        functools.partial(FireParams, stall_window=100))
    with pytest.raises(RunFailure, match=r"no_progress\) at stage 'delta round \d+' .* and 3 "
                       r"restarts"):
        build(fire_only_config())


def test_stalls_are_judged_only_at_the_final_tolerance(monkeypatch):
    """The loose stages and the overlap hunt run with the detector off: FIRE is
    asked for a stall window only at the final force_tol."""
    import granshock_cli.scenes.disordered as mod

    seen = []
    plain = mod.minimize

    def spy(system, params, *args, **kwargs):
        seen.append((params.force_tol, params.stall_window))
        return plain(system, params, *args, **kwargs)

    monkeypatch.setattr(mod, "minimize", spy)
    build(pack_config(target__delta0=1e-3, scene__n_particles=120, minimize__newton=False))
    loose = [w for tol, w in seen if tol > 1e-9]
    tight = [w for tol, w in seen if tol <= 1e-9]
    assert loose and set(loose) == {0}
    assert tight and set(tight) == {FireParams().stall_window}


def test_the_push_off_skin_is_capped_by_the_period_and_never_narrower():
    cfg = pack_config(scene__n_particles=120, minimize__push_off_skin=0.5)
    system = initial_state(cfg)
    room = 0.45 * system.box.ly - 2.0 * system.radius.max()
    assert room > 0.5 and push_off_skin(cfg, system) == 0.5
    assert push_off_skin(pack_config(scene__n_particles=120), system) == 0.1  # neighbors.skin
    assert push_off_skin(pack_config(scene__n_particles=120, minimize__push_off_skin=0.05),
                         system) == 0.1
    # the widest skin the config allows is more than this short period takes
    widest = pack_config(scene__n_particles=120, minimize__push_off_skin=2.0)
    assert push_off_skin(widest, system) == room < 2.0


def test_the_stall_keys_at_their_defaults_change_no_hash():
    """Packing caches from before the keys keep their names; other values are
    other packings."""
    plain = cfgmod.config_hash(pack_config())
    assert cfgmod.config_hash(pack_config(minimize__stall_accept_factor=3.0)) == plain
    assert cfgmod.config_hash(pack_config(minimize__stall_accept_factor=10.0)) != plain
    assert cfgmod.config_hash(pack_config(minimize__push_off_skin=0.5)) != plain


def test_large_packings_are_renumbered_by_x_and_still_pass(monkeypatch):
    """From SORT_MIN grains on every minimisation starts from the grains in x order
    (memory locality); the packing still meets the protocol's targets, checked by
    the naive O(N^2) code, and below SORT_MIN nothing is renumbered."""
    from granshock_cli.md.system import System

    calls = []
    original = System.reorder

    def spy(self, order):
        calls.append(bool(np.all(np.diff(self.pos[order, 0]) >= 0)))
        original(self, order)

    monkeypatch.setattr(System, "reorder", spy)
    build(pack_config(target__delta0=1e-3))
    assert calls == []  # 300 grains: below SORT_MIN
    monkeypatch.setattr(disordered, "SORT_MIN", 100)
    p = build(pack_config(target__delta0=1e-3))
    assert len(calls) >= 3 and all(calls)  # every minimisation, each in x order
    d = p.diagnostics
    assert d["delta0"] == pytest.approx(1e-3, rel=5e-3)
    f, _, _ = forces_energy_virial(p.pos, p.radius, p.box.ly, p.box.x_lo, p.box.x_hi, 2.5,
                                   "hertz")
    assert np.hypot(f[:, 0], f[:, 1]).max() / d["mean_contact_force"] <= 1.01e-9
    assert d["stress_anisotropy"] <= 0.02
