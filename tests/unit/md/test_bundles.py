"""md/bundles.py: the kernel view of a contact law."""

from __future__ import annotations

import pytest

from granshock_cli.md.bundles import Law, law_terms
from granshock_cli.md.contact import LAW_GENERAL, LAW_HERTZ, ContactLaw


@pytest.mark.parametrize(("alpha", "code"), [(2.5, LAW_HERTZ), (2.7, LAW_GENERAL), (3, None)])
def test_law_terms(alpha, code):
    law = ContactLaw(alpha, "paper")
    t = law_terms(law, eta=0.05)
    assert isinstance(t, Law)
    assert t.alpha == alpha and t.am1 == alpha - 1.0 and t.eta == 0.05
    assert t.exponent_code == (law.law if code is None else code)
    # one Numba signature whatever the caller passed: floats and an int
    assert [type(v) for v in t] == [float, float, int, float]
    assert law_terms(law).eta == 0.0
