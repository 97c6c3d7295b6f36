"""Two-disk and disk-wall contacts against the closed forms of docs/model.md."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.md.contact import (
    LAW_CUBIC,
    LAW_GENERAL,
    LAW_HARMONIC,
    LAW_HERTZ,
    ContactLaw,
    force_magnitude,
)
from granshock_cli.md.system import Box, System

PREFACTORS = ["hertz", "paper", "constant"]
ALPHAS = [2.0, 2.5, 3.0]


def expected_eps(kind, ri, rj, eps=0.7):
    reff = ri if rj is None else ri * rj / (ri + rj)
    return {"hertz": 4 / 3 * math.sqrt(reff), "paper": 4 / 3 * reff, "constant": eps}[kind]


@pytest.mark.parametrize("kind", PREFACTORS)
@pytest.mark.parametrize("alpha", ALPHAS)
def test_two_disks(kind, alpha):
    ri, rj, delta = 0.45, 0.58, 0.013
    law = ContactLaw(alpha, kind, 0.7)
    theta = 0.3  # an oblique line of centres: both components are checked
    sep = ri + rj - delta
    pos = np.array([[5.0, 5.0], [5.0 + sep * math.cos(theta), 5.0 + sep * math.sin(theta)]])
    r = np.array([ri, rj])
    s = System(pos, np.zeros((2, 2)), r, np.ones(2), Box(0.0, 20.0, 20.0), law)
    summ = s.compute_forces()
    eps = expected_eps(kind, ri, rj)
    f = eps * delta ** (alpha - 1)
    # rounding of the separation: delta is known to ~1e-16 * 5 / 0.013
    tol = 1e-12
    np.testing.assert_allclose(s.force[0], -f * np.array([math.cos(theta), math.sin(theta)]),
                               rtol=tol)
    np.testing.assert_allclose(s.force[1], -s.force[0], rtol=1e-15)
    obs, _ = s.grain_observables()
    assert obs[:, 0].sum() == pytest.approx(eps / alpha * delta**alpha, rel=tol)
    # virial of one pair: r (x) f = f * sep * n n
    assert summ.virial_xx == pytest.approx(f * sep * math.cos(theta) ** 2, rel=tol)
    assert summ.virial_yy == pytest.approx(f * sep * math.sin(theta) ** 2, rel=tol)


@pytest.mark.parametrize("kind", PREFACTORS)
@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("side", ["left", "right"])
def test_disk_wall(kind, alpha, side):
    ri, delta, lx = 0.55, 0.021, 10.0
    law = ContactLaw(alpha, kind, 0.7)
    x = ri - delta if side == "left" else lx - ri + delta
    s = System(np.array([[x, 3.0]]), np.zeros((1, 2)), np.array([ri]), np.ones(1),
               Box(0.0, lx, 6.0), law)
    summ = s.compute_forces()
    f = expected_eps(kind, ri, None) * delta ** (alpha - 1)
    sign = 1.0 if side == "left" else -1.0
    assert s.force[0, 0] == pytest.approx(sign * f, rel=1e-12)
    assert s.force[0, 1] == 0.0
    wall = summ.wall_lo if side == "left" else summ.wall_hi
    assert wall == pytest.approx(sign * f, rel=1e-12)
    obs, _ = s.grain_observables()
    assert obs[0, 0] == pytest.approx(expected_eps(kind, ri, None) / alpha * delta**alpha,
                                      rel=1e-12)


def test_no_force_without_overlap():
    law = ContactLaw()
    pos = np.array([[2.0, 2.0], [3.0 + 1e-9, 2.0]])
    s = System(pos, np.zeros((2, 2)), np.array([0.5, 0.5]), np.ones(2), Box(0.0, 6.0, 6.0), law)
    s.compute_forces()
    assert np.all(s.force == 0.0)


def test_general_alpha_matches_fast_paths():
    """The pow() path and the special cases agree (alpha = 2.5 via 2.5 + 0)."""
    law_fast = ContactLaw(2.5, "hertz")
    law_gen = ContactLaw(2.5000000000000004, "hertz")  # forces the general pow path
    assert law_fast.law != law_gen.law
    pos = np.array([[2.0, 2.0], [2.97, 2.1]])
    out = []
    for law in (law_fast, law_gen):
        s = System(pos, np.zeros((2, 2)), np.array([0.5, 0.5]), np.ones(2),
                   Box(0.0, 6.0, 6.0), law)
        s.compute_forces()
        out.append(s.force.copy())
    np.testing.assert_allclose(out[0], out[1], rtol=1e-14)


@pytest.mark.parametrize(("alpha", "code"), [(2.0, LAW_HARMONIC), (2.5, LAW_HERTZ),
                                             (3.0, LAW_CUBIC), (2.7, LAW_GENERAL)])
def test_force_magnitude_fast_paths(alpha, code):
    """Each fast path is delta^(alpha - 1); a path taken for the wrong exponent
    (e.g. delta for alpha = 2.5) misses by a factor sqrt(delta) ~ 0.1."""
    law = ContactLaw(alpha)
    assert law.law == code
    for delta in (1e-6, 3e-3, 0.05):
        # sqrt and one product against pow: an ulp or two
        assert force_magnitude(delta, alpha - 1.0, code) == pytest.approx(
            delta ** (alpha - 1.0), rel=1e-15)


def test_array_force_and_energy():
    """ContactLaw.force / energy on arrays: the closed forms for delta > 0, else 0."""
    law = ContactLaw(2.5, "constant", 0.7)
    delta = np.array([-0.01, 0.0, 0.004, 0.02])
    eps = 0.7
    want_f = [0.0, 0.0, eps * 0.004**1.5, eps * 0.02**1.5]
    want_u = [0.0, 0.0, eps / 2.5 * 0.004**2.5, eps / 2.5 * 0.02**2.5]
    np.testing.assert_allclose(law.force(eps, delta), want_f, rtol=1e-14)
    np.testing.assert_allclose(law.energy(eps, delta), want_u, rtol=1e-14)


def test_invalid_laws_are_refused():
    with pytest.raises(ValueError, match="alpha must be >= 2"):
        ContactLaw(1.5)
    with pytest.raises(ValueError, match="unknown prefactor"):
        ContactLaw(2.5, "Hertz")


def test_describe_names_the_rule():
    assert "sqrt(R_i R_j/(R_i+R_j))" in ContactLaw(2.5, "hertz").describe()
    assert "eps_ij = 0.7" in ContactLaw(2.5, "constant", 0.7).describe()
    assert "alpha = 3.0" in ContactLaw(3.0, "paper").describe()
