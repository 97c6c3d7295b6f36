"""Tests of granshock_cli.theory.thermal: U_thermal and the energy budget (Sec. IV).

Every tolerance is justified next to its assertion.  "Round-off" means a few units of
float64 epsilon (2.2e-16) times the condition number of the quantity tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from granshock_cli import theory as th
from tests.unit.theory.hand import EPS, R


@pytest.mark.parametrize("alpha", [2.5, 3.0])
def test_thermal_fraction_at_sonic_vacuum(alpha):
    # At delta0 = 0 the printed U_thermal is eps delta_S^a (1/2 - 1/a)/(2R - delta_S):
    # (a-2)/2 of the Hertzian energy per contact, (a-2)/4 of the per-grain sum over both
    # contacts.  Closed forms: round-off only.
    ds = np.array([1e-4, 1e-2, 0.1])
    u_th = th.thermal_energy(ds, 0.0, alpha=alpha)
    hertz = EPS * ds**alpha / alpha / (2 * R - ds)
    np.testing.assert_allclose(u_th / hertz, (alpha - 2) / 2, rtol=1e-13)
    np.testing.assert_allclose(
        th.thermal_energy_ratio(ds, 0.0, alpha=alpha), (alpha - 2) / 2, rtol=1e-13
    )
    np.testing.assert_allclose(
        th.thermal_energy_ratio(ds, 0.0, alpha=alpha, normalisation="grain"),
        (alpha - 2) / 4,
        rtol=1e-13,
    )


def test_thermal_fraction_is_the_papers_one_eighth():
    # Sec. IV: "when delta0 = 0 and alpha = 5/2, U_thermal is (alpha-2)/4 = 1/8 of the
    # potential energy" -- true in the per-grain normalisation (round-off), twice that
    # per contact (see thermal_energy_ratio and the paper typos in the docs/model.md)
    assert th.thermal_energy_ratio(0.02, 0.0, normalisation="grain") == pytest.approx(
        1 / 8, rel=1e-14
    )
    assert th.thermal_energy_ratio(0.02, 0.0) == pytest.approx(1 / 4, rel=1e-14)
    with pytest.raises(ValueError):
        th.thermal_energy_ratio(0.02, 0.0, normalisation="bond")


def test_thermal_energy_printed_formula_and_weak_limit():
    d0 = 1e-3
    a = 2.5
    ds = d0 * np.array([1.6, 3.0, 50.0])
    printed = (
        EPS / 2 * (d0 ** (a - 1) + ds ** (a - 1)) * (ds - d0) - EPS / a * (ds**a - d0**a)
    ) / (2 * R - ds)
    # far from the cancellation region (jump >= 0.6 delta0): the printed formula itself
    # is accurate to ~1e-13 relative
    np.testing.assert_allclose(th.thermal_energy(ds, d0, alpha=a), printed, rtol=1e-12)
    # per grain is per length times the shocked spacing 2R - delta_S (round-off)
    np.testing.assert_allclose(
        th.thermal_energy(ds, d0, alpha=a, per="grain"), printed * (2 * R - ds), rtol=1e-12
    )
    # weak shocks: trapezoid error eps (a-1)(a-2)/12 d0^(a-3) h^3 (1 + O(h/d0)); at
    # h = 1e-6 d0 the O(h/d0) correction is < 1e-5.  The printed formula would return
    # pure round-off here (~1e-16 d0^a vs the true 1e-19 d0^a).
    h = 1e-6 * d0
    lead = EPS * (a - 1) * (a - 2) / 12 * d0 ** (a - 3) * h**3 / (2 * R - d0 - h)
    assert th.thermal_energy(d0 + h, d0, alpha=a) == pytest.approx(lead, rel=1e-5)
    # "When alpha is close to 2, this energy excess becomes insignificant"
    assert np.all(th.thermal_energy(ds, d0, alpha=2.0) == 0.0)
    with pytest.raises(ValueError):
        th.thermal_energy(ds, d0, per="volume")
    with pytest.raises(ValueError):
        th.thermal_energy(0.5 * d0, d0)  # a rarefaction is not a shock


def test_energy_conservation_per_grain():
    # Piston work per grain P_S delta_S = eps delta_S^a at delta0 = 0; mass and momentum
    # give m u_P^2 = P_S delta_S, so the kinetic energy (from the shock relation's u_P) is
    # half the work; the rest is the Hertzian eps delta_S^a/a plus U_thermal.  Each term
    # is a closed form, so the residual is round-off: 1e-13 of the work.
    ds = np.geomspace(1e-5, 0.1, 7)
    for a in (2.5, 3.0):
        for exact in (False, True):
            b = th.energy_budget_per_grain(ds, 0.0, alpha=a, exact_density=exact)
            np.testing.assert_allclose(b.kinetic, 0.5 * EPS * ds**a, rtol=1e-13)
            assert np.all(np.abs(b.residual) < 1e-13 * EPS * ds**a)
    # delta0 > 0: exact only with exact_density (the same round-off bound); the paper's
    # convention overestimates the kinetic energy (about half the work) by
    # (2R/(2R - delta0))^2 - 1, hence a residual below half of that (1% slack).
    d0 = 1e-3
    ds = d0 * np.array([1.01, 2.0, 10.0, 100.0])
    b = th.energy_budget_per_grain(ds, d0, exact_density=True)
    assert np.all(np.abs(b.residual) < 1e-12 * b.work)
    b = th.energy_budget_per_grain(ds, d0)
    bound = 0.5 * ((2 * R / (2 * R - d0)) ** 2 - 1) * 1.01
    assert np.all(b.residual < 0) and np.all(-b.residual < bound * b.work)
