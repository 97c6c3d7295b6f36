"""The 1D chain against the naive forces and against the 2D machinery on the same chain."""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli.md.chain import ChainSystem, ChainVerlet, not_a_line
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.integrate import Diverged, Piston, VelocityVerlet
from granshock_cli.md.system import Box, System
from tests.naive import forces_energy_virial

LAWS = [(2.0, "hertz"), (2.5, "hertz"), (2.5, "paper"), (3.0, "constant"), (2.7, "hertz")]
Y = 2.0


def line_state(n=60, seed=0, law=None, spacing=0.995, jitter=2e-3):
    """Equal-radius grains on y = Y with random overlaps (some apart) and velocities,
    the end grains pressed into the walls."""
    rng = np.random.default_rng(seed)
    x = 0.5 - 2e-3 + spacing * np.arange(n) + rng.uniform(-jitter, jitter, n)
    x[0] = 0.5 - 2e-3
    pos = np.column_stack([x, np.full(n, Y)])
    vel = np.column_stack([rng.normal(scale=1e-3, size=n), np.zeros(n)])
    radius = np.full(n, 0.5)
    box = Box(0.0, x[-1] + 0.5 - 1e-3, 4.0)
    return pos, vel, radius, np.pi * radius**2, box, law or ContactLaw()


def both(n=60, seed=0, law=None, **kw):
    pos, vel, radius, mass, box, law = line_state(n, seed, law, **kw)
    return (ChainSystem(pos.copy(), vel.copy(), radius, mass, box, law),
            System(pos.copy(), vel.copy(), radius, mass, box, law))


@pytest.mark.parametrize(("alpha", "kind"), LAWS)
def test_forces_and_observables_match_naive(alpha, kind):
    law = ContactLaw(alpha, kind, 0.8)
    c, _ = both(seed=1, law=law)
    summ = c.compute_forces()
    f, e, w = forces_energy_virial(c.pos, c.radius, c.box.ly, 0.0, c.box.x_hi, alpha, kind, 0.8)
    obs, totals = c.grain_observables()
    scale = np.abs(f).max()
    assert scale > 0 and summ.n_contacts > 20
    np.testing.assert_allclose(c.force, f, rtol=0, atol=1e-13 * scale)
    assert obs[:, 0].sum() == pytest.approx(e, rel=1e-12)
    assert obs[:, 1].sum() == pytest.approx(w[0, 0], rel=1e-12)
    assert summ.virial_xx == pytest.approx(w[0, 0], rel=1e-12)
    assert np.all(obs[:, 2:4] == 0.0) and np.all(c.vel[:, 1] == 0.0)
    assert totals[0] > 0.0 > totals[1]  # both end grains pressed into their walls


def test_observables_match_the_2d_system():
    """The (N, 7) table and its totals, which the recorder reads, as the 2D system
    computes them (the bond virial is rounded differently: 1e-15 relative)."""
    c, s = both(seed=2)
    oc, tc = c.grain_observables()
    os_, ts = s.grain_observables()
    np.testing.assert_allclose(oc, os_, rtol=1e-14, atol=1e-20)
    np.testing.assert_allclose(tc, ts, rtol=1e-14)


@pytest.mark.parametrize("eta", [0.0, 0.05])
@pytest.mark.parametrize(("alpha", "kind"), LAWS)
def test_dynamics_match_the_2d_machinery(alpha, kind, eta):
    """Both integrate the same equations with the same step: 3000 steps of a
    compressed chain hit by the piston agree to rounding (measured 1e-15 of the
    velocity scale without a dashpot, 1e-13 with it: the 2D dashpot goes through
    (v . dx) / r^2)."""
    law = ContactLaw(alpha, kind, 0.8)
    c, s = both(n=80, seed=3, law=law)
    runs = []
    for system, cls in ((c, ChainVerlet), (s, VelocityVerlet)):
        vv = cls(system, 0.02, piston=Piston(0.0, 2e-3), eta=eta)
        vv.prime()
        vv.run(3000)
        runs.append(vv)
    a, b = runs
    assert np.abs(c.pos - s.pos).max() < 1e-12
    assert np.abs(c.vel - s.vel).max() < 1e-9 * 2e-3
    assert a.work == pytest.approx(b.work, rel=1e-10)
    assert a.dissipated == pytest.approx(b.dissipated, rel=1e-10, abs=1e-300)
    assert a.max_overlap == b.max_overlap or a.max_overlap == pytest.approx(b.max_overlap,
                                                                            rel=1e-12)
    assert (a.dissipated > 0.0) == (eta > 0.0)


def test_a_wrong_bond_would_be_seen():
    """The comparison above can fail: a bond prefactor off by 1e-6 moves the
    velocities apart by ~2e-5 of their scale (measured), 10^4 x the tolerance."""
    c, s = both(n=80, seed=3)
    c.bond_eps *= 1.0 + 1e-6
    for system, cls in ((c, ChainVerlet), (s, VelocityVerlet)):
        vv = cls(system, 0.02, piston=Piston(0.0, 2e-3))
        vv.prime()
        vv.run(3000)
    assert np.abs(c.vel - s.vel).max() > 1e-6 * 2e-3


def test_only_the_active_prefix_moves():
    """Grains [0, n_active) are integrated and feel the first grain at rest; the
    rest keep their state, as in the 2D kernel."""
    c, s = both(n=50, seed=4)
    for system, cls in ((c, ChainVerlet), (s, VelocityVerlet)):
        vv = cls(system, 0.02, piston=Piston(0.0, 2e-3))
        vv.prime()
        vv.n_active = 20
        vv.run(500)
    pos0, vel0, *_ = line_state(n=50, seed=4)
    assert np.array_equal(c.pos[20:], pos0[20:]) and np.array_equal(c.vel[20:], vel0[20:])
    assert np.abs(c.pos - s.pos).max() < 1e-13
    assert np.abs(c.vel[:20] - vel0[:20]).max() > 1e-5


def test_split_runs_are_bit_identical():
    out = []
    for chunks in ([700], [1, 99, 600]):
        c, _ = both(seed=5)
        vv = ChainVerlet(c, 0.02, piston=Piston(0.0, 2e-3), eta=0.01)
        vv.prime()
        for k in chunks:
            vv.run(k)
        out.append((c.pos.copy(), c.vel.copy(), c.force.copy(), vv.totals.copy(), vv.step))
    for a, b in zip(*out, strict=True):
        assert np.array_equal(a, b)


def test_divergence_is_caught_at_the_step_the_2d_kernel_catches_it():
    steps = []
    c, s = both(seed=6)
    for system, cls in ((c, ChainVerlet), (s, VelocityVerlet)):
        vv = cls(system, 0.05, piston=Piston(0.0, 0.3), delta_limit=0.05)
        vv.prime()
        with pytest.raises(Diverged, match="exceeded its bound, the divergence limit"):
            vv.run(5000)
        steps.append((vv.step, vv.max_overlap))
    assert steps[0][0] == steps[1][0] > 0
    assert steps[0][1] == pytest.approx(steps[1][1], rel=1e-12)
    assert steps[0][1] > 0.05


def test_energy_balance_with_a_dashpot():
    """W = dE + D through the shared bookkeeping (integrate.close_totals)."""
    c, _ = both(n=80, seed=7)
    vv = ChainVerlet(c, 0.02, piston=Piston(0.0, 5e-3), eta=0.05)
    vv.prime()

    def energy():
        obs, _ = c.grain_observables()
        return obs[:, 0].sum() + 0.5 * np.sum(c.mass * c.vel[:, 0] ** 2)

    e0 = energy()
    vv.run(2000)
    assert vv.dissipated > 0.05 * vv.work > 0.0
    assert energy() - e0 + vv.dissipated == pytest.approx(vv.work, rel=2e-3)


def test_states_that_are_not_a_line_are_refused():
    pos, vel, radius, mass, box, law = line_state(n=10)
    assert not_a_line(pos, vel, radius) is None
    bad = pos.copy()
    bad[3, 1] += 1e-9
    assert "one line" in not_a_line(bad, vel, radius)
    swapped = pos[[1, 0, *range(2, 10)]]
    assert "sorted" in not_a_line(swapped, vel, radius)
    moving = vel.copy()
    moving[2, 1] = 1e-6
    assert "y velocities" in not_a_line(pos, moving, radius)
    with pytest.raises(ValueError, match="one line"):
        ChainSystem(bad, vel, radius, mass, box, law)


def naive_damped_run(pos, vel, radius, mass, box, law, eta, u, dt, n_steps):
    """The scheme of md/chain.py's docstring in plain numpy, independent of the
    kernels: velocity Verlet with the dashpot taken at the half-kicked velocities,
    the piston at x0 + u t, work and dissipation by the trapezoid rule. Returns
    (x, v, work, dissipated)."""
    x, v = pos[:, 0].copy(), vel[:, 0].copy()
    eps_b = law.pair_eps(radius[:-1], radius[1:])
    eps_w = law.wall_eps(radius)
    am1 = law.alpha - 1.0

    def forces(x, v, x_lo):
        d = radius[:-1] + radius[1:] - (x[1:] - x[:-1])
        on = d > 0.0
        dv = v[:-1] - v[1:]
        fb = np.where(on, -eps_b * np.maximum(d, 0.0) ** am1 - eta * dv, 0.0)
        power = np.sum(np.where(on, eta * dv * dv, 0.0))
        f = np.zeros_like(x)
        f[:-1] += fb
        f[1:] -= fb
        f_lo = 0.0
        for k, plane, normal, u_wall in ((0, x_lo, 1.0, u), (-1, box.x_hi, -1.0, 0.0)):
            dw = radius[k] - normal * (x[k] - plane)
            if dw > 0.0:
                fw = normal * eps_w[k] * dw**am1 - eta * (v[k] - u_wall)
                f[k] += fw
                power += eta * (v[k] - u_wall) ** 2
                f_lo = fw if k == 0 else f_lo
        return f, f_lo, power

    x0 = box.x_lo
    f, f_lo, power = forces(x, v, x0)
    work = dissipated = 0.0
    h = 0.5 * dt
    for k in range(n_steps):
        v = v + h * f / mass
        x = x + dt * v
        f, f_lo_new, power_new = forces(x, v, x0 + u * ((k + 1) * dt))
        v = v + h * f / mass
        work += u * h * (f_lo + f_lo_new)
        dissipated += h * (power + power_new)
        f_lo, power = f_lo_new, power_new
    return x, v, work, dissipated


@pytest.mark.parametrize("eta", [0.05, 0.5])
@pytest.mark.parametrize(("alpha", "kind"), [(2.5, "hertz"), (2.0, "hertz")])
def test_the_damped_chain_matches_a_naive_verlet(alpha, kind, eta):
    """The damped sweep (vectorized for Hertz, scalar otherwise) against plain numpy
    on a polydisperse chain pressed by the piston into the far wall, 400 steps.

    The two round differently (d^(alpha - 1) by pow against d sqrt(d), the forces
    summed in another order, the dissipation summed in lanes by the kernel): each
    step adds ~1e-16 relative and a damped chain does not amplify it (measured:
    positions equal, velocities 0.7-4e-16 of their scale, work and dissipation
    within 2.2e-16), so 1e-13 is ~300x above. A dashpot 1e-6 too strong moves
    the velocities by 1.5-2.5e-7 of their scale and the dissipation by 4-6e-7
    (measured with the naive code), 10^6 x the bounds."""
    law = ContactLaw(alpha, kind, 0.8)
    rng = np.random.default_rng(11)
    n = 40
    radius = rng.uniform(0.45, 0.55, n)
    x = np.cumsum(np.concatenate([[radius[0] - 1e-3],
                                  radius[:-1] + radius[1:] - rng.uniform(-2e-3, 4e-3, n - 1)]))
    pos = np.column_stack([x, np.full(n, Y)])
    vel = np.column_stack([rng.normal(scale=1e-3, size=n), np.zeros(n)])
    mass = np.pi * radius**2
    box = Box(0.0, x[-1] + radius[-1] - 1e-3, 4.0)
    u, dt, n_steps = 5e-3, 0.02, 400
    xr, vr, work, dissipated = naive_damped_run(pos, vel, radius, mass, box, law, eta, u, dt,
                                                n_steps)
    c = ChainSystem(pos.copy(), vel.copy(), radius, mass, box, law)
    vv = ChainVerlet(c, dt, piston=Piston(0.0, u), eta=eta)
    vv.prime()
    vv.run(n_steps)
    assert vv.dissipated > 0.1 * vv.work > 0.0  # the dashpot matters here
    scale = np.abs(vr).max()
    assert np.abs(c.pos[:, 0] - xr).max() < 1e-13
    assert np.abs(c.vel[:, 0] - vr).max() < 1e-13 * scale
    assert vv.work == pytest.approx(work, rel=1e-13)
    assert vv.dissipated == pytest.approx(dissipated, rel=1e-13)


def test_both_systems_provide_the_grain_system_interface():
    """The disk and chain systems are used interchangeably by the run loop and the
    recorder: both satisfy md.system.GrainSystem, with its methods' signatures."""
    import inspect

    from granshock_cli.md.system import GrainSystem

    chain, disks = both(n=20)
    for s in (chain, disks):
        assert isinstance(s, GrainSystem)
        for name in ("walls", "compute_forces", "grain_observables", "copy"):
            want = list(inspect.signature(getattr(GrainSystem, name)).parameters)
            assert list(inspect.signature(getattr(type(s), name)).parameters) == want, name

    class NoForces:  # what the interface check must refuse
        pos = vel = radius = mass = force = box = law = None
        n = 0

        def walls(self, u_lo=0.0): ...
        def grain_observables(self, static=None): ...
        def copy(self): ...

    assert not isinstance(NoForces(), GrainSystem)
