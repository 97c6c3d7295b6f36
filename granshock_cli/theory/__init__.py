"""Closed-form and ODE results of the 1D theory of Gomez, Turner & Vitelli (PRE 86, 041302, 2012).

A chain of equal grains (radius ``R``, mass ``m``) with the simulations' contact law
(force ``eps * delta**(alpha - 1)``, energy ``eps / alpha * delta**alpha``), precompressed
to a uniform overlap ``delta0 >= 0`` (0: the sonic vacuum) and driven by a piston at
``u_p``: the sound speed, the shock relation v_S(u_P) (Sec. IV), its thermal energy, and
the steady profiles (App. B).  One subject per module (:mod:`.chain`, :mod:`.shock`,
:mod:`.master`, :mod:`.thermal`, :mod:`.solitary`, :mod:`.potential`, :mod:`.steady`,
:mod:`.hugoniot`), with the continuum's elastic moduli and the jamming references in
any dimension (:mod:`.elastic`, :mod:`.jamming`); everything public is re-exported here,
so callers write ``theory.master_curve(...)``.

Units are the project's (lengths in mean diameters, so ``R = 1/2``; density 1; E* = 1);
in 1D the pressure is the contact force.  ``alpha`` is a scalar >= 2; the other inputs of
the closed forms broadcast, the ODE functions take scalars; the model parameters are
keyword arguments of every function they enter.  ``exact_density=False`` (default)
reproduces the paper's formulas (its v_S is the Lagrangian front speed), ``True`` the
exact lab-frame relations; the derivation, and the paper's typos corrected here, are in
docs/model.md.
"""

from granshock_cli.theory.chain import (
    DEFAULT_EPS,
    DEFAULT_MASS,
    DEFAULT_R,
    chain_parameters,
    contact_force,
    damping_from_dashpot,
)
from granshock_cli.theory.elastic import (
    isotropic_moduli,
    longitudinal_modulus,
    longitudinal_sound_speed,
)
from granshock_cli.theory.hugoniot import (
    DyakovResult,
    HugoniotState,
    downstream_mach,
    dyakov_parameter,
    dyakov_parameter_theory,
    dyakov_stability,
    hugoniot,
    rayleigh_slope,
)
from granshock_cli.theory.jamming import (
    isostatic_contact_count,
    isostatic_contact_number,
    jamming_exponents,
)
from granshock_cli.theory.master import (
    crossover_exponent,
    crossover_speed,
    master_curve,
    master_curve_interpolator,
    master_curve_parametric,
    master_curve_strong_limit,
    master_curve_weak_limit,
    sound_speed_exponent,
    strong_shock_exponent,
)
from granshock_cli.theory.potential import (
    critical_viscosity,
    effective_potential,
    effective_potential_curvature,
    effective_potential_derivative,
    shock_curvature,
)
from granshock_cli.theory.shock import (
    overlap_from_shock_speed,
    overlap_jump,
    piston_speed_from_overlap,
    shock_speed,
    shock_speed_from_overlap,
    shocked_overlap,
    sound_speed,
)
from granshock_cli.theory.solitary import solitary_overlap, solitary_wave_speed
from granshock_cli.theory.steady import (
    ProfileClassification,
    SteadyProfile,
    classify_profile,
    count_overshoots,
    steady_profile,
)
from granshock_cli.theory.thermal import (
    EnergyBudget,
    energy_budget_per_grain,
    thermal_energy,
    thermal_energy_ratio,
)

__all__ = [
    "DEFAULT_EPS",
    "DEFAULT_MASS",
    "DEFAULT_R",
    "DyakovResult",
    "EnergyBudget",
    "HugoniotState",
    "ProfileClassification",
    "SteadyProfile",
    "chain_parameters",
    "classify_profile",
    "contact_force",
    "count_overshoots",
    "critical_viscosity",
    "crossover_exponent",
    "crossover_speed",
    "damping_from_dashpot",
    "downstream_mach",
    "dyakov_parameter",
    "dyakov_parameter_theory",
    "dyakov_stability",
    "effective_potential",
    "effective_potential_curvature",
    "effective_potential_derivative",
    "energy_budget_per_grain",
    "hugoniot",
    "isostatic_contact_count",
    "isostatic_contact_number",
    "isotropic_moduli",
    "jamming_exponents",
    "longitudinal_modulus",
    "longitudinal_sound_speed",
    "master_curve",
    "master_curve_interpolator",
    "master_curve_parametric",
    "master_curve_strong_limit",
    "master_curve_weak_limit",
    "overlap_from_shock_speed",
    "overlap_jump",
    "piston_speed_from_overlap",
    "rayleigh_slope",
    "shock_curvature",
    "shock_speed",
    "shock_speed_from_overlap",
    "shocked_overlap",
    "solitary_overlap",
    "solitary_wave_speed",
    "sound_speed",
    "sound_speed_exponent",
    "steady_profile",
    "strong_shock_exponent",
    "thermal_energy",
    "thermal_energy_ratio",
]
