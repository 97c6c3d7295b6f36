"""md/bundles.py: the kernel view of a contact law."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from granshock_cli.md.bundles import ElasticLaw, Law, damped, law_terms
from granshock_cli.md.contact import LAW_GENERAL, LAW_HERTZ, ContactLaw
from granshock_cli.md.forces import A_DISS, compute_forces_kernel, new_acc
from tests.conftest import random_system


@pytest.mark.parametrize(("alpha", "code"), [(2.5, LAW_HERTZ), (2.7, LAW_GENERAL), (3, None)])
def test_law_terms(alpha, code):
    law = ContactLaw(alpha, "paper")
    t = law_terms(law, eta=0.05)
    assert isinstance(t, Law)
    assert t.alpha == alpha and t.am1 == alpha - 1.0 and t.eta == 0.05
    assert t.exponent_code == (law.law if code is None else code)
    # one Numba signature whatever the caller passed: floats and an int
    assert [type(v) for v in t] == [float, float, int, float]
    elastic = law_terms(law)
    assert isinstance(elastic, ElasticLaw) and elastic.eta == 0.0
    assert [type(v) for v in elastic] == [float, float, int, float]


@numba.njit
def _damped(law):
    return damped(law)


def test_damped_is_decided_by_the_bundle_type():
    law = ContactLaw()
    for terms, want in ((law_terms(law, 0.1), True), (law_terms(law), False),
                        (Law(alpha=2.5, am1=1.5, exponent_code=1, eta=0.0), False)):
        assert damped(terms) is want and _damped(terms) is want


def test_an_elastic_law_has_no_dashpot_code():
    """The kernels compiled for an ElasticLaw do not contain the dashpot: even
    given (inconsistently) an eta, they dissipate nothing, while a Law does."""
    s = random_system(n=120, seed=4)
    s.rebuild()
    out = {}
    for cls in (Law, ElasticLaw):
        acc = new_acc(s.n)
        terms = cls(2.5, 1.5, LAW_HERTZ, 0.3)
        compute_forces_kernel.serial(s.grains(), s.pair_list(), s.n, s.walls(), terms, False,
                                     acc)
        out[cls] = (acc[:, A_DISS].sum(), s.force.copy())
    assert out[Law][0] > 0.0 and out[ElasticLaw][0] == 0.0
    assert not np.array_equal(out[Law][1], out[ElasticLaw][1])


def test_the_elastic_step_is_the_step_with_the_branches(jammed, monkeypatch):
    """At eta = 0 the dashpot branches are not taken: compiling them out changes
    no bit of a run (400 Verlet steps, piston moving, list rebuilds included)."""
    from granshock_cli.md import integrate
    from granshock_cli.md.integrate import Piston, VelocityVerlet

    out = []
    for branches in (False, True):
        if branches:
            monkeypatch.setattr(integrate, "law_terms",
                                lambda law, eta=0.0: Law(**law_terms(law, eta)._asdict()))
        s = jammed.system()
        s.vel[:] = np.random.default_rng(2).normal(scale=1e-3, size=s.vel.shape)
        vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 2e-3))
        vv.prime()
        vv.run(400)
        out.append((s.pos.copy(), s.vel.copy(), s.force.copy(), vv.totals.copy()))
    laws = {str(sig[4]).split("(")[0] for sig in integrate.verlet_kernel.serial.signatures}
    assert {"Law", "ElasticLaw"} <= laws  # both builds ran
    for a, b in zip(*out, strict=True):
        assert np.array_equal(a, b)
