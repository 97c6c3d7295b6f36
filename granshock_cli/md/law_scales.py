"""The contact law's own scales: its typical prefactor and the stiffness time unit.

Functions of a :class:`~granshock_cli.md.contact.ContactLaw` alone (no config,
no packing), so they sit beside the law in ``md``, where the kernels' callers
(FIRE's time unit, the benchmarks, the md tests) take them without reaching up
to the scenes. The config's law (``law_from``) and the jammed packing's
overlap-pressure guess live in :mod:`granshock_cli.scenes.law`.
"""

from __future__ import annotations

import math

from granshock_cli.md.contact import ContactLaw


def typical_eps(law: ContactLaw) -> float:
    """eps_ij of two grains of the mean diameter (R = 1/2) [E* d^(2 - alpha)]."""
    return float(law.pair_eps(0.5, 0.5))


def time_unit(law: ContactLaw, delta: float) -> float:
    """sqrt(m/k) for unit masses and the contact stiffness k at overlap delta."""
    k = (law.alpha - 1.0) * typical_eps(law) * delta ** (law.alpha - 2.0)
    return 1.0 / math.sqrt(k)
