"""Forces, energies, virials and dashpots against naive O(N^2) references and closed forms."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from granshock_cli.md.bundles import law_terms
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.forces import compute_forces_kernel, new_acc, pair_contact, wall_contact
from granshock_cli.md.geometry import period
from granshock_cli.md.jit import set_threads
from granshock_cli.md.system import Box, System
from tests.conftest import random_system
from tests.naive import forces_energy_virial

CASES = [(2.0, "hertz"), (2.5, "hertz"), (2.5, "paper"), (3.0, "constant"), (2.7, "hertz")]
FAR = 1e9  # a wall this far away touches nothing


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(("alpha", "kind"), CASES)
def test_forces_energy_virial_match_naive(seed, alpha, kind):
    law = ContactLaw(alpha, kind, 0.8)
    s = random_system(n=150, seed=seed, law=law)
    summ = s.compute_forces()
    f, e, w = forces_energy_virial(s.pos, s.radius, s.box.ly, 0.0, s.box.x_hi, alpha, kind, 0.8)
    obs, _ = s.grain_observables()
    scale = np.abs(f).max()
    wscale = np.abs(w).max()
    # the two codes sum the same contact terms in different orders: a few ulps
    # of the largest term, far below any term a wrong law would change
    np.testing.assert_allclose(s.force, f, rtol=0, atol=1e-13 * scale)
    assert obs[:, 0].sum() == pytest.approx(e, rel=1e-13)
    assert summ.virial_xx == pytest.approx(w[0, 0], rel=1e-13)
    assert summ.virial_yy == pytest.approx(w[1, 1], rel=1e-13)
    assert obs[:, 1].sum() == pytest.approx(w[0, 0], rel=1e-13)
    assert obs[:, 2].sum() == pytest.approx(w[1, 1], rel=1e-13)
    # W_xy sums terms of both signs: compare on the scale of the whole virial;
    # a table that stored dx dx or dy dy there would miss by ~ wscale
    assert obs[:, 3].sum() == pytest.approx(w[0, 1], abs=1e-13 * wscale)
    assert abs(w[0, 1]) > 1e-6 * wscale  # the xy check is not 0 == 0


def naive_pair(s, i, j, kind, eps):
    """Force on i from j, pair energy and virial: the naive code on the pair alone."""
    pos = s.pos[[i, j]]
    radius = s.radius[[i, j]]
    return forces_energy_virial(pos, radius, s.box.ly, -FAR, FAR, s.law.alpha, kind, eps)


def naive_wall(s, i, kind, eps):
    """Force, energy and virial of grain i against the walls, no other grain."""
    return forces_energy_virial(s.pos[[i]], s.radius[[i]], s.box.ly, s.box.x_lo, s.box.x_hi,
                                s.law.alpha, kind, eps)


@pytest.mark.parametrize(("alpha", "kind"), CASES)
def test_pair_helper_of_both_kernels_matches_naive(alpha, kind):
    """forces.pair_contact, which the force kernel and the observables kernel both
    call, pair by pair and grain by grain against the naive code; and a law off
    by 1e-3 in the exponent is caught by the same comparison."""
    law = ContactLaw(alpha, kind, 0.8)
    s = random_system(n=120, seed=7, law=law, lx=12.0, ly=10.0)
    s.compute_forces()
    obs, _ = s.grain_observables()
    nl, ly = s.nl, s.box.ly
    terms = law_terms(law)
    # the slots: written by the two-pass kernel only (one thread scatters instead)
    compute_forces_kernel.serial(s.grains(), s.pair_list(gather=True), s.n, s.walls(),
                                 terms.normal, terms.damping, False, new_acc(s.n))
    wrong = terms._replace(normal=terms.normal._replace(am1=terms.normal.am1 + 1e-3,
                                                        exponent_code=0))
    want = np.zeros((s.n, 7))
    n_touch = 0
    for i in range(s.n):
        for k in range(nl.start[i], nl.start[i + 1]):
            j = nl.index[k]
            args = (((s.pos[i, 0], s.pos[i, 1]), s.radius[i]), s.pos, s.radius, j, nl.eps, k,
                    period(ly))
            touch, (dx, dy), _, r, d, fm = pair_contact(*args, terms)
            f, e, w = naive_pair(s, i, j, kind, 0.8)
            f = f[0]  # the force on i
            assert touch == (e > 0.0)
            if not touch:
                assert np.all(s.pair_force[k] == 0.0)
                continue
            n_touch += 1
            branch = s.pos[i] - s.pos[j]
            branch[1] -= ly * round(branch[1] / ly)
            dist = math.hypot(*branch)
            np.testing.assert_allclose([dx, dy], branch, rtol=0, atol=1e-14)
            assert r == pytest.approx(dist, rel=1e-15)
            # delta = R_i + R_j - r cancels: both codes round it to ~1e-16 absolute
            d_ref = s.radius[i] + s.radius[j] - dist
            assert d == pytest.approx(d_ref, abs=1e-14)
            rtol = 1e-12 + (alpha - 1.0) * 1e-14 / d  # the force inherits delta's error
            assert fm == pytest.approx(np.hypot(*f), rel=rtol)
            np.testing.assert_allclose(s.pair_force[k], f, rtol=rtol, atol=1e-300)
            assert pair_contact(*args, wrong)[5] != pytest.approx(fm, rel=1e-6)
            for g in (i, j):
                want[g, 0] += 0.5 * e
                want[g, 1:4] += 0.5 * np.array([w[0, 0], w[1, 1], w[0, 1]])
                want[g, 4] += 1.0
                want[g, 6] += d_ref
    for i in range(s.n):
        _, e, w = naive_wall(s, i, kind, 0.8)
        want[i, 0] += e
        want[i, 1] += w[0, 0]
        want[i, 5] += e > 0.0
    assert n_touch > s.n // 2 and want[:, 5].sum() > 0  # pairs and walls both in play
    for c in range(7):  # per column, on the column's own scale
        np.testing.assert_allclose(obs[:, c], want[:, c], rtol=0,
                                   atol=1e-12 * np.abs(want[:, c]).max())


@pytest.mark.parametrize("kind", ["hertz", "constant"])
def test_wall_helper_matches_closed_form(kind):
    """forces.wall_contact for both walls: overlap r - |x - plane|, force eps delta^(a-1)."""
    law = law_terms(ContactLaw(2.5, kind, 0.7))
    r, eps = 0.55, 0.9
    for plane, normal, x in ((0.0, 1.0, 0.53), (10.0, -1.0, 9.47)):
        d, fm = wall_contact(x, r, eps, plane, normal, law)
        want = r - abs(x - plane)
        assert d == pytest.approx(want, abs=1e-15)
        assert fm == pytest.approx(eps * want**1.5, rel=1e-12)
    d, fm = wall_contact(0.6, r, eps, 0.0, 1.0, law)  # apart: no force, no nan
    assert d < 0.0 and fm == 0.0


def test_periodic_images_in_y():
    """A pair across the y boundary interacts through the minimum image."""
    law = ContactLaw()
    pos = np.array([[3.0, 0.1], [3.0, 9.15]])  # distance 0.95 through the boundary
    s = System(pos, np.zeros((2, 2)), np.array([0.5, 0.5]), np.ones(2), Box(0, 6, 10.0), law)
    s.compute_forces()
    f = 4.0 / 3.0 * math.sqrt(0.25) * 0.05**1.5
    # 0.05 = 1 - 0.95 is known to ~1e-15 absolute, 2e-14 relative
    assert s.force[0, 1] == pytest.approx(f, rel=1e-12)
    assert s.force[1, 1] == pytest.approx(-f, rel=1e-12)
    assert s.force[0, 0] == 0.0


def test_pair_dashpot_closed_form():
    """Force on i: eps delta^(a-1) n - eta ((v_i - v_j) . n) n; power eta (v_rel . n)^2."""
    law = ContactLaw(2.5, "constant", 1.3)
    eta, delta, theta = 0.2, 0.02, 0.4
    n = np.array([math.cos(theta), math.sin(theta)])  # from j to i
    pos = np.array([[5.0, 5.0], [5.0, 5.0]])
    pos[0] += (1.0 - delta) * n
    vel = np.array([[0.03, -0.01], [-0.02, 0.005]])
    s = System(pos, vel, np.array([0.5, 0.5]), np.ones(2), Box(0.0, 20.0, 20.0), law)
    summ = s.compute_forces(eta=eta)
    vn = (vel[0] - vel[1]) @ n
    want = (1.3 * delta**1.5 - eta * vn) * n
    # delta from positions near 5: ~1e-15 absolute on 0.02
    np.testing.assert_allclose(s.force[0], want, rtol=1e-11)
    np.testing.assert_allclose(s.force[1], -want, rtol=1e-11)
    assert summ.dissipation == pytest.approx(eta * vn**2, rel=1e-11)
    assert vn != 0.0 and abs(eta * vn) > 0.1 * 1.3 * delta**1.5  # the dashpot term matters


@pytest.mark.parametrize("side", ["left", "right"])
def test_wall_dashpot_closed_form(side):
    """The piston (moving at u_lo) and the far wall damp the normal relative velocity."""
    law = ContactLaw(2.0, "constant", 1.0)
    eta, delta, u_lo, v = 0.3, 0.01, 0.05, -0.02
    x = 0.5 - delta if side == "left" else 8.0 - 0.5 + delta
    s = System(np.array([[x, 2.0]]), np.array([[v, 0.0]]), np.array([0.5]), np.ones(1),
               Box(0.0, 8.0, 6.0), law)
    summ = s.compute_forces(eta=eta, u_lo=u_lo)
    if side == "left":
        want, power = delta - eta * (v - u_lo), eta * (v - u_lo) ** 2
        assert summ.wall_lo == pytest.approx(want, rel=1e-12)
    else:
        want, power = -delta - eta * v, eta * v**2
        assert summ.wall_hi == pytest.approx(want, rel=1e-12)
    # delta = 0.5 - (x - plane) to ~1e-16 absolute on 0.01
    assert s.force[0, 0] == pytest.approx(want, rel=1e-12)
    assert summ.dissipation == pytest.approx(power, rel=1e-12)


def test_finite_difference_force_is_minus_gradient():
    """F = -dU/dx by central differences, on grains with walls and images in play."""
    law = ContactLaw(2.5, "hertz")
    s = random_system(n=60, seed=4, law=law, lx=8.0, ly=7.0)
    s.compute_forces()
    force = s.force.copy()

    def energy(pos):
        return forces_energy_virial(pos, s.radius, s.box.ly, 0.0, s.box.x_hi, 2.5, "hertz")[1]

    h = 1e-6
    rng = np.random.default_rng(0)
    for i in rng.choice(s.n, 12, replace=False):
        for a in range(2):
            p = s.pos.copy()
            p[i, a] += h
            up = energy(p)
            p[i, a] -= 2 * h
            down = energy(p)
            fd = -(up - down) / (2 * h)
            # central difference error ~ h^2 U''' plus rounding U * 1e-16 / h
            assert fd == pytest.approx(force[i, a], abs=1e-7 * max(1.0, abs(force).max()))


def test_results_do_not_depend_on_thread_count():
    """Bitwise identical forces, virial and energies for 1 and 2 threads."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    out = []
    for threads in (1, 2):
        set_threads(threads)
        s = random_system(n=3000, seed=9, lx=60.0, ly=45.0)
        summ = s.compute_forces(eta=0.05, u_lo=0.01)
        out.append((s.force.copy(), summ))
    set_threads(1)
    assert np.array_equal(out[0][0], out[1][0])
    assert out[0][1] == out[1][1]
    assert np.abs(out[0][0]).max() > 0.0  # a build that drops its writes gives zeros
