"""Power laws across delta0: recovered exponents and corrections with honest errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.analysis.powerlaw import corrected_power_law, local_slopes, power_law


def coverage(z):
    """Fractions of |z| within 1, 2 and 3."""
    z = np.abs(np.asarray(z))
    return [float(np.mean(z <= k)) for k in (1, 2, 3)]


def test_power_law_recovers_exponent_with_an_honest_error():
    """y = 3 x^0.31 with 1 % noise on 8 points, 100 seeds. With 6 degrees of freedom
    the 1- and 2-sigma intervals of an honest error hold 64 % and 91 % (Student t);
    measured 61 % / 89 % over 200 seeds. Binomial spread over 100 seeds: 5 % / 3 %."""
    x = np.geomspace(1e-5, 1e-2, 8)
    z = []
    for seed in range(100):
        y = 3.0 * x**0.31 * (1 + 0.01 * np.random.default_rng(seed).normal(size=8))
        fit = power_law(x, y)
        z.append((fit["exponent"] - 0.31) / fit["exponent_err"])
    within1, within2, _ = coverage(z)
    assert 0.5 <= within1 <= 0.8
    assert within2 >= 0.82


def test_power_law_with_true_errors_covers_at_least_nominally():
    """The same with the true 1 % errors given: errors are max(1, chi2/dof) times the
    propagated ones, so coverage is at least normal (68 / 95 %) within the spread."""
    x = np.geomspace(1e-5, 1e-2, 5)
    z = []
    for seed in range(200):
        y = 3.0 * x**0.31 * (1 + 0.01 * np.random.default_rng(seed).normal(size=5))
        fit = power_law(x, y, 0.01 * y)
        z.append((fit["exponent"] - 0.31) / fit["exponent_err"])
    within1, within2, _ = coverage(z)
    assert within1 >= 0.65 and within2 >= 0.93


def test_power_law_weights_by_the_errors():
    """A point 10x off but with a 1e6 relative error has no weight: the exact power
    law through the other points comes back."""
    x = np.geomspace(1.0, 100.0, 6)
    y = 2.0 * x**-0.5
    y[2] *= 10.0
    yerr = np.where(np.arange(6) == 2, 1e6 * y, 1e-3 * y)
    fit = power_law(x, y, yerr)
    assert fit["exponent"] == pytest.approx(-0.5, abs=1e-6)
    assert fit["prefactor"] == pytest.approx(2.0, rel=1e-6)
    assert abs(power_law(x, y)["exponent"] + 0.5) > 0.01  # unweighted, the outlier pulls


def test_power_law_needs_two_positive_points():
    fit = power_law([1.0, -2.0, 3.0], [1.0, 2.0, np.nan])
    assert fit["n"] == 1 and math.isnan(fit["exponent"])


def test_local_slopes_of_a_corrected_law_rise_with_delta0():
    """c0 = d^(1/4) (1 + 1.5 d^(1/2)): the local slope between neighbours is the
    secant of log c0, 1/4 + the correction's, exactly; errors: rel. errors in
    quadrature over the log step."""
    d = np.geomspace(1e-5, 1e-2, 5)
    c = d**0.25 * (1 + 1.5 * np.sqrt(d))
    slopes = local_slopes(d, c, 0.01 * c)
    assert len(slopes) == 4
    for s, lo, hi in zip(slopes, d[:-1], d[1:], strict=True):
        secant = math.log(hi**0.25 * (1 + 1.5 * hi**0.5) / (lo**0.25 * (1 + 1.5 * lo**0.5)))
        assert s["slope"] == pytest.approx(secant / math.log(hi / lo), rel=1e-12)
        assert s["slope_err"] == pytest.approx(0.01 * math.sqrt(2) / math.log(hi / lo))
    assert [s["slope"] for s in slopes] == sorted(s["slope"] for s in slopes)
    assert slopes[-1]["slope"] > 0.27  # where the pure power law's 0.268 comes from


def test_corrected_law_recovers_b_and_c_with_honest_errors():
    """c0 = 0.7 d^(1/4) (1 + 1.5 d^(1/2)) at the fig5 delta0 with 1 % noise and the
    true errors, 200 seeds: B and C within 2 sigma in >= 93 % (normal: 95 %);
    the pure power law on the same data reads an exponent ~0.27."""
    d = np.geomspace(1e-5, 1e-2, 5)
    truth = 0.7 * d**0.25 * (1 + 1.5 * np.sqrt(d))
    zb, zc, pure = [], [], []
    for seed in range(200):
        c = truth * (1 + 0.01 * np.random.default_rng(seed).normal(size=5))
        fit = corrected_power_law(d, c, 0.01 * c, leading=0.25)
        zb.append((fit["B"] - 0.7) / fit["B_err"])
        zc.append((fit["C"] - 1.5) / fit["C_err"])
        pure.append(power_law(d, c, 0.01 * c)["exponent"])
    assert coverage(zb)[1] >= 0.93 and coverage(zc)[1] >= 0.93
    assert abs(np.median(zc)) < 0.2  # unbiased
    assert np.mean(pure) == pytest.approx(0.27, abs=0.005)


def test_corrected_law_with_a_free_leading_exponent():
    """Noise-free data: the free fit returns the leading exponent and C exactly;
    with fewer points than parameters it says so instead of a number."""
    d = np.geomspace(1e-5, 1e-2, 5)
    c = 0.7 * d**0.3 * (1 - 2.0 * np.sqrt(d))
    fit = corrected_power_law(d, c, 0.01 * c, leading=0.25, free_leading=True)
    assert fit["exponent"] == pytest.approx(0.3, abs=1e-6)
    assert fit["C"] == pytest.approx(-2.0, abs=1e-5)
    assert fit["B"] == pytest.approx(0.7, rel=1e-6)
    short = corrected_power_law(d[:2], c[:2], 0.01 * c[:2], leading=0.25, free_leading=True)
    assert math.isnan(short["exponent"]) and "2 points for 3 parameters" in short["reason"]
