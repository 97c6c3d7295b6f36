"""md/parts.py: a new contact model is one new part.

The linear spring (:class:`Hookean`) is a normal part of its own, not the power
law at alpha = 2; composed with the normal dashpot and integrated by the real
kernels (the 2D Verlet step: pairs and walls; the chain's sweep), a head-on
collision follows the damped harmonic oscillator m_eff delta'' + eta delta' +
k delta = 0 (the dashpot's force on grain i is -eta v_n along the line of
centres, md/forces.row_forces; the ODE holds while delta > 0, the dashpot
acting on every overlapping contact even where the total force pulls):
contact time pi / omega_d and restitution e = exp(-zeta pi / sqrt(1 - zeta^2)),
omega_0 = sqrt(k / m_eff), zeta = eta / (2 sqrt(k m_eff)), omega_d = omega_0
sqrt(1 - zeta^2).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
import pytest

from granshock_cli.md import chain, integrate, parts
from granshock_cli.md.bundles import Law, law_terms
from granshock_cli.md.chain import ChainSystem, ChainVerlet
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.parts import Dashpot, Hookean, NoDamping, PowerLaw, normal_energy
from granshock_cli.md.system import Box, System

K = 1.0  # spring stiffness [E* d]
ZETA = 0.2  # damping ratio of the damped collisions
V_IN = 1e-2  # approach speed [d / t]: the largest overlap V_IN / omega_0 ~ 6e-3 d
OMEGA_DT = 1e-3  # omega_0 dt
R = 0.5
MASS = math.pi * R**2


def _use(monkeypatch, law: Law) -> None:
    """Make the drivers integrate with the kernel bundle ``law`` (no config reaches
    a Hookean part: the drivers take their bundle from law_terms)."""
    for module in (integrate, chain):
        monkeypatch.setattr(module, "law_terms", lambda contact, eta=0.0: law)


def _two_grains(kind: str):
    """Two equal grains touching at x = 10 and closing at V_IN (``pair``: the 2D
    kernels; ``chain``: the 1D sweep), or one grain touching the far wall
    (``wall``); returns (driver maker, overlap, normal relative speed, m_eff)."""
    box = Box(0.0, 20.0, 10.0)
    law = ContactLaw(2.0, "constant", K)  # the packing's own law; the bundle is the test's
    if kind == "wall":
        s = System(np.array([[19.5, 5.0]]), np.array([[V_IN, 0.0]]), np.array([R]),
                   np.array([MASS]), box, law)

        def overlap():
            return R - (box.x_hi - s.pos[0, 0])

        return s, VelocityVerlet, overlap, lambda: s.vel[0, 0], MASS
    pos = np.array([[9.5, 5.0], [10.5, 5.0]])
    vel = np.array([[0.5 * V_IN, 0.0], [-0.5 * V_IN, 0.0]])
    radius, mass = np.full(2, R), np.full(2, MASS)
    if kind == "chain":
        s = ChainSystem(pos, vel, radius, mass, box, law)
        driver = ChainVerlet
    else:
        s = System(pos, vel, radius, mass, box, law)
        driver = VelocityVerlet

    def overlap():
        return 2 * R - math.hypot(*(s.pos[1] - s.pos[0]))

    return s, driver, overlap, lambda: s.vel[0, 0] - s.vel[1, 0], 0.5 * MASS


def collide(kind: str, zeta: float, monkeypatch):
    """(contact time, restitution, dissipated energy / kinetic energy lost, omega_0 dt)
    of one collision: the step where the overlap turns negative, the crossing
    interpolated linearly between the two steps."""
    s, driver, overlap, speed, m_eff = _two_grains(kind)
    omega0 = math.sqrt(K / m_eff)
    eta = 2.0 * zeta * math.sqrt(K * m_eff)
    damping = Dashpot(eta=eta) if zeta > 0 else NoDamping()
    _use(monkeypatch, Law(normal=Hookean(k=K), damping=damping))
    dt = OMEGA_DT / omega0
    vv = driver(s, dt, piston=Piston(0.0, 0.0), eta=eta)
    vv.prime()
    u_in = speed()
    before = now = 0.0
    while now >= 0.0 and vv.step < 20 * round(math.pi / OMEGA_DT):
        before = now
        vv.run(1)
        now = overlap()
    t_end = (vv.step - 1 + before / (before - now)) * dt
    e = speed() / -u_in
    lost = 0.5 * m_eff * u_in**2 * (1.0 - e**2)
    return t_end, e, (vv.dissipated / lost if zeta > 0 else vv.dissipated), omega0


def closed_form(zeta: float, omega0: float):
    """(contact time, restitution) of the damped harmonic oscillator."""
    root = math.sqrt(1.0 - zeta**2)
    return math.pi / (omega0 * root), math.exp(-zeta * math.pi / root)


@pytest.mark.parametrize("kind", ["pair", "wall", "chain"])
def test_elastic_hookean_collision_restores_the_speed(kind, monkeypatch):
    """Without damping e = 1 to 1e-6 and the contact lasts pi / omega_0: velocity
    Verlet conserves a harmonic oscillator's energy up to an oscillating error
    O((omega_0 dt)^2) = 1e-6 (measured |e - 1| = 1.2e-7, 3.2e-7 at omega_0 dt =
    2e-3), and its frequency is off by (omega_0 dt)^2 / 24; the crossing is
    interpolated between steps, a straight line there to O(omega_0 dt)^2 of a
    step (measured 4e-8 relative). So 1e-6 for e and 1e-5 relative for the time."""
    t_end, e, dissipated, omega0 = collide(kind, 0.0, monkeypatch)
    t_th, _ = closed_form(0.0, omega0)
    assert abs(e - 1.0) < 1e-6
    assert t_end == pytest.approx(t_th, rel=1e-5)
    assert dissipated == 0.0


@pytest.mark.parametrize("kind", ["pair", "wall", "chain"])
def test_damped_hookean_collision_is_the_damped_oscillator(kind, monkeypatch):
    """With the dashpot at zeta = 0.2, e = 0.527 and the contact time 1.02 pi / omega_0.

    The discrete dashpot is first order in dt: it acts from the first step with
    an overlap (not from the touching instant, an impulse eta v dt / 2 missed)
    and takes the half-kicked velocity (half a step late); each shifts e by up
    to about zeta omega_0 dt = 2e-4 relative (measured: 4e-5 here, 5.7e-4 at
    omega_0 dt = 2e-3). The tolerance is 5 zeta omega_0 dt = 1e-3 relative,
    against 1 - e = 0.47 (the elastic e = 1 lies 900 tolerances away). The
    contact time is off by about one step at most (the onset; measured -0.31
    dt): 2 dt. The dissipation the kernels book (trapezoid rule in time, the
    power of a dashpot switched on between steps) matches the kinetic energy
    lost to O(zeta omega_0 dt) (measured 2.0e-4): 1e-3 relative.
    """
    t_end, e, booked, omega0 = collide(kind, ZETA, monkeypatch)
    t_th, e_th = closed_form(ZETA, omega0)
    assert 1.0 - e_th > 0.4
    assert e == pytest.approx(e_th, rel=5 * ZETA * OMEGA_DT)
    assert t_end == pytest.approx(t_th, abs=2 * OMEGA_DT / omega0)
    assert booked == pytest.approx(1.0, rel=1e-3)


def _shock(jammed, monkeypatch, law: Law, eta: float, chain_scene: bool):
    """200 steps of a piston at 0.1 d/t (strong: many contacts open and close) into
    the stored jammed packing or a 100-grain chain, under ``law``."""
    _use(monkeypatch, law)
    if chain_scene:
        n = 100
        x = np.arange(n) * 0.999 + 0.5
        s = ChainSystem(np.column_stack([x, np.zeros(n)]), np.zeros((n, 2)), np.full(n, R),
                        np.full(n, MASS), Box(0.0, x[-1] + 0.5, 4.0), ContactLaw(2.0, "constant",
                                                                                 K))
        vv = ChainVerlet(s, 0.02, piston=Piston(0.0, 0.1), eta=eta)
    else:
        p = jammed
        s = System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box,
                   ContactLaw(2.0, "constant", K), skin=p.skin)
        vv = VelocityVerlet(s, 0.02, piston=Piston(p.box.x_lo, 0.1), eta=eta)
    vv.prime()
    vv.run(200)
    return s.pos.copy(), s.vel.copy(), s.force.copy(), vv.totals.copy()


@pytest.mark.parametrize(("eta", "chain_scene"), [(0.0, False), (0.3, False), (0.0, True)])
def test_hookean_part_is_the_power_law_at_alpha_2(jammed, monkeypatch, eta, chain_scene):
    """A Hookean part of stiffness k runs bit for bit as today's law at alpha = 2 with
    the constant prefactor eps = k (k delta = eps delta^1, the same products): the
    2D step with and without dashpot; the elastic chain, where the Hookean part
    takes the vectorized sweep and the power law at alpha = 2 the scalar one.
    (A damped chain sums the dashpot power in another order on the two paths.)"""
    damping = Dashpot(eta=eta) if eta > 0 else NoDamping()
    power = law_terms(ContactLaw(2.0, "constant", K), eta)
    assert isinstance(power.normal, PowerLaw)
    runs = [_shock(jammed, monkeypatch, law, eta, chain_scene)
            for law in (power, Law(normal=Hookean(k=K), damping=damping))]
    assert runs[0][3][0] > 0.0  # the piston did work
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)


def test_energies_of_the_normal_parts():
    """U = k delta^2 / 2 for the spring, eps delta^alpha / alpha for the power law,
    from the force magnitude each kernel already has."""
    d = 3e-3
    assert normal_energy(Hookean(k=2.0), 2.0 * d, d) == pytest.approx(d * d)
    law = law_terms(ContactLaw(2.5, "constant", 1.5)).normal
    assert normal_energy(law, 1.5 * d**1.5, d) == pytest.approx(1.5 / 2.5 * d**2.5, rel=1e-15)


class Stiffer(NamedTuple):
    """A normal part no slot has an implementation for."""

    k: float


def _doubled(normal, d):
    return 2.0 * normal.k * d


def _tripled(normal, d):
    return 3.0 * normal.k * d


def test_a_slot_calls_its_tables_implementation_in_python_and_compiled_code():
    """The factory's function picks the implementation by the part's class, in Python
    and once compiled (2 k d for Hookean, 3 k d for a part entered into the table
    after the slot was made: adding a part is one table entry); the library slots
    give the closed forms k d and eps d^(3/2) (Hertz) both ways."""
    table = {Hookean: _doubled}
    twice = parts._slot("twice", table, "2 k d")
    compiled = numba.njit(lambda part, d: twice(part, d))
    assert twice(Hookean(k=2.0), 3.0) == compiled(Hookean(k=2.0), 3.0) == 12.0
    table[Stiffer] = _tripled
    assert twice(Stiffer(k=2.0), 3.0) == compiled(Stiffer(k=2.0), 3.0) == 18.0
    hertz = law_terms(ContactLaw(2.5, "constant", 1.0)).normal
    force = numba.njit(lambda part, eps, d: parts.normal_force(part, eps, d))
    for part, want in ((Hookean(k=2.0), 2.0 * 4e-3), (hertz, 1.5 * 4e-3**1.5)):
        assert parts.normal_force(part, 1.5, 4e-3) == pytest.approx(want, rel=1e-15)
        assert force(part, 1.5, 4e-3) == parts.normal_force(part, 1.5, 4e-3)


def test_a_slot_refuses_a_part_type_it_has_no_implementation_for():
    """A part no table entry names is an error naming the function and the type, in
    Python (TypeError) and when a kernel is compiled (Numba's TypingError); the
    known part of the same call passes (above), so the refusal is the type's."""
    with pytest.raises(TypeError, match=r"normal_force: no implementation for a part of "
                                        r"type Stiffer \(known: PowerLaw, Hookean\)"):
        parts.normal_force(Stiffer(k=1.0), 1.0, 1e-3)
    with pytest.raises(TypeError, match="line_damping: no implementation for a part of type "
                                        "float"):
        parts.line_damping(0.5, 1.0, 1e-3)
    kernel = numba.njit(lambda part: parts.normal_force(part, 1.0, 1e-3))
    with pytest.raises(numba.core.errors.TypingError,
                       match="normal_force: no implementation for a part of type Stiffer"):
        kernel(Stiffer(k=1.0))
    damp = numba.njit(lambda part: parts.dissipates(part))
    with pytest.raises(numba.core.errors.TypingError,
                       match="dissipates: no implementation for a part of type float64"):
        damp(0.5)


def test_a_slot_refuses_implementations_with_different_parameters():
    """Every implementation of a slot takes the same parameters (Numba matches
    each to the one typing signature): a table mixing (normal, d) with (normal,
    eps, d) is refused when the slot is made; one signature is accepted."""
    with pytest.raises(TypeError, match="does not take the parameters"):
        parts._slot("mixed", {Hookean: _doubled, PowerLaw: parts._power_force}, "mixed")
    assert parts._slot("same", {Hookean: _doubled, Stiffer: _tripled}, "same")(
        Stiffer(k=1.0), 1.0) == 3.0
