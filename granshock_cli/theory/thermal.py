"""The paper's thermal energy behind the shock and the energy budget per grain (Sec. IV).

The shock relation of :mod:`granshock_cli.theory.shock` uses only the mass and
momentum jump conditions; with purely Hertzian pressure and energy the third (energy)
condition then fails, and Sec. IV reads the missing energy as the random motion of the
grains, U_thermal.  This module holds U_thermal as printed (per length or per grain),
its ratio to the elastic energy (with the two normalisations that explain the paper's
"(alpha-2)/4"), and the per-grain balance piston work = kinetic + elastic + thermal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granshock_cli.theory._numerics import check_alpha, nonneg, trapezoid_excess
from granshock_cli.theory.chain import DEFAULT_EPS, DEFAULT_MASS, DEFAULT_R
from granshock_cli.theory.shock import piston_speed_from_overlap

__all__ = ["EnergyBudget", "energy_budget_per_grain", "thermal_energy", "thermal_energy_ratio"]


def thermal_energy(delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, eps=DEFAULT_EPS, per="length"):
    """The paper's thermal energy U_thermal behind the shock (Sec. IV), as printed.

    U_thermal = [eps/2 (delta0^(alpha-1) + delta_S^(alpha-1))(delta_S - delta0)
                 - eps/alpha (delta_S^alpha - delta0^alpha)] / (2R - delta_S),

    the energy the third jump condition requires beyond the Hertzian one, when pressure
    and density are Hertzian (from (rho0 U_S - rho_S U0)/(rho_S - rho0) = (P0 + P_S)/2 with
    rho = m/(2R - delta): per grain u_S - u_0 = (P0 + P_S)/2 (delta_S - delta0)).  The
    numerator is eps times the trapezoid-rule error of int delta^(alpha-1) ddelta: >= 0,
    O((delta_S - delta0)^3), evaluated without cancellation.  It vanishes for alpha = 2.

    per : "length" (default, the paper's U_thermal, energy per unit chain length in the
        shocked state) or "grain" (the numerator: energy per grain).
    delta_s, delta0 [d] -> [E* d^2 / d] per length or [E* d^3 / d] per grain; broadcasts.
    See :func:`thermal_energy_ratio` for its size relative to the elastic energy.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    if np.any(ds < d0):
        raise ValueError("delta_s must be >= delta0")
    per_grain = eps * trapezoid_excess(ds - d0, d0, a - 1.0)
    if per == "grain":
        return per_grain
    if per == "length":
        return per_grain / (2.0 * R - ds)
    raise ValueError(f"per must be 'length' or 'grain', got {per!r}")


def thermal_energy_ratio(delta_s, delta0, *, alpha=2.5, normalisation="contact"):
    """U_thermal relative to the Hertzian elastic energy in the shocked state (Sec. IV).

    ``normalisation="contact"``: divided by the Hertzian energy per unit length
    eps delta_S^alpha / (alpha (2R - delta_S)), i.e. one contact per grain, as in the
    chain.  At delta0 = 0 this is exactly (alpha-2)/2 (1/4 for Hertz):
    U_thermal (2R - delta_S) = eps delta_S^alpha (1/2 - 1/alpha).

    ``normalisation="grain"``: divided by twice that, i.e. a grain's potential energy
    counted as the sum over both its contacts, 2 eps delta_S^alpha/alpha per grain (each
    contact counted once for each of its grains).  At delta0 = 0 this is (alpha-2)/4
    (1/8 for Hertz), the number stated in the paper; the paper's statement matches the
    formula only in this normalisation (or, equivalently, if only half the thermal
    energy -- its kinetic share under equipartition -- is compared with one contact).

    delta_s, delta0 [d] -> ratio [-] (independent of R and eps); broadcasts.
    """
    a = check_alpha(alpha)
    ds = np.asarray(delta_s, float)
    per_grain = thermal_energy(ds, delta0, alpha=a, eps=1.0, per="grain")
    contact = ds**a / a
    if normalisation == "contact":
        return per_grain / contact
    if normalisation == "grain":
        return per_grain / (2.0 * contact)
    raise ValueError(f"normalisation must be 'contact' or 'grain', got {normalisation!r}")


@dataclass(frozen=True)
class EnergyBudget:
    """Energy per grain swept by the shock [E* d^3] (see :func:`energy_budget_per_grain`).

    work: piston work P_S (delta_S - delta0); kinetic: m u_P^2 / 2; elastic: increase of
    the Hertzian energy eps/alpha (delta_S^alpha - delta0^alpha); thermal: the paper's
    U_thermal per grain.  ``residual`` = work - (kinetic + elastic + thermal).  All
    arrays of the broadcast input shape.
    """

    work: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    thermal: np.ndarray

    @property
    def residual(self) -> np.ndarray:
        return self.work - (self.kinetic + self.elastic + self.thermal)


def energy_budget_per_grain(
    delta_s, delta0, *, alpha=2.5, R=DEFAULT_R, m=DEFAULT_MASS, eps=DEFAULT_EPS, exact_density=False
):
    """Energy balance per grain engulfed by the shock front (Sec. IV).

    While the front sweeps one grain the piston advances delta_S - delta0 against the
    force P_S, doing work P_S (delta_S - delta0); this goes into kinetic energy
    m u_P^2/2, Hertzian energy eps/alpha (delta_S^alpha - delta0^alpha) and the paper's
    thermal energy.  With ``exact_density=True`` the balance closes exactly for any
    delta0 (mass + momentum give m u_P^2 = (P_S - P0)(delta_S - delta0)); with the paper's
    convention it closes exactly at delta0 = 0 (where both coincide) and to
    O(delta0/2R) otherwise.

    delta_s, delta0 [d] -> :class:`EnergyBudget` of arrays [E* d^3]; broadcasts.
    """
    a = check_alpha(alpha)
    d0 = nonneg(delta0, "delta0")
    ds = np.asarray(delta_s, float)
    u_p = piston_speed_from_overlap(ds, d0, alpha=a, R=R, m=m, eps=eps, exact_density=exact_density)
    work = eps * ds ** (a - 1.0) * (ds - d0)
    elastic = eps / a * (ds**a - d0**a)
    thermal = thermal_energy(ds, d0, alpha=a, R=R, eps=eps, per="grain")
    work, kinetic, elastic, thermal = np.broadcast_arrays(work, 0.5 * m * u_p**2, elastic, thermal)
    return EnergyBudget(work, kinetic, elastic, thermal)
