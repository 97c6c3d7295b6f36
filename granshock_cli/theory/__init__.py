"""Closed-form and ODE results of the 1D theory of Gomez, Turner & Vitelli (PRE 86, 041302, 2012).

The theory describes a chain of equal grains (radius ``R``, mass ``m``) on a line, with
the contact law of the simulations,

    overlap delta,   force  eps * delta**(alpha - 1),   energy  eps / alpha * delta**alpha,

precompressed to a uniform overlap ``delta0 >= 0`` (``delta0 = 0`` is the sonic vacuum)
and driven by a piston at speed ``u_p``.  It gives the sound speed, the shock relation
v_S(u_P) of Sec. IV, its thermal-energy estimate, and the steady profiles of Appendix B.

Modules (each one subject; everything public is re-exported here, so callers write
``from granshock_cli import theory; theory.master_curve(...)``)
-------------------------------------------------------------------------------------
* :mod:`.chain`     chain parameters (by the rule of :mod:`granshock_cli.md.material`),
                    contact force, dashpot damping, the ``DEFAULT_*`` model constants
* :mod:`.shock`     sound speed and the shock relation v_S(u_P) in every direction
                    (Sec. IV, Eqs. tt + shockspeedtheory)
* :mod:`.master`    crossover speed u_P*, the master curve M(u_P/u_P*), its limits
                    and the power-law exponents (Sec. III.C, Fig. 5)
* :mod:`.thermal`   U_thermal and the energy budget per grain (Sec. IV)
* :mod:`.solitary`  solitary waves: speed <-> peak overlap (App. B)
* :mod:`.potential` the effective potential W(delta, v_S), its derivatives and the
                    critical viscosity (App. B)
* :mod:`.steady`    the damped steady-profile ODE and its classification (App. B)
* :mod:`.hugoniot`  Hugoniot, Rayleigh line, Dyakov parameter and stability
                    (Sec. III.D-E)
* ``_numerics``     private: cancellation-free divided differences, root finders,
                    argument checks

Conventions
-----------
* Units are the project's: lengths in mean grain diameters (so the chain spacing at zero
  overlap is ``2R = 1`` and ``R = 1/2`` by default), grain density 1, E* = 1, time in
  d * sqrt(rho / E*).  ``eps`` carries units E* d**(2 - alpha) (force / length**(alpha-1)).
  In 1D the "pressure" P is the contact force itself, P = eps * delta**(alpha - 1), and
  energies "per unit length" are per unit chain length (divide by the grain spacing
  ``2R - delta`` to go from per grain to per length).
* The defaults ``m`` and ``eps`` are those of :func:`chain_parameters` for mean-size disks
  with the Hertz prefactor: m = pi R**2 = pi/4, eps = 4/3 sqrt(R/2) = 2/3.
* ``alpha`` is a scalar >= 2 everywhere.  All other inputs of the closed-form functions
  broadcast with numpy rules; the ODE functions take scalars.
* The model parameters ``alpha``, ``R``, ``m``, ``eps`` (and ``exact_density``) are
  keyword arguments of every function they enter.

The two shock-speed conventions (``exact_density``)
-------------------------------------------------
The mass and momentum jump conditions for the chain, with density rho = m / (2R - delta)
and P = eps delta**(alpha-1), give for the lab-frame front speed

    v_S**2 = (2R - delta0)**2 * (eps / m) * (delta_S**(alpha-1) - delta0**(alpha-1))
                                           / (delta_S - delta0)                 (exact)

while the paper's Eq. (shockspeedtheory, Sec. IV) together with its c0 (App. B) reads

    v_S**2 = (2R)**2 * (eps / m) * (delta_S**(alpha-1) - delta0**(alpha-1))
                                  / (delta_S - delta0)                          (paper).

The paper's form is the exact *Lagrangian* front speed: the number of grains swept per
unit time times the undeformed spacing 2R (the continuum model of App. A labels grains
by x = 2Rn).  The lab speed is smaller by the factor (2R - delta0) / 2R.  The paper then
combines its v_S with the Eulerian mass balance u_P = v_S (delta_S - delta0)/(2R - delta0)
(Eq. tt), which makes u_P too large by 2R / (2R - delta0) -- a relative error
O(delta0 / 2R), below 1% for the paper's packings.  ``exact_density=False`` (default)
reproduces the paper's formulas; ``exact_density=True`` uses the exact lab-frame
relations, for which mass, momentum *and* the energy budget per grain close exactly.  The
same keyword selects the matching sound speed (2R or 2R - delta0 prefactor) and, in the
Appendix-B functions, converts a lab speed to the model's Lagrangian speed.

Paper typos found while deriving these results (the code implements the corrected forms)
-------------------------------------------------------------------------------------
* App. B, travelling-wave ODE before integration: printed
  ``R^2/(3 v^2) d4delta - v^2 d delta/dt + eps/(m v^2) d2[delta^(alpha-1)] = 0``; from the
  continuum equation it is
  ``R^2/(3 v^2) d4delta - d2delta + 4 R^2 eps/(m v^2) d2[delta^(alpha-1)] = 0``.  The
  integrated form and W (Eq. field) are correct.
* App. B, damped equation of motion: the nonlinear term is printed with 4R^2 instead of
  (2R)^alpha (App. A's Eq. motionphi); it does not affect W.
* Sec. IV: the Hertzian energy per unit length is printed as eps delta^alpha rho/M and
  rho_S delta_S^alpha/(M alpha); it is eps delta^alpha rho / (M alpha).
* Sec. IV: "U_thermal is (alpha-2)/4 of the potential energy" at delta0 = 0; the formula
  as printed gives (alpha-2)/2 of the Hertzian energy of one contact (one contact per
  grain in a chain).  See :func:`thermal_energy_ratio`.
"""

from granshock_cli.theory.chain import (
    DEFAULT_EPS,
    DEFAULT_MASS,
    DEFAULT_R,
    chain_parameters,
    contact_force,
    damping_from_dashpot,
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
