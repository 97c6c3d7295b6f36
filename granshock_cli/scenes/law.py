"""The contact law a pack config asks for, and the overlap-pressure guess it implies.

``law_from`` reads a :class:`~granshock_cli.config.PackConfig`: config and md
are both layer 2 and may not import each other, so it lives here, in the
scenes layer, which may import both and which every caller (the scene
builders, ``experiment.limits`` and ``experiment.cost``) may import. The
pressure-overlap rule is an empirical property of the jammed 2D disk packings
the disordered scene builds, not of the law alone, so it sits here too; the
law's own scales (``typical_eps``, ``time_unit``) are in
:mod:`granshock_cli.md.law_scales`.
"""

from __future__ import annotations

from granshock_cli.config import PackConfig
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.law_scales import typical_eps

# Empirical P ~ C eps delta^(alpha-1) for 2D jammed disks (C ~ Z phi / (4 pi <R^2>));
# only a starting guess, refined by the overlap loop.
PRESSURE_PER_OVERLAP = 1.05
# Spheres: P = Z phi <f r> / (6 v) ~ Z phi f / (pi d^2) (a force per area); measured 1.38
# on the protocol's N = 300 packing at delta0 = 1e-3; likewise a starting guess.
PRESSURE_PER_OVERLAP_3D = 1.4


def _per_overlap(dim: int) -> float:
    return PRESSURE_PER_OVERLAP_3D if dim == 3 else PRESSURE_PER_OVERLAP


def law_from(cfg: PackConfig) -> ContactLaw:
    """The contact law of a pack config's ``contact`` section."""
    return ContactLaw(cfg.contact.alpha, cfg.contact.prefactor, cfg.contact.eps)


def pressure_guess(law: ContactLaw, delta0: float, dim: int = 2) -> float:
    """The pressure [E*] of a jammed packing at mean overlap delta0 [d] in ``dim``
    dimensions, a starting guess."""
    return _per_overlap(dim) * typical_eps(law) * delta0 ** (law.alpha - 1.0)


def overlap_guess(law: ContactLaw, pressure: float, dim: int = 2) -> float:
    """The mean overlap [d] of a jammed packing at ``pressure`` [E*]: pressure_guess inverted."""
    return (pressure / (_per_overlap(dim) * typical_eps(law))) ** (1.0 / (law.alpha - 1.0))
