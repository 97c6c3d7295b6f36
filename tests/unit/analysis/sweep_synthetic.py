"""Synthetic sweep tables with known answers, for the collapse tests.

The grid is the fig5 sweep's (configs/sweep_fig5.yaml): 5 delta0 log-spaced
over 1e-5..1e-2 times 12 piston speeds u_P/u_P*(chain) log-spaced over
0.1..300, less the points the plan refuses (the 1D theory's shocked overlap
above integration.max_overlap = 0.1 d), which trims the strong end of the two
largest delta0.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from granshock_cli import theory

FIG5_DELTA0 = np.geomspace(1e-5, 1e-2, 5)
FIG5_RATIO = np.geomspace(0.1, 300.0, 12)
MAX_OVERLAP = 0.1


def fig5_speeds(delta0: float) -> np.ndarray:
    """The piston speeds the fig5 sweep runs at delta0 (refused ones left out)."""
    u = FIG5_RATIO * float(theory.crossover_speed(delta0))
    return u[theory.shocked_overlap(u, delta0) <= MAX_OVERLAP]


def c0_ideal(d0):
    return 0.7 * d0**0.25


def c0_2d(d0, c_corr=1.5):
    """c0 with the 2D correction: apparent exponent ~0.27 over 1e-5..1e-2."""
    return 0.7 * d0**0.25 * (1.0 + c_corr * np.sqrt(d0))


def ustar_ideal(d0):
    """u_P* ~ delta0^(5/4), 1.3 x the chain's (so a fit cannot return its prior)."""
    return 1.3 * float(theory.crossover_speed(d0))


def sweep_table(rng, *, c0_of=c0_ideal, ustar_of=ustar_ideal, alpha_of=lambda d0: 2.5,
                noise=0.01, c0_noise=0.01, delta0s=FIG5_DELTA0, speeds_of=fig5_speeds,
                mach_of=None) -> pd.DataFrame:
    """One row per (delta0, u_P): v_S = c0 M(u_P/u_P*; alpha(delta0)) (1 + noise N(0,1)).

    The measured c0 carries its own c0_noise; v_S_err and c0_err are the true
    noise levels. ``mach_of(u_p, delta0)`` replaces the master curve if given.
    """
    rows = []
    for d0 in delta0s:
        c0 = float(c0_of(d0))
        c0_meas = c0 * (1.0 + c0_noise * rng.normal())
        u = speeds_of(d0)
        if mach_of is None:
            m = theory.master_curve(u / ustar_of(d0), alpha=alpha_of(d0), delta0=d0)
        else:
            m = mach_of(u, d0)
        v = c0 * m * (1.0 + noise * rng.normal(size=len(u)))
        for u_p, v_s in zip(u, v, strict=True):
            rows.append({"delta0_group": d0, "delta0": d0, "piston_speed": u_p, "v_S": v_s,
                         "v_S_err": noise * v_s, "c0": c0_meas, "c0_err": c0_noise * c0_meas,
                         "n_seeds": 1, "rho0": 0.84, "P0": d0**1.5, "rho_S": 0.86,
                         "P_S": 2 * d0**1.5})
    return pd.DataFrame(rows)
