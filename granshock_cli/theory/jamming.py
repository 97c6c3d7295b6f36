"""Jamming references for frictionless packings in D dimensions (O'Hern, Silbert, Liu &
Nagel, PRE 68, 011306 (2003)): the isostatic contact count of a box walled in x and
periodic in the D - 1 other directions, and the power laws in the overlap delta0.

Counting (frictionless grains, rattlers removed, N of them): the D N coordinates
less the D - 1 uniform translations along the periodic directions (a wall fixes x;
the periodic images forbid rotations) are the degrees of freedom; a rigid packing
needs one independent contact per degree of freedom, plus one for the state of
self-stress that carries a positive pressure, plus one per further box length the
packing is balanced against: N_iso = D N - (D - 1) + max(n_box, 1) (scenes.moduli
counts so for disks and chains). Counting each contact at every grain it touches,
Z = (2 N_gg + N_w) / N with N_gg grain-grain and N_w wall contacts, so at N_iso

    Z_iso = (2 N_iso - N_w) / N = 2 D - N_w / N + 2 (max(n_box, 1) - D + 1) / N:

a wall contact is a constraint only one grain counts, so the walls' share N_w / N
of the 2D contacts per grain is missing (two flat walls of area A holding n_w
contacts per area, at packing fraction phi and mean grain volume v: N_w / N = 2
n_w v / (phi L_x), a boundary term). Z - Z_iso = 2 (N_c - N_iso) / N, the excess
scenes.moduli reports. Above jamming, with delta0 ~ phi - phi_c and the contact
law's energy ~ delta^alpha: P ~ delta0^(alpha - 1), Z - Z_iso ~ delta0^(1/2),
B ~ delta0^(alpha - 2), G ~ delta0^(alpha - 3/2), so c_L ~ delta0^((alpha - 2) / 2);
the exponents are the same in 2D and 3D, Z_iso is not.
"""

from __future__ import annotations

from granshock_cli.theory._numerics import check_alpha

__all__ = ["isostatic_contact_count", "isostatic_contact_number", "jamming_exponents"]


def _check(dimension: int, n_grains: int) -> None:
    if dimension not in (1, 2, 3):
        raise ValueError(f"dimension {dimension}: a line (1), disks (2) or spheres (3)")
    if n_grains < 1:
        raise ValueError(f"{n_grains} grains: a packing has at least one")


def isostatic_contact_count(n_grains: int, dimension: int, n_box: int = 2) -> int:
    """N_iso = D N - (D - 1) + max(n_box, 1) contacts (grain-grain and wall) for
    ``n_grains`` non-rattlers in a box walled in x, periodic otherwise; ``n_box``: the
    box lengths the packing is balanced against (2 for the disordered protocol's
    independent box, see the module doc)."""
    _check(dimension, n_grains)
    return dimension * n_grains - (dimension - 1) + max(n_box, 1)


def isostatic_contact_number(n_grains: int, n_wall_contacts: int, dimension: int,
                             n_box: int = 2) -> float:
    """Z_iso = (2 N_iso - N_w) / N: the isostatic mean contact number when each
    grain-grain contact counts at both grains and each of the ``n_wall_contacts``
    at its one grain; 2 D less the walls' share N_w / N and O(1 / N)."""
    n_iso = isostatic_contact_count(n_grains, dimension, n_box)
    return (2 * n_iso - n_wall_contacts) / n_grains


def jamming_exponents(alpha=2.5) -> dict[str, float]:
    """Exponents of the power laws in delta0 above jamming (O'Hern et al. 2003), for the
    contact energy ~ delta^alpha: pressure alpha - 1 (3/2 for Hertz), excess contact
    number 1/2, bulk modulus alpha - 2, shear modulus alpha - 3/2, longitudinal sound
    speed (alpha - 2) / 2 (M = B + 2 (D - 1) / D G is B at leading order: G / B ~
    delta0^(1/2))."""
    a = check_alpha(alpha)
    return {"pressure": a - 1.0, "excess_contact_number": 0.5, "bulk_modulus": a - 2.0,
            "shear_modulus": a - 1.5, "sound_speed": 0.5 * (a - 2.0)}
