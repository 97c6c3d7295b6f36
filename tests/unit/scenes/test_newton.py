"""Newton's method on a packing's enthalpy (scenes.newton).

References, each independent of the code under test:
* central finite differences of the generalized forces for the Hessian;
* FIRE (md.fire.minimize) from the same state for the minimum it reaches;
* the packing's own diagnostics (scenes.packing.diagnose) for the tolerances.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.scenes import build, newton
from granshock_cli.scenes import disordered as dis
from granshock_cli.scenes.law import pressure_guess
from granshock_cli.scenes.packing import contact_pairs, diagnose, find_rattlers
from tests.conftest import pack_config

P_FD = 1e-3  # pressure of the finite-difference state [E*]


def loose_state(n=300, delta0=1e-3, tol=dis.ROUND_TOL, seed=3):
    """A packing relaxed by FIRE to ``tol`` at the pressure of ``delta0``: where
    the protocol hands over to Newton."""
    cfg = pack_config(scene__n_particles=n, target__delta0=delta0, scene__seed=seed)
    system = dis.initial_state(cfg)
    relax = dis.Relaxer(system, cfg)
    p = pressure_guess(system.law, delta0)
    for ps in dis.stage_pressures(p):
        relax(ps, dis.STAGE_TOL, "stage", stress_tol=dis.STAGE_TOL)
    relax(p, tol, "round")
    return system, p, cfg


def network_rattlers(system):
    i, j, _, _ = contact_pairs(system)
    x = system.pos[:, 0]
    walls = ((system.radius > x) + (system.radius > system.box.x_hi - x)).astype(np.int64)
    return find_rattlers(system.n, i, j, walls)


def network_contacts(system):
    i, j, _, _ = contact_pairs(system)
    rat = network_rattlers(system)
    keep = ~(rat[i] | rat[j])
    lo, hi = np.minimum(i, j)[keep].tolist(), np.maximum(i, j)[keep].tolist()
    return sorted(zip(lo, hi, strict=True))


def shifted(system, dq):
    s = system.copy()
    s.box = system.box
    newton.apply(s, dq)
    return s


def forces(system, p):
    return newton.measure(system, p, "independent")[1]


@pytest.fixture(scope="module")
def handover():
    return loose_state()


def test_hessian_is_the_derivative_of_the_generalized_forces(handover):
    # dg = -H dq to O(dq^2) (central differences cancel the O(dq^2) term); dq
    # 1e-8 d is 1e-5 of the mean overlap, so no contact opens or closes
    system, p, _ = handover
    pairs, g, _, _ = newton.measure(system, p, "independent")
    h = newton.hessian(system, p, pairs)
    rng = np.random.default_rng(7)
    dq = rng.normal(size=g.size) * 1e-8
    fd = -(forces(shifted(system, dq), p) - forces(shifted(system, -dq), p)) / 2.0
    an = h @ dq
    # rattler pairs carry the secant, not the tangent, stiffness: compare the rest
    loose = np.zeros(system.n, dtype=bool)
    i, j, *_, loose_pair = pairs
    loose[i[loose_pair]] = loose[j[loose_pair]] = True
    keep = np.ones(g.size, dtype=bool)
    keep[: 2 * system.n] = ~np.repeat(loose, 2)
    scale = np.abs(an[keep]).max()
    err = np.abs(fd[keep] - an[keep]).max()
    assert err <= 1e-6 * scale
    # the box rows are in the comparison, and the periodic image couples Ly
    assert keep[-2:].all() and np.any(pairs[6] != 0)
    # a Hessian without the enthalpy's P on (Lx, Ly) is 100x further off (P is
    # small against the contact stiffness, so its term is ~1e-4 of the scale)
    wrong = h.tolil()
    wrong[-2, -1] = wrong[-1, -2] = 0.0
    assert np.abs(fd[keep] - (wrong.tocsr() @ dq)[keep]).max() > 100.0 * err


def test_relax_reaches_the_minimum_fire_reaches(handover):
    system, p, cfg = handover
    tol = 1e-9
    by_newton = system.copy()
    by_newton.box = system.box
    res = newton.relax(by_newton, p, "independent", tol, cfg.minimize.stress_tol)
    assert res.converged and res.negative_modes == 0
    d = diagnose(by_newton)
    assert d["force_residual"] <= tol
    assert abs(d["sigma_xx"] / p - 1.0) <= cfg.minimize.stress_tol
    assert abs(d["sigma_yy"] / p - 1.0) <= cfg.minimize.stress_tol
    by_fire = system.copy()
    by_fire.box = system.box
    dis.Relaxer(by_fire, cfg)(p, tol, "tight")
    # the same basin: the network's grains end within 1e-6 d (1e-3 of an
    # overlap) of FIRE's minimum, up to the free uniform y translation; rattlers
    # may sit anywhere in their cages
    net = ~network_rattlers(by_newton)
    shift = by_newton.pos[net] - by_fire.pos[net]
    shift -= np.median(shift, axis=0)
    assert np.abs(shift).max() < 1e-6
    assert abs(by_newton.box.lx / by_fire.box.lx - 1.0) < 1e-6
    assert abs(diagnose(by_fire)["delta0"] / d["delta0"] - 1.0) < 1e-4


def test_relax_takes_no_step_that_raises_the_residual():
    # a state far from the minimum of the pressure asked (FIRE stopped at 1 %
    # at three times it): whatever Newton does in five steps, |g| does not grow
    system, p, _ = loose_state(tol=dis.STAGE_TOL)
    target = p / 3.0
    g0 = forces(system, target)
    res = newton.relax(system, target, "independent", 1e-9, 1e-4, max_steps=5)
    g1 = forces(system, target)
    assert not res.converged and res.why
    assert g1 @ g1 <= g0 @ g0
    assert res.steps <= 5


def test_a_packing_is_the_same_with_and_without_newton():
    cfg = pack_config(scene__n_particles=300, target__delta0=1e-4)
    with_newton = build(cfg)
    fire_only = build(cfg.model_copy(update={"minimize": cfg.minimize.model_copy(
        update={"newton": False})}))
    a, b = with_newton.diagnostics, fire_only.diagnostics
    assert a["newton_steps"] > 0 and b["newton_steps"] == 0
    for d in (a, b):
        assert d["force_residual"] <= d["force_tol_effective"]
    assert abs(a["delta0"] / b["delta0"] - 1.0) < 1e-4
    # the force network is the same contacts (rattlers' touching contacts may
    # open or close: their overlaps go to zero either way)
    assert network_contacts(with_newton.system()) == network_contacts(fire_only.system())
    net = ~network_rattlers(with_newton.system())
    shift = with_newton.pos[net] - fire_only.pos[net]
    shift -= np.median(shift, axis=0)
    assert np.abs(shift).max() < 1e-5


def test_newton_is_left_out_of_the_resolved_form_at_its_default():
    cfg = pack_config()
    assert "newton" not in cfgmod.resolved(cfg)["minimize"]
    off = cfg.model_copy(update={"minimize": cfg.minimize.model_copy(update={"newton": False})})
    assert cfgmod.resolved(off)["minimize"]["newton"] is False
