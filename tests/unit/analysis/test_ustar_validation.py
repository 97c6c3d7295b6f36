"""The validation that chose the u_P* primary (tests/validation/ustar_validation.py), read
from benchmarks/results/ustar_validation.json: every estimator's bias and coverage on
synthetic sweeps that reproduce what 2D data do, and the constants the analysis takes
from it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from granshock_cli.analysis import ustar_estimators as ue

RESULTS = Path(__file__).resolve().parents[3] / "benchmarks/results/ustar_validation.json"
TWO_D = ("2d_plus", "2d_minus", "fig5_plus", "fig5_minus")


@pytest.fixture(scope="module")
def validation():
    return json.loads(RESULTS.read_text())["families"]


def test_every_estimator_has_a_bias_and_a_coverage(validation):
    assert set(validation) == {"chain", *TWO_D}
    for fam in validation.values():
        assert set(fam["estimators"]) == set(ue.ESTIMATORS)
        for e in fam["estimators"].values():
            assert e["n"] >= 20
            assert all(math.isfinite(e[k]) for k in ("bias", "bias_err", "mean_err",
                                                     "coverage_2sigma"))


def test_the_primary_is_unbiased_where_the_shape_drifts(validation):
    """The choice of PRIMARY: on every 2D-like family its bias is below its
    statistical error and within 2 of the bias's own error (20 realisations), its
    errors cover 5/4 at 2 sigma in >= 90 % (normal: 95 %); the estimators that
    assume the chain's shape are biased beyond 10 of their bias's error."""
    for name in TWO_D:
        est = validation[name]["estimators"]
        p = est[ue.PRIMARY]
        assert abs(p["bias"]) < p["mean_err"], name
        assert abs(p["bias"]) < 2.0 * p["bias_err"], name
        assert p["coverage_2sigma"] >= 0.9, name
        for other in ("template_all", "template_window", "crossing"):
            assert abs(est[other]["bias"]) > 10.0 * est[other]["bias_err"], (name, other)


def test_the_c0_correction_moves_only_definition(validation):
    """M = v_S / c0 with the measured c0: the sign of c0's delta0^(1/2) correction is
    invisible to every estimator that reads M, and moves 'definition' by its exponent
    (+0.018 and -0.022): the estimator restates c0 and is kept out of the syst."""
    for a, b in (("2d_plus", "2d_minus"), ("fig5_plus", "fig5_minus")):
        for k in ue.ESTIMATORS:
            pa, pb = validation[a]["estimators"][k], validation[b]["estimators"][k]
            if k == "definition":
                assert pa["bias"] - pb["bias"] > 0.03
            else:
                assert pa["mean"] == pytest.approx(pb["mean"], abs=1e-9)
    assert "definition" not in ue.SYST_ESTIMATORS


def test_the_constants_are_the_validations(validation):
    """CORRELATION (fig5_plus) to the 2 digits quoted; VALIDATION_SYST is the
    largest hypot(bias, bias_err) of the primary over the 2D-like families; and
    the differences' spread sqrt(s0^2 + si^2 - 2 rho s0 si) with those rho matches
    the measured spread of the differences within 15 % (20 realisations estimate a
    spread to 16 %)."""
    fam = validation["fig5_plus"]
    for k, rho in ue.CORRELATION.items():
        pair = fam["pairs"].get(f"{k}|{ue.PRIMARY}") or fam["pairs"][f"{ue.PRIMARY}|{k}"]
        assert rho == pytest.approx(pair["correlation"], abs=0.006), k
        s0 = fam["estimators"][ue.PRIMARY]["mean_err"]
        si = fam["estimators"][k]["mean_err"]
        model = ue._difference_spread(s0, k, si)
        assert model == pytest.approx(pair["difference_spread"], rel=0.15), k
    bound = max(math.hypot(validation[n]["estimators"][ue.PRIMARY]["bias"],
                           validation[n]["estimators"][ue.PRIMARY]["bias_err"]) for n in TWO_D)
    assert abs(ue.VALIDATION_SYST - bound) < 6e-4
