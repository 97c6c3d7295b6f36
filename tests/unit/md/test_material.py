"""md/material.py: the prefactor rule and the mass model against closed forms, and
the compiled copies the kernels use against the plain-Python original."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.md import material
from granshock_cli.md.contact import PREFACTORS, ContactLaw
from granshock_cli.scenes.packing import masses
from tests.naive import prefactor as naive_prefactor


def test_reduced_radius():
    assert material.reduced_radius(0.5, 0.5) == 0.25
    assert material.reduced_radius(0.4, 0.6) == pytest.approx(0.24, rel=1e-15)
    assert material.reduced_radius(0.4, 0.6) == material.reduced_radius(0.6, 0.4)


@pytest.mark.parametrize(("kind", "want"), [("hertz", 4.0 / 3.0 * 0.5), ("paper", 1.0 / 3.0),
                                            ("constant", 0.7)])
def test_prefactor_closed_forms(kind, want):
    """R_ij = 1/4 (two grains of radius 1/2): hertz 4/3 sqrt(1/4), paper 4/3 * 1/4."""
    assert material.prefactor(material.prefactor_code(kind), 0.25, 0.7) == pytest.approx(
        want, rel=1e-15)


def test_prefactor_names():
    assert set(material.PREFACTOR_CODE) == set(PREFACTORS) == {"hertz", "paper", "constant"}
    assert len(set(material.PREFACTOR_CODE.values())) == 3
    with pytest.raises(ValueError, match="unknown prefactor 'hertzian'"):
        material.prefactor_code("hertzian")
    with pytest.raises(ValueError, match="unknown prefactor"):
        ContactLaw(2.5, "hertzian")


@pytest.mark.parametrize("kind", PREFACTORS)
def test_compiled_prefactor_is_the_python_one(kind):
    """ContactLaw.pair_eps / wall_eps run the Numba-compiled material.prefactor: the
    same bits as the plain-Python function, and the naive closed form to an ulp."""
    rng = np.random.default_rng(1)
    r_i, r_j = rng.uniform(0.4, 0.6, (2, 500))
    law = ContactLaw(2.5, kind, 0.7)
    code = material.prefactor_code(kind)
    got = law.pair_eps(r_i, r_j)
    pairs = list(zip(r_i, r_j, strict=True))
    py = [material.prefactor(code, material.reduced_radius(a, b), 0.7) for a, b in pairs]
    assert np.array_equal(got, py)
    # the naive code forms R_ij and the root in its own order: a few ulps
    np.testing.assert_allclose(got, [naive_prefactor(kind, a, b, 0.7) for a, b in pairs],
                               rtol=4 * 2.2e-16)
    wall = law.wall_eps(r_i)
    assert np.array_equal(wall, [material.prefactor(code, a, 0.7) for a in r_i])
    np.testing.assert_allclose(wall, [naive_prefactor(kind, a, np.inf, 0.7) for a in r_i],
                               rtol=4 * 2.2e-16)


def test_pair_eps_broadcasts():
    law = ContactLaw()
    r = np.array([0.4, 0.5, 0.6])
    table = law.pair_eps(r[:, None], r[None, :])
    assert table.shape == (3, 3)
    assert np.array_equal(table, table.T)
    assert float(law.pair_eps(0.5, 0.5)) == pytest.approx(2.0 / 3.0, rel=1e-15)
    assert law.wall_eps(np.full((2, 2), 0.25)).shape == (2, 2)


@pytest.mark.parametrize(("model", "c", "k"),
                         [("disk", math.pi, 2), ("sphere", 4 / 3 * math.pi, 3)])
def test_grain_mass(model, c, k):
    r = np.array([0.4, 0.5, 0.6])
    np.testing.assert_allclose(material.grain_mass(r, model), c * r**k, rtol=1e-15)
    np.testing.assert_allclose(material.grain_mass(r, model, density=2.5), 2.5 * c * r**k,
                               rtol=1e-15)
    assert np.array_equal(masses(r, model), material.grain_mass(r, model))
    assert material.grain_mass(0.5, model) == pytest.approx(c * 0.5**k, rel=1e-15)


def test_unknown_mass_model():
    with pytest.raises(ValueError, match="unknown mass model 'cube'"):
        material.grain_mass(np.ones(2), "cube")
    with pytest.raises(ValueError, match="unknown mass model"):
        masses(np.ones(2), "cube")


def test_a_mass_model_is_one_entry(monkeypatch):
    """A new mass model is one MassModel in MASS_MODELS: grain_mass then makes it."""
    monkeypatch.setitem(material.MASS_MODELS, "rod", material.MassModel(factor=2.0, power=1.0))
    r = np.array([0.4, 0.5])
    assert np.array_equal(material.grain_mass(r, "rod", density=3.0), 3.0 * 2.0 * r)
    assert material.mass_model("disk").mass(0.5) == math.pi * 0.5**2
