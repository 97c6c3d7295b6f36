"""md/bundles.py: the kernel view of a contact law, a bundle of parts."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from granshock_cli.md.bundles import law_terms
from granshock_cli.md.contact import LAW_GENERAL, LAW_HERTZ, ContactLaw
from granshock_cli.md.forces import A_DISS, compute_forces_kernel, new_acc
from granshock_cli.md.parts import Dashpot, NoDamping, PowerLaw, dissipates
from tests.conftest import random_system


@pytest.mark.parametrize(("alpha", "code"), [(2.5, LAW_HERTZ), (2.7, LAW_GENERAL), (3, None)])
def test_law_terms(alpha, code):
    law = ContactLaw(alpha, "paper")
    t = law_terms(law, eta=0.05)
    assert isinstance(t.normal, PowerLaw) and t.damping == Dashpot(eta=0.05)
    n = t.normal
    assert n.alpha == alpha and n.am1 == alpha - 1.0
    assert n.exponent_code == (law.law if code is None else code)
    assert (n.prefactor_code, n.eps) == (law.prefactor_code, law.eps)
    # one Numba signature whatever the caller passed: floats and ints
    assert [type(v) for v in n] == [float, float, int, int, float]
    assert type(t.damping.eta) is float
    assert law_terms(law).damping == NoDamping() == law_terms(law, eta=0.0).damping


@numba.njit
def _dissipates(damp):
    return dissipates(damp)


def test_dissipation_is_decided_by_the_part_type():
    for part, want in ((Dashpot(eta=0.1), True), (NoDamping(), False)):
        assert dissipates(part) is want and _dissipates(part) is want


def test_no_damping_has_no_dashpot_code():
    """The same forces with a dashpot dissipate and differ; without, none."""
    s = random_system(n=120, seed=4)
    s.rebuild()
    out = {}
    for damping in (Dashpot(eta=0.3), NoDamping()):
        acc = new_acc(s.n)
        terms = law_terms(s.law)._replace(damping=damping)
        s.vel[:] = np.random.default_rng(1).normal(scale=1e-2, size=s.vel.shape)
        compute_forces_kernel.serial(s.grains(), s.pair_list(gather=True), s.n, s.walls(),
                                     terms.normal, terms.damping, False, acc)
        out[type(damping)] = (acc[:, A_DISS].sum(), s.force.copy())
    assert out[Dashpot][0] > 0.0 and out[NoDamping][0] == 0.0
    assert not np.array_equal(out[Dashpot][1], out[NoDamping][1])


def test_the_elastic_step_is_the_step_with_a_zero_dashpot(jammed, monkeypatch):
    """At eta = 0 a Dashpot part changes nothing: compiling it out (NoDamping)
    changes no bit of a run (400 Verlet steps, piston moving, list rebuilds included)."""
    from granshock_cli.md import integrate
    from granshock_cli.md.integrate import Piston, VelocityVerlet

    out = []
    for dashpot in (False, True):
        if dashpot:
            monkeypatch.setattr(integrate, "law_terms", lambda law, eta=0.0: law_terms(
                law, eta)._replace(damping=Dashpot(eta=float(eta))))
        s = jammed.system()
        s.vel[:] = np.random.default_rng(2).normal(scale=1e-3, size=s.vel.shape)
        vv = VelocityVerlet(s, 0.05, piston=Piston(0.0, 2e-3))
        vv.prime()
        vv.run(400)
        out.append((s.pos.copy(), s.vel.copy(), s.force.copy(), vv.totals.copy()))
    parts = {str(sig[4]) for sig in integrate.verlet_kernel.serial.signatures}
    assert any("Dashpot" in p for p in parts) and any("NoDamping" in p for p in parts)
    for a, b in zip(*out, strict=True):
        assert np.array_equal(a, b)
